"""Mission files <-> ground-station plans: QGroundControl's ``.plan`` JSON and the MAVLink waypoint file.

Both formats carry the mission as the MAVLink items the vehicle's mission protocol speaks
(:func:`firmware_py.core.mission.mission_to_items`: item 0 the limits, then each leg's DUV item and its
modifiers,
NAV_WAYPOINT for a glide target); so an exported file can be loaded by QGroundControl, MAVProxy (``wp load``)
or pymavlink's ``mavwp`` and uploaded as is, and an imported one is validated by the same rules as ``duv
mission check`` (:func:`firmware_py.core.mission.mission_from_items`).

Lossless for what both can say: every leg field round-trips exactly (floats are written as their shortest
repr, NaN as JSON ``null`` / ``nan``; a waypoint as MAVLink's 1e-7 degrees). What a plan cannot say stays in
the TOML: the harness ``[[check]]`` entries and the ``[plant]``/``[ocean]`` tables (the vehicle neither
reads nor needs them). The ``.plan`` keeps the name and description under a top-level ``"duv"`` key
(QGroundControl reads the keys it documents and ignores others); the waypoint file cannot hold them, so an
import names the mission after the file.

``.plan`` (docs.qgroundcontrol.com, "Plan File Format"): ``fileType`` "Plan", ``version`` 1,
``groundStation``, ``mission`` {``version`` 2, ``firmwareType``, ``vehicleType``, ``cruiseSpeed``,
``hoverSpeed``, ``plannedHomePosition`` [lat, lon, alt], ``items``: SimpleItem {``type``, ``command``,
``frame``, ``params`` (7, null for NaN), ``autoContinue``, ``doJumpId``}}, ``geoFence`` {``version`` 2,
``polygons``, ``circles``}, ``rallyPoints`` {``version`` 2, ``points``}.

Waypoint file (mavlink.io, "File Formats"): ``QGC WPL 110``, then one tab-separated line per item: index,
current, frame, command, param1-4, x/lat, y/lon, z, autocontinue.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.mission import (
    Mission,
    MissionItem,
    mission_from_items,
    mission_to_dict,
    mission_to_items,
)
from userinput.errors import ConfigError

WPL_HEADER = "QGC WPL 110"
#: MAV_AUTOPILOT_GENERIC, MAV_TYPE_GENERIC: what our HEARTBEAT says (no other autopilot's tables apply).
PLAN_FIRMWARE_TYPE = 0
PLAN_VEHICLE_TYPE = 0


def _is_global(it: MissionItem) -> bool:
    return it.frame in pm.GLOBAL_FRAMES


def _num(v: float) -> float | None:
    return None if math.isnan(v) else v


def _home(m: Mission) -> list[float]:
    """plannedHomePosition: the first waypoint (a plan needs one; the vehicle takes its own GPS fix)."""
    for leg in m.legs:
        h = getattr(leg, "heading", None)
        if h is not None and h.has_waypoint:
            return [h.waypoint_lat_deg, h.waypoint_lon_deg, 0.0]
    return [0.0, 0.0, 0.0]


def to_plan(m: Mission) -> dict[str, Any]:
    """The QGroundControl .plan document of ``m``."""
    items = []
    for i, it in enumerate(mission_to_items(m)):
        x: float = it.x / 1e7 if _is_global(it) else float(it.x)
        y: float = it.y / 1e7 if _is_global(it) else float(it.y)
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": it.command,
                "doJumpId": i + 1,
                "frame": it.frame,
                "params": [_num(it.param1), _num(it.param2), _num(it.param3), _num(it.param4), x, y, it.z],
            }
        )
    duv: dict[str, Any] = {"name": m.name}
    if m.description:
        duv["description"] = m.description
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "duv",
        "mission": {
            "version": 2,
            "firmwareType": PLAN_FIRMWARE_TYPE,
            "vehicleType": PLAN_VEHICLE_TYPE,
            "cruiseSpeed": max((getattr(leg, "speed_mps", 0.0) for leg in m.legs), default=0.0),
            "hoverSpeed": 0,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": _home(m),
            "items": items,
        },
        "geoFence": {"version": 2, "polygons": [], "circles": []},
        "rallyPoints": {"version": 2, "points": []},
        "duv": duv,
    }


def to_waypoints(m: Mission) -> str:
    """The MAVLink waypoint file (``QGC WPL 110``) of ``m``."""
    lines = [WPL_HEADER]
    for i, it in enumerate(mission_to_items(m)):
        x: float = it.x / 1e7 if _is_global(it) else float(it.x)
        y: float = it.y / 1e7 if _is_global(it) else float(it.y)
        fields = [
            i,
            1 if i == 0 else 0,
            it.frame,
            it.command,
            it.param1,
            it.param2,
            it.param3,
            it.param4,
            x,
            y,
        ]
        lines.append("\t".join([*(_w(v) for v in fields), _w(it.z), "1"]))
    return "\n".join(lines) + "\n"


def _w(v: float | int) -> str:
    if isinstance(v, int):
        return str(v)
    if math.isnan(v):
        return "nan"
    return repr(float(v))


def _item(source: str, field: str, command: Any, frame: Any, p: list[Any]) -> MissionItem:
    """One item from a file's fields (ConfigError naming the field when one is no number)."""
    if isinstance(command, bool) or not isinstance(command, int):
        raise ConfigError(source, f"{field}.command", f"must be an integer MAV_CMD (got {command!r})")
    if isinstance(frame, bool) or not isinstance(frame, int):
        raise ConfigError(source, f"{field}.frame", f"must be an integer MAV_FRAME (got {frame!r})")
    vals: list[float] = []
    for k, v in enumerate(p):
        if v is None:
            vals.append(math.nan)
        elif isinstance(v, bool) or not isinstance(v, int | float):
            raise ConfigError(source, f"{field}.params[{k}]", f"must be a number or null (got {v!r})")
        else:
            vals.append(float(v))
    glob = frame in pm.GLOBAL_FRAMES  # x/y are lat/lon whatever the command (as _is_global exports them)
    xs, ys = vals[4], vals[5]
    for k, v in ((4, xs), (5, ys)):
        if not math.isfinite(v):
            raise ConfigError(source, f"{field}.params[{k}]", f"must be a finite number (got {v!r})")
    if glob:
        if not (-90.0 <= xs <= 90.0 and -180.0 <= ys <= 180.0):
            raise ConfigError(
                source, f"{field}.params[4]", "latitude in [-90, 90], longitude in [-180, 180] deg"
            )
        x, y = round(xs * 1e7), round(ys * 1e7)
    else:
        if xs != math.floor(xs) or ys != math.floor(ys) or max(abs(xs), abs(ys)) >= 2**31:
            raise ConfigError(
                source, f"{field}.params[4]", "param5/param6 of this command are int32 integers"
            )
        x, y = int(xs), int(ys)
    return MissionItem(command, frame, vals[0], vals[1], vals[2], vals[3], x, y, vals[6])


def items_from_plan(doc: Any, source: str) -> tuple[tuple[MissionItem, ...], str, str]:
    """(items, name, description) of a .plan document; ConfigError on what the schema does not allow."""
    if not isinstance(doc, dict) or doc.get("fileType") != "Plan":
        raise ConfigError(source, "fileType", 'must be "Plan" (a QGroundControl plan file)')
    if doc.get("version") != 1:
        raise ConfigError(source, "version", f"must be 1 (got {doc.get('version')!r})")
    mission = doc.get("mission")
    if not isinstance(mission, dict) or not isinstance(mission.get("items"), list):
        raise ConfigError(source, "mission.items", "required: a list of mission items")
    out: list[MissionItem] = []
    for i, raw in enumerate(mission["items"]):
        f = f"mission.items[{i}]"
        if not isinstance(raw, dict) or raw.get("type") != "SimpleItem":
            raise ConfigError(source, f"{f}.type", '"SimpleItem" only (no complex items in a DUV plan)')
        p = raw.get("params")
        if not isinstance(p, list) or len(p) != 7:
            raise ConfigError(source, f"{f}.params", "must be a list of 7 numbers (null for NaN)")
        out.append(_item(source, f, raw.get("command"), raw.get("frame"), p))
    raw_duv = doc.get("duv")
    duv: dict[str, Any] = raw_duv if isinstance(raw_duv, dict) else {}
    name, desc = duv.get("name"), duv.get("description")
    return (
        tuple(out),
        name if isinstance(name, str) else Path(source).stem,
        desc if isinstance(desc, str) else "",
    )


def items_from_waypoints(text: str, source: str) -> tuple[MissionItem, ...]:
    """The items of a ``QGC WPL 110`` file; ConfigError naming the line on a bad one."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines or lines[0].strip() != WPL_HEADER:
        raise ConfigError(source, "line 1", f'must be "{WPL_HEADER}" (a MAVLink waypoint file)')
    out: list[MissionItem] = []
    for n, ln in enumerate(lines[1:], start=2):
        cols = ln.split("\t") if "\t" in ln else ln.split()
        f = f"line {n}"
        if len(cols) != 12:
            raise ConfigError(source, f, f"needs 12 tab-separated fields (got {len(cols)})")
        try:
            seq, command, frame = int(cols[0]), int(cols[3]), int(cols[2])
            p: list[Any] = [float(c) for c in cols[4:11]]
        except ValueError:
            raise ConfigError(source, f, "fields must be numbers") from None
        if seq != len(out):
            raise ConfigError(source, f, f"index must be {len(out)} (got {seq})")
        out.append(_item(source, f, command, frame, p))
    return tuple(out)


def load_plan_file(path: str | Path) -> Mission:
    """Read a ``.plan`` or waypoint file and validate it into a mission (ConfigError, one line)."""
    p = Path(path)
    src = str(p)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(src, "file", f"cannot be read ({exc.__class__.__name__})") from None
    if text.lstrip().startswith("QGC WPL"):
        items, name, desc = items_from_waypoints(text, src), p.stem, ""
    else:
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(src, f"line {exc.lineno}", "not JSON (a .plan) nor QGC WPL 110") from None
        items, name, desc = items_from_plan(doc, src)
    m = mission_from_items(items, src, name=name)
    return dataclasses.replace(m, description=desc) if desc else m


# ---------------------------------------------------------------------- TOML out
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"TOML cannot hold {v!r} here")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a JSON string is a valid TOML basic string
    raise TypeError(f"no TOML for {type(v).__name__}")


def to_toml(m: Mission) -> str:
    """The TOML mission file of ``m`` (:func:`firmware_py.core.mission.mission_to_dict`; checks are not
    kept)."""
    doc = mission_to_dict(m)
    out: list[str] = []
    for k, v in doc.items():
        if not isinstance(v, dict | list):
            out.append(f"{k} = {_toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict):
            out.append(f"\n[{k}]")
            out.extend(f"{kk} = {_toml_value(vv)}" for kk, vv in v.items())
    for leg in doc["leg"]:
        out.append("\n[[leg]]")
        subs = []
        for kk, vv in leg.items():
            if isinstance(vv, dict):
                subs.append((kk, vv))
            else:
                out.append(f"{kk} = {_toml_value(vv)}")
        for kk, vv in subs:
            inner = ", ".join(f"{a} = {_toml_value(b)}" for a, b in vv.items())
            out.append(f"{kk} = {{ {inner} }}")
    return "\n".join(out) + "\n"

"""``duv mission export/import``: TOML missions <-> QGroundControl .plan and the MAVLink waypoint file.

Pins: every stock mission round-trips through both formats and back to TOML leg for leg; our .plan obeys the
rules QGroundControl's "Plan File Format" documents (encoded in :func:`plan_schema_problems`, which is shown
to fail on broken plans); pymavlink's ``mavwp.MAVWPLoader`` (nobody here wrote it) reads our waypoint file
into the same items; bad files are one line naming the field, exit 2, nothing written.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from pymavlink import mavwp

from firmware_py.core.mission import load_mission, mission_from_items, mission_to_items, parse_mission
from tests.helpers.mission_compare import first_difference, same
from tools.mission_convert import (
    items_from_plan,
    items_from_waypoints,
    load_plan_file,
    to_plan,
    to_toml,
    to_waypoints,
)
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
#: Exact but for a legacy ``_rad`` value, held in degrees to 1 ulp (3.2 rad -> 3.2000000000000006 rad)
ULP = 1e-15
MISSIONS = [p for p in sorted((ROOT / "missions").glob("*.toml")) if "network_trial" not in p.name]


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def plan_schema_problems(doc: Any) -> list[str]:
    """What a .plan breaks of the schema QGroundControl documents (its "Plan File Format" page)."""
    bad: list[str] = []
    if not isinstance(doc, dict):
        return ["top level is not an object"]
    if doc.get("fileType") != "Plan":
        bad.append('fileType must be "Plan"')
    if doc.get("version") != 1:
        bad.append("version must be 1")
    if not isinstance(doc.get("groundStation"), str):
        bad.append("groundStation must be a string")
    m = doc.get("mission")
    if not isinstance(m, dict):
        return [*bad, "mission must be an object"]
    if m.get("version") != 2:
        bad.append("mission.version must be 2")
    for k in ("firmwareType", "vehicleType"):
        if not isinstance(m.get(k), int) or isinstance(m.get(k), bool):
            bad.append(f"mission.{k} must be an integer (MAV_AUTOPILOT / MAV_TYPE)")
    for k in ("cruiseSpeed", "hoverSpeed"):
        if not _num(m.get(k)):
            bad.append(f"mission.{k} must be a number")
    home = m.get("plannedHomePosition")
    if not (isinstance(home, list) and len(home) == 3 and all(_num(v) for v in home)):
        bad.append("mission.plannedHomePosition must be [lat, lon, alt]")
    items = m.get("items")
    if not isinstance(items, list) or not items:
        return [*bad, "mission.items must hold at least one item"]
    last_jump = 0
    for i, it in enumerate(items):
        f = f"mission.items[{i}]"
        if not isinstance(it, dict) or it.get("type") != "SimpleItem":
            bad.append(f"{f}.type must be SimpleItem")
            continue
        for k in ("command", "frame", "doJumpId"):
            if not isinstance(it.get(k), int) or isinstance(it.get(k), bool):
                bad.append(f"{f}.{k} must be an integer")
        if not isinstance(it.get("autoContinue"), bool):
            bad.append(f"{f}.autoContinue must be true/false")
        p = it.get("params")
        if not (isinstance(p, list) and len(p) == 7 and all(v is None or _num(v) for v in p)):
            bad.append(f"{f}.params must be 7 numbers or null")
        if isinstance(it.get("doJumpId"), int):
            if it["doJumpId"] <= last_jump:
                bad.append(f"{f}.doJumpId must increase")
            last_jump = it["doJumpId"]
    fence = doc.get("geoFence", {"version": 2, "polygons": [], "circles": []})
    if not (isinstance(fence, dict) and fence.get("version") == 2):
        bad.append("geoFence.version must be 2")
    elif not (isinstance(fence.get("polygons"), list) and isinstance(fence.get("circles"), list)):
        bad.append("geoFence.polygons and circles must be lists")
    rally = doc.get("rallyPoints", {"version": 2, "points": []})
    if not (isinstance(rally, dict) and rally.get("version") == 2 and isinstance(rally.get("points"), list)):
        bad.append("rallyPoints must be {version 2, points []}")
    return bad


def _strict_json(text: str) -> Any:
    def no_constant(name: str) -> Any:
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=no_constant)


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_plan_round_trip_and_schema(path: Path) -> None:
    m = load_mission(path)
    text = json.dumps(to_plan(m), indent=4, allow_nan=False)
    doc = _strict_json(text)  # strict JSON: NaN params are null, as QGroundControl writes them
    assert plan_schema_problems(doc) == []
    items, name, _ = items_from_plan(doc, "x.plan")
    back = mission_from_items(items, "x.plan", name=name)
    assert name == m.name
    assert same(back.legs, m.legs, rel=ULP), first_difference(back.legs, m.legs, rel=ULP)
    assert (back.limits, back.controller, back.arm_at_start) == (m.limits, m.controller, m.arm_at_start)


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_waypoint_file_round_trip_and_toml(path: Path) -> None:
    m = load_mission(path)
    items = items_from_waypoints(to_waypoints(m), "x.waypoints")
    assert same(items, mission_to_items(m), rel=ULP)
    back = mission_from_items(items, "x.waypoints")
    assert same(back.legs, m.legs, rel=ULP)
    import tomllib

    again = parse_mission(tomllib.loads(to_toml(back)), "again.toml")
    assert same(again.legs, m.legs, rel=ULP) and again.limits == m.limits


def test_schema_check_fails_on_broken_plans() -> None:
    doc = to_plan(load_mission(ROOT / "missions" / "current_crossing.toml"))
    assert plan_schema_problems(doc) == []
    broken = json.loads(json.dumps(doc))
    broken["mission"]["items"][1]["params"] = broken["mission"]["items"][1]["params"][:6]
    broken["fileType"] = "plan"
    broken["mission"]["items"][2]["doJumpId"] = 1
    problems = plan_schema_problems(broken)
    assert (
        len(problems) == 3 and any("params" in p for p in problems) and any("fileType" in p for p in problems)
    )


def test_pymavlink_mavwp_reads_our_waypoint_file(tmp_path: Path) -> None:
    m = load_mission(ROOT / "missions" / "current_crossing.toml")
    f = tmp_path / "cc.waypoints"
    f.write_text(to_waypoints(m), encoding="utf-8")
    wp = mavwp.MAVWPLoader()
    n = wp.load(str(f))
    ours = mission_to_items(m)
    assert n == wp.count() == len(ours)
    for i, it in enumerate(ours):
        w = wp.wp(i)
        assert (w.seq, w.command, w.frame) == (i, it.command, it.frame)
        got = (w.param1, w.param2, w.param3, w.param4, w.z)
        want = (it.param1, it.param2, it.param3, it.param4, it.z)
        assert all((math.isnan(a) and math.isnan(b)) or a == b for a, b in zip(got, want, strict=True))
        if it.command == 16:
            assert (round(w.x * 1e7), round(w.y * 1e7)) == (it.x, it.y)  # a waypoint in degrees
            assert w.x == pytest.approx(18.0027)
        else:
            assert (w.x, w.y) == (it.x, it.y)
    # and mavwp's own writer gives a file we import to the same mission
    out = tmp_path / "by_mavwp.waypoints"
    wp.save(str(out))
    assert same(load_plan_file(out).legs, m.legs, rel=1e-9)


def test_bad_plan_is_one_line_naming_the_field_exit_2_nothing_written(tmp_path: Path) -> None:
    m = load_mission(ROOT / "missions" / "current_crossing.toml")
    doc = to_plan(m)
    glide = next(it for it in doc["mission"]["items"] if it["command"] == 31102)
    glide["params"][1] = glide["params"][0] - 5.0  # bottom above the top
    bad = tmp_path / "bad.plan"
    bad.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"leg\[4\]\.bottom_m"):
        load_plan_file(bad)
    out = tmp_path / "out.toml"
    r = subprocess.run(
        [sys.executable, "-m", "tools", "mission", "import", str(bad), "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "bottom_m" in r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]
    doc["mission"]["items"][0]["params"] = [1, 2]
    bad.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"mission\.items\[0\]\.params"):
        load_plan_file(bad)


def test_cli_export_then_import_gives_the_same_mission(tmp_path: Path) -> None:
    src = ROOT / "missions" / "paper_dual_mode.toml"
    for fmt in ("plan", "waypoints"):
        f = tmp_path / f"paper.{fmt}"
        t = tmp_path / f"paper_{fmt}.toml"
        for args in (
            ["export", str(src), "--format", fmt, "--out", str(f)],
            ["import", str(f), "--out", str(t)],
        ):
            r = subprocess.run(
                [sys.executable, "-m", "tools", "mission", *args],
                cwd=ROOT,
                capture_output=True,
                text=True,
                check=False,
            )
            assert r.returncode == 0, r.stderr
        assert same(load_mission(t).legs, load_mission(src).legs, rel=ULP)


def test_a_global_item_that_is_not_a_waypoint_reads_back_as_it_was_written() -> None:
    """One lat/lon rule (protocol.mavlink.GLOBAL_FRAMES) for export and import: a loiter at 18 N 116 E in
    MAV_FRAME_GLOBAL went out in degrees but came back as the integers 18 and 116 (import scaled only
    NAV_WAYPOINTs), 1e7 times off."""
    text = (
        "QGC WPL 110\n"
        "0\t1\t0\t17\t0\t0\t0\t0\t18.0001\t116.0002\t0\t1\n"  # MAV_CMD_NAV_LOITER_UNLIM, MAV_FRAME_GLOBAL
        "1\t0\t2\t31102\t30\t0\t0\t0\t7\t0\t0\t1\n"  # a DUV item in MAV_FRAME_MISSION: integers stay integers
    )
    loiter, duv = items_from_waypoints(text, "w.txt")
    assert (loiter.x, loiter.y) == (180_001_000, 1_160_002_000)
    assert (duv.x, duv.y) == (7, 0)
    with pytest.raises(ConfigError, match="latitude in"):
        items_from_waypoints(text.replace("18.0001", "95.0"), "w.txt")  # a global item's lat is range-checked

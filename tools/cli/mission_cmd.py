"""``duv mission check FILE...``: validate mission, fleet, scenario and campaign files.

Every file given is checked (one does not hide the next): a valid file prints its summary (unless
``--quiet``), a bad one its one-line error on stderr, and the exit code is 2 when any was bad, else 0.
A fleet file (``[[vehicle]]``, tools/run_fleet.py) checks each vehicle's mission from its launch point; a
scenario its mission and checks; a campaign its base and every scenario it names. Each mission must also fit
its own limits (:func:`firmware_py.core.mission.check_fit`, docs/missions.md "Does it fit?").
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from firmware_py.core.mission import Mission, check_fit
from userinput.errors import ConfigError
from userinput.toml_file import read_toml

ROOT = Path(__file__).resolve().parents[2]


def register(sub: Any) -> None:
    """Add ``duv mission``."""
    p = sub.add_parser("mission", help="mission files: check, export, import")
    msub = p.add_subparsers(dest="mission_command", metavar="ACTION")
    msub.required = True
    c = msub.add_parser("check", help="validate mission files against the schema (docs/missions.md)")
    c.add_argument("files", nargs="+", metavar="FILE")
    c.add_argument("--quiet", action="store_true", help="print nothing when valid")
    c.add_argument(
        "--start",
        metavar="LAT,LON",
        help="launch point [deg] for a mission file's first waypoint distance (default: not known, not "
        "counted; a fleet file gives each vehicle's)",
    )
    c.set_defaults(func=run_check)
    e = msub.add_parser(
        "export", help="a mission as a QGroundControl .plan or a MAVLink waypoint file (docs/missions.md)"
    )
    e.add_argument("file", metavar="FILE")
    e.add_argument("--format", choices=("plan", "waypoints"), required=True)
    e.add_argument("--out", metavar="OUT", help="write there (default: standard output)")
    e.set_defaults(func=run_export)
    i = msub.add_parser("import", help="a .plan or waypoint file as a TOML mission (validated)")
    i.add_argument("file", metavar="FILE")
    i.add_argument("--out", metavar="OUT.toml", help="write there (default: standard output)")
    i.set_defaults(func=run_import)


def _write_out(out: str | None, text: str) -> None:
    """Standard output, or ``out`` written whole (a temporary file renamed) so nothing is half-written."""
    if out is None:
        sys.stdout.write(text)
        return
    p = Path(out)
    if p.is_dir() or not p.parent.is_dir():
        raise ConfigError(out, "--out", "must be a file in an existing directory")
    tmp = p.with_name(f".{p.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(p)


def run_export(args: argparse.Namespace) -> int:
    """``duv mission export FILE --format plan|waypoints [--out OUT]``."""
    import json

    from tools.mission_convert import to_plan, to_waypoints
    from tools.run_mission import load_mission_file

    mission = load_mission_file(args.file)
    if args.format == "plan":
        text = json.dumps(to_plan(mission), indent=4, allow_nan=False) + "\n"
    else:
        text = to_waypoints(mission)
    _write_out(args.out, text)
    return 0


def run_import(args: argparse.Namespace) -> int:
    """``duv mission import FILE [--out OUT.toml]``: validated by the rules of ``duv mission check``."""
    from tools.mission_convert import load_plan_file, to_toml

    _write_out(args.out, to_toml(load_plan_file(args.file)))
    return 0


def describe(m: Mission) -> str:
    """One line per leg, for the operator."""
    out = [
        f"{m.source}: {m.name}: {len(m.legs)} legs, {len(m.check_tables)} checks, controller {m.controller}, "
        f"max depth {m.limits.max_depth_m:g} m, max duration {m.limits.max_duration_s:g} s"
    ]
    for i, leg in enumerate(m.legs):
        until = "" if math.isnan(leg.until_t_s) else f", until {leg.until_t_s:g} s"
        out.append(f"  leg[{i}] {leg.kind}{until}")
    return "\n".join(out)


def _start(text: str | None) -> tuple[float, float]:
    """``--start LAT,LON`` (NaN, NaN when not given)."""
    if text is None:
        return math.nan, math.nan
    try:
        lat, lon = (float(x) for x in text.split(","))
    except ValueError:
        raise ConfigError("--start", text, "must be LAT,LON in degrees, e.g. 18.0,116.0") from None
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 360.0):
        raise ConfigError("--start", text, "must be LAT in [-90, 90], LON in [-180, 360] deg")
    return lat, lon


def file_kind(path: str) -> str:
    """What a TOML file is: "fleet" ([[vehicle]]), "scenario" (mission = path), "campaign" (base = path)
    or "mission"."""
    try:
        data = read_toml(path)
    except ConfigError:
        return "mission"  # the mission reader reports it, as one line
    if isinstance(data.get("vehicle"), list):
        return "fleet"
    if isinstance(data.get("mission"), str):
        return "scenario"
    if isinstance(data.get("base"), str):
        return "campaign"
    return "mission"


def check_file(path: str, start: tuple[float, float] = (math.nan, math.nan)) -> list[str]:
    """Validate one file of any kind; its summary lines (ConfigError, one line, on the first problem)."""
    from hil.checks import validate_checks
    from hil.scenario import load_scenario
    from tools.campaign.spec import load_campaign
    from tools.run_fleet import check_fleet
    from tools.run_mission import load_mission_file

    kind = file_kind(path)
    if kind == "fleet":
        cfg, missions = check_fleet(path)
        head = f"{path}: fleet {cfg.name}: {len(cfg.vehicles)} vehicles"
        return [head] + [
            f"  {v.name} (system {v.system_id}) at {v.lat_deg:g}, {v.lon_deg:g}: "
            + describe(m).replace("\n", "\n  ")
            for v, m in zip(cfg.vehicles, missions, strict=True)
        ]
    if kind == "scenario":
        sc = load_scenario(path)
        mission = load_mission_file(sc.mission_path)
        validate_checks(sc.checks, path)
        check_fit(mission, *start)
        return [
            f"{path}: scenario {sc.name}: {len(sc.faults)} faults, {len(sc.checks)} checks, on "
            + describe(mission)
        ]
    if kind == "campaign":
        camp = load_campaign(path)
        paths = sorted({camp.base, *(c.path for c in camp.cases)})
        out = [f"{path}: campaign {camp.name}: {len(camp.cases)} cases over {len(paths)} files"]
        for p in paths:
            out.extend(
                "  " + line for line in check_file(str(ROOT / p) if not Path(p).is_absolute() else p, start)
            )
        return out
    mission = load_mission_file(path)
    check_fit(mission, *start)
    return [describe(mission)]


def run_check(args: argparse.Namespace) -> int:
    """Validate every file given; one line on stderr per bad file; 2 when any was bad, else 0."""
    start = _start(args.start)
    bad = 0
    for path in args.files:
        try:
            lines = check_file(path, start)
        except ConfigError as exc:
            print(f"duv: error: {exc}", file=sys.stderr)
            bad += 1
            continue
        if not args.quiet:
            print("\n".join(lines))
    if bad and len(args.files) > 1:
        print(f"duv mission check: {bad} of {len(args.files)} files bad", file=sys.stderr)
    return 2 if bad else 0

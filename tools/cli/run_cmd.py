"""``duv run MISSION [--bus lockstep|virtual|socketcan:CH] [--out DIR] [--seed N]``: a mission in the HIL.

Exit 0 when the mission's own checks pass, 1 when they fail, 2 on bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from protocol.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser(
        "run", help="run a mission in the lockstep HIL harness (summary, rrd, CAN log, report)"
    )
    p.add_argument("mission", help="mission TOML file, e.g. missions/paper_dual_mode.toml")
    p.add_argument(
        "--bus",
        default=None,
        help="lockstep (in-process, no locks or copies; the default), virtual (python-can's in-process bus, "
        "frame-identical), or socketcan:CHANNEL (firmware and safety node as their own processes)",
    )
    p.add_argument("--out", type=Path, default=None, help="output directory (default: out/<mission name>)")
    p.add_argument("--seed", type=int, default=0, help="seed of the ocean and sensor noise (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--realtime", action="store_true", help="pace to the wall clock (bench); report jitter")
    p.add_argument(
        "--link",
        choices=("bench", "surface"),
        default="bench",
        help="ground link model: bench (always on, default) or surface (only at the surface, ~300 B/s)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hil.bus import IN_PROCESS
    from hil.fleet import is_fleet_file
    from tools.run_mission import run_mission

    out = args.out if args.out is not None else Path("out") / Path(args.mission).stem
    if is_fleet_file(args.mission):  # several vehicles: each its own bus and firmware (duv fleet)
        from tools.cli import fleet_cmd

        bus = args.bus if args.bus is not None else "lockstep"
        if bus not in IN_PROCESS:
            raise ConfigError(
                "--bus", bus, "a fleet runs on in-process buses (virtual or lockstep), in lockstep"
            )
        if args.realtime:
            raise ConfigError("--realtime", args.mission, "a fleet runs in lockstep, as fast as it can")
        fleet_args = argparse.Namespace(
            fleet=args.mission,
            out=str(out),
            max_duration=None,
            workers=2,
            bus=bus,
            link=args.link,
            quiet=args.quiet,
        )
        return int(fleet_cmd.run(fleet_args))
    summary = run_mission(
        args.mission,
        out,
        seed=args.seed,
        bus=args.bus if args.bus is not None else "lockstep",
        quiet=args.quiet,
        realtime=args.realtime,
        link=args.link,
    )
    for name, c in summary["checks"].items():
        print(f"  {'ok  ' if c['ok'] else 'FAIL'} {name}: {c['value']} ({c['limit']})")
    files = ", ".join(sorted(p.name for p in out.iterdir()))
    print(
        f"{summary['result']}: {summary['sim_time_s']:.0f} s simulated in {summary['wall_time_s']:.1f} s "
        f"({summary['rtf']}x real time); outputs in {out}/: {files}"
    )
    return 0 if summary["result"] == "pass" else 1

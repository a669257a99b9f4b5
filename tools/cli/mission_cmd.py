"""``duv mission check FILE...``: validate mission files (exit 0 when all are valid, 2 on the first bad)."""

from __future__ import annotations

import argparse
import math
from typing import Any

from firmware_py.mission import Mission


def register(sub: Any) -> None:
    """Add ``duv mission``."""
    p = sub.add_parser("mission", help="mission files: check")
    msub = p.add_subparsers(dest="mission_command", metavar="ACTION")
    msub.required = True
    c = msub.add_parser("check", help="validate mission files against the schema (docs/missions.md)")
    c.add_argument("files", nargs="+", metavar="FILE")
    c.add_argument("--quiet", action="store_true", help="print nothing when valid")
    c.set_defaults(func=run_check)


def describe(m: Mission) -> str:
    """One line per leg, for the operator."""
    out = [
        f"{m.source}: {m.name}: {len(m.legs)} legs, {len(m.checks)} checks, controller {m.controller}, "
        f"max depth {m.limits.max_depth_m:g} m, max duration {m.limits.max_duration_s:g} s"
    ]
    for i, leg in enumerate(m.legs):
        until = "" if math.isnan(leg.until_t_s) else f", until {leg.until_t_s:g} s"
        out.append(f"  leg[{i}] {leg.kind}{until}")
    return "\n".join(out)


def run_check(args: argparse.Namespace) -> int:
    """Validate each file; a ConfigError propagates to the CLI (one line, exit 2)."""
    from tools.run_mission import load_mission_file

    for path in args.files:
        mission = load_mission_file(path)
        if not args.quiet:
            print(describe(mission))
    return 0

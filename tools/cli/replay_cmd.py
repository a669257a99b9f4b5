"""``duv replay RUN_DIR/can.log [--mission FILE]``: does a fresh firmware send exactly the logged commands?

Exit 0 when identical, 1 when the firmware's frames differ, 2 on bad input (including a log with no firmware
frames: an empty or garbage file is never "identical").
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("replay", help="replay a CAN log against a fresh firmware and compare its commands")
    p.add_argument("log", type=Path, help="can.log of a run (candump text)")
    p.add_argument("--mission", default=None, help="mission file (default: from summary.json beside the log)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hil.replay import replay

    mission = args.mission
    if mission is None:
        summary = args.log.parent / "summary.json"
        try:
            mission = json.loads(summary.read_text())["mission_path"]
        except (OSError, KeyError, TypeError, ValueError):
            mission = None
        if not isinstance(mission, str):
            raise ConfigError(str(summary), "mission_path", "needed to find the mission: pass --mission")
    result = replay(args.log, mission)
    print(
        f"fed {result.frames_in} frames; firmware frames: {result.expected} logged, "
        f"{result.produced} replayed, {result.matched} identical; {result.bad_lines} unreadable lines"
    )
    if result.identical:
        print("identical: the firmware's commands match the log exactly")
        return 0
    print(f"DIFFERENT: {result.first_mismatch}")
    return 1

"""``duv demo [--out DIR] [--seed N] [--quiet]``: the paper's dual-mode mission, the run ``make demo`` makes.

Shorthand for ``duv run missions/paper_dual_mode.toml --out out/paper_dual_mode``: the mission in lockstep on
the in-process CAN bus, writing ``summary.json``, ``telemetry.rrd``, ``can.log``, ``report.png`` and
``trace.npz`` into DIR. Exit 0 when the mission's checks pass, 1 when one fails, 2 on bad input. (The
plant-only open-loop dive this command used to run is ``duv sim argo-dive``.)
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

#: The paper's mission, found from this file so ``duv demo`` works from any directory.
PAPER_MISSION = Path(__file__).resolve().parents[2] / "missions" / "paper_dual_mode.toml"


def register(sub: Any) -> None:
    """Add ``duv demo`` to the ``duv`` parser."""
    p = sub.add_parser(
        "demo", help="the paper's dual-mode mission, as make demo (duv run missions/paper_dual_mode.toml)"
    )
    p.add_argument(
        "--out", default="out/paper_dual_mode", help="output directory (default out/paper_dual_mode)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the ocean and sensor noise (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def run_argv(args: argparse.Namespace) -> list[str]:
    """The ``duv run`` command line this demo stands for."""
    argv = ["run", str(PAPER_MISSION), "--out", str(args.out), "--seed", str(args.seed)]
    return [*argv, "--quiet"] if args.quiet else argv


def run(args: argparse.Namespace) -> int:
    """Run the paper's mission through ``duv run`` (same parser, same defaults); returns the exit code."""
    from tools.cli import build_parser

    run_args = build_parser().parse_args(run_argv(args))
    return int(run_args.func(run_args))

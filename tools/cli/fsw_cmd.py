"""``duv fsw --mission FILE [--bus ...]``: the flight software executable, as ``python -m firmware_py``."""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    from firmware_py.__main__ import add_arguments

    p = sub.add_parser(
        "fsw", help="the flight software executable (python -m firmware_py): bus, params, mission, log"
    )
    add_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from firmware_py.__main__ import config_from_args
    from firmware_py.main_loop import StopFlag
    from firmware_py.main_loop import run as run_fsw

    cfg = config_from_args(args)  # ConfigError: one line, exit 2 (tools.cli.main)
    stop = StopFlag()
    stop.install()
    try:
        return run_fsw(cfg, stop)
    finally:
        stop.uninstall()

"""``duv fleet FLEET.toml --out DIR [--max-duration S] [--workers N] [--quiet]``: a multi-vehicle trial."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from protocol.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("fleet", help="run several vehicles in one ocean (writes ctd.csv, fleet.json)")
    p.add_argument("fleet", help="fleet file (TOML with [[vehicle]] tables)")
    p.add_argument("--out", required=True, help="run directory to write")
    p.add_argument(
        "--max-duration", type=float, default=None, metavar="S", help="cut each vehicle's run at S s"
    )
    p.add_argument("--workers", type=int, default=2, help="vehicles run in parallel processes (default 2)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hil.fleet import load_fleet, run_fleet

    if args.max_duration is not None and not args.max_duration > 0.0:
        raise ConfigError("--max-duration", "S", f"must be > 0 s (got {args.max_duration:g})")
    if not 1 <= args.workers <= 64:
        raise ConfigError("--workers", "N", f"must be in [1, 64] (got {args.workers})")
    cfg = load_fleet(args.fleet)
    meta = run_fleet(
        cfg, Path(args.out), max_duration_s=args.max_duration, workers=args.workers, quiet=args.quiet
    )
    for v in meta["vehicles"]:
        print(
            f"{v['name']} (id {v['system_id']}): {v['sim_time_s']:.0f} s simulated, "
            f"{v['ctd_samples']} CTD samples, "
            f"max depth {v['max_depth_m']:.0f} m, rtf {v['rtf']:.0f}x, {v['end_reason']}"
        )
    print(
        f"fleet: {meta['ctd_samples']} CTD samples, {meta['wall_time_s']:.1f} s wall, "
        f"fleet rtf {meta['fleet_rtf']:.0f}x"
    )
    print(f"wrote {Path(args.out) / 'ctd.csv'}", file=sys.stderr)
    return 0

"""``duv fleet FLEET.toml --out DIR [--max-duration S] [--workers N] [--quiet]``: a multi-vehicle trial.

``duv run FLEET.toml`` is the same with ``--workers 2`` and ``--out out/<fleet file name>``. Exit 0 when every
vehicle's CTD samples reached the ground station, 1 when some did not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser(
        "fleet",
        help="run several vehicles in one ocean, one ground station (ctd.csv, telemetry.rrd, fleet.json)",
    )
    p.add_argument(
        "fleet", help="fleet file (TOML with [[vehicle]] tables), e.g. missions/network_trial.toml"
    )
    p.add_argument("--out", required=True, help="run directory to write")
    p.add_argument(
        "--max-duration", type=float, default=None, metavar="S", help="cut each vehicle's run at S s"
    )
    p.add_argument(
        "--workers", type=int, default=2, help="vehicles run in parallel Dask worker processes (default 2)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the vehicles on an existing Dask cluster (tcp://HOST:8786), as duv campaign does",
    )
    p.add_argument(
        "--bus",
        default="lockstep",
        choices=("lockstep", "virtual"),
        help="each vehicle's in-process CAN bus: lockstep (default, fast) or python-can's virtual",
    )
    p.add_argument(
        "--link",
        default="bench",
        choices=("bench", "surface"),
        help="ground link: bench (always on, default) or surface (only at the surface, ~300 B/s)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument(
        "--mavlink",
        default=None,
        metavar="udpout:HOST:PORT|udp:HOST:PORT",
        help="stream every vehicle live (own system id) through one hub to a ground station there",
    )
    p.add_argument(
        "--speed", type=float, default=None, metavar="N", help="pace each vehicle at N x real time"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hil.fleet import load_fleet
    from tools.run_fleet import run_fleet

    if args.max_duration is not None and not args.max_duration > 0.0:
        raise ConfigError("--max-duration", "S", f"must be > 0 s (got {args.max_duration:g})")
    if not 1 <= args.workers <= 64:
        raise ConfigError("--workers", "N", f"must be in [1, 64] (got {args.workers})")
    speed = getattr(args, "speed", None)
    if speed is not None and not (math.isfinite(speed) and 0.0 < speed <= 1000.0):
        raise ConfigError("--speed", str(speed), "must be a number in (0, 1000] (times real time)")
    if getattr(args, "mavlink", None) is not None:
        from firmware_py.udp_link import open_udp_link

        open_udp_link(args.mavlink, "--mavlink").close()  # bad endpoint: exit 2 before anything runs
    cfg = load_fleet(args.fleet)
    out = Path(args.out)
    meta = run_fleet(
        cfg,
        out,
        max_duration_s=args.max_duration,
        workers=args.workers,
        quiet=args.quiet,
        bus=args.bus,
        link=args.link,
        scheduler=args.scheduler,
        mavlink=getattr(args, "mavlink", None),
        speed=getattr(args, "speed", None),
    )
    for v in meta["vehicles"]:
        g = v["ground_station"]["ctd"]
        err = g["position_error_m"]
        print(
            f"{v['name']} (id {v['system_id']}): {v['sim_time_s']:.0f} s simulated, rtf {v['rtf']:.0f}x, "
            f"max depth {v['max_depth_m']:.0f} m, {v['end_reason']}; CTD {g['received']} received of "
            f"{v['onboard_ctd_samples']} logged ({g['still_queued_onboard']} still queued), "
            f"{g['sequence_gaps']} gaps, dead-reckoning error median {err['dead_reckoned_median']} m"
        )
    print(
        f"fleet: {meta['ctd_samples']} CTD samples, {meta['wall_time_s']:.1f} s wall "
        f"(ground station {meta['ground_station_wall_time_s']:.1f} s), fleet rtf {meta['fleet_rtf']}x"
    )
    files = ", ".join(sorted(p.name for p in out.iterdir() if not p.name.startswith(".")))
    print(f"outputs in {out}/: {files}", file=sys.stderr)
    if not meta["ctd_complete"]:
        print("FAIL: some CTD samples did not reach the ground station (see fleet.json)", file=sys.stderr)
        return 1
    return 0

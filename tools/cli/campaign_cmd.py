"""``duv campaign CAMPAIGN.toml --out DIR [--workers N] [--scheduler ADDRESS]``: many runs on Dask.

Exit 0 when every case passes, 1 when any case fails or errs, 2 on bad input, 130 when interrupted (re-run
the same command to resume).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("campaign", help="run a campaign (factors x seeds) of missions or scenarios on Dask")
    p.add_argument("campaign", help="campaign TOML file, e.g. campaigns/robustness.toml")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: out/campaign_<name>)")
    p.add_argument(
        "--workers", type=int, default=None, help="local Dask worker processes (default: CPU count)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster (tcp://HOST:8786) instead of a local one",
    )
    p.add_argument("--list", action="store_true", help="print the cases and exit")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tools.campaign.runner import run_campaign
    from tools.campaign.spec import load_campaign
    from tools.engine import EngineSpec

    engine = EngineSpec(scheduler=args.scheduler, workers=args.workers)
    camp = load_campaign(args.campaign)
    out = args.out if args.out is not None else Path("out") / f"campaign_{camp.name}"
    if args.list:
        for c in camp.cases:
            print(c.case, c.command(str(out / "repro" / c.case), camp.bus))
        return 0
    summary = run_campaign(camp, out, engine, quiet=args.quiet)
    print(
        f"{summary['pass']}/{summary['cases']} cases pass ({summary['fail']} fail, "
        f"{summary['error']} error); outputs in {out}/: results.parquet, summary.json, report.png, "
        "failures.txt"
    )
    for level_key, levels in summary["by_factor"].items():
        rates = ", ".join(f"{lv}: {v['pass']}/{v['cases']}" for lv, v in levels.items())
        print(f"  {level_key}: {rates}")
    return 0 if summary["pass"] == summary["cases"] else 1

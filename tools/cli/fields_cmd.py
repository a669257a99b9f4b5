"""``duv fields RUN_DIR|FILE... [--out DIR] [--grid NX,NY,NZ] [--time T_S|ISO] [--depth MIN,MAX]
[--iso-t/--iso-s L] [--estimator NAME] [--workers N | --scheduler ADDR]``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def _ints(text: str, option: str, n: int) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(option, text, f"must be {n} comma-separated integers") from None
    if len(values) != n:
        raise ConfigError(option, text, f"must be {n} comma-separated integers")
    return values


def _floats(text: str, option: str, n: int) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(option, text, f"must be {n} comma-separated numbers") from None
    if len(values) != n:
        raise ConfigError(option, text, f"must be {n} comma-separated numbers")
    return values


def _time(text: str) -> float:
    """``--time``: seconds since the package's epoch (:data:`tools.fields.readers.EPOCH`) or ISO 8601 UTC."""
    import datetime as dt

    from tools.fields.readers import EPOCH

    try:
        return float(text)
    except ValueError:
        pass
    try:
        when = dt.datetime.fromisoformat(text.strip().replace("Z", "+00:00"))
    except ValueError:
        raise ConfigError(
            "--time", text, "must be seconds (T_S) or an ISO 8601 time (2019-07-22T12:00Z)"
        ) from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=dt.UTC)
    return (when - EPOCH).total_seconds()


def register(sub: Any) -> None:
    p = sub.add_parser("fields", help="reconstruct T/S/C fields from a run's CTD casts (kriging)")
    p.add_argument(
        "run_dir",
        nargs="+",
        metavar="INPUT",
        help="a run directory holding ctd.csv (and fleet.json), or data files: IOOS Glider DAC or OG1 "
        "NetCDF, "
        "Argo *_prof.nc, ctd.csv (each file a platform; --out required; see docs/fields.md)",
    )
    p.add_argument("--out", default=None, help="output directory (default RUN_DIR/fields)")
    p.add_argument("--grid", default="40,40,100", metavar="NX,NY,NZ", help="grid nodes (default 40,40,100)")
    p.add_argument(
        "--time",
        default=None,
        metavar="T_S|ISO",
        help="field time: seconds since 2021-04-24T00:00Z (a run's t = 0) or an ISO 8601 UTC time "
        "(default: mid-data)",
    )
    p.add_argument("--depth", default=None, metavar="MIN,MAX", help="depth range [m] (default: the data's)")
    p.add_argument(
        "--iso-t", default=None, metavar="LEVELS", help="temperature isosurfaces, deg C (comma list)"
    )
    p.add_argument("--iso-s", default=None, metavar="LEVELS", help="salinity isosurfaces, psu (comma list)")
    p.add_argument(
        "--no-cv",
        action="store_true",
        help="skip leave-one-profile-out cross-validation (the blocked CV that chooses the method "
        "always runs)",
    )
    p.add_argument(
        "--positions",
        default="reported",
        metavar="reported|true",
        help="sample positions: as the vehicles reported them (default) or the plant's true track",
    )
    p.add_argument(
        "--estimator",
        default=None,
        metavar="NAME",
        help="reconstruction method: only sk-blocked-cv (kriging or a baseline per variable, by blocked CV; "
        "docs/fields.md)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="solve the kriging neighbourhoods as Dask tasks on a local cluster of N worker processes",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="solve them on the Dask cluster at ADDR (tcp://HOST:8786) instead",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tools.engine import EngineSpec
    from tools.fields.estimator import ESTIMATOR_NAME
    from tools.fields.pipeline import run_fields

    nx, ny, nz = _ints(args.grid, "--grid", 3)
    engine = None
    if args.workers is not None or args.scheduler is not None:
        engine = EngineSpec(scheduler=args.scheduler, workers=args.workers)
    depth = _floats(args.depth, "--depth", 2) if args.depth is not None else None
    m = run_fields(
        Path(args.run_dir[0]) if len(args.run_dir) == 1 else [Path(p) for p in args.run_dir],
        Path(args.out) if args.out else None,
        shape=(nx, ny, nz),
        t_s=_time(args.time) if args.time is not None else None,
        depth_m=(depth[0], depth[1]) if depth is not None else None,
        iso_t=args.iso_t,
        iso_s=args.iso_s,
        cross_validation=not args.no_cv,
        positions=args.positions,
        estimator=args.estimator or ESTIMATOR_NAME,
        engine=engine,
    )
    out = Path(args.out) if args.out else Path(args.run_dir[0]) / "fields"
    print(
        f"{m['casts']} casts, {m['samples']} samples ({m['samples_below_50m']} below 50 m) -> {out} "
        f"in {m['fields_s']:.1f} s; estimator {m['estimator']['name']}, {m['engine']}"
    )
    for name in ("temperature_c", "salinity_psu"):
        line = [name]
        if "cv" in m:
            cv_b = m["cv"][name]["blocked"]["combined"]
            line.append(
                f"field by {m['cv'][name]['chosen']}; blocked-cv rmse "
                + ", ".join(
                    f"{k} {cv_b[k]['grid_like_rmse']:.4g}" for k in ("kriging", "idw", "nearest_profile")
                )
            )
        if "truth" in m:
            tr = m["truth"][name]
            line.append(
                "grid rmse "
                + ", ".join(
                    f"{k} {tr[k]['rmse']:.4g}" for k in ("default", "kriging", "idw", "nearest_profile")
                )
            )
            line.append(f"95 % coverage {tr['coverage_95']['all']:.1%}")
        if "lopo_cv" in m:
            cv = m["lopo_cv"][name]
            line.append(
                "lopo rmse "
                + ", ".join(f"{k} {cv[k]['rmse']:.4g}" for k in ("kriging", "idw", "nearest_profile"))
            )
        print("  " + "; ".join(line))
    return 0

"""``duv sim open-loop`` and ``duv sim argo-dive``: the plant alone, no firmware.

``open-loop`` flies fixed actuator settings and prints the flight figures; ``argo-dive``
(:mod:`tools.cli.argo_dive_cmd`) dives to a depth and back with full ballast and writes a summary and a plot.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from tools.cli import argo_dive_cmd
from userinput.errors import ConfigError


def register(sub: Any) -> None:
    """Add ``duv sim ...`` to the ``duv`` parser."""
    p = sub.add_parser("sim", help="run the plant alone (no firmware)")
    simsub = p.add_subparsers(dest="sim_command", metavar="SIMCOMMAND", parser_class=type(p))
    simsub.required = True
    ol = simsub.add_parser("open-loop", help="fixed actuator settings, no controller")
    ol.add_argument(
        "--params", default="consistent", help="paper, consistent or a TOML file (default consistent)"
    )
    ol.add_argument("--mb", type=float, required=True, metavar="KG", help="ballast m_b [kg], + heavier")
    ol.add_argument("--gamma", type=float, required=True, metavar="DEG", help="eccentric-mass angle [deg]")
    ol.add_argument(
        "--rmrx", type=float, required=True, metavar="M", help="moving mass from trim [m], + forward"
    )
    ol.add_argument("--duration", type=float, required=True, metavar="S", help="simulated time [s]")
    ol.add_argument(
        "--dt", type=float, default=0.1, metavar="S", help="plant step [s], must divide 0.1 (0.1)"
    )
    ol.add_argument(
        "--uniform", action="store_true", help="still uniform water (1025 kg/m^3) instead of the ocean"
    )
    ol.add_argument("--json", action="store_true", help="print one JSON object")
    ol.set_defaults(func=run_open_loop_cmd)
    argo_dive_cmd.register(simsub)


def run_open_loop_cmd(args: argparse.Namespace) -> int:
    """Run ``duv sim open-loop``; returns the exit code."""
    from sim.open_loop import run_open_loop, validate_settings
    from sim.parameters import load_params
    from sim.plant import UniformWater

    params = load_params(args.params)
    validate_settings(params, args.mb, args.gamma, args.rmrx, args.duration)
    if not (math.isfinite(args.dt) and args.dt > 0.0):
        raise ConfigError("--dt", "dt", f"must be > 0 s and divide 0.1 s (got {args.dt:g})")
    long_run = args.duration >= 1800.0

    def progress(t_s: float, depth_m: float) -> None:
        if long_run:
            print(
                f"[sim] t = {t_s:8.0f} s of {args.duration:.0f} s, depth {depth_m:7.1f} m",
                file=sys.stderr,
                flush=True,
            )

    try:
        result = run_open_loop(
            params,
            m_b_kg=args.mb,
            gamma_deg=args.gamma,
            r_mrx_m=args.rmrx,
            duration_s=args.duration,
            dt_s=args.dt,
            ocean=UniformWater() if args.uniform else None,
            progress=progress,
        )
    except ConfigError as exc:
        if exc.source == "dt_s":  # the plant names its argument; the user typed --dt
            raise ConfigError("--dt", "dt", exc.allowed) from None
        raise
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, sort_keys=True))
        return 0
    print(
        f"open loop: m_b {args.mb:+.3f} kg, gamma {args.gamma:.1f} deg, r_mrx {args.rmrx:+.4f} m, "
        f"{result.duration_s:.0f} s ({params.source})"
    )
    print(f"{'':28s}{'final':>12s}{'steady':>12s}")
    for name, unit in (
        ("depth_m", "m"),
        ("horizontal_speed_mps", "m/s"),
        ("vertical_speed_mps", "m/s"),
        ("speed_through_water_mps", "m/s"),
        ("pitch_deg", "deg"),
        ("roll_deg", "deg"),
        ("heading_deg", "deg"),
        ("heading_rate_deg_s", "deg/s"),
        ("glide_path_deg", "deg"),
        ("alpha_deg", "deg"),
        ("net_mass_kg", "kg"),
    ):
        label = f"{name} [{unit}]"
        print(f"{label:28s}{getattr(result.final, name):12.4f}{getattr(result.steady, name):12.4f}")
    print(f"steady state (last {result.window_s:.0f} s): {'yes' if result.steady_reached else 'not yet'}")
    return 0

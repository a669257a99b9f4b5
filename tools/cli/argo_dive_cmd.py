"""``duv sim argo-dive --out DIR``: an open-loop Argo dive and ascent of the plant alone.

No firmware, no controller: full heavy and vertical to ``--depth`` (default 1000 m), then full light back
to the surface. Writes DIR/summary.json and DIR/report.png and prints where they are. DIR is checked before
the dive and replaced whole, only if empty or a previous output of ours (:mod:`tools.output_dir`).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(simsub: Any) -> None:
    """Add ``argo-dive`` to the ``duv sim`` subcommands."""
    p = simsub.add_parser("argo-dive", help="open-loop Argo dive and ascent: summary.json and report.png")
    p.add_argument("--out", default="out/argo_dive", help="output directory (default out/argo_dive)")
    p.add_argument("--params", default="consistent", help="paper, consistent or a TOML file")
    p.add_argument("--depth", type=float, default=1000.0, metavar="M", help="turnaround depth [m] (1000)")
    p.add_argument("--seed", type=int, default=0, help="ocean seed")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``duv sim argo-dive``; returns the exit code."""
    from sim.ocean import Ocean
    from sim.parameters import load_params
    from sim.plant import Plant

    if not (math.isfinite(args.depth) and 10.0 <= args.depth <= 4000.0):
        raise ConfigError("--depth", "depth", f"must be in [10, 4000] m (got {args.depth:g})")
    from tools.output_dir import check_out_dir, staged_dir

    params = load_params(args.params)
    out = Path(args.out)
    check_out_dir(out, "--out", [args.params] if Path(args.params).suffix == ".toml" else [])
    plant = Plant(params, Ocean(seed=args.seed), seed=args.seed)
    mp = params.mass
    wall0 = time.perf_counter()
    series: dict[str, list[float]] = {
        k: [] for k in ("t_s", "depth_m", "vz_mps", "pitch_deg", "m_b_kg", "rho")
    }
    plant.set_targets(mp.m_b_max, mp.r_mrx_max, math.pi)  # Argo descent: heavy, vertical nose-down
    events: list[dict[str, object]] = [{"t_s": 0.0, "severity": "info", "text": "descent"}]
    modes: list[dict[str, object]] = [{"t_s": 0.0, "mode": "ARGO_DESCENT"}]
    ascending = False
    max_depth = 0.0
    limit_s = 6.0 * 3600.0
    while plant.t_s < limit_s:
        plant.step()
        t = plant.truth
        max_depth = max(max_depth, t.z_m)
        if not ascending and t.z_m >= args.depth:
            ascending = True
            plant.set_targets(mp.m_b_min, mp.r_mrx_min, math.pi)  # full light, nose up
            events.append({"t_s": plant.t_s, "severity": "info", "text": f"turnaround at {t.z_m:.1f} m"})
            modes.append({"t_s": plant.t_s, "mode": "ARGO_ASCENT"})
        if ascending and t.at_surface and t.vz_mps > -0.01:
            events.append({"t_s": plant.t_s, "severity": "info", "text": "at the surface"})
            modes.append({"t_s": plant.t_s, "mode": "SURFACE"})
            break
        if plant.steps % 50 == 0:
            series["t_s"].append(plant.t_s)
            series["depth_m"].append(t.z_m)
            series["vz_mps"].append(t.vz_mps)
            series["pitch_deg"].append(math.degrees(t.pitch_rad))
            series["m_b_kg"].append(t.m_b_kg)
            series["rho"].append(t.density_kg_m3)
    surfaced = ascending and plant.truth.at_surface
    summary = {
        "sim_time_s": plant.t_s,
        "wall_time_s": time.perf_counter() - wall0,
        "result": "pass" if surfaced else "fail",
        "checks": {
            "reached_depth": {"ok": max_depth >= args.depth, "value": max_depth, "limit": args.depth},
            "surfaced": {"ok": surfaced, "value": plant.truth.z_m, "limit": 0.5 * params.hull.length},
        },
        "modes": modes,
        "max_depth_m": max_depth,
        "final_depth_m": plant.truth.z_m,
        "ctd_samples": 0,
        "events": events,
        "faults_injected": [],
        "energy_used_wh": plant.battery.consumed_wh,
        "params": params.source,
    }
    with staged_dir(out) as tmp:
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        _plot(series, tmp / "report.png", args.depth)
    print(f"argo dive: {summary['result']}, max depth {max_depth:.1f} m, {plant.t_s:.0f} s simulated")
    print(f"wrote {out / 'summary.json'} and {out / 'report.png'}")
    return 0 if surfaced else 1


def _plot(series: dict[str, list[float]], path: Path, depth_m: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    t_h = [t / 3600.0 for t in series["t_s"]]
    axes[0].plot(t_h, series["depth_m"])
    axes[0].axhline(depth_m, ls=":", c="grey")
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth [m]")
    axes[1].plot(t_h, series["vz_mps"])
    axes[1].set_ylabel("vertical speed [m/s]\n(+ down)")
    axes[2].plot(t_h, series["pitch_deg"])
    axes[2].set_ylabel("pitch [deg]")
    axes[3].plot(t_h, series["m_b_kg"])
    axes[3].set_ylabel("ballast m_b [kg]")
    axes[3].set_xlabel("time [h]")
    fig.suptitle("Open-loop Argo dive (plant only, no firmware)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)

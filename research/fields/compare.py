"""The estimator comparison of docs/fields.md: every candidate by grid RMSE against the truth and LOPO CV.

``python -m research.fields.compare RUN_DIR [--grid NX,NY,NZ] [--only NAME,...] [--no-baselines]`` prints a
Markdown table (and writes ``compare_<grid>[_<names>].json`` into the run directory): for each candidate of
:data:`tools.fields.reconstruct.CANDIDATES` and the two baselines, RMSE of temperature and salinity on the
grid against ``Ocean(seed).truth_fields`` and in leave-one-profile-out cross-validation. The baselines use
the time-to-space scale of the chosen estimator's temperature fit, as ``duv fields`` does.

The grid at one instant (mid-run, as ``duv fields`` makes it) is one sample of where the vehicles happen to
be against the eddy and the phase of the tide; so the same grid is also scored at five instants (10, 30,
50, 70 and 90 % of the run, :data:`INSTANTS`), and the table gives the RMSE over all five
(``grid5_rmse``; the mid-run grid is the third of them when the run's samples are symmetric in time,
here always within a minute of it).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from research.fields.reconstruct import (
    CANDIDATES,
    ESTIMATOR,
    Estimator,
    GridSpec,
    baselines_at,
    cross_validate,
    fit_variable,
    krige_grid,
    make_grid,
    time_scale,
    trend_window_h,
)
from research.fields.trend_study import SCORED, grid_shape, run_with_truth
from sim.ocean import Ocean
from tools.fields.profiles import BinnedProfiles
from tools.fields.variogram import SECOND_WAVE_KEYS, TIDAL_KEYS
from userinput.errors import ConfigError


def _rmse(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e[np.isfinite(e)] ** 2)))


#: Fractions of the run at which the grid is also scored (``grid5_rmse``).
INSTANTS: tuple[float, ...] = (0.1, 0.3, 0.5, 0.7, 0.9)


def instant_grids(
    binned: BinnedProfiles, shape: tuple[int, int, int], seed: int
) -> list[tuple[GridSpec, dict[str, np.ndarray]]]:
    """The grid of ``shape`` at each of :data:`INSTANTS` and the truth of T and S on it."""
    ocean = Ocean(seed=seed)
    t0, t1 = float(binned.t_s.min()), float(binned.t_s.max())
    out = []
    for frac in INSTANTS:
        g = make_grid(binned, shape, t_s=t0 + frac * (t1 - t0))
        x, y, z = g.points()
        tr = ocean.truth_fields(x, y, z, g.t_s)
        out.append((g, {name: tr[name] for name in SCORED}))
    return out


def score_candidate(
    binned: BinnedProfiles,
    est: Estimator,
    shape: tuple[int, int, int],
    truth: dict[str, np.ndarray],
    instants: list[tuple[GridSpec, dict[str, np.ndarray]]] | None = None,
) -> dict[str, Any]:
    """Grid RMSE and LOPO-CV RMSE of T and S for one estimator (and the RMSE over ``instants``' grids)."""
    grid = make_grid(binned, shape)
    out: dict[str, Any] = {}
    for name in SCORED:
        t0 = time.perf_counter()
        fit = fit_variable(binned, name, estimator=est)
        fe = krige_grid(binned, fit, grid)
        cv = cross_validate(fit, binned, baselines=False)
        errs = [krige_grid(binned, fit, g).value.ravel() - tr[name] for g, tr in instants or ()]
        out[name] = {
            "grid_rmse": _rmse(fe.value.ravel() - truth[name]),
            "grid5_rmse": _rmse(np.concatenate(errs)) if errs else float("nan"),
            "cv_rmse": cv["kriging"]["rmse"],
            "trend_window_h": trend_window_h(fit),
            "harmonic_trend_periods_h": [p / 3600.0 for p in fit.trend_periods_s],
            "tidal_component": {
                k: v for k, v in fit.model.as_dict().items() if k in TIDAL_KEYS + SECOND_WAVE_KEYS
            },
            "family": fit.model.family,
            "variance_factor": fit.variance_factor,
            "family_evidence": {fam: asdict(ev) for fam, ev in fit.family_evidence.items()},
            "wall_s": time.perf_counter() - t0,
        }
    return out


def compare(
    run_dir: Path, shape: tuple[int, int, int], only: list[str] | None = None, baselines: bool = True
) -> dict[str, Any]:
    """Every candidate (or ``only``) and, unless ``baselines`` is false, the baselines on one run."""
    binned, grid, truth = run_with_truth(run_dir, shape)
    # run_with_truth has checked fleet.json's seed (no seed, no truth: it exits)
    instants = instant_grids(binned, shape, int(json.loads((run_dir / "fleet.json").read_text())["seed"]))
    x, y, z = grid.points()
    rows: dict[str, Any] = {}
    for name in only or list(CANDIDATES):
        print(f"[compare] {name} ...", file=sys.stderr, flush=True)
        rows[name] = score_candidate(binned, CANDIDATES[name], shape, truth, instants)
    t = np.full(x.size, grid.t_s)
    for name in SCORED if baselines else ():
        fit = fit_variable(binned, name, estimator=ESTIMATOR)
        scale = time_scale(fit)
        grid_bl = baselines_at(binned, name, x, y, z, t, scale)
        per_instant = [
            baselines_at(binned, name, *g.points(), np.full(g.nx * g.ny * g.nz, g.t_s), scale)
            for g, _ in instants
        ]
        cv = cross_validate(fit, binned)
        for method, est in grid_bl.items():
            errs = [p[method] - tr[name] for p, (_g, tr) in zip(per_instant, instants, strict=True)]
            rows.setdefault(method, {})[name] = {
                "grid_rmse": _rmse(est - truth[name]),
                "grid5_rmse": _rmse(np.concatenate(errs)),
                "cv_rmse": cv[method]["rmse"],
            }
    return {"run_dir": str(run_dir), "grid": list(shape), "casts": binned.n_casts, "rows": rows}


def markdown(result: dict[str, Any]) -> str:
    """The comparison as a Markdown table (RMSE; T in deg C, S in psu)."""
    lines = [
        "| estimator | T grid vs truth | T grid, 5 instants | T LOPO CV"
        " | S grid vs truth | S grid, 5 instants | S LOPO CV |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, row in result["rows"].items():
        t, s = row["temperature_c"], row["salinity_psu"]
        keys = ("grid_rmse", "grid5_rmse", "cv_rmse")
        cells = [f"{t[k]:.4f}" for k in keys] + [f"{s[k]:.5f}" for k in keys]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m research.fields.compare", description=__doc__)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--grid", default="40,40,100")
    p.add_argument("--only", default=None, help="comma-separated candidate names")
    p.add_argument("--no-baselines", action="store_true", help="score the candidates only")
    a = p.parse_args(argv)
    only = a.only.split(",") if a.only else None
    try:
        nx, ny, nz = grid_shape(a.grid)
        unknown = [name for name in only or () if name not in CANDIDATES]
        if unknown:
            raise ConfigError(
                "--only", "NAME", f"must be among {', '.join(CANDIDATES)} (got {', '.join(unknown)})"
            )
        res = compare(a.run_dir, (nx, ny, nz), only, baselines=not a.no_baselines)
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    tag = f"{nx}x{ny}x{nz}" + ("_" + "_".join(only) if only else "")
    (a.run_dir / f"compare_{tag}.json").write_text(json.dumps(res, indent=2) + "\n")
    print(markdown(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

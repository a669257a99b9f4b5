"""The trend windows on one run: the time-local trend alone on the grid and in leave-one-profile-out CV.

``python -m research.fields.trend_study RUN_DIR [--grid 20,20,50] [--windows 0,48,24,12,6,3,2,1]
[--buffers 0,3,6]`` prints a Markdown table (docs/fields.md, round 4): for each window (hours; 0 is the
mean profile of all casts) the RMSE against ``Ocean(seed).truth_fields`` on the grid of the trend alone,
without a kriged residual (what simple kriging returns to far from the data), and the leave-one-profile-out
RMSE of the same trend, plain and buffered (:func:`tools.fields.trend.trend_cv_rmse`), for T and S.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from research.fields.reconstruct import GridSpec, make_grid
from research.fields.trend import fit_trend, trend_cv_rmse
from sim.ocean import Ocean
from tools.fields.derived import KRIGED
from tools.fields.profiles import BinnedProfiles, bin_profiles
from tools.fields.samples import load_run
from userinput.errors import ConfigError

#: The variables the studies score: the kriged ones (conductivity is derived from them).
SCORED = KRIGED


def study_row(
    b: BinnedProfiles, grid: GridSpec, truth: dict[str, np.ndarray], window_h: float, buffers_h: list[float]
) -> list[float]:
    """Grid RMSE and CV RMSE (per buffer) of the trend of one window, T then S."""
    window_s = window_h * 3600.0 if window_h > 0 else math.inf
    _x, _y, z = grid.points()
    t = np.full(z.size, grid.t_s)
    out: list[float] = []
    for name in SCORED:
        err = fit_trend(b, name, window_s).at(z, t) - truth[name]
        out.append(float(np.sqrt(np.mean(err**2))))
        out.extend(trend_cv_rmse(b, name, window_s, h * 3600.0) for h in buffers_h)
    return out


def run_with_truth(
    run_dir: Path, shape: tuple[int, int, int]
) -> tuple[BinnedProfiles, GridSpec, dict[str, np.ndarray]]:
    """The binned casts of a run (positions as reported), a grid of ``shape`` over them at mid-run and the
    truth of T and S on it (``Ocean(seed)``; a run without a seed in fleet.json has none: exit)."""
    samples, meta = load_run(run_dir, "reported")
    if meta.seed is None:
        raise SystemExit(f"{run_dir}: fleet.json has no seed: no truth to score against")
    b = bin_profiles(samples)
    grid = make_grid(b, shape)
    x, y, z = grid.points()
    tr = Ocean(seed=meta.seed).truth_fields(x, y, z, grid.t_s)
    return b, grid, {name: tr[name] for name in SCORED}


def grid_shape(text: str) -> tuple[int, int, int]:
    """``NX,NY,NZ`` as three integers (their ranges are :func:`tools.fields.reconstruct.make_grid`'s)."""
    parts = text.split(",")
    if len(parts) != 3 or not all(p.strip().isdigit() for p in parts):
        raise ConfigError(
            "--grid", "NX,NY,NZ", f"must be three comma-separated integers in [2, 400] (got {text!r})"
        )
    nx, ny, nz = (int(p) for p in parts)
    return nx, ny, nz


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m research.fields.trend_study", description=__doc__)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--grid", default="20,20,50")
    p.add_argument("--windows", default="0,48,24,12,6,3,2,1", help="hours; 0 = the mean profile")
    p.add_argument("--buffers", default="0,3,6", help="hours of the buffered CV")
    a = p.parse_args(argv)
    nx, ny, nz = (int(v) for v in a.grid.split(","))
    windows = [float(v) for v in a.windows.split(",")]
    buffers = [float(v) for v in a.buffers.split(",")]
    b, grid, truth = run_with_truth(a.run_dir, (nx, ny, nz))
    cols = [f"{v} {k}" for v in ("T", "S") for k in ("grid", *(f"CV B={h:g} h" for h in buffers))]
    print("| window | " + " | ".join(cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for w in windows:
        row = study_row(b, grid, truth, w, buffers)
        k = 1 + len(buffers)
        cells = [f"{v:.4f}" for v in row[:k]] + [f"{v:.5f}" for v in row[k:]]
        print(f"| {'mean profile' if w <= 0 else f'{w:g} h'} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The product's one estimator (issue 32 item 2): blocked CV, the per-variable choice, the variance
calibration, the continuity measure, and research/ kept out of the product."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tools.fields.estimator import METHODS, calibration_factor, cv_blocks, fit_variable, grid_like_score
from tools.fields.profiles import bin_profiles
from tools.fields.steps import continuity, isolated_cells
from tools.fields.synthetic import synthetic_samples

ROOT = Path(__file__).resolve().parents[1]


def test_product_code_never_imports_research() -> None:
    offenders = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "tools").rglob("*.py")
        if "research" in "".join(line for line in p.read_text().splitlines() if "import" in line)
    ]
    assert offenders == []


def _smooth_field() -> np.ndarray:
    x, y, z = np.meshgrid(np.linspace(0, 1, 30), np.linspace(0, 1, 30), np.linspace(0, 1, 5), indexing="ij")
    out: np.ndarray = np.sin(3.0 * x) + np.cos(2.0 * y) + z
    return out


def test_continuity_holds_on_a_smooth_field_and_fails_on_injected_single_cell_squares() -> None:
    rng = np.random.default_rng(0)
    field = _smooth_field()
    data_steps = np.abs(rng.normal(0.0, 0.2, 500))  # along-track steps of casts far apart
    ok = continuity(field, data_steps)
    assert ok["holds"] and ok["isolated_cells"] == 0
    bad = field.copy()
    amp = float(np.quantile(data_steps, 0.5)) * 3.0
    for i, j, k in ((5, 5, 1), (12, 20, 2), (25, 8, 3)):
        bad[i, j, k] += amp  # a square one node wide, as on the glider's salinity maps of issue 32
    res = continuity(bad, data_steps)
    assert res["isolated_cells"] == 3 and not res["holds"]


def test_isolated_cells_ignores_a_step_along_a_line() -> None:
    field = np.zeros((10, 10, 2))
    field[5:, :, :] = 1.0  # a front (or a block edge): a line, not an isolated node
    assert isolated_cells(field, 0.1) == 0


@settings(max_examples=25, deadline=None)
@given(st.floats(0.2, 5.0), st.integers(0, 10_000))
def test_calibration_factor_restores_95_percent_coverage(ratio: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    err = rng.normal(0.0, 1.0, 4000)
    sd = np.full(err.size, 1.0 / ratio)  # a model that is `ratio` times too confident
    f = calibration_factor(err, sd)
    cov = float(np.mean(np.abs(err) <= 1.959964 * math.sqrt(f) * sd))
    assert abs(cov - 0.95) < 0.002
    assert 0.8 * ratio**2 < f < 1.25 * ratio**2


def test_grid_like_score_weighs_depth_bins_equally_and_only_inside_the_grid() -> None:
    z = np.array([5.0, 5.0, 5.0, 15.0, 500.0])
    err = np.array([1.0, 1.0, 1.0, 3.0, 100.0])
    # the 500 m bin is outside the grid; the 5 m bin's three errors weigh as much as the 15 m bin's one
    assert math.isclose(grid_like_score(err, z, 10.0, (0.0, 20.0)), math.sqrt((1.0 + 9.0) / 2.0))


def _binned() -> object:
    s = synthetic_samples(seed=0, days=1.0)
    return bin_profiles(s)


def test_blocks_partition_the_casts_in_space_and_in_time() -> None:
    b = _binned()
    blocks = cv_blocks(b)  # type: ignore[arg-type]
    casts = np.unique(b.cast)  # type: ignore[attr-defined]
    for kind in ("space", "time"):
        joined = np.sort(np.concatenate(blocks[kind]))
        assert np.array_equal(joined, casts), kind
        assert len(blocks[kind]) >= 2
    # time blocks are windows: every cast of a block is no later than every cast of the next
    t = b.cast_t_s  # type: ignore[attr-defined]
    for a, c in zip(blocks["time"][:-1], blocks["time"][1:], strict=True):
        assert t[a].max() <= t[c].min()


def test_the_field_is_the_method_of_least_blocked_cv_score() -> None:
    b = _binned()
    fit = fit_variable(b, "salinity_psu", (50.0, 300.0))  # type: ignore[arg-type]
    combined = {m: fit.blocked_cv["combined"][m]["grid_like_rmse"] for m in METHODS}
    assert fit.chosen == min(combined, key=lambda m: combined[m])
    assert set(fit.blocked_cv) == {"space", "time", "combined"}
    assert fit.variance_factor > 0.0
    cal = fit.blocked_cv["combined"]["kriging"]["coverage_95_calibrated"]
    assert 0.93 <= cal <= 0.97  # calibrated on these same held-out residuals

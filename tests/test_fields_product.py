"""The product's one estimator (issue 32 item 2): blocked CV, the per-variable choice, the variance
calibration, the continuity measure, and research/ kept out of the product."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tools.fields.errormodel import (
    covariate_shift_weights,
    effective_casts,
    fit_error_model,
    nearest_scaled,
    weighted_quantile,
)
from tools.fields.estimator import METHODS, calibration_factor, cv_blocks, fit_variable, grid_like_score
from tools.fields.profiles import bin_profiles
from tools.fields.steps import continuity, isolated_cells
from tools.fields.synthetic import synthetic_samples
from tools.fields.variogram import empirical, fit_metric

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


def test_continuity_judges_each_level_by_the_data_steps_at_its_depth() -> None:
    """A thermocline level whose data step is 0.3 carries a 0.05 bump (the data's own scale: no artefact);
    a deep level whose data step is 0.001 carries a 0.02 square (an artefact). The pooled median (set by
    the many deep steps) gets both wrong; the per-level threshold gets both right."""
    rng = np.random.default_rng(1)
    z = np.array([100.0, 900.0])
    steps_z = np.concatenate((np.full(200, 100.0), np.full(600, 900.0)))
    steps = np.concatenate((np.abs(rng.normal(0.0, 0.4, 200)), np.abs(rng.normal(0.0, 0.0015, 600))))
    bump = np.zeros((20, 20, 2))
    bump[8, 8, 0] = 0.05  # inside the thermocline's own steps
    pooled, per_level = continuity(bump, steps), continuity(bump, steps, steps_z, z)
    assert pooled["isolated_cells"] == 1 and per_level["isolated_cells"] == 0 and per_level["holds"]
    square = np.zeros((20, 20, 2))
    square[5, 12, 1] = 0.02
    square[8, 8, 0] = 0.05
    res = continuity(square, steps, steps_z, z)
    assert res["isolated_cells"] == 1 and not res["holds"]


def test_injected_single_cell_squares_fail_the_per_level_measure_too() -> None:
    rng = np.random.default_rng(0)
    field = _smooth_field()
    z = np.linspace(0.0, 1000.0, field.shape[2])
    steps_z = rng.uniform(0.0, 1000.0, 500)
    data_steps = np.abs(rng.normal(0.0, 0.2, 500))
    assert continuity(field, data_steps, steps_z, z)["holds"]
    bad = field.copy()
    for i, j, k in ((5, 5, 1), (12, 20, 2), (25, 8, 3)):
        bad[i, j, k] += float(np.quantile(data_steps, 0.5)) * 3.0
    res = continuity(bad, data_steps, steps_z, z)
    assert res["isolated_cells"] == 3 and not res["holds"]


def test_error_model_rises_to_its_physical_bound_beyond_the_distances_the_cv_tested() -> None:
    """Held-out errors whose variance grows with the distance to the training casts, tested only up to
    2 km: the model fits them (95 % inside), and 20 km away its variance is the far limit, not the 2 km
    level nor anything the near errors' luck would shrink."""
    rng = np.random.default_rng(3)
    n = 6000
    d_m = rng.uniform(0.0, 2000.0, n)
    g_true = 1.0 - 0.9 * np.exp(-d_m / 800.0)
    u = rng.normal(0.0, np.sqrt(g_true))
    x, y, t, z = d_m, np.zeros(n), np.zeros(n), rng.uniform(0.0, 500.0, n)
    rest = [(np.arange(n), np.array([0.0]), np.array([0.0]), np.array([0.0]))]  # one cast at the origin
    em = fit_error_model(u, z, x, y, t, rest, g_inf=1.2)
    d = nearest_scaled(x, y, t, *rest[0][1:], em.lh_m, em.lt_s)
    inside = np.abs(u) <= 1.959964 * np.sqrt(em.at(z, d, em.beyond_tested(x, y, t, *rest[0][1:])))
    assert abs(float(np.mean(inside)) - 0.95) < 0.01
    assert em.tested_h_m <= 2000.0 and em.lh_m <= em.tested_h_m
    far_x = np.full(10, 20_000.0)
    zero = np.zeros(10)
    far = em.beyond_tested(far_x, zero, zero, *rest[0][1:])
    assert far.all()
    v_far = em.at(
        np.linspace(0.0, 500.0, 10), nearest_scaled(far_x, zero, zero, *rest[0][1:], em.lh_m, em.lt_s), far
    )
    assert np.all(v_far >= 1.2 - 1e-6)  # the far limit: the data's variance plus the mean profile's


def test_effective_casts_counts_correlated_casts_as_one() -> None:
    cx = np.array([0.0, 10.0, 20.0, 50_000.0])
    zero = np.zeros(4)

    def corr(h: np.ndarray, dt: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.exp(-h / 1000.0)
        return out

    n_eff = effective_casts(cx, zero, zero, corr)
    # three casts 10 m apart are as one: the mean of the four has the variance
    # (3 sigma^2 x 3 + sigma^2) / 16
    assert abs(n_eff - 16.0 / 10.0) < 0.03


def test_fitted_ranges_never_exceed_the_longest_lag_of_the_empirical_variogram() -> None:
    """A field smooth over the whole survey (a linear trend of a few km): unconstrained ranges ran to the
    500 km / 60-day bounds; they stop at the longest lag the data hold."""
    rng = np.random.default_rng(2)
    n = 3000
    cast = np.repeat(np.arange(60), 50)
    cx, cy, ct = rng.uniform(0, 3000.0, 60), rng.uniform(0, 3000.0, 60), rng.uniform(0, 86_400.0, 60)
    z = np.tile(np.linspace(10.0, 500.0, 50), 60)
    x, y, t = cx[cast], cy[cast], ct[cast]
    v = 1e-4 * x + 1e-4 * y + 1e-3 * z + rng.normal(0.0, 0.01, n)
    emp = empirical(x, y, z, t, v, cast)
    m = fit_metric(emp)
    assert m.range_h_m <= max(float(np.max(emp.h_m)), 1000.0) + 1e-6
    assert m.range_t_s <= max(float(np.max(emp.dt_s)), 1200.0) + 1e-6
    assert m.range_z_m <= max(float(np.max(emp.dz_m)), 10.0) + 1e-6


def test_covariate_shift_weights_give_the_held_out_data_the_grid_nodes_distances() -> None:
    """Held-out data spread evenly over scaled distances 0-10, the grid's nodes all within 2: weighted,
    the held-out data's share within 2 is the nodes' (1, but for the bin that straddles 2), beyond that
    bin they weigh nothing, the mean weight is 1."""
    rng = np.random.default_rng(5)
    d_cv = rng.uniform(0.0, 10.0, 5000)
    d_grid = rng.uniform(0.0, 2.0, 800)
    w = covariate_shift_weights(d_cv, d_grid)
    assert abs(float(np.mean(w)) - 1.0) < 1e-9
    assert float(np.sum(w[d_cv <= 2.0]) / np.sum(w)) > 0.95
    assert np.all(w[d_cv > 3.5] == 0.0)
    # grid nodes beyond every held-out distance fall in the last bin, not lost
    w_far = covariate_shift_weights(d_cv, np.full(10, 50.0))
    assert np.all(w_far[d_cv >= np.quantile(d_cv, 0.9) + 1e-9] > 0.0) and w_far[d_cv < 9.0].sum() == 0.0


def test_weighted_quantile_is_the_empirical_one_and_ignores_zero_weights() -> None:
    v = np.arange(1.0, 101.0)
    assert weighted_quantile(v, np.ones(100), 0.95) == 95.0
    w = np.where(v <= 50.0, 1.0, 0.0)
    assert weighted_quantile(v, w, 0.95) == 48.0


def test_error_model_weighted_to_the_grid_covers_the_grid_like_held_out_data() -> None:
    """Held-out errors with heavier tails far from the casts than near them, the grid's nodes all near:
    the weighted model's interval holds 95 % of the near errors; the unweighted one, calibrated on every
    distance alike, is too wide for them."""
    rng = np.random.default_rng(11)
    n = 8000
    d_m = rng.uniform(0.0, 4000.0, n)
    near = d_m < 1000.0
    u = np.where(near, rng.normal(0.0, 0.7, n), rng.laplace(0.0, 0.7, n))
    x, y, t, z = d_m, np.zeros(n), np.zeros(n), rng.uniform(0.0, 500.0, n)
    rest = [(np.arange(n), np.array([0.0]), np.array([0.0]), np.array([0.0]))]
    w = covariate_shift_weights(d_m, rng.uniform(0.0, 1000.0, 500))

    def near_coverage(weight: np.ndarray | None) -> float:
        em = fit_error_model(u, z, x, y, t, rest, g_inf=1.0, weight=weight)
        d = nearest_scaled(x, y, t, *rest[0][1:], em.lh_m, em.lt_s)
        v = em.at(z, d, em.beyond_tested(x, y, t, *rest[0][1:]))
        return float(np.mean(np.abs(u[near]) <= 1.959964 * np.sqrt(v[near])))

    assert abs(near_coverage(w) - 0.95) < 0.015
    assert near_coverage(None) > 0.97

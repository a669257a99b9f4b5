"""The estimator of issue 16: simple kriging, signed standardisation, 95 % coverage, Dask neighbourhoods."""

from __future__ import annotations

import math
from dataclasses import replace

import gstools as gs
import numpy as np
import pytest

from research.fields.reconstruct import (
    CALIBRATION_BUFFER_S,
    CANDIDATES,
    ESTIMATOR,
    LONG_COMPONENTS,
    MEDIUM_COMPONENTS,
    TIDAL_PERIODS_S,
    VariableFit,
    _selection_score,
    _with_nested,
    calibrated,
    coverage,
    cross_validate,
    krige_points,
    residuals,
)
from research.tests.field_models import (
    heaved_casts,
    krige_drawn_fields,
    physical_points,
    reference_covariance,
)
from tools.engine import EngineSpec, dask_client
from tools.fields.kriging import krige
from tools.fields.parallel import dask_runner
from tools.fields.profiles import BinnedProfiles
from tools.fields.variogram import MetricModel, with_long_component, with_tidal_component


def _model() -> MetricModel:
    return MetricModel(
        "Exponential", sill=1.0, nugget=0.02, range_h_m=6000.0, range_z_m=80.0, range_t_s=30000.0
    )


def _gaussian_field(
    rng: np.random.Generator, m: MetricModel, n_data: int, n_tgt: int
) -> tuple[np.ndarray, ...]:
    """Data (with nugget noise) and noise-free targets drawn jointly from the model (Cholesky)."""
    n = n_data + n_tgt
    x, y = rng.uniform(0, 20000, n), rng.uniform(0, 20000, n)
    z, t = rng.uniform(0, 400, n), rng.uniform(0, 1e5, n)
    p = m.scale(x, y, z, t)
    d = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2))
    c = m.sill * np.exp(-d) + 1e-9 * np.eye(n)
    f = np.linalg.cholesky(c) @ rng.standard_normal(n)
    obs = f[:n_data] + rng.normal(0.0, np.sqrt(m.nugget), n_data)
    return p[:n_data], obs, p[n_data:], f[n_data:]


def test_simple_kriging_with_all_data_equals_gstools_simple() -> None:
    rng = np.random.default_rng(5)
    m = _model()
    data, val, tgt, _ = _gaussian_field(rng, m, 60, 20)
    one_block = np.zeros((20, 1), dtype=np.int64)
    ours = krige(m, data, val, tgt, n_neighbours=60, block_keys=one_block, simple=True)
    ref = gs.krige.Simple(m.gstools(), data.T, val, mean=0.0, exact=False, cond_err="nugget")
    est, var = ref(tgt.T, mesh_type="unstructured", return_var=True)
    np.testing.assert_allclose(ours.estimate, est, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(ours.variance, np.asarray(var) - m.nugget, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("simple", [True, False])
def test_95_percent_interval_covers_about_95_percent_of_a_field_drawn_from_the_model(simple: bool) -> None:
    # the kriging variance is the variance of the error when the model is right: then about 95 % of the
    # true values lie inside +- 1.96 std (90-98 % allows for 25 draws x 40 targets of sampling scatter)
    m = _model()
    errs, vars_ = [], []
    for seed in range(25):
        rng = np.random.default_rng(100 + seed)
        data, val, tgt, truth = _gaussian_field(rng, m, 150, 40)
        r = krige(m, data, val, tgt, n_neighbours=150, simple=simple)
        errs.append(r.estimate - truth)
        vars_.append(r.variance)
    err, var = np.concatenate(errs), np.concatenate(vars_)
    assert 0.90 <= coverage(err, var) <= 0.98
    # the check can fail: a variance four times too small (std halved) covers far less
    assert coverage(err, var / 4.0) < 0.80


def test_coverage_counts_the_share_inside_the_interval() -> None:
    err = np.array([0.0, 1.0, -1.9, 2.0, np.nan])
    assert coverage(err, np.ones(5)) == pytest.approx(3 / 4)  # 2.0 > 1.96; NaN ignored


def _heave_profiles() -> BinnedProfiles:
    """Casts of a column heaved up and down: T falls with depth, S has a maximum at 150 m."""
    rng = np.random.default_rng(2)
    n_casts, z = 40, np.arange(5.0, 400.0, 10.0)
    eta = rng.normal(0.0, 10.0, n_casts)  # each cast sees its own displacement of the whole column

    def t_bg(zz: np.ndarray) -> np.ndarray:
        return 28.0 - 0.04 * zz

    def s_bg(zz: np.ndarray) -> np.ndarray:
        return 34.6 - 1e-5 * (zz - 150.0) ** 2

    cast = np.repeat(np.arange(n_casts), z.size)
    zz = np.tile(z, n_casts)
    src = zz - eta[cast]
    values = {"temperature_c": t_bg(src), "salinity_psu": s_bg(src), "conductivity_s_per_m": 0.1 * t_bg(src)}
    cx = rng.uniform(0, 10000, n_casts)
    return BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), np.repeat(np.arange(n_casts) * 3600.0, z.size), zz, values,
        np.ones(n_casts), np.ones(n_casts), np.arange(n_casts) * 3600.0, cx, np.zeros(n_casts),
    )  # fmt: skip


def test_signed_standardisation_makes_salinity_follow_the_heave_across_its_maximum() -> None:
    b = _heave_profiles()
    _, _, _, r_t = residuals(b, "temperature_c", signed=True)
    above, below = b.depth_m < 100.0, b.depth_m > 200.0
    _, _, scale, r_s = residuals(b, "salinity_psu", signed=True)
    # signed: the standardised salinity residual moves with the temperature one above and below the maximum
    assert np.corrcoef(r_s[above], r_t[above])[0, 1] > 0.9
    assert np.corrcoef(r_s[below], r_t[below])[0, 1] > 0.9
    assert (scale[:5] < 0).all() and (scale[-5:] > 0).all()  # the sign flips at the maximum
    # unsigned (issue 7's method): above the maximum it is anticorrelated with the temperature residual
    # and below it correlated, a sign change across the column that a positive covariance cannot express
    _, _, _, r_u = residuals(b, "salinity_psu", signed=False)
    assert np.corrcoef(r_u[above], r_t[above])[0, 1] < -0.9
    assert np.corrcoef(r_u[below], r_t[below])[0, 1] > 0.9


@pytest.mark.parametrize(("window_s", "blend"), [(math.inf, 0.0), (6 * 3600.0, 0.25)])
def test_dask_neighbourhoods_give_identical_fields_on_one_and_two_workers(
    window_s: float, blend: float
) -> None:
    # also with a time-local trend (round 4), which is evaluated here, around the kriging the workers do,
    # and with the blocks blended across their edges (round 8), whose (point, block) pairs the workers share
    b = _heave_profiles()
    fit = VariableFit(
        "salinity_psu",
        *residuals(b, "salinity_psu", signed=True, window_s=window_s)[:3],
        _model(),
        estimator=ESTIMATOR,
        trend_window_s=window_s,
    )
    rng = np.random.default_rng(9)
    n = 3000
    x, y = rng.uniform(0, 10000, n), rng.uniform(0, 5000, n)
    z, t = rng.uniform(5, 395, n), rng.uniform(0, 40 * 3600.0, n)
    serial = krige_points(b, fit, x, y, z, t, n_neighbours=80, blend=blend)
    results = []
    for workers in (1, 2):
        with dask_client(EngineSpec(workers=workers), quiet=True) as client:
            runner = dask_runner(client)
            results.append(krige_points(b, fit, x, y, z, t, n_neighbours=80, runner=runner, blend=blend))
    for est, var in results:
        np.testing.assert_array_equal(est, serial[0])
        np.testing.assert_array_equal(var, serial[1])


def test_the_default_estimator_is_a_listed_candidate() -> None:
    assert CANDIDATES[ESTIMATOR.name] is ESTIMATOR


def _nested() -> MetricModel:
    """A short Exponential (internal-wave-like) plus a long Gaussian (eddy-like) component."""
    return with_long_component(_model(), 0.4, 60_000.0, 400.0, 5 * 86_400.0)


@pytest.mark.parametrize("tidal", [False, True])
def test_nested_kriging_with_all_data_equals_a_dense_solve_from_the_variogram(tidal: bool) -> None:
    # the kriging code works in the short component's scaled space; the reference in metres and seconds;
    # with a tidal component (round 6) on top too
    rng = np.random.default_rng(11)
    m = _nested()
    if tidal:
        m = with_tidal_component(m, 0.5, 20_000.0, 1_000.0, 4 * 86_400.0, TIDAL_PERIODS_S[0])
    assert m.nested and m.tidal == tidal and m.total_sill == pytest.approx(_model().sill)
    data, tgt = physical_points(rng, 80, 0.0, 4e5), physical_points(rng, 15, 0.0, 4e5)
    val = rng.standard_normal(80)
    ours = krige(
        m, m.scale(*data.T), val, m.scale(*tgt.T), n_neighbours=200,
        block_keys=np.zeros((15, 1), dtype=np.int64), simple=True,
    )  # fmt: skip
    c_dd = reference_covariance(m, data, data) + m.nugget * np.eye(80)
    c_dt = reference_covariance(m, data, tgt)
    w = np.linalg.solve(c_dd, c_dt)
    np.testing.assert_allclose(ours.estimate, w.T @ val, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(ours.variance, m.total_sill - (w * c_dt).sum(axis=0), rtol=1e-6, atol=1e-9)


def test_a_long_component_predicts_between_casts_where_a_short_model_reverts_to_the_trend() -> None:
    # a field drawn from the nested model, targets a day from the data (beyond the short component's
    # 8 h time range): only the long component carries information there
    m = _nested()

    def points(rng: np.random.Generator) -> tuple[np.ndarray, int]:
        return np.vstack((physical_points(rng, 150, 0.0, 2e5), physical_points(rng, 40, 2.9e5, 3.1e5))), 150

    rmse, cov = krige_drawn_fields(m, {"nested": m, "short": _model()}, points, range(300, 320))
    assert rmse["nested"] < 0.9 * rmse["short"]
    assert 0.90 <= cov <= 0.98


def test_calibration_scales_the_variance_to_cover_95_percent_of_held_out_casts_and_keeps_the_estimate() -> (
    None
):
    b = _heave_profiles()
    est = CANDIDATES["sk-signed-select-nested"]
    base = VariableFit(
        "temperature_c", *residuals(b, "temperature_c", signed=True)[:3], _model(), estimator=est
    )
    # a model whose variance is far too small: its 95 % intervals cover few held-out bins
    tight = replace(base, model=replace(_model(), sill=0.05, nugget=0.001))
    # the calibration's held-out casts: every fifth, each with the same vehicle's casts near it in time
    casts, buf = range(0, b.n_casts, 5), CALIBRATION_BUFFER_S
    before = cross_validate(tight, b, casts=casts, baselines=False, buffer_s=buf)["kriging"]["coverage_95"]
    cal = calibrated(tight, b)
    after = cross_validate(cal, b, casts=casts, baselines=False, buffer_s=buf)["kriging"]["coverage_95"]
    assert before < 0.80 and cal.variance_factor > 1.0
    assert 0.93 <= after <= 0.97
    rng = np.random.default_rng(4)
    x, y, z, t = rng.uniform(0, 1e4, 50), np.zeros(50), rng.uniform(5, 395, 50), rng.uniform(0, 1.4e5, 50)
    e0, v0 = krige_points(b, tight, x, y, z, t, n_neighbours=80)
    e1, v1 = krige_points(b, cal, x, y, z, t, n_neighbours=80)
    np.testing.assert_allclose(e1, e0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(v1, cal.variance_factor * v0, rtol=1e-9, atol=1e-15)


def _twin_profiles(twin_vehicle: int) -> BinnedProfiles:
    """Pairs of identical casts ten minutes apart at one place: the first of each pair by vehicle 1, its
    twin by vehicle ``twin_vehicle``; each pair sees its own heave of the column."""
    rng = np.random.default_rng(6)
    n_pairs, z = 12, np.arange(5.0, 400.0, 10.0)
    eta = np.repeat(rng.normal(0.0, 20.0, n_pairs), 2)
    n_casts = 2 * n_pairs
    cast_t = np.repeat(np.arange(n_pairs) * 4 * 3600.0, 2) + np.tile([0.0, 600.0], n_pairs)
    cx = np.repeat(rng.uniform(0, 10000, n_pairs), 2)
    sid = np.tile([1.0, float(twin_vehicle)], n_pairs)
    cast = np.repeat(np.arange(n_casts), z.size)
    zz = np.tile(z, n_casts)
    t_c = 28.0 - 0.04 * (zz - eta[cast])
    values = {"temperature_c": t_c, "salinity_psu": 34.6 + 0.0 * zz, "conductivity_s_per_m": 0.1 * t_c}
    return BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), cast_t[cast], zz, values,
        sid, np.ones(n_casts), cast_t, cx, np.zeros(n_casts),
    )  # fmt: skip


def test_buffered_cross_validation_leaves_out_the_same_vehicles_casts_close_in_time() -> None:
    # a held-out cast whose twin (ten minutes later, same place) stays in is predicted exactly by the
    # nearest profile; the buffer removes the twin when the same vehicle made it, and only then
    def scores(twin_vehicle: int, buffer_s: float) -> dict[str, dict[str, float]]:
        b = _twin_profiles(twin_vehicle)
        fit = VariableFit(
            "temperature_c", *residuals(b, "temperature_c", signed=True)[:3], _model(), estimator=ESTIMATOR
        )
        return cross_validate(fit, b, casts=range(0, b.n_casts, 2), buffer_s=buffer_s)

    plain, buffered = scores(1, 0.0), scores(1, 1200.0)
    assert plain["nearest_profile"]["rmse"] < 1e-9
    assert buffered["nearest_profile"]["rmse"] > 0.1
    assert buffered["kriging"]["rmse"] > 3.0 * plain["kriging"]["rmse"]
    # the other vehicle's twin is not the same vehicle's recent cast: it stays in
    assert scores(2, 1200.0)["nearest_profile"]["rmse"] < 1e-9


def _drifting_profiles(drift_m: float) -> BinnedProfiles:
    """Two vehicles 12 km apart casting every hour for two days; the whole column heaves by ``drift_m``
    x sin(2 pi t / 1 day) (the same everywhere in the box, slow in time) plus each cast's own 4 m."""
    rng = np.random.default_rng(8)
    hours = np.arange(48)
    cast_t = np.concatenate([hours * 3600.0, hours * 3600.0 + 1800.0])
    sid = np.repeat([1.0, 2.0], hours.size)
    cx = np.where(sid == 1.0, 0.0, 12_000.0) + rng.uniform(0.0, 500.0, sid.size)
    eta = drift_m * np.sin(2 * np.pi * cast_t / 86_400.0) + rng.normal(0.0, 4.0, sid.size)
    return heaved_casts(cast_t, sid, cx, eta)


@pytest.mark.parametrize("drift_m", [25.0, 0.0])
def test_the_selection_picks_a_medium_time_component_only_where_the_column_drifts_in_time(
    drift_m: float,
) -> None:
    # the short model (1 h, 6 km) cannot link the two vehicles' casts; where the whole column drifts over
    # the day, a component of the whole box and hours in time does, and the buffered score finds it
    b = _drifting_profiles(drift_m)
    est = CANDIDATES["sk-signed-select-nested-b3h-mt"]
    short = replace(_model(), range_z_m=1000.0, range_t_s=3600.0)
    fit = VariableFit("temperature_c", *residuals(b, "temperature_c", signed=True)[:3], short, estimator=est)
    chosen = _with_nested(fit, b).model
    medium_t = {c[3] for c in MEDIUM_COMPONENTS}
    assert medium_t.isdisjoint(c[3] for c in LONG_COMPONENTS)
    if drift_m > 0.0:
        assert chosen.nested and chosen.range2_t_s in medium_t
        # and it beats what the mesoscale components alone give
        meso = _with_nested(replace(fit, estimator=replace(est, medium_time=False)), b)
        buf = est.nested_buffer_s
        assert _selection_score(replace(fit, model=chosen), b, buf) < 0.8 * _selection_score(meso, b, buf)
    else:
        assert not (chosen.nested and chosen.range2_t_s in medium_t)

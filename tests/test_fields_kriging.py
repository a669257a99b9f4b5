"""Kriging, variogram and cast splitting of tools.fields, against GSTools and known answers."""

from __future__ import annotations

import gstools as gs
import numpy as np
import pytest

from tools.fields.kriging import krige
from tools.fields.profiles import split_casts, turning_points
from tools.fields.samples import CtdSamples
from tools.fields.steps import neighbour_step_p99
from tools.fields.variogram import MetricModel, empirical, fit_metric


def _model() -> MetricModel:
    return MetricModel(
        "Exponential", sill=1.3, nugget=0.05, range_h_m=5000.0, range_z_m=100.0, range_t_s=20000.0
    )


def test_local_kriging_with_all_data_equals_gstools_ordinary() -> None:
    rng = np.random.default_rng(3)
    m = _model()
    n = 60
    x, y = rng.uniform(0, 20000, n), rng.uniform(0, 20000, n)
    z, t = rng.uniform(0, 500, n), rng.uniform(0, 1e5, n)
    val = rng.normal(2.0, 1.0, n)
    data = m.scale(x, y, z, t)
    tgt = m.scale(
        rng.uniform(0, 20000, 25), rng.uniform(0, 20000, 25), rng.uniform(0, 500, 25), np.full(25, 5e4)
    )
    ours = krige(m, data, val, tgt, n_neighbours=n, block_keys=np.zeros((25, 1), dtype=np.int64))
    ref = gs.krige.Ordinary(m.gstools(), data.T, val, exact=False, cond_err="nugget", pseudo_inv=False)
    est, var = ref(tgt.T, mesh_type="unstructured", return_var=True)
    np.testing.assert_allclose(ours.estimate, est, rtol=1e-8, atol=1e-8)
    # GSTools reports the variance of the noisy observation's estimate: ours (smooth field) differs by nugget
    np.testing.assert_allclose(ours.variance, np.asarray(var) - m.nugget, rtol=1e-6, atol=1e-8)


def test_kriging_variance_grows_away_from_the_data() -> None:
    rng = np.random.default_rng(4)
    m = _model()
    x = rng.uniform(0, 5000, 80)
    data = m.scale(x, np.zeros(80), rng.uniform(0, 300, 80), np.zeros(80))
    val = rng.normal(0.0, 1.0, 80)
    near = m.scale(np.array([2500.0]), np.array([0.0]), np.array([150.0]), np.array([0.0]))
    far = m.scale(np.array([60000.0]), np.array([60000.0]), np.array([150.0]), np.array([0.0]))
    r_near = krige(m, data, val, near, n_neighbours=40)
    r_far = krige(m, data, val, far, n_neighbours=40)
    assert r_near.variance[0] < 0.2 * m.sill
    assert r_far.variance[0] > 0.99 * m.sill  # no information: the whole sill (plus the mean's uncertainty)


def test_variogram_fit_recovers_the_ranges_of_a_simulated_field() -> None:
    # casts on a line, a field drawn from a known metric model (Cholesky), then Eq. 65 + WLS fit
    rng = np.random.default_rng(11)
    truth = MetricModel(
        "Exponential", sill=1.0, nugget=0.0, range_h_m=8000.0, range_z_m=80.0, range_t_s=40000.0
    )
    n_casts, n_z = 30, 25
    cx = rng.uniform(0, 40000, n_casts)
    ct = rng.uniform(0, 3e5, n_casts)
    cast = np.repeat(np.arange(n_casts), n_z)
    x, t = cx[cast], ct[cast]
    z = np.tile(np.arange(n_z) * 10.0 + 5.0, n_casts)
    y = np.zeros_like(x)
    p = truth.scale(x, y, z, t)
    d = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2))
    c = truth.gstools().covariance(d) + 1e-9 * np.eye(d.shape[0])
    val = np.linalg.cholesky(c) @ rng.standard_normal(d.shape[0])
    fit = fit_metric(empirical(x, y, z, t, val, cast, max_dz_m=200.0, seed=0))

    # One realisation on a domain a few ranges wide does not pin sill and range separately (the known
    # sill-range trade-off of the exponential model); what it does identify is the short-lag slope
    # sill / range and the anisotropy (ratios of the ranges).
    def ratio(a: float, b: float) -> float:
        return max(a / b, b / a)

    assert ratio(fit.sill / fit.range_z_m, truth.sill / truth.range_z_m) < 1.5
    assert ratio(fit.range_z_m / fit.range_h_m, truth.range_z_m / truth.range_h_m) < 1.5
    assert ratio(fit.range_t_s / fit.range_h_m, truth.range_t_s / truth.range_h_m) < 1.5
    assert fit.nugget < 0.05 * fit.sill  # the field had none


def test_turning_points_ignore_noise_and_split_two_dives_into_four_casts() -> None:
    rng = np.random.default_rng(0)
    down = np.linspace(0.0, 300.0, 150)
    dive = np.concatenate((down, down[::-1], np.zeros(40)))
    depth = np.concatenate((dive, dive)) + rng.normal(0.0, 0.5, 2 * dive.size)
    tp = turning_points(depth, 15.0)
    assert len(tp) == 5  # start, bottom, surface, bottom, end
    n = depth.size
    z = np.zeros(n)
    s = CtdSamples(np.ones(n), np.arange(n) * 2.0, z, z, z + 18, z + 116, depth, z + 10, z + 4, depth, z, z)
    cast = split_casts(s)
    assert sorted(set(cast.tolist()) - {-1}) == [0, 1, 2, 3]
    # each cast is one-directional: depth change has one sign apart from the noise
    for c in range(4):
        d = depth[cast == c]
        assert abs(d[-1] - d[0]) > 250.0


def test_pairwise_covariance_equals_the_covariance_of_the_lags() -> None:
    # the kriging builds its matrices with covariance_between (cdist); it must be covariance() of each lag,
    # for a single model and a nested one (the long component in its own scaled space)
    rng = np.random.default_rng(8)
    a, b = rng.normal(0.0, 3.0, (30, 4)), rng.normal(0.0, 3.0, (20, 4))
    single = _model()
    nested = MetricModel(
        "Gaussian", 0.7, 0.05, 5000.0, 100.0, 20000.0, sill2=0.3, range2_h_m=50_000.0, range2_z_m=1000.0,
        range2_t_s=4 * 86_400.0,
    )  # fmt: skip
    for m in (single, nested):
        np.testing.assert_allclose(
            m.covariance_between(a, b), m.covariance(a[:, None, :] - b[None, :, :]), rtol=1e-12, atol=1e-14
        )


def test_neighbour_steps_see_a_block_edge_that_a_smooth_field_does_not_have() -> None:
    x = np.linspace(0.0, 1.0, 30)
    z = np.array([50.0, 150.0, 400.0])
    smooth = np.broadcast_to((x[:, None] + x[None, :])[:, :, None], (30, 30, 3)).copy()
    stepped = smooth.copy()
    stepped[15:, :, 1] += 0.5  # one block offset at 150 m: a jump along a whole row of node pairs
    s0, s1 = neighbour_step_p99(smooth, z), neighbour_step_p99(stepped, z)
    assert s0["depth_m"] == s1["depth_m"] == 150.0
    assert s0["p99"] == pytest.approx(1.0 / 29.0)
    assert s1["p99"] > 0.5

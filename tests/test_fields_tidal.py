"""The tidal covariance component (issue 16, round 6): a Gaussian envelope times cos(2 pi u / period)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tools.fields.kriging import krige
from tools.fields.profiles import BinnedProfiles
from tools.fields.reconstruct import (
    CANDIDATES,
    TIDAL_COMPONENTS,
    TIDAL_PERIODS_S,
    FamilyEvidence,
    VariableFit,
    _selection_score,
    _with_nested,
    coverage,
    residuals,
    tide_supported,
)
from tools.fields.trend import fit_trend
from tools.fields.variogram import MetricModel, with_long_component, with_tidal_component

M2_S = TIDAL_PERIODS_S[0]


def _short() -> MetricModel:
    return MetricModel(
        "Exponential", sill=1.0, nugget=0.02, range_h_m=6000.0, range_z_m=80.0, range_t_s=30000.0
    )


def _tidal() -> MetricModel:
    """Short + long (eddy-like) + M2 tidal component."""
    nested = with_long_component(_short(), 0.2, 60_000.0, 400.0, 5 * 86_400.0)
    return with_tidal_component(nested, 0.5, 20_000.0, 1_000.0, 4 * 86_400.0, M2_S)


def _points(rng: np.random.Generator, n: int, t_lo: float, t_hi: float) -> np.ndarray:
    return np.column_stack(
        (
            rng.uniform(0, 20000, n),
            rng.uniform(0, 20000, n),
            rng.uniform(0, 400, n),
            rng.uniform(t_lo, t_hi, n),
        )
    )


def _from_variogram(m: MetricModel, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """C = total sill + nugget - gamma in metres and seconds: independent of the scaled-space code."""
    h = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    dz = np.abs(a[:, None, 2] - b[None, :, 2])
    dt = np.abs(a[:, None, 3] - b[None, :, 3])
    out: np.ndarray = m.total_sill + m.nugget - m.gamma(h, dz, dt)
    return out


@pytest.mark.parametrize("family", ["Exponential", "Gaussian", "Matern"])
def test_the_tidal_covariance_is_the_variograms_and_positive_definite(family: str) -> None:
    rng = np.random.default_rng(21)
    m = replace(_tidal(), family=family)
    assert m.tidal and m.total_sill == pytest.approx(_short().sill)
    a, b = _points(rng, 60, 0.0, 5e5), _points(rng, 40, 0.0, 5e5)
    sa, sb = m.scale(*a.T), m.scale(*b.T)
    between = m.covariance_between(sa, sb)
    np.testing.assert_allclose(between, _from_variogram(m, a, b), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(between, m.covariance(sa[:, None, :] - sb[None, :, :]), rtol=1e-9, atol=1e-12)
    # half a period apart at one place, the tidal component is anti-correlated: the covariance dips below
    # what the other two components give
    p = np.array([[0.0, 0.0, 100.0, 0.0], [0.0, 0.0, 100.0, M2_S / 2]])
    c = m.covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
    without = replace(m, sill3=0.0).covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
    assert c < without - 0.35  # sill3 = 0.4, its envelope 0.997 at 6.2 h
    full = m.covariance_between(sa, sa)
    assert np.linalg.eigvalsh(full).min() > -1e-9


def test_tidal_kriging_with_all_data_equals_a_dense_solve_from_the_variogram() -> None:
    rng = np.random.default_rng(22)
    m = _tidal()
    data, tgt = _points(rng, 80, 0.0, 4e5), _points(rng, 15, 0.0, 4e5)
    val = rng.standard_normal(80)
    ours = krige(
        m, m.scale(*data.T), val, m.scale(*tgt.T), n_neighbours=200,
        block_keys=np.zeros((15, 1), dtype=np.int64), simple=True,
    )  # fmt: skip
    c_dd = _from_variogram(m, data, data) + m.nugget * np.eye(80)
    c_dt = _from_variogram(m, data, tgt)
    w = np.linalg.solve(c_dd, c_dt)
    np.testing.assert_allclose(ours.estimate, w.T @ val, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(ours.variance, m.total_sill - (w * c_dt).sum(axis=0), rtol=1e-6, atol=1e-9)


def test_a_tidal_component_carries_the_tide_across_a_gap_where_a_plain_envelope_does_not() -> None:
    # a field drawn from the tidal model; targets in a 20 h gap (beyond the short component's 8 h): the
    # same envelope without the cosine (a plain long component) cannot tell the tide's phase there
    m = _tidal()
    plain = replace(
        m, sill3=0.0, sill2=m.sill2 + m.sill3, range2_h_m=m.range3_h_m, range2_z_m=m.range3_z_m,
        range2_t_s=m.range3_t_s,
    )  # fmt: skip
    assert plain.total_sill == pytest.approx(m.total_sill)
    errs: dict[str, list[np.ndarray]] = {"tidal": [], "plain": []}
    var_tidal: list[np.ndarray] = []
    for seed in range(20):
        rng = np.random.default_rng(400 + seed)
        pts = np.vstack(
            (_points(rng, 90, 0.0, 1.5e5), _points(rng, 90, 2.3e5, 3.8e5), _points(rng, 40, 1.7e5, 2.1e5))
        )
        c = _from_variogram(m, pts, pts) - m.nugget + 1e-9 * np.eye(pts.shape[0])
        f = np.linalg.cholesky(c) @ rng.standard_normal(pts.shape[0])
        obs = f[:180] + rng.normal(0.0, math.sqrt(m.nugget), 180)
        for name, model in (("tidal", m), ("plain", plain)):
            r = krige(
                model,
                model.scale(*pts[:180].T),
                obs,
                model.scale(*pts[180:].T),
                n_neighbours=180,
                simple=True,
            )
            errs[name].append(r.estimate - f[180:])
            if name == "tidal":
                var_tidal.append(r.variance)
    rmse = {k: float(np.sqrt(np.mean(np.concatenate(v) ** 2))) for k, v in errs.items()}
    assert rmse["tidal"] < 0.8 * rmse["plain"]
    assert 0.90 <= coverage(np.concatenate(errs["tidal"]), np.concatenate(var_tidal)) <= 0.98


def _tidal_profiles(amplitude_m: float) -> BinnedProfiles:
    """Two vehicles 12 km apart casting every 100 min for three days; the column heaves by ``amplitude_m``
    x cos(2 pi t / M2) with the phase of a 40 km plane wave, plus each cast's own 4 m."""
    rng = np.random.default_rng(9)
    z, k = np.arange(5.0, 400.0, 10.0), np.arange(43)
    cast_t = np.concatenate([k * 6000.0, k * 6000.0 + 3000.0])
    sid = np.repeat([1.0, 2.0], k.size)
    cx = np.where(sid == 1.0, 0.0, 12_000.0) + rng.uniform(0.0, 500.0, sid.size)
    phase = 2 * np.pi * cx / 40_000.0 - 2 * np.pi * cast_t / M2_S
    eta = amplitude_m * np.cos(phase) + rng.normal(0.0, 4.0, sid.size)
    cast = np.repeat(np.arange(sid.size), z.size)
    zz = np.tile(z, sid.size)
    t_c = 28.0 - 0.04 * (zz - eta[cast])
    values = {"temperature_c": t_c, "salinity_psu": 34.6 + 0.0 * zz, "conductivity_s_per_m": 0.1 * t_c}
    return BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), cast_t[cast], zz, values,
        sid, np.ones(sid.size), cast_t, cx, np.zeros(sid.size),
    )  # fmt: skip


@pytest.mark.parametrize("amplitude_m", [20.0, 0.0])
def test_the_selection_adds_a_tidal_component_only_where_the_column_heaves_with_the_tide(
    amplitude_m: float,
) -> None:
    b = _tidal_profiles(amplitude_m)
    est = CANDIDATES["sk-signed-select-nested-b3h-cs-tide"]
    assert est.tidal and {c[4] for c in TIDAL_COMPONENTS} == set(TIDAL_PERIODS_S)
    short = replace(_short(), range_z_m=1000.0, range_t_s=3600.0)
    fit = VariableFit("temperature_c", *residuals(b, "temperature_c", signed=True)[:3], short, estimator=est)
    chosen = _with_nested(fit, b).model
    untidal = _with_nested(replace(fit, estimator=replace(est, tidal=False)), b)
    if amplitude_m > 0.0:
        assert chosen.tidal and chosen.period3_s == M2_S
        buf = est.nested_buffer_s
        assert _selection_score(replace(fit, model=chosen), b, buf) < 0.8 * _selection_score(untidal, b, buf)
    else:
        assert not chosen.tidal


def test_a_harmonic_trend_follows_a_tidal_heave_that_the_mean_profile_does_not() -> None:
    b = _tidal_profiles(20.0)
    name = "temperature_c"
    mean_trend, tidal_trend = fit_trend(b, name), fit_trend(b, name, harmonic_periods_s=(M2_S,))
    res_mean = b.values[name] - mean_trend.at_bins(b)
    res_tidal = b.values[name] - tidal_trend.at_bins(b)
    # 20 m of tide x 0.04 degC/m is 0.57 degC rms; each cast's own 4 m (0.16 degC) is what must remain
    assert np.sqrt(np.mean(res_mean**2)) > 0.5
    assert np.sqrt(np.mean(res_tidal**2)) < 0.2
    # at vehicle 2's place, half-way between two of its casts, at a crest of the tide (+20 m of heave):
    # the trend predicts the heave from the phase it fitted over three days
    x, t = np.array([12_250.0]), np.array([(12_250.0 / 40_000.0 + 2.0) * M2_S])
    z = np.array([195.0])
    eta = 20.0 * np.cos(2 * np.pi * x / 40_000.0 - 2 * np.pi * t / M2_S)
    truth = 28.0 - 0.04 * (z - eta)
    assert abs(float(tidal_trend.at(z, t, x, np.zeros(1))[0] - truth[0])) < 0.2
    assert eta[0] == pytest.approx(20.0)
    assert abs(float(mean_trend.at(z, t)[0] - truth[0])) > 0.6
    with pytest.raises(ValueError, match="positions"):
        tidal_trend.at(z, t)
    with pytest.raises(ValueError, match="mean profile"):
        fit_trend(b, name, 3600.0, (M2_S,))


def test_a_tidal_fit_is_supported_only_if_its_variance_away_from_the_casts_is_not_far_below_the_plain() -> (
    None
):
    # the week's salinity (round 6): the Gaussian with the tide at -1.762 against the Exponential chosen
    # without it at -0.604 is 0.31 of its variance: passed over; the week's temperature (-0.237 against the
    # Exponential's -0.343) is not
    plain_s = FamilyEvidence(0.0227, 4.35, -0.604)
    assert not tide_supported(FamilyEvidence(0.0216, 1.52, -1.762), plain_s, 0.5)
    assert tide_supported(FamilyEvidence(0.34, 3.24, -0.237), FamilyEvidence(0.28, 10.2, -0.343), 0.5)
    # the limit is a ratio of variances: exactly half is still supported, a little less is not
    half = math.log(0.5)
    assert tide_supported(FamilyEvidence(0.0, 1.0, -0.604 + half), plain_s, 0.5)
    assert not tide_supported(FamilyEvidence(0.0, 1.0, -0.604 + half - 1e-9), plain_s, 0.5)

"""The tidal covariance component (issue 16, round 6): a Gaussian envelope times cos(2 pi u / period)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from research.fields.reconstruct import (
    CANDIDATES,
    TIDAL_COMPONENTS,
    TIDAL_PERIODS_S,
    FamilyEvidence,
    VariableFit,
    _selection_score,
    _with_nested,
    offered_tidal_components,
    residuals,
    tidal_waves,
    tide_supported,
)
from research.fields.trend import fit_trend
from research.tests.field_models import (
    heaved_casts,
    krige_drawn_fields,
    physical_points,
    reference_covariance,
)
from tools.fields.profiles import BinnedProfiles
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


@pytest.mark.parametrize("family", ["Exponential", "Gaussian", "Matern"])
def test_the_tidal_covariance_is_the_variograms_and_positive_definite(family: str) -> None:
    rng = np.random.default_rng(21)
    m = replace(_tidal(), family=family)
    assert m.tidal and m.total_sill == pytest.approx(_short().sill)
    a, b = physical_points(rng, 60, 0.0, 5e5), physical_points(rng, 40, 0.0, 5e5)
    sa, sb = m.scale(*a.T), m.scale(*b.T)
    between = m.covariance_between(sa, sb)
    np.testing.assert_allclose(between, reference_covariance(m, a, b), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(between, m.covariance(sa[:, None, :] - sb[None, :, :]), rtol=1e-9, atol=1e-12)
    # half a period apart at one place, the tidal component is anti-correlated: the covariance dips below
    # what the other two components give
    p = np.array([[0.0, 0.0, 100.0, 0.0], [0.0, 0.0, 100.0, M2_S / 2]])
    c = m.covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
    without = replace(m, sill3=0.0).covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
    assert c < without - 0.35  # sill3 = 0.4, its envelope 0.997 at 6.2 h
    full = m.covariance_between(sa, sa)
    assert np.linalg.eigvalsh(full).min() > -1e-9


def test_a_tidal_component_carries_the_tide_across_a_gap_where_a_plain_envelope_does_not() -> None:
    # a field drawn from the tidal model; targets in a 20 h gap (beyond the short component's 8 h): the
    # same envelope without the cosine (a plain long component) cannot tell the tide's phase there
    m = _tidal()
    plain = replace(
        m, sill3=0.0, sill2=m.sill2 + m.sill3, range2_h_m=m.range3_h_m, range2_z_m=m.range3_z_m,
        range2_t_s=m.range3_t_s,
    )  # fmt: skip
    assert plain.total_sill == pytest.approx(m.total_sill)

    def points(rng: np.random.Generator) -> tuple[np.ndarray, int]:
        data = (physical_points(rng, 90, 0.0, 1.5e5), physical_points(rng, 90, 2.3e5, 3.8e5))
        return np.vstack((*data, physical_points(rng, 40, 1.7e5, 2.1e5))), 180

    rmse, cov = krige_drawn_fields(m, {"tidal": m, "plain": plain}, points, range(400, 420))
    assert rmse["tidal"] < 0.8 * rmse["plain"]
    assert 0.90 <= cov <= 0.98


def _tidal_profiles(amplitude_m: float, casts: int = 60) -> BinnedProfiles:
    """Two vehicles 12 km apart casting every 100 min (``casts`` each: 60 is 4.2 days, longer than the
    tidal envelope's 4 days); the column heaves by ``amplitude_m`` x cos(2 pi t / M2) with the phase of a
    40 km plane wave, plus each cast's own 4 m."""
    rng = np.random.default_rng(9)
    k = np.arange(casts)
    cast_t = np.concatenate([k * 6000.0, k * 6000.0 + 3000.0])
    sid = np.repeat([1.0, 2.0], k.size)
    cx = np.where(sid == 1.0, 0.0, 12_000.0) + rng.uniform(0.0, 500.0, sid.size)
    phase = 2 * np.pi * cx / 40_000.0 - 2 * np.pi * cast_t / M2_S
    eta = amplitude_m * np.cos(phase) + rng.normal(0.0, 4.0, sid.size)
    return heaved_casts(cast_t, sid, cx, eta)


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


def test_no_tidal_component_is_offered_on_a_record_shorter_than_its_envelope() -> None:
    # three days of the same heaving column: the envelope's 4 days cannot be tested on it
    b = _tidal_profiles(20.0, casts=43)
    assert float(b.t_s.max() - b.t_s.min()) < min(c[3] for c in TIDAL_COMPONENTS)
    assert offered_tidal_components(b) == ()
    assert offered_tidal_components(_tidal_profiles(20.0)) == TIDAL_COMPONENTS
    est = CANDIDATES["sk-signed-select-nested-b3h-cs-wave"]
    short = replace(_short(), range_z_m=1000.0, range_t_s=3600.0)
    fit = VariableFit("temperature_c", *residuals(b, "temperature_c", signed=True)[:3], short, estimator=est)
    assert not _with_nested(fit, b).model.tidal
    assert tidal_waves(fit, b)[M2_S] == (0.0, 0.0)  # nor is a wave vector estimated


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

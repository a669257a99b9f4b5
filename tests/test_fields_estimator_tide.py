"""The estimator's tide term and banded variance calibration (issue 32 item 2, second pass): which
constituents a record resolves, the plane-wave harmonic regression, the blocked CV keeping the tide only
when the data have one, and the calibration by variance-ratio and depth band."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tools.fields.estimator import (
    TIDES,
    Z95,
    Trend,
    _hat,
    banded_calibration,
    fit_tide,
    fit_variable,
    resolvable_tides,
    wave_vectors,
)
from tools.fields.profiles import BinnedProfiles

HOUR = 3600.0


def test_a_record_resolves_only_the_constituents_the_rayleigh_criterion_allows() -> None:
    assert resolvable_tides(3 * HOUR) == ()  # the three-hour trial: shorter than any period
    assert resolvable_tides(18 * HOUR) == ("M2",)  # one semidiurnal period, not yet a diurnal one
    assert resolvable_tides(7 * 24 * HOUR) == ("M2", "K1")  # S2 from M2 needs 14.8 d, O1 from K1 13.7 d
    assert resolvable_tides(30 * 24 * HOUR) == tuple(n for n, _p in TIDES)


def _cube(seed: int, n_casts: int = 40, days: float = 3.0) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    cx, cy = rng.uniform(0, 30_000, n_casts), rng.uniform(0, 30_000, n_casts)
    ct = np.sort(rng.uniform(0, days * 86_400.0, n_casts))
    z = np.arange(5.0, 400.0, 10.0)
    cast = np.repeat(np.arange(n_casts), z.size)
    return cast, cx[cast], cy[cast], ct[cast], np.tile(z, n_casts), cx, cy, ct


def test_fit_tide_recovers_a_planted_plane_wave() -> None:
    _cast, x, y, t, z, *_ = _cube(1)
    k = wave_vectors(math.hypot(float(np.ptp(x)), float(np.ptp(y))))[3 * 16 + 5]  # one of the candidates
    w = 2.0 * math.pi / (dict(TIDES)["M2"] * HOUR)
    amp = np.exp(-(((z - 150.0) / 80.0) ** 2))  # a heave profile peaking in the thermocline
    rng = np.random.default_rng(2)
    r = amp * np.cos(w * t - k[0] * x - k[1] * y) + rng.normal(0, 0.1, z.size)
    knots = np.linspace(5.0, 395.0, 12)
    tide = fit_tide(x, y, z, t, r, ("M2",), knots)
    assert np.allclose(tide.k_xy[0], k)
    assert abs(tide.amplitude()["M2"] - 1.0) < 0.15
    assert np.std(r - tide(x, y, z, t)) < 0.12  # what is left is the noise
    # a standing fit (the wave vector forced to 0) explains far less of a propagating wave
    standing = fit_tide(x, y, z, t, r, ("M2",), knots, np.zeros((1, 2)))
    assert np.std(r - standing(x, y, z, t)) > 0.3


def test_trend_restore_inverts_standardise_with_a_tide() -> None:
    _cast, x, y, t, z, *_ = _cube(3)
    knots = np.linspace(5.0, 395.0, 6)
    r = np.cos(2.0 * math.pi * t / (dict(TIDES)["K1"] * HOUR))
    tide = fit_tide(x, y, z, t, r, ("K1",), knots)
    zc = np.arange(5.0, 400.0, 10.0)
    trend = Trend(zc, 20.0 - zc / 40.0, 0.5 + 0 * zc, tide)
    v = 20.0 - z / 40.0 + 0.3 * np.sin(z)
    back, _var = trend.restore(z, trend.standardise(z, v, t, x, y), np.zeros(z.size), t, x, y)
    assert np.allclose(back, v)


def _binned(tide_amp: float, seed: int) -> BinnedProfiles:
    cast, x, y, t, z, cx, cy, ct = _cube(seed, n_casts=36, days=4.0)
    rng = np.random.default_rng(seed + 10)
    w = 2.0 * math.pi / (dict(TIDES)["M2"] * HOUR)
    # a smooth eddy-like field, a standing M2 heave of the thermocline (or none), and noise
    eddy = np.exp(-((x - 15_000) ** 2 + (y - 15_000) ** 2) / (2 * 8000.0**2))
    heave = tide_amp * np.exp(-(((z - 150.0) / 80.0) ** 2)) * np.cos(w * t + 0.7)
    v = 25.0 - z / 30.0 + (1.0 * eddy + heave) * np.exp(-z / 300.0) + rng.normal(0, 0.02, z.size)
    n = cx.size
    return BinnedProfiles(
        10.0, cast, x, y, t, z, {"temperature_c": v}, np.ones(n, dtype=int), np.ones(n, dtype=int), ct, cx, cy
    )


def test_the_blocked_cv_keeps_a_tide_the_data_have_and_none_they_lack() -> None:
    with_tide = fit_variable(_binned(1.5, 5), "temperature_c", (5.0, 395.0))
    assert "M2" in with_tide.tides
    assert with_tide.tide_cv[with_tide.tide_label] < with_tide.tide_cv["none"]
    without = fit_variable(_binned(0.0, 5), "temperature_c", (5.0, 395.0))
    assert "M2" not in without.tides  # M2 and K1 were both resolvable (four days)
    assert set(without.tide_resolvable) == {"M2", "K1"}


@settings(max_examples=20, deadline=None)
@given(near=st.floats(0.3, 3.0), far=st.floats(0.3, 3.0), seed=st.integers(0, 2**16))
def test_banded_calibration_restores_95_percent_coverage_near_and_far_from_the_data(
    near: float, far: float, seed: int
) -> None:
    """A model over- or under-confident by a different factor near the casts (low variance ratio) and far
    from them: one pooled factor cannot fix both, the banded one does, in each band."""
    rng = np.random.default_rng(seed)
    n = 6000
    ratio = rng.uniform(0.0, 1.0, n)
    z = rng.uniform(0.0, 500.0, n)
    sd = 0.1 + ratio
    true_sd = sd * np.where(ratio < 0.5, near, far)
    err = rng.normal(0.0, 1.0, n) * true_sd
    cal = banded_calibration(err, sd, z, ratio, n_bands=3, n_ratio=2)
    inside = np.abs(err) <= Z95 * np.sqrt(cal.at(z, ratio)) * sd
    for band in (ratio < 0.5, ratio >= 0.5):
        assert 0.92 <= float(np.mean(inside[band])) <= 0.98


def test_hat_basis_is_a_partition_of_unity_and_exact_at_knots() -> None:
    knots = np.array([0.0, 100.0, 300.0])
    z = np.array([-5.0, 0.0, 50.0, 100.0, 200.0, 300.0, 400.0])
    h = _hat(z, knots)
    assert np.allclose(h.sum(axis=1), 1.0)
    assert np.allclose(h[[1, 3, 5]], np.eye(3))
    assert np.allclose(h[2], [0.5, 0.5, 0.0])

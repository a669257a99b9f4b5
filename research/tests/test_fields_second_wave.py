"""A second internal wave under the tidal envelope (issue 16, round 8): its covariance, and its period and
wave vector from the casts."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from research.fields.reconstruct import (
    CANDIDATES,
    VariableFit,
    _selection_score,
    _with_second_wave,
    residuals,
    second_wave_of,
)
from research.fields.tide_wave import replicated_second_wave, second_wave, wave_vector, without_wave
from research.tests.field_models import assert_every_covariance_path_matches, heaved_casts
from research.tests.test_fields_tide_wave import M2_S, _wave_model, crossing_tracks
from research.tests.test_fields_tide_wave import K as K1
from tools.fields.profiles import BinnedProfiles
from tools.fields.variogram import SECOND_WAVE_KEYS, MetricModel, with_tidal_component

#: The tide (from the round 7 tests): 40 km towards 120 degrees; the second wave: 3 h, 15 km towards
#: -45 degrees (x north, y east)
K2 = (
    2 * math.pi / 15_000.0 * math.cos(math.radians(-45.0)),
    2 * math.pi / 15_000.0 * math.sin(math.radians(-45.0)),
)
P2_S = 3 * 3600.0


def _two_wave_model(family: str = "Exponential", share: float = 0.3) -> MetricModel:
    """Round 7's travelling-tide model with the second wave under its envelope."""
    return replace(
        _wave_model(family), share3b=share, period3b_s=P2_S, wave3b_kx_per_m=K2[0], wave3b_ky_per_m=K2[1]
    )


@pytest.mark.parametrize("family", ["Exponential", "Gaussian", "Matern"])
def test_the_two_wave_covariance_is_the_mixture_of_plane_waves_and_positive_definite(family: str) -> None:
    m = _two_wave_model(family)
    assert m.propagating and len(m.waves()) == 2
    sa, full = assert_every_covariance_path_matches(m, np.random.default_rng(5))
    # the second wave changes the covariance (it is not silently dropped), and its keys are written
    assert np.abs(full - replace(m, share3b=0.0).covariance_between(sa, sa)).max() > 0.01
    assert set(SECOND_WAVE_KEYS) <= set(m.as_dict())
    assert not set(SECOND_WAVE_KEYS) & set(replace(m, share3b=0.0).as_dict())


def test_a_standing_two_wave_variogram_mixes_the_two_periods() -> None:
    m = replace(
        _two_wave_model(), wave3_kx_per_m=0.0, wave3_ky_per_m=0.0, wave3b_kx_per_m=0.0, wave3b_ky_per_m=0.0
    )
    assert not m.propagating
    dt = np.array([0.0, P2_S / 2, M2_S / 2, 7000.0])
    zero = np.zeros(dt.size)
    g = m.gamma(zero, zero, dt)
    base = replace(m, sill3=0.0).gamma(zero, zero, dt)
    env = np.exp(-((dt / m.range3_t_s) ** 2))
    mix = (1 - m.share3b) * np.cos(2 * math.pi * dt / M2_S) + m.share3b * np.cos(2 * math.pi * dt / P2_S)
    np.testing.assert_allclose(g - base, m.sill3 * (1.0 - env * mix), rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="direction"):
        _two_wave_model().gamma(zero, zero, dt)


def _casts(amp2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Round 7's :func:`crossing_tracks`; the column heaves by the 40 km tide (20 m) and the 3 h, 15 km wave
    (``amp2`` m), plus each cast's own 3 m."""
    rng = np.random.default_rng(6)
    cast_t, sid, cx, cy = crossing_tracks()
    eta = 20.0 * np.cos(2 * math.pi * cast_t / M2_S - K1[0] * cx - K1[1] * cy)
    eta += amp2 * np.cos(2 * math.pi * cast_t / P2_S - K2[0] * cx - K2[1] * cy + 1.0)
    return cast_t, sid, cx, cy, eta + rng.normal(0.0, 3.0, sid.size)


def _binned(amp2: float) -> BinnedProfiles:
    cast_t, sid, cx, cy, eta = _casts(amp2)
    b = heaved_casts(cast_t, sid, cx, eta)
    b.y_m = cy[b.cast]
    b.cast_y_m = cy
    return b


def test_the_second_wave_is_found_besides_the_tide() -> None:
    b = _binned(10.0)
    _z, _m, _s, res = residuals(b, "temperature_c", signed=True)
    k1 = wave_vector(b, res, M2_S)
    period, kx, ky, share = second_wave(b, res, M2_S, k1)
    assert abs(period - P2_S) < 0.01 * P2_S
    assert math.hypot(kx - K2[0], ky - K2[1]) < 0.05 * math.hypot(*K2)
    # the heaves' variances are 20^2 / 2 and 10^2 / 2: a fifth of the waves' explained variance
    assert 0.15 < share < 0.27
    # removing the tide leaves the second wave's variance and the noise
    rest = without_wave(b, res, M2_S, k1)
    assert np.var(rest) < 0.3 * np.var(res)
    # the estimator looks for it only when it has a second wave
    fit = VariableFit("temperature_c", *residuals(b, "temperature_c", signed=True)[:3], _two_wave_model())
    waves = {M2_S: k1}
    assert second_wave_of(
        replace(fit, estimator=CANDIDATES["sk-signed-select-nested-b3h-cs-wave2"]), b, waves
    ) == (period, kx, ky, share)
    assert (
        second_wave_of(replace(fit, estimator=CANDIDATES["sk-signed-select-nested-b3h-cs-wave"]), b, waves)
        is None
    )


def test_without_a_second_wave_its_share_is_small() -> None:
    b = _binned(0.0)
    _z, _m, _s, res = residuals(b, "temperature_c", signed=True)
    share = second_wave(b, res, M2_S, wave_vector(b, res, M2_S))[3]
    assert share < 0.05


@pytest.mark.parametrize("amp2", [10.0, 0.0])
def test_the_second_wave_is_kept_only_where_the_column_heaves_with_it(amp2: float) -> None:
    b = _binned(amp2)
    est = CANDIDATES["sk-signed-select-nested-b3h-cs-wave2"]
    z, mean, spread, res = residuals(b, "temperature_c", signed=True)
    k1 = wave_vector(b, res, M2_S)
    short = MetricModel(
        "Exponential", sill=1.0, nugget=0.02, range_h_m=6000.0, range_z_m=1000.0, range_t_s=3600.0
    )
    tidal = with_tidal_component(short, 0.9, 10_000.0, 1_000.0, 4 * 86_400.0, M2_S, wave_per_m=k1)
    fit = VariableFit("temperature_c", z, mean, spread, tidal, estimator=est)
    out = _with_second_wave(fit, b, {M2_S: k1})
    buf = est.nested_buffer_s
    if amp2 > 0.0:
        assert out.model.share3b > 0.0 and abs(out.model.period3b_s - P2_S) < 0.01 * P2_S
        assert _selection_score(out, b, buf) < 0.9 * _selection_score(fit, b, buf)
    else:
        assert out is fit


def test_a_peak_that_changes_period_between_the_halves_of_the_record_is_not_taken() -> None:
    # the column heaves at 3 h for the first half of the record and at 4.5 h for the second: the whole
    # record's scan finds a peak, but each half finds its own period, so no second wave is offered
    cast_t, sid, cx, cy, eta = _casts(0.0)
    mid = 0.5 * (cast_t.min() + cast_t.max())
    period = np.where(cast_t < mid, P2_S, 1.5 * P2_S)
    eta = eta + 10.0 * np.cos(2 * math.pi * cast_t / period - K2[0] * cx - K2[1] * cy)
    b = heaved_casts(cast_t, sid, cx, eta)
    b.y_m = cy[b.cast]
    b.cast_y_m = cy
    _z, _m, _s, res = residuals(b, "temperature_c", signed=True)
    k1 = wave_vector(b, res, M2_S)
    assert second_wave(b, res, M2_S, k1)[3] > 0.05
    assert replicated_second_wave(b, res, M2_S, k1) is None
    # the same column heaving at 3 h throughout is offered its wave
    steady = _binned(10.0)
    _z, _m, _s, res = residuals(steady, "temperature_c", signed=True)
    assert replicated_second_wave(steady, res, M2_S, wave_vector(steady, res, M2_S)) is not None

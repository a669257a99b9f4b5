"""The propagating internal tide (issue 16, round 7): its covariance, and its wave vector from the casts."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from research.fields.reconstruct import CANDIDATES, TIDAL_PERIODS_S, VariableFit, residuals, tidal_waves
from research.fields.tide_wave import wave_vector
from research.tests.field_models import (
    assert_every_covariance_path_matches,
    heaved_casts,
    krige_drawn_fields,
    physical_points,
    wave_covariance,
)
from tools.fields.variogram import MetricModel, with_long_component, with_tidal_component

M2_S = TIDAL_PERIODS_S[0]
#: A 40 km internal tide travelling towards 120 degrees (x north, y east)
K = (
    2 * math.pi / 40_000.0 * math.cos(math.radians(120.0)),
    2 * math.pi / 40_000.0 * math.sin(math.radians(120.0)),
)


def _wave_model(family: str = "Exponential") -> MetricModel:
    short = MetricModel(family, sill=1.0, nugget=0.02, range_h_m=6000.0, range_z_m=80.0, range_t_s=30000.0)
    nested = with_long_component(short, 0.2, 60_000.0, 400.0, 5 * 86_400.0)
    return with_tidal_component(nested, 0.5, 30_000.0, 1_000.0, 4 * 86_400.0, M2_S, wave_per_m=K)


@pytest.mark.parametrize("family", ["Exponential", "Gaussian", "Matern"])
def test_the_propagating_covariance_is_a_plane_waves_and_positive_definite(family: str) -> None:
    m = _wave_model(family)
    assert m.propagating
    assert_every_covariance_path_matches(m, np.random.default_rng(3))
    # a crest travels: a point a quarter wavelength along k, a quarter period later, is in phase
    lam = 2 * math.pi / math.hypot(*K)
    p = np.array(
        [
            [0.0, 0.0, 100.0, 0.0],
            [0.25 * lam * K[0] / math.hypot(*K), 0.25 * lam * K[1] / math.hypot(*K), 100.0, M2_S / 4],
        ]
    )
    tide = (
        m.covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
        - replace(m, sill3=0.0).covariance_between(m.scale(*p.T), m.scale(*p.T))[0, 1]
    )
    assert tide > 0.9 * m.sill3 * math.exp(
        -((0.25 * lam / m.range3_h_m) ** 2) - (M2_S / 4 / m.range3_t_s) ** 2
    )
    with pytest.raises(ValueError, match="direction"):
        m.gamma(np.array([1.0]), np.array([0.0]), np.array([0.0]))


def test_kriging_with_the_wave_beats_the_standing_heave_on_fields_of_a_travelling_tide() -> None:
    # a field drawn from the travelling-wave model; targets 6-10 km from the data at the data's times
    m = _wave_model()
    standing = replace(m, wave3_kx_per_m=0.0, wave3_ky_per_m=0.0)

    def points(rng: np.random.Generator) -> tuple[np.ndarray, int]:
        data = physical_points(rng, 200, 0.0, 3e5)
        data[:, 1] = rng.uniform(0.0, 4000.0, 200)  # the casts along a 4 km strip ...
        targets = physical_points(rng, 40, 0.0, 3e5)
        targets[:, 1] = rng.uniform(10_000.0, 14_000.0, 40)  # ... the targets 6-14 km east of it
        return np.vstack((data, targets)), 200

    rmse, cov = krige_drawn_fields(
        m, {"wave": m, "standing": standing}, points, range(500, 512), covariance=wave_covariance
    )
    assert rmse["wave"] < 0.85 * rmse["standing"]
    assert 0.90 <= cov <= 0.98


def crossing_tracks() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two vehicles on crossing tracks for 4.2 days, a cast every 100 min each: cast times, vehicle ids,
    x and y of the casts."""
    n = 60
    cast_t = np.concatenate([np.arange(n) * 6000.0, np.arange(n) * 6000.0 + 3000.0])
    sid = np.repeat([1.0, 2.0], n)
    along = 8000.0 * np.sin(2 * math.pi * cast_t / (2.1 * 86_400.0))
    return cast_t, sid, np.where(sid == 1.0, along, 6000.0), np.where(sid == 1.0, 2000.0, along)


def _travelling_casts(
    k: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`crossing_tracks`; the column heaves by 20 m x cos(w t - k . x) plus each cast's own 4 m."""
    rng = np.random.default_rng(4)
    cast_t, sid, cx, cy = crossing_tracks()
    eta = 20.0 * np.cos(2 * math.pi * cast_t / M2_S - k[0] * cx - k[1] * cy) + rng.normal(0.0, 4.0, sid.size)
    return cast_t, sid, cx, cy, eta


@pytest.mark.parametrize("k", [K, (0.0, 0.0)], ids=["travelling", "standing"])
def test_the_wave_vector_is_found_from_two_vehicles_casts(k: tuple[float, float]) -> None:
    cast_t, sid, cx, cy, eta = _travelling_casts(k)
    b = heaved_casts(cast_t, sid, cx, eta)
    b.y_m = cy[b.cast]
    b.cast_y_m = cy
    _z, _m, _s, res = residuals(b, "temperature_c", signed=True)
    kx, ky = wave_vector(b, res, M2_S)
    assert math.hypot(kx - k[0], ky - k[1]) < 0.1 * 2 * math.pi / 40_000.0
    # the estimator takes it only when it propagates the tide
    fit = VariableFit("temperature_c", *residuals(b, "temperature_c", signed=True)[:3], _wave_model())
    assert tidal_waves(replace(fit, estimator=CANDIDATES["sk-signed-select-nested-b3h-cs-wave"]), b)[
        M2_S
    ] == (kx, ky)
    assert tidal_waves(replace(fit, estimator=CANDIDATES["sk-signed-select-nested-b3h-cs-tide"]), b)[
        M2_S
    ] == (0.0, 0.0)

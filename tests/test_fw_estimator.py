"""Estimator: UNESCO depth, quaternion attitude, glide-angle speed model, vertical speed, dead reckoning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from firmware_py.core.estimator import Estimator, depth_from_pressure_m, glide_path_deg
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.params import EstParams, ParamStore


def _est() -> Estimator:
    return Estimator(ParamStore().section(EstParams))


def _quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def test_unesco_1983_check_value() -> None:
    assert depth_from_pressure_m(10000.0, 30.0) == pytest.approx(9712.653, abs=5e-4)
    assert depth_from_pressure_m(0.0, 45.0) == 0.0
    # deeper at the equator (weaker gravity) than at the pole for the same pressure
    assert depth_from_pressure_m(1000.0, 0.0) > depth_from_pressure_m(1000.0, 90.0)


@pytest.mark.parametrize(
    ("roll", "pitch", "yaw"),
    [(0.0, -math.pi / 2 + 1e-6, 0.0), (0.1, math.radians(30), 1.5), (-0.3, -0.7, -2.5)],
)
def test_attitude_from_the_quaternion(roll: float, pitch: float, yaw: float) -> None:
    est = _est()
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(roll, pitch, yaw)
    si.roll_rad = si.pitch_rad = si.heading_rad = 9.0  # must be ignored while the quaternion is valid
    nav = est.update(0.0, si)
    assert nav.theta == pytest.approx(pitch, abs=1e-6)
    if abs(pitch) < 1.5:
        assert nav.phi == pytest.approx(roll, abs=1e-9) and nav.psi == pytest.approx(yaw, abs=1e-9)
    assert est.attitude_source == 1


def test_euler_fallback_without_a_quaternion() -> None:
    est = _est()
    si = SensorInputs()
    si.roll_rad, si.pitch_rad, si.heading_rad = 0.1, -0.5, 2.0
    nav = est.update(0.0, si)
    assert (nav.phi, nav.theta, nav.psi) == (0.1, -0.5, 2.0) and est.attitude_source == 2


def test_glide_polar_matches_model_md() -> None:
    est = _est()
    assert est.pitch_min_deg == pytest.approx(14.2, abs=0.1)
    assert glide_path_deg(est.alpha_max_rad, 18.6, 380.29, 330.99) == pytest.approx(26.9, abs=0.1)
    assert math.degrees(est.alpha_for_pitch(41.5)) == pytest.approx(3.46, abs=0.03)
    assert math.degrees(est.alpha_for_pitch(20.0)) == pytest.approx(8.6, abs=0.1)


def _steady(
    est: Estimator, pitch: float, vz: float, heading: float, seconds: float, z0: float = 100.0
) -> None:
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, pitch, heading)
    for k in range(int(seconds * 10) + 1):
        t = k * 0.1
        si.pressure_dbar = (z0 + vz * t) / 0.9926  # inverse of the formula's slope near 100 m at 30 deg
        si.t_pressure_s = t
        est.update(t, si)


def test_speed_through_water_from_the_glide_angle_model() -> None:
    est = _est()
    pitch = math.radians(-41.5)
    alpha = math.radians(3.46)
    U = 0.4
    vz = U * math.sin(-pitch + alpha)  # path 45 deg: descending
    _steady(est, pitch, vz, 0.0, 120.0)
    nav = est.nav
    assert nav.depth_rate_mps == pytest.approx(vz, rel=0.01)
    assert est.speed_mps == pytest.approx(U, rel=0.01)
    assert nav.u == pytest.approx(U * math.cos(alpha), rel=0.01)
    assert nav.w > 0.0  # descending glide: positive angle of attack
    assert math.degrees(est.path_rad) == pytest.approx(44.96, abs=0.1)


def test_vertical_hull_speed_is_the_vertical_speed() -> None:
    est = _est()
    _steady(est, -math.pi / 2 + 1e-4, 0.4, 0.0, 60.0)
    assert est.nav.u == pytest.approx(0.4, rel=0.01)
    assert est.horiz_speed_mps == 0.0


def test_vertical_speed_filter_follows_samples_not_ticks() -> None:
    est = _est()
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, -0.7, 0.0)
    rng = np.random.default_rng(3)
    for k in range(3000):
        t = k * 0.1
        if k % 2 == 0:  # pressure at 5 Hz while the estimator ticks at 10 Hz
            si.pressure_dbar = (100.0 + 0.25 * t) / 0.9926 + rng.normal(0.0, 0.002)
            si.t_pressure_s = t
        est.update(t, si)
    assert est.nav.depth_rate_mps == pytest.approx(0.25, abs=0.01)


def test_dead_reckoning_and_gps_reset() -> None:
    est = _est()
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, 0.0, 0.0)
    si.pressure_dbar, si.t_pressure_s = 0.2, 0.0
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.0, 110.0, 1.0, 0.0
    est.update(0.0, si)
    assert est.has_fix and est.lat_deg == 18.0
    pitch = math.radians(-20.0)
    alpha = est.alpha_for_pitch(20.0)
    U = 0.3
    vz = U * math.sin(-pitch + alpha)
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, pitch, math.pi / 2)  # heading east
    for k in range(1, 6001):
        t = k * 0.1
        si.pressure_dbar = (0.2 + vz * t) / 0.9926
        si.t_pressure_s = t
        est.update(t, si)
    vh = U * math.cos(-pitch + alpha)
    t_submerged = (est.prm.EST_SURF_M + 0.5 - 0.2) / vz  # dead reckoning starts below the surface flag
    assert est.east_m == pytest.approx(vh * (600.0 - t_submerged), rel=0.02)
    assert abs(est.north_m) < 1.0
    assert est.lon_deg > 110.0 and est.lat_deg == pytest.approx(18.0, abs=1e-4)
    # back at the surface with a new fix (plausible: ~120 m from dead reckoning): the position resets to it
    si.pressure_dbar, si.t_pressure_s = 0.1, 700.0
    si.gps_lat_deg, si.gps_lon_deg, si.t_gps_s = 18.001, 110.002, 700.0
    est.update(700.0, si)
    est.update(700.1, si)
    assert (est.lat_deg, est.lon_deg, est.north_m, est.east_m) == (18.001, 110.002, 0.0, 0.0)


def test_gamma_is_unwrapped_with_the_cut_at_minus_half_pi() -> None:
    est = _est()
    si = SensorInputs()
    si.m_b_kg, si.r_mrx_m = 0.0, 0.0
    for wire, expected in [
        (0.0, 0.0),
        (6.2, 6.2 - 2 * math.pi),
        (math.pi, math.pi),
        (4.0, 4.0),
        (5.0, 5.0 - 2 * math.pi),
    ]:
        si.gamma_rad = wire  # the CAN bus carries [0, 2 pi)
        est.update(0.0, si)
        assert est.nav.gamma_rad == pytest.approx(expected)
        assert -math.pi / 2 <= est.nav.gamma_rad < 1.5 * math.pi

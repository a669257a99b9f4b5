"""The depth-averaged current estimate (fix minus dead reckoning over the dive) and the crab heading."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from firmware_py.core.current_estimate import MIN_DIVE_S, CurrentEstimate
from firmware_py.core.estimator import EARTH_RADIUS_M
from firmware_py.core.inputs import SensorInputs
from tests.test_fw_estimator import _est, _quat


def test_a_dive_gives_the_drift_over_the_time_submerged_and_later_dives_refine_it() -> None:
    c = CurrentEstimate()
    c.submerged_s = 1000.0
    assert c.at_fix(200.0, -100.0)
    assert (c.north_mps, c.east_mps, c.updates, c.submerged_s) == (0.2, -0.1, 1, 0.0)
    c.submerged_s = 2000.0  # dead reckoning already added the estimate: a zero residual keeps it
    assert c.at_fix(0.0, 0.0)
    assert (c.north_mps, c.east_mps) == (0.2, -0.1)
    c.submerged_s = MIN_DIVE_S - 1.0  # too short to say anything
    assert not c.at_fix(500.0, 500.0)
    assert (c.north_mps, c.east_mps, c.updates) == (0.2, -0.1, 2)
    c.submerged_s = 1000.0
    assert not c.at_fix(math.nan, 0.0)


@given(
    st.floats(min_value=-math.pi, max_value=math.pi),
    st.floats(min_value=0.1, max_value=1.0),
    st.floats(min_value=0.0, max_value=0.7),
    st.floats(min_value=-math.pi, max_value=math.pi),
)
def test_the_crab_heading_makes_the_course_over_ground_the_wanted_course(
    course: float, speed: float, current_frac: float, toward: float
) -> None:
    c = CurrentEstimate()
    c.north_mps = current_frac * speed * math.cos(toward)
    c.east_mps = current_frac * speed * math.sin(toward)
    psi = c.heading_for_course(course, speed)
    vn = speed * math.cos(psi) + c.north_mps
    ve = speed * math.sin(psi) + c.east_mps
    across = -vn * math.sin(course) + ve * math.cos(course)
    along = vn * math.cos(course) + ve * math.sin(course)
    assert abs(across) < 1e-9 * (1.0 + speed)
    assert along > 0.0


def test_the_estimator_learns_the_current_from_a_vertical_profile() -> None:
    """A vertical hull has no speed over ground of its own: all the drift between two fixes is the water's."""
    est = _est()
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, -math.pi / 2 + 1e-3, 0.0)
    si.pressure_dbar, si.t_pressure_s = 0.2, 0.0
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.0, 116.0, 1.0, 0.0
    est.update(0.0, si)
    for k in range(1, 10001):  # 1000 s: down at 0.2 m/s and back up
        t = k * 0.1
        depth = 0.2 + 0.2 * (t if t < 500.0 else 1000.0 - t)
        si.pressure_dbar = depth / 0.9926
        si.t_pressure_s = t
        est.update(t, si)
    assert est.current.updates == 0
    # the fix at the surface: 0.1 m/s east and 0.05 m/s south over the ~990 s under the surface flag
    t_sub = est.current.submerged_s
    assert 950.0 < t_sub < 1000.0
    m_per_deg = math.radians(EARTH_RADIUS_M)
    si.pressure_dbar, si.t_pressure_s = 0.1, 1000.1
    si.gps_lat_deg = 18.0 - 0.05 * t_sub / m_per_deg
    si.gps_lon_deg = 116.0 + 0.1 * t_sub / (m_per_deg * math.cos(math.radians(18.0)))
    si.t_gps_s = 1000.1
    est.update(1000.1, si)
    assert est.current.updates == 1
    assert est.current.north_mps == pytest.approx(-0.05, abs=1e-3)
    assert est.current.east_mps == pytest.approx(0.1, abs=1e-3)


def test_no_fix_before_the_dive_teaches_nothing() -> None:
    est = _est()
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat(0.0, -math.pi / 2 + 1e-3, 0.0)
    for k in range(1, 6001):
        t = k * 0.1
        si.pressure_dbar = (0.2 + 0.2 * (t if t < 300.0 else 600.0 - t)) / 0.9926
        si.t_pressure_s = t
        est.update(t, si)
    si.pressure_dbar, si.t_pressure_s = 0.1, 600.1
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.001, 116.0, 1.0, 600.1
    est.update(600.1, si)
    assert est.has_fix and est.current.updates == 0 and est.current.submerged_s == 0.0

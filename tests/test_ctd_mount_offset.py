"""EST_CTD_DZ_M: the CTD's pressure port sits at another height than the pressure sensor's.

Before, when the pressure sensor went stale, the depth filter took the CTD's pressure as if it were the
pressure sensor's (firmware_py/core/estimator.py, "Depth source"): on a hull whose CTD port sits 0.6 m below
the pressure port, a vehicle holding 30 m saw its depth step by 0.51 m at the hand-over (the filter's gain on
the first CTD sample, 4.8 s after the last pressure sample: 0.6 x (1 - exp(-2 x 4.8 / 5))) and by as much
again when the pressure sensor came back; the depth loop took each step as a disturbance. The boot vote took
the CTD's depth the same way. Now EST_CTD_DZ_M (how far the CTD's port sits below the pressure sensor's) is
taken off each CTD depth: the fallback's depth is the pressure sensor's, and the steps are gone.

Fed through the estimator's and the flight software's public inputs in simulated time; no noise, so the
filter's normal tick-to-tick change is known exactly (0 at a steady depth, the descent's 0.02 m per tick on
a ramp).
"""

from __future__ import annotations

import itertools
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.core.estimator import (
    BOOT_MAX_WAIT_S,
    DEPTH_SRC_CTD,
    DEPTH_SRC_PRESSURE,
    BootDepthVote,
    Estimator,
)
from firmware_py.core.events import EventId
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.mission import load_mission
from firmware_py.core.params import EstParams, ParamStore
from firmware_py.core.prearm import PA_DEPTH_DISAGREE
from firmware_py.core.results import CommandResult
from tests.helpers.toy_vehicle import standin_flight_software
from tests.test_depth_fallback import LAT, PAPER, _Bench, _dbar, _events

DZ = 0.6  # the CTD's port 0.6 m below the pressure sensor's
TICK_S = 0.1
TAU_S = ParamStore().section(EstParams).EST_VZ_TAU_S


def _est(dz_m: float, dx_m: float = 0.0) -> Estimator:
    p = ParamStore()
    assert p.set("EST_CTD_DZ_M", dz_m) is CommandResult.ACCEPTED
    assert p.set("EST_CTD_DX_M", dx_m) is CommandResult.ACCEPTED
    return Estimator(p.section(EstParams))


def _rotate_z(q: tuple[float, float, float, float], v: tuple[float, float, float]) -> float:
    """The inertial z (down) component of body vector ``v`` turned by unit quaternion ``q`` (w x y z):
    q v q*, written out independently of the estimator's Euler angles."""
    w, x, y, z = q
    vx, vy, vz = v
    # t = 2 (q_vec x v); v' = v + w t + q_vec x t
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return vz + w * tz + (x * ty - y * tx)


def _pitch_q(pitch_deg: float) -> tuple[float, float, float, float]:
    h = 0.5 * math.radians(pitch_deg)
    return (math.cos(h), 0.0, math.sin(h), 0.0)


def _fly(
    est: Estimator,
    depth_at: object,
    mount: tuple[float, float] = (0.0, DZ),
    pitch_deg: float | None = None,
) -> list[tuple[float, int, float, float]]:
    """10 Hz ticks over 0-300 s: the pressure sensor (10 Hz) reports ``depth_at(t)`` except over 220-260 s
    (stale: the CTD takes over), the CTD (0.5 Hz) the depth of its port, ``mount`` = (ahead, below) the
    pressure port in the hull [m], all along; the AHRS the attitude (``None``: never heard, level). Returns
    (t, source, filtered depth, the time of the last sample the filter took) per tick."""
    assert callable(depth_at)
    si = SensorInputs()
    q = _pitch_q(pitch_deg if pitch_deg is not None else 0.0)
    if pitch_deg is not None:
        si.q0, si.q1, si.q2, si.q3 = q
    below = _rotate_z(q, (mount[0], 0.0, mount[1]))
    out = []
    for k in range(3000):
        t = round(k * TICK_S, 6)
        z = depth_at(t)
        if not 220.0 <= t < 260.0:
            si.pressure_dbar, si.t_pressure_s = _dbar(z), t
        if k % 20 == 7:
            si.ctd_pres_dbar, si.t_ctd_s = _dbar(z + below), t
        est.update(t, si)
        out.append((t, est.depth_source, est.nav.depth_m, est._last_z_t))
    return out


def _max_step(rows: list[tuple[float, int, float, float]], t0: float, t1: float) -> float:
    """Largest tick-to-tick change of the filtered depth over [t0, t1]."""
    sel = [r for r in rows if t0 <= r[0] <= t1]
    return max(abs(b[2] - a[2]) for a, b in itertools.pairwise(sel))


def test_holding_a_depth_the_hand_over_to_the_ctd_and_back_does_not_step() -> None:
    """Holding 30 m: the filter's normal tick-to-tick change is 0 (noise-free samples of a still depth).
    With EST_CTD_DZ_M = 0.6 it stays 0 (to rounding) across pressure -> CTD -> pressure; with 0 (before)
    the depth steps by the filter's gain on the first CTD sample times the 0.6 m offset, and back."""
    hover = lambda t: 30.0  # noqa: E731
    rows = _fly(_est(DZ), hover)
    sources = [r[1] for r in rows]
    assert DEPTH_SRC_CTD in sources and sources[-1] == DEPTH_SRC_PRESSURE  # both hand-overs happened
    normal = _max_step(rows, 100.0, 219.0)  # the filter's tick-to-tick change on the pressure sensor
    assert normal < 1e-9
    assert _max_step(rows, 200.0, 300.0) <= normal + 1e-9  # before: 0.51 m
    assert all(abs(r[2] - 30.0) < 1e-9 for r in rows if r[0] >= 100.0)

    old = _fly(_est(0.0), hover)
    first = next(i for i, r in enumerate(old) if r[1] == DEPTH_SRC_CTD)
    dts = old[first][3] - 219.9  # the first CTD sample after the last pressure sample
    gain = 1.0 - math.exp(-2.0 * dts / TAU_S)  # alpha = 1 - theta^2 of the alpha-beta filter
    assert abs((old[first][2] - old[first - 1][2]) - gain * DZ) < 1e-9, (dts, old[first])
    assert gain * DZ > 0.5  # the step the depth loop saw
    back = next(i for i, r in enumerate(old) if r[0] >= 260.0)
    # and back when the pressure sensor returns: its first sample 1.3 s after the last CTD one, gain 0.41
    gain = 1.0 - math.exp(-2.0 * (old[back][3] - old[back - 1][3]) / TAU_S)
    assert old[back][2] - old[back - 1][2] < -0.9 * gain * DZ < -0.2


def test_on_a_descent_the_ctd_depth_is_the_pressure_sensors() -> None:
    """Descending at 0.2 m/s: the critically damped filter follows a ramp without lag, so its depth equals the
    truth at the last sample it took; with the offset applied that holds on the CTD too, to well within the
    descent's 0.02 m per tick. Without it (before) the CTD's 0.6 m shows."""
    v = 0.2
    ramp = lambda t: 10.0 + v * t  # noqa: E731
    for dz, within in ((DZ, True), (0.0, False)):
        rows = _fly(_est(dz), ramp)
        err = max(abs(d - ramp(tz)) for t, _, d, tz in rows if 150.0 <= t <= 300.0)
        if within:
            assert err < 1e-6 < v * TICK_S, err
        else:
            assert err > 0.5, err


def test_gliding_the_offset_along_the_hull_turns_with_the_pitch() -> None:
    """A CTD 0.6 m aft of the pressure port, diving at 0.2 m/s nose down 25 deg: it sits 0.25 m ABOVE the
    pressure port. With EST_CTD_DX_M = -0.6 the fallback's depth is the pressure sensor's again; a fixed
    vertical offset (EST_CTD_DZ_M = 0.6, right for the hull hanging vertically) is wrong by 0.85 m, and no
    offset (before) by 0.25 m."""
    ramp = lambda t: 10.0 + 0.2 * t  # noqa: E731
    aft = (-0.6, 0.0)
    for est, worst in ((_est(0.0, -0.6), 1e-6), (_est(0.6), 0.8), (_est(0.0), 0.2)):
        rows = _fly(est, ramp, mount=aft, pitch_deg=-25.0)
        assert {r[1] for r in rows} == {DEPTH_SRC_PRESSURE, DEPTH_SRC_CTD}
        err = max(abs(d - ramp(tz)) for t, _, d, tz in rows if 150.0 <= t <= 300.0)
        assert (err < worst) if worst < 1e-3 else (err > worst), (est.prm, err)


@settings(max_examples=200, deadline=None)
@given(
    roll=st.floats(-180.0, 180.0),
    pitch=st.floats(-90.0, 90.0),
    yaw=st.floats(-180.0, 180.0),
    dx=st.floats(-3.0, 3.0),
    dz=st.floats(-3.0, 3.0),
)
def test_the_offset_below_is_the_mount_turned_by_the_attitude(
    roll: float, pitch: float, yaw: float, dx: float, dz: float
) -> None:
    """ctd_below_m is the inertial depth of the mount (dx ahead, dz below) turned by the AHRS quaternion."""
    est = _est(dz, dx)
    cr, sr = math.cos(math.radians(roll) / 2), math.sin(math.radians(roll) / 2)
    cp, sp = math.cos(math.radians(pitch) / 2), math.sin(math.radians(pitch) / 2)
    cy, sy = math.cos(math.radians(yaw) / 2), math.sin(math.radians(yaw) / 2)
    q = (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )  # ZYX: yaw, then pitch, then roll
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = q
    est.update(0.0, si)
    # to a micrometre: at pitch +-90 deg the estimator's asin is only good to ~1e-8 (sqrt of rounding)
    assert abs(est.ctd_below_m() - _rotate_z(q, (dx, 0.0, dz))) < 1e-6


def test_the_boot_vote_takes_the_offset_off_the_ctd_depth() -> None:
    """A hull floating at 1.5 m whose CTD port sits 2.5 m lower (4.0 m, below the 3.5 m surface line): without
    the offset the two sources disagree and the vote says submerged after BOOT_MAX_WAIT_S; with it they agree
    and the vote says at the surface."""
    for dz, verdict in ((2.5, 1), (0.0, 0)):
        vote = BootDepthVote()
        si = SensorInputs()
        got = -1
        k = 0
        while got < 0:
            t = round(k * TICK_S, 6)
            si.pressure_dbar, si.t_pressure_s = _dbar(1.5), t
            if k % 20 == 7:
                si.ctd_pres_dbar, si.t_ctd_s = _dbar(4.0), t
            got = vote.update(t, si, LAT, 3.5, dz)
            k += 1
        assert got == verdict, (dz, got)
        assert abs(vote.ctd_depth_m - (4.0 - dz)) < 1e-6
        if dz == 0.0:
            assert t >= BOOT_MAX_WAIT_S  # undecided while they disagreed


def test_the_flight_software_gives_the_vote_and_the_pre_arm_check_the_live_parameter() -> None:
    """The bench hull hangs vertically, nose up, its CTD port 2.5 m aft of the pressure port: 2.5 m lower
    (4.0 m against 1.5 m). PARAM_SET of EST_CTD_DX_M = -2.5 before the vote decides reaches it (the vote reads
    the estimator's parameters each tick, as EST_SURF_M): the hull boots at the surface and the pre-arm
    depth check sees the two sensors agree; without it the vote says submerged and the check quotes 2.5 m."""
    for dx, surface in ((-2.5, True), (0.0, False)):
        fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1, arm_at_start="operator")
        assert fw.set_param(0.0, "EST_CTD_DX_M", dx) is CommandResult.ACCEPTED
        assert dx == fw.estimator.prm.EST_CTD_DX_M
        bench = _Bench(fw, gps_above_m=0.0)
        bench.run(0.0, 15.0, lambda t: 1.5, ctd_dbar=_dbar(4.0))
        told = _events(fw, EventId.BOOT_DEPTH)
        assert len(told) == 1 and abs(told[0][2] - (4.0 + dx)) < 1e-6, told  # the CTD median it used
        assert fw.estimator.at_surface is surface
        fw.prearm_failures()
        assert abs(fw.prearm.values[PA_DEPTH_DISAGREE] - (2.5 + dx)) < 1e-6

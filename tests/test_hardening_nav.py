"""Navigation inputs gated by plausibility (issue 27, item 3): attacks on the GPS fix and the current.

Before: a GPS_POS frame heard while submerged was kept and used as the surfacing fix ~20 minutes later, and
one spoofed frame (+0.05 deg of latitude) at a surfacing made a 1.5 m/s current estimate; the vehicle then
surfaced 1,031 m from its waypoint instead of 44 m (missions/current_crossing.toml). Now a fix is used only at
the surface, only if received after the surfacing, and only if its jump from dead reckoning is within time x
plausible current + navigation error; an estimate beyond a plausible current is refused, not flown.

The unit tests drive the estimator and the flight software directly (fast); the last two fly the attack
through the lockstep harness, the frame injected on the bus as the GPS node would send it (slow).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from firmware_py.core.current_estimate import MAX_PLAUSIBLE_CURRENT_MPS, MIN_DIVE_S, CurrentEstimate
from firmware_py.core.estimator import (
    EARTH_RADIUS_M,
    GPS_REACQUIRE_N,
    GPS_REACQUIRE_S,
    GPS_REJECT_JUMP,
    GPS_REJECT_STALE,
    GPS_REJECT_SUBMERGED,
    Estimator,
)
from firmware_py.core.events import EventId
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.mission import load_mission
from firmware_py.core.params import EstParams, ParamStore
from firmware_py.events_text import event_text
from tests.helpers.toy_vehicle import ToyVehicle, standin_flight_software

ROOT = Path(__file__).resolve().parents[1]
M_PER_DEG = math.radians(EARTH_RADIUS_M)
LAT0, LON0 = 18.0, 116.0
#: The spoof of the issue: one frame with latitude +0.05 deg (5.6 km north).
SPOOF_DLAT_DEG = 0.05


def _quat_vertical() -> tuple[float, float, float, float]:
    """Nose up, hanging vertical (an Argo profile): no speed over ground of its own."""
    half = 0.5 * (math.pi / 2 - 1e-3)
    return (math.cos(half), 0.0, math.sin(half), 0.0)


def _profile(
    est: Estimator,
    si: SensorInputs,
    t0: float,
    duration_s: float,
    depth_m: float,
    during: Callable[[float], None] | None = None,
) -> float:
    """A vertical profile from the surface to ``depth_m`` and back in ``duration_s``, then 20 s floating;
    ``during(t)`` is called once at the deepest point. Returns the end time."""
    rate = 2.0 * depth_m / duration_s
    n = round((duration_s + 20.0) / 0.1)
    for k in range(1, n + 1):
        t = t0 + k * 0.1
        s = t - t0
        depth = 0.2 + max(0.0, rate * (s if s < duration_s / 2 else duration_s - s))
        si.pressure_dbar = depth / 0.9926
        si.t_pressure_s = t
        if during is not None and k == n // 2:
            during(t)
        est.update(t, si)
    return t0 + n * 0.1


def _surface_fix_then_dive() -> tuple[Estimator, SensorInputs]:
    """An estimator with a fix at the surface at t = 0 (the dead reckoning's origin)."""
    est = Estimator(ParamStore().section(EstParams))
    si = SensorInputs()
    si.q0, si.q1, si.q2, si.q3 = _quat_vertical()
    si.pressure_dbar, si.t_pressure_s = 0.2, 0.0
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = LAT0, LON0, 1.0, 0.0
    est.update(0.0, si)
    assert est.has_fix
    return est, si


def _fix(est: Estimator, si: SensorInputs, t: float, lat: float, lon: float) -> None:
    si.pressure_dbar, si.t_pressure_s = 0.2, t
    si.gps_lat_deg, si.gps_lon_deg, si.t_gps_s = lat, lon, t
    est.update(t, si)


# ---------------------------------------------------------------------------- unit level (fast)
def test_a_gps_frame_heard_while_submerged_is_not_used_at_the_next_surfacing() -> None:
    est, si = _surface_fix_then_dive()

    def frame(
        t: float,
    ) -> None:  # deep in the dive, one GPS_POS frame (a replay, or the attacker's) 2 km east
        assert not est.at_surface
        si.gps_lon_deg = LON0 + 2000.0 / (M_PER_DEG * math.cos(math.radians(LAT0)))
        si.gps_lat_deg, si.t_gps_s = LAT0, t  # the GPS_STATUS of the last surfacing still says "fix"

    # the dive with the frame, back to the surface, and 20 s floating with no new fix
    _profile(est, si, 0.0, 1000.0, 100.0, frame)
    assert est.at_surface
    # the stale frame was never taken as the surfacing fix: dead reckoning stands, the current learnt nothing
    assert est.current.updates == 0
    assert abs(est.lon_deg - LON0) * M_PER_DEG < 10.0
    assert est.gps_rejected == 1 and est.gps_reject_reason == GPS_REJECT_SUBMERGED


def test_a_fix_received_before_the_surfacing_is_stale() -> None:
    """Defence in depth: a sample stamped before the surface flag went up is refused even when looked at
    after it (e.g. a stamp that travelled with the value)."""
    est, si = _surface_fix_then_dive()
    t = _profile(est, si, 0.0, 1000.0, 100.0)
    assert est.at_surface and est.t_surfaced_s > 900.0 and est.gps_rejected == 0
    _fix(est, si, t + 1.0, LAT0, LON0)  # accepted: received after the surfacing
    si.t_gps_s = est.t_surfaced_s - 5.0
    est.update(t + 1.1, si)
    assert est.gps_rejected == 1 and est.gps_reject_reason == GPS_REJECT_STALE


def test_a_spoofed_fix_at_a_surfacing_cannot_make_a_fast_current() -> None:
    est, si = _surface_fix_then_dive()
    t = _profile(est, si, 0.0, 1000.0, 100.0)
    assert est.at_surface
    _fix(est, si, t + 0.1, LAT0 + SPOOF_DLAT_DEG, LON0)  # the spoof: first fix after the dive, 5.6 km off
    assert est.current.updates == 0 and (est.current.north_mps, est.current.east_mps) == (0.0, 0.0)
    assert abs(est.lat_deg - LAT0) * M_PER_DEG < 10.0  # the position did not jump to it either
    assert est.gps_rejected == 1 and est.gps_reject_reason == GPS_REJECT_JUMP
    assert est.gps_reject_jump_m == pytest.approx(SPOOF_DLAT_DEG * M_PER_DEG, rel=0.01)
    # the genuine fix a second later: 0.1 m/s east over the ~990 s dive is learnt as before
    t_sub = est.current.submerged_s
    _fix(est, si, t + 1.0, LAT0, LON0 + 0.1 * t_sub / (M_PER_DEG * math.cos(math.radians(LAT0))))
    assert est.current.updates == 1
    assert est.current.east_mps == pytest.approx(0.1, abs=2e-3)
    assert abs(est.current.north_mps) < 2e-3


def test_a_spoofed_fix_at_the_surface_between_genuine_ones_is_refused() -> None:
    est, si = _surface_fix_then_dive()
    _fix(est, si, 1.0, LAT0 + 0.5 / M_PER_DEG, LON0)
    _fix(est, si, 2.0, LAT0 + SPOOF_DLAT_DEG, LON0)
    assert abs(est.lat_deg - LAT0) * M_PER_DEG < 1.0
    assert est.gps_rejected == 1


def test_an_estimate_beyond_a_plausible_current_is_refused_and_the_previous_one_kept() -> None:
    c = CurrentEstimate()
    c.submerged_s = 1000.0
    assert c.at_fix(200.0, -100.0)  # 0.2 m/s north, 0.1 m/s south: plausible
    c.submerged_s = 1000.0
    # the +0.05 deg spoof over a 1000 s dive: 5.6 m/s; before, clamped to 1.5 m/s per component and flown
    assert not c.at_fix(SPOOF_DLAT_DEG * M_PER_DEG, 0.0)
    assert (c.north_mps, c.east_mps, c.updates, c.refused) == (0.2, -0.1, 1, 1)
    assert c.refused_n_mps > MAX_PLAUSIBLE_CURRENT_MPS
    c.submerged_s = MIN_DIVE_S
    assert not c.at_fix(0.0, MIN_DIVE_S * 1.1)  # 0.2 north and 1.0 east: 1.02 m/s, just beyond the bound
    assert c.refused == 2 and c.updates == 1


def test_the_jump_bound_grows_with_the_time_since_the_last_fix() -> None:
    c = CurrentEstimate()
    assert c.max_fix_jump_m(0.0) < c.max_fix_jump_m(1000.0) < c.max_fix_jump_m(5000.0)
    # a 1000 s dive: at most ~1.2 km from dead reckoning; the 5.6 km spoof is far outside
    assert c.max_fix_jump_m(1000.0) < SPOOF_DLAT_DEG * M_PER_DEG / 4.0
    c.north_mps = 0.6  # a known current: the water may differ from it by more
    assert c.max_fix_jump_m(1000.0) > CurrentEstimate().max_fix_jump_m(1000.0)


def test_a_vehicle_whose_dead_reckoning_is_off_reacquires_from_consistent_fixes() -> None:
    """Not locked out: the receiver insisting on one place for a minute wins (the current learns nothing)."""
    est, si = _surface_fix_then_dive()
    lat = LAT0 + 0.03  # 3.3 km north, far outside the bound 1 s after the last fix
    n = 0
    t = 1.0
    while est.gps_reacquired == 0 and t < 200.0:
        _fix(est, si, t, lat + (n % 3) * 1e-5, LON0)
        n += 1
        t += 1.0
    assert est.gps_reacquired == 1
    assert n >= GPS_REACQUIRE_N and t - 1.0 >= GPS_REACQUIRE_S
    assert est.lat_deg == pytest.approx(lat, abs=1e-4) and est.current.updates == 0


def test_a_genuine_fix_between_spoofed_ones_restarts_the_reacquisition() -> None:
    est, si = _surface_fix_then_dive()
    for k in range(1, 200):
        t = float(k)
        if k % 10 == 0:  # the genuine receiver, now and then
            _fix(est, si, t, LAT0, LON0)
        else:
            _fix(est, si, t, LAT0 + SPOOF_DLAT_DEG, LON0)
    assert est.gps_reacquired == 0 and abs(est.lat_deg - LAT0) * M_PER_DEG < 1.0


def test_refused_fixes_and_estimates_are_events_and_telemetry() -> None:
    """Through the flight software: a refusal is an event (the first of its run, see
    tests/test_gps_reject_events.py), and the counts reach the telemetry snapshot."""
    fw = standin_flight_software(load_mission(ROOT / "missions" / "paper_dual_mode.toml"), auto_start=False)
    toy = ToyVehicle(fw)
    toy.run(10.0)
    assert fw.estimator.has_fix
    cursor = fw.events.total
    si = fw.inputs
    fw.estimator.current.submerged_s = 0.0
    toy.sensors_alive = False  # the toy would overwrite the frame: publish by hand for one tick
    t = toy.t_s
    si.t_pressure_s = si.t_ahrs_s = si.t_actuator_s = t
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.0 + SPOOF_DLAT_DEG, 110.0, 1.0, t
    fw.tick(t)
    fw.tick(t + 1.0)  # a housekeeping tick: the telemetry snapshot
    texts = [event_text(e, a0, a1) for _, e, a0, a1 in fw.events.since(cursor)]
    ids = [e for _, e, _, _ in fw.events.since(cursor)]
    assert EventId.GPS_REJECTED in ids
    assert any(s.startswith("GPS fix rejected: jump of") for s in texts), texts
    assert fw.telemetry.nav_gps_rejected == 1
    assert event_text(EventId.CURRENT_REFUSED, 1.2, 0.3).startswith("current estimate refused")


# ---------------------------------------------------------------------------- through the harness (slow)
def _fly_current_crossing(hook: Any) -> tuple[float, list[str], Any]:
    """missions/current_crossing.toml at seed 0 with ``hook`` called after every lockstep step; returns the
    surfacing distance from the waypoint (the ``arrival`` check), the event texts and the harness."""
    from hil.checks import evaluate_all
    from hil.harness import Harness, RunConfig
    from sim.variation import from_mission_tables
    from userinput.toml_file import read_toml

    path = ROOT / "missions" / "current_crossing.toml"
    mission = load_mission(path)
    variation = from_mission_tables(read_toml(path), str(path))
    h = Harness(RunConfig(mission=mission, seed=0, variation=variation, step_hooks=[hook]))
    try:
        h.run()
    finally:
        h.close()
    checks = evaluate_all(mission, h.trace, h.events, h.modes)
    return float(checks["arrival"]["value"]), [e["text"] for e in h.events], h


def _send_gps(h: Any, lat: float, lon: float) -> None:
    from protocol.can import CODECS

    codec = CODECS["GPS_POS"]
    h.ep_plant.raw_send(codec.frame_id, codec.encode({"LAT": lat, "LON": lon}))


class _SpoofAtSurfacing:
    """At the second profile's surfacing (the one that gives the first current estimate), one GPS_POS frame
    with the genuine latitude + 0.05 deg, before the receiver's next genuine fix."""

    def __init__(self) -> None:
        self.surfacings = 0
        self.was_submerged = False
        self.sent = 0

    def __call__(self, h: Any) -> None:
        est = h.fw.estimator
        if not est.at_surface:
            self.was_submerged = True
            return
        if self.was_submerged:
            self.was_submerged = False
            self.surfacings += 1
            if self.surfacings == 2:
                truth = h.plant.truth
                lat = LAT0 + truth.x_m / M_PER_DEG + SPOOF_DLAT_DEG
                lon = LON0 + truth.y_m / (M_PER_DEG * math.cos(math.radians(LAT0)))
                _send_gps(h, lat, lon)
                self.sent += 1


class _ReplayWhileSubmerged:
    """The last genuine fix before the second profile's dive, replayed once while the vehicle is 100 m deep:
    used at the surfacing it says "no drift" and the current estimate loses the 0.15 m/s east."""

    def __init__(self) -> None:
        self.last_fix: tuple[float, float] | None = None
        self.dives = 0
        self.was_surface = True
        self.sent = 0

    def __call__(self, h: Any) -> None:
        si = h.fw.inputs
        est = h.fw.estimator
        if est.at_surface:
            self.was_surface = True
            if si.gps_fix > 0.0 and si.gps_lat_deg == si.gps_lat_deg:
                self.last_fix = (si.gps_lat_deg, si.gps_lon_deg)
            return
        if self.was_surface:
            self.was_surface = False
            self.dives += 1
        if self.dives == 2 and not self.sent and est.nav.depth_m > 100.0 and self.last_fix is not None:
            _send_gps(h, *self.last_fix)
            self.sent += 1


pytestmark_slow = pytest.mark.slow


@pytestmark_slow
def test_one_spoofed_gps_frame_at_a_surfacing_does_not_steer_the_vehicle_off() -> None:
    hook = _SpoofAtSurfacing()
    err_m, texts, h = _fly_current_crossing(hook)
    assert hook.sent == 1
    assert err_m <= 200.0, f"surfaced {err_m:.0f} m from the waypoint"
    assert any(t.startswith("GPS fix rejected: jump of") for t in texts)
    assert h.fw.telemetry.nav_gps_rejected >= 1
    assert abs(h.fw.estimator.current.east_mps - 0.15) < 0.05


@pytestmark_slow
def test_a_gps_frame_replayed_while_submerged_is_not_the_surfacing_fix() -> None:
    hook = _ReplayWhileSubmerged()
    err_m, texts, h = _fly_current_crossing(hook)
    assert hook.sent == 1
    assert err_m <= 200.0, f"surfaced {err_m:.0f} m from the waypoint"
    assert any(t.startswith("GPS fix rejected: submerged") for t in texts)
    assert abs(h.fw.estimator.current.east_mps - 0.15) < 0.05

"""GPS_REJECTED is reported once per run of refusals, and every run is reported.

Before: every refused fix was a WARNING event (onboard log, STATUSTEXT). A disarmed vehicle whose boot vote
said "submerged" while its receiver had a fix (a hull in a pressure pot on the bench, a pressure sensor
reading deep at the surface) stays in BOOT and refused a fix every second: one WARNING a second, for ever.
Now the first refusal of a run is reported, and again when the reason changes; a run ends when a fix is used,
the mode changes or the vehicle arms or disarms (firmware_py/core/flight.py ``_nav_events``). Every refusal is
still counted (``Estimator.gps_rejected``, the telemetry's ``nav_gps_rejected``).
"""

from __future__ import annotations

import math
from pathlib import Path

from firmware_py.core.estimator import GPS_REJECT_JUMP, GPS_REJECT_SUBMERGED
from firmware_py.core.events import EventId
from firmware_py.core.flight import FlightSoftware
from firmware_py.core.mission import load_mission
from firmware_py.events_text import event_text
from protocol.enums import DuvMode
from tests.helpers.toy_vehicle import ToyVehicle, standin_flight_software

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "missions" / "paper_dual_mode.toml"
M = DuvMode


def _rejections(fw: FlightSoftware, cursor: int = 0) -> list[tuple[float, float, float]]:
    """(t, reason, jump) of every GPS_REJECTED event since ``cursor``."""
    return [(t, a0, a1) for t, e, a0, a1 in fw.events.since(cursor) if e == EventId.GPS_REJECTED]


def _bench(fw: FlightSoftware, t0_s: float, seconds: float, depth_dbar: float) -> float:
    """A hull on the bench at ``depth_dbar`` (pressure and CTD agree), vertical, its GPS receiver reporting
    a fix every second (it is in air); ticks at 10 Hz; returns the time reached."""
    si = fw.inputs
    half = 0.25 * math.pi
    k0 = round(t0_s / 0.1)
    t = t0_s
    for k in range(k0, k0 + round(seconds / 0.1)):
        t = round(k * 0.1, 6)
        si.pressure_dbar, si.t_pressure_s = depth_dbar, t
        si.q0, si.q1, si.q2, si.q3 = math.cos(half), 0.0, math.sin(half), 0.0
        si.p_rps = si.q_rps = si.r_rps = 0.0
        si.t_ahrs_s = t
        si.m_b_kg, si.r_mrx_m, si.gamma_rad, si.t_actuator_s = 0.0, 0.0, math.pi, t
        si.t_buoyancy_s = si.t_mass_s = t
        si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.0, 1.0, 1000.0, t
        si.leak, si.t_leak_s = 0.0, t
        si.t_can_rx_s = si.t_ground_link_s = t
        if k % 20 == 5:  # the CTD at 0.5 Hz, agreeing with the pressure sensor
            si.ctd_cond_s_m, si.ctd_temp_c, si.t_ctd_s, si.ctd_pres_dbar = 4.5, 15.0, t, depth_dbar
        if k % 10 == 3:  # the receiver: a fix every second
            si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.25, 109.5, 1.0, t
        fw.tick(t)
    return t


def test_a_disarmed_boot_that_voted_submerged_reports_its_refused_fixes_once() -> None:
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1, arm_at_start="operator")
    t = _bench(fw, 0.0, 120.0, 10.0)
    assert fw.mode is M.BOOT and not fw.armed and not fw.estimator.at_surface
    refused = fw.estimator.gps_rejected
    assert refused >= 100  # a fix a second, each refused: the estimator's gate is unchanged
    rej = _rejections(fw)
    assert len(rej) == 1, f"{len(rej)} GPS_REJECTED events for {refused} refused fixes"  # before: 1 each
    assert event_text(EventId.GPS_REJECTED, rej[0][1], rej[0][2]) == "GPS fix rejected: submerged"
    fw.tick(t + 1.0)  # housekeeping: every refusal is still counted in the telemetry
    assert fw.telemetry.nav_gps_rejected == fw.estimator.gps_rejected
    # arming ends the run: the armed vehicle's first refusal is reported (BOOT -> ARGO_ASCENT: come up) ...
    assert fw.command_arm(t + 1.0, force=True).name == "ACCEPTED"
    cursor = fw.events.total
    _bench(fw, t + 1.5, 60.0, 10.0)
    assert fw.mode is M.ARGO_ASCENT and fw.armed
    assert len(_rejections(fw, cursor)) == 1
    # ... and while it stays in that mode, still refusing a fix a second, nothing more
    assert fw.estimator.gps_rejected >= refused + 55
    # disarming ends a run too (the mode stays): the disarmed vehicle's first refusal is reported
    t = _bench(fw, t + 61.5, 0.5, 10.0)
    assert fw.command_disarm(t, force=True).name == "ACCEPTED"
    cursor = fw.events.total
    t = _bench(fw, t + 0.5, 30.0, 10.0)
    assert fw.mode is M.ARGO_ASCENT and not fw.armed
    assert len(_rejections(fw, cursor)) == 1
    # and so does arming again, in the same mode
    assert fw.command_arm(t, force=True).name == "ACCEPTED"
    cursor = fw.events.total
    _bench(fw, t + 0.5, 30.0, 10.0)
    assert fw.mode is M.ARGO_ASCENT and fw.armed
    assert len(_rejections(fw, cursor)) == 1


class _DeafToWater(ToyVehicle):
    """The toy vehicle whose GPS frames the test injects by hand (:meth:`frame`), at any depth."""

    def frame(self, lat_deg: float = 18.0) -> None:
        """One GPS sample, published after the toy's own (which it replaces at the surface); the same
        sample for two ticks, so the next control tick looks at it (once)."""
        si = self.fw.inputs
        t_fix = self.t_s
        for _ in range(2):
            self.publish()
            si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = lat_deg, 110.0, 1.0, t_fix
            self.fw.tick(self.t_s)
            self.step(0.5)


def test_in_flight_every_run_of_refusals_is_reported() -> None:
    """Armed, flying the paper mission: a frame heard while submerged is reported; two more in the same mode
    are counted, not reported; one after the inflection (a new mode, still submerged) is. At the surface,
    two jumps are reported once; a fix used after them ends that run, so the next jump is reported, with
    neither the mode nor the surface flag changed."""
    fw = standin_flight_software(load_mission(PAPER))
    toy = _DeafToWater(fw)
    toy.run(30_000.0, stop_mode=int(M.GLIDE_DOWN))
    while toy.depth_m < 50.0:
        toy.run(toy.t_s + 10.0)
    assert fw.mode is M.GLIDE_DOWN and fw.armed and not fw.estimator.at_surface
    cursor = fw.events.total
    toy.frame()
    rej = _rejections(fw, cursor)
    assert [r[1] for r in rej] == [float(GPS_REJECT_SUBMERGED)]  # in flight: reported
    n = fw.estimator.gps_rejected
    toy.frame()
    toy.frame()
    assert fw.estimator.gps_rejected == n + 2 and len(_rejections(fw, cursor)) == 1  # the same run
    used = fw.estimator.gps_accepted
    toy.run(30_000.0, stop_mode=int(M.GLIDE_UP))  # the inflection, still submerged: a new mode, a new run
    toy.frame()
    assert fw.estimator.gps_accepted == used and not fw.estimator.at_surface
    assert [r[1] for r in _rejections(fw, cursor)] == [float(GPS_REJECT_SUBMERGED)] * 2
    toy.run(30_000.0, stop_mode=int(M.SAFE))  # up, the mission done: the toy's receiver has a fix again
    toy.run(toy.t_s + 5.0)
    assert fw.mode is M.SAFE and fw.estimator.gps_accepted > used
    cursor = fw.events.total
    mode = fw.mode
    toy.frame(lat_deg=18.5)  # 55 km from where the vehicle is: a jump, refused at the surface
    toy.frame(lat_deg=18.5)
    assert [r[1] for r in _rejections(fw, cursor)] == [float(GPS_REJECT_JUMP)]  # once for the two
    used = fw.estimator.gps_accepted
    toy.run(toy.t_s + 1.0)  # the genuine receiver again: its fix is used, and ends the run
    assert fw.estimator.gps_accepted > used
    toy.frame(lat_deg=18.5)
    assert fw.mode is mode and fw.estimator.at_surface  # neither the mode nor the surface flag changed
    assert [r[1] for r in _rejections(fw, cursor)] == [float(GPS_REJECT_JUMP)] * 2

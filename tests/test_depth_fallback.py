"""The depth when the pressure sensor dies (the CTD's pressure instead), and the boot vote's surface flag.

Before (scenarios/depth_sensor_dropout.toml, seed 0): the pressure sensor falls silent at 200 s, the vehicle
raises PRESSURE_TIMEOUT at 205.1 s, aborts and is at the surface by 260 s; but the estimator held its last
depth (56 m) for the rest of the run, never raised its surface flag, stayed in ABORT and refused 3,318 GPS
fixes (one a second) until the 3,600 s limit. Now the CTD's pressure feeds the depth filter while the pressure
sensor is stale (firmware_py/core/estimator.py, "Depth source"): the flag goes up at 260.0 s, ABORT -> SAFE,
the first fix is used at 262.0 s and none is refused.

Second defect: with the pressure sensor at 1.5 dbar and the CTD at 30 dbar, disarmed, the boot vote said
"submerged" and lowered the surface flag every tick, but every pressure sample raised it again in the
estimator's update, and 110 of 120 fixes were used while the vote said submerged. Now the vote owns the flag
from its decision until the vehicle leaves BOOT.

Everything here is fed through the flight software's (or the estimator's) public inputs, in simulated time.
"""

from __future__ import annotations

import math
from pathlib import Path

from firmware_py.core.estimator import (
    BOOT_MAX_WAIT_S,
    DEPTH_SRC_CTD,
    DEPTH_SRC_NONE,
    DEPTH_SRC_PRESSURE,
    Estimator,
    depth_from_pressure_m,
)
from firmware_py.core.events import EventId
from firmware_py.core.flight import FlightSoftware
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.mission import load_mission
from firmware_py.core.params import EstParams, FsParams, ParamStore
from firmware_py.events_text import event_text
from protocol.enums import DuvMode, Fault
from tests.helpers.allocation import blocks_kept
from tests.helpers.toy_vehicle import standin_flight_software

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "missions" / "paper_dual_mode.toml"
M = DuvMode
LAT = 30.0  # EST_LAT_DEG's default: the estimator's latitude before any fix
#: FS_SENS_TO_S and FS_CTD_TO_S's defaults: the estimator's stale-source timeouts.
_FS = ParamStore().section(FsParams)
P_TO_S = _FS.FS_SENS_TO_S
CTD_TO_S = _FS.FS_CTD_TO_S


def _dbar(depth_m: float) -> float:
    """The pressure [dbar] that UNESCO 1983 turns into ``depth_m`` at LAT (bisection; 1 dbar ~ 1 m)."""
    lo, hi = 0.0, 2.0 * depth_m + 10.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if depth_from_pressure_m(mid, LAT) < depth_m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _est() -> Estimator:
    return Estimator(ParamStore().section(EstParams))


def _feed(
    est: Estimator,
    si: SensorInputs,
    t0_s: float,
    t1_s: float,
    depth_at: object,
    pressure: bool = True,
    ctd: bool = True,
) -> list[tuple[float, int, float, bool]]:
    """Ticks at 10 Hz from ``t0_s`` to ``t1_s``: the pressure sensor at 10 Hz and the CTD at 0.5 Hz report
    ``depth_at(t)`` (the ones switched off say nothing); returns (t, source, depth, at_surface) per tick."""
    assert callable(depth_at)
    out = []
    for k in range(round(t0_s * 10), round(t1_s * 10)):
        t = round(k * 0.1, 6)
        p = _dbar(depth_at(t))
        if pressure:
            si.pressure_dbar, si.t_pressure_s = p, t
        if ctd and k % 20 == 7:
            si.ctd_pres_dbar, si.t_ctd_s = p, t
        est.update(t, si)
        out.append((t, est.depth_source, est.nav.depth_m, est.at_surface))
    return out


def _dive(t: float) -> float:
    """Down at 0.2 m/s to 40 m by 200 s; from 250 s up at 0.25 m/s to a hull floating at 1.5 m."""
    if t < 250.0:
        return min(40.0, 0.2 * t)
    return max(1.5, 40.0 - 0.25 * (t - 250.0))


def test_a_stale_pressure_sensor_hands_the_depth_to_the_ctd_and_back() -> None:
    est = _est()
    si = SensorInputs()
    _feed(est, si, 0.0, 220.0, _dive)
    assert est.depth_source == DEPTH_SRC_PRESSURE and not est.at_surface
    held = est.nav.depth_m
    # the pressure sensor falls silent after its 219.9 s sample: FS_SENS_TO_S later the CTD takes over
    rows = _feed(est, si, 220.0, 420.0, _dive, pressure=False)
    first = next(r for r in rows if r[1] == DEPTH_SRC_CTD)
    # the first tick at which PRESSURE_TIMEOUT's condition (failsafes.py: t - t_rx > FS_SENS_TO_S) holds
    assert first[0] - 219.9 > P_TO_S and round(first[0] - 0.1, 6) - 219.9 <= P_TO_S, first
    assert all(r[1] == DEPTH_SRC_PRESSURE and r[2] == held for r in rows if r[0] < first[0])  # held till then
    # on the CTD (0.5 Hz) the depth follows the ascent (updated every 2 s: 0.5 m of truth's motion)
    for t, src, depth, _ in rows:
        assert src == DEPTH_SRC_CTD or t < first[0]
        if 280.0 <= t <= 400.0:
            assert abs(depth - _dive(t)) < 0.6, (t, depth, _dive(t))  # before: held at 40 m for ever
    up = next(r for r in rows if r[3])
    assert 398.0 <= up[0] <= 402.0, up  # the truth crosses EST_SURF_M (3 m) at 398 s
    assert est.at_surface and est.t_surfaced_s == up[0]  # stamped with the CTD sample that raised it
    # the pressure sensor is back: its first sample takes the depth again, at once
    rows = _feed(est, si, 420.0, 425.0, _dive)
    assert [r[1] for r in rows] == [DEPTH_SRC_PRESSURE] * len(rows)
    assert abs(est.nav.depth_m - 1.5) < 0.2 and est.at_surface


def test_both_sources_stale_hold_the_depth_and_the_flag() -> None:
    """Today's behaviour kept when the CTD is silent too: nothing to go on, the last depth is held."""
    est = _est()
    si = SensorInputs()
    _feed(est, si, 0.0, 220.0, _dive)
    rows = _feed(est, si, 220.0, 260.0, _dive, pressure=False)  # the CTD still talks: its depth
    assert rows[-1][1] == DEPTH_SRC_CTD
    last_ctd = si.t_ctd_s
    rows = _feed(est, si, 260.0, 400.0, _dive, pressure=False, ctd=False)
    none = [r for r in rows if r[1] == DEPTH_SRC_NONE]
    assert none and none[0][0] == round(last_ctd + CTD_TO_S + 0.1, 6)  # FS_CTD_TO_S after its last sample
    held = none[0][2]
    assert all(r[2] == held and not r[3] for r in none)  # held, still submerged (ABORT stays ABORT)
    # the CTD again (pressure still silent): its samples take the depth over once more
    rows = _feed(est, si, 400.0, 404.0, _dive, pressure=False)
    assert rows[-1][1] == DEPTH_SRC_CTD and abs(rows[-1][2] - _dive(400.0)) < abs(held - _dive(400.0))


def test_a_bench_with_no_pressure_sensor_takes_the_ctd_and_one_with_none_reports_nothing() -> None:
    """Never heard counts from the first update, as PRESSURE_TIMEOUT does: a CTD alone gives the depth after
    FS_SENS_TO_S; with no depth sensor at all there is no depth to hold, and no source change to report."""
    est = _est()
    si = SensorInputs()
    for k in range(200):
        est.update(k * 0.1, si)
    assert est.depth_source == DEPTH_SRC_PRESSURE and math.isnan(est.depth_raw_m)
    est = _est()
    rows = _feed(est, SensorInputs(), 0.0, 20.0, lambda t: 12.0, pressure=False)
    first = next(r for r in rows if r[1] == DEPTH_SRC_CTD)
    assert first[0] - 0.0 > P_TO_S and round(first[0] - 0.1, 6) <= P_TO_S
    assert abs(est.nav.depth_m - 12.0) < 1e-6 and not est.at_surface


def test_the_ctd_fallback_allocates_nothing_per_update() -> None:
    est = _est()
    si = SensorInputs()
    _feed(est, si, 0.0, 220.0, _dive)
    _feed(est, si, 220.0, 240.0, _dive, pressure=False)
    assert est.depth_source == DEPTH_SRC_CTD
    t = [240.0]

    def one() -> None:
        t[0] += 0.1
        if round(t[0] * 10) % 20 == 7:
            si.t_ctd_s = t[0]
            si.ctd_pres_dbar = 30.0
        est.update(t[0], si)

    for _ in range(200):
        one()
    assert est.depth_source == DEPTH_SRC_CTD
    assert abs(blocks_kept(one, 5000)) <= 5


class _Bench:
    """A hull on the bench (vertical, ideal actuators: their feedback is the targets), every sensor fed
    through :class:`SensorInputs` at 10 Hz; the CTD at 0.5 Hz, a GPS fix every second while the hull is
    shallower than ``gps_above_m``."""

    def __init__(self, fw: FlightSoftware, gps_above_m: float = 1.6) -> None:
        self.fw = fw
        self.gps_above_m = gps_above_m
        self.pressure_alive = True
        self.ctd_alive = True

    def run(self, t0_s: float, t1_s: float, depth_at: object, ctd_dbar: float | None = None) -> None:
        assert callable(depth_at)
        fw = self.fw
        si = fw.inputs
        half = 0.25 * math.pi
        for k in range(round(t0_s * 10), round(t1_s * 10)):
            t = round(k * 0.1, 6)
            z = depth_at(t)
            p = _dbar(z)
            if self.pressure_alive:
                si.pressure_dbar, si.t_pressure_s = p, t
            si.q0, si.q1, si.q2, si.q3 = math.cos(half), 0.0, math.sin(half), 0.0
            si.p_rps = si.q_rps = si.r_rps = 0.0
            si.t_ahrs_s = t
            tg = fw.targets
            ready = tg.m_b_kg == tg.m_b_kg
            si.m_b_kg = tg.m_b_kg if ready else 0.0
            si.r_mrx_m = tg.r_mrx_m if ready else 0.0
            si.gamma_rad = (tg.gamma_rad if ready else math.pi) % (2.0 * math.pi)
            si.t_actuator_s = si.t_buoyancy_s = si.t_mass_s = t
            si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.0, 1.0, 1000.0, t
            si.leak, si.t_leak_s = 0.0, t
            si.t_can_rx_s = si.t_ground_link_s = t
            if self.ctd_alive and k % 20 == 5:
                si.ctd_cond_s_m, si.ctd_temp_c, si.t_ctd_s = 4.5, 15.0, t
                si.ctd_pres_dbar = p if ctd_dbar is None else ctd_dbar
            if k % 10 == 3 and z < self.gps_above_m:
                si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.25, 109.5, 1.0, t
            fw.tick(t)


def _events(fw: FlightSoftware, eid: EventId, cursor: int = 0) -> list[tuple[float, float, float]]:
    return [(t, a0, a1) for t, e, a0, a1 in fw.events.since(cursor) if e == eid]


def _abort_dive(t: float) -> float:
    """Floating at 1.5 m for 10 s, down at 0.2 m/s; the pressure sensor dies at 100 s (19.5 m), the vehicle
    aborts at 105 s and rises at 0.25 m/s from 106 s (20.7 m) to 1.5 m (182.8 s; 3 m at 176.8 s)."""
    if t < 10.0:
        return 1.5
    if t < 106.0:
        return 1.5 + 0.2 * (t - 10.0)
    return max(1.5, 1.5 + 0.2 * 96.0 - 0.25 * (t - 106.0))


def test_an_abort_for_a_dead_pressure_sensor_surfaces_on_the_ctd_depth_and_uses_gps() -> None:
    """The scenario's chain in the flight software: PRESSURE_TIMEOUT, ABORT, depth from the CTD (one
    DEPTH_SOURCE event), the surface seen, ABORT -> SAFE, fixes used; the pressure sensor back: one more."""
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1)
    bench = _Bench(fw)
    bench.run(0.0, 100.0, _abort_dive)
    assert fw.armed and fw.mode is not M.BOOT and not fw.estimator.at_surface
    used = fw.estimator.gps_accepted
    refused = fw.estimator.gps_rejected
    bench.pressure_alive = False
    bench.run(100.0, 230.0, _abort_dive)
    raised = [e for e in _events(fw, EventId.FAULT_RAISED) if int(e[1]) == int(Fault.PRESSURE_TIMEOUT)]
    src = _events(fw, EventId.DEPTH_SOURCE)
    assert len(raised) == 1 and len(src) == 1
    assert src[0][0] == raised[0][0] and src[0][1] == float(DEPTH_SRC_CTD)  # the same tick
    text = event_text(EventId.DEPTH_SOURCE, src[0][1], src[0][2])
    assert text.startswith("depth from the CTD at ") and text.endswith(" m"), text
    assert abs(float(text.split()[-2]) - _abort_dive(104.5)) < 0.5  # the CTD's sample at 104.5 s, filtered
    modes = [(t, M(int(a1))) for t, a0, a1 in _events(fw, EventId.MODE_CHANGED)]
    aborted = next(t for t, m in modes if m is M.ABORT)
    safe = [t for t, m in modes if m is M.SAFE]
    assert safe and 176.0 < safe[0] < 182.0, modes  # before: ABORT for ever, the depth held at 19.5 m
    assert aborted < safe[0] and fw.mode is M.SAFE and fw.estimator.at_surface
    assert fw.estimator.gps_accepted >= used + 45  # the fixes at the surface are used (before: none) ...
    assert fw.estimator.gps_rejected == refused  # ... and none refused (before: every one, "submerged")
    # the pressure sensor is heard again: the depth is its own again, reported once
    bench.pressure_alive = True
    bench.run(230.0, 240.0, _abort_dive)
    src = _events(fw, EventId.DEPTH_SOURCE)
    assert [e[1] for e in src] == [float(DEPTH_SRC_CTD), float(DEPTH_SRC_PRESSURE)]
    assert event_text(EventId.DEPTH_SOURCE, src[1][1], src[1][2]).startswith("depth from the pressure sensor")
    assert fw.estimator.depth_source == DEPTH_SRC_PRESSURE


def test_both_sources_dead_the_abort_holds_the_depth_as_before() -> None:
    """Pressure sensor and CTD both silent: depth held, ABORT stays (the drop weight and the buoyancy
    bring it up; the safety node's own depth evidence is separate), one DEPTH_SOURCE per change."""
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1)
    bench = _Bench(fw)
    bench.run(0.0, 100.0, _abort_dive)
    bench.pressure_alive = bench.ctd_alive = False
    bench.run(100.0, 200.0, _abort_dive)
    assert [e[1] for e in _events(fw, EventId.DEPTH_SOURCE)] == [float(DEPTH_SRC_CTD), float(DEPTH_SRC_NONE)]
    assert fw.mode is M.ABORT and not fw.estimator.at_surface
    assert abs(fw.estimator.nav.depth_m - _abort_dive(100.0)) < 1.0  # the last depth heard, held
    src = _events(fw, EventId.DEPTH_SOURCE)
    assert event_text(EventId.DEPTH_SOURCE, src[1][1], src[1][2]).startswith("depth from no sensor (held)")


def test_the_boot_vote_owns_the_surface_flag_while_its_sources_disagree() -> None:
    """Pressure sensor 1.5 dbar, CTD 30 dbar, disarmed, a fix a second for 120 s: the vote says submerged,
    so the flag stays down on every tick after it and no fix is used (before: 110 of 120 used)."""
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1, arm_at_start="operator")
    bench = _Bench(fw, gps_above_m=10.0)
    flags: list[tuple[float, bool]] = []
    for s in range(120):
        bench.run(float(s), float(s + 1), lambda t: 1.5, ctd_dbar=30.0)
        flags.append((float(s + 1), fw.estimator.at_surface))
    assert fw.mode is M.BOOT and not fw.armed
    assert _events(fw, EventId.BOOT_DEPTH)  # the vote decided (after its 10 s wait): submerged
    assert fw.estimator.gps_accepted == 0, fw.estimator.gps_accepted
    assert fw.estimator.gps_rejected >= 105  # every fix after the decision refused, as the vote says
    assert not any(up for t, up in flags if t > BOOT_MAX_WAIT_S + 0.5)
    # the vote's decision stays its own while BOOT lasts; the depth filter still runs on the samples
    assert fw.estimator.surface_by_vote and fw.estimator.depth_raw_m < 2.0


def test_after_boot_the_depth_filter_owns_the_flag_again() -> None:
    """Force-armed, the disagreeing boot comes up (ARGO_ASCENT): out of BOOT the pressure sensor's 1.5 m
    raises the flag again at its next sample and the next fix is used."""
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1, arm_at_start="operator")
    bench = _Bench(fw, gps_above_m=10.0)
    bench.run(0.0, 15.0, lambda t: 1.5, ctd_dbar=30.0)
    assert fw.mode is M.BOOT and not fw.estimator.at_surface
    assert fw.command_arm(15.0, force=True).name == "ACCEPTED"
    bench.run(15.0, 20.0, lambda t: 1.5, ctd_dbar=30.0)
    assert fw.mode is not M.BOOT and not fw.estimator.surface_by_vote
    assert fw.estimator.at_surface and fw.estimator.gps_accepted >= 1

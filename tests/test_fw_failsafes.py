"""Failsafes: persistence in simulated time (a short glitch does nothing, a held fault acts); ABORT wins."""

from __future__ import annotations

import math

import pytest

from firmware_py.control.types import NavState
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.failsafes import FAILSAFES, FailsafeAction, FailsafeInputs, Failsafes
from firmware_py.core.inputs import ActuatorTargets, SensorInputs
from firmware_py.core.mission import load_mission
from firmware_py.core.params import ActParams, FsParams, ParamStore
from protocol.enums import DuvMode, Fault
from tests.helpers.toy_vehicle import PAPER_MISSION, ToyVehicle, standin_flight_software

_TIME_SLOT = {
    "pressure": "t_pressure_s",
    "ahrs": "t_ahrs_s",
    "ctd": "t_ctd_s",
    "actuator": "t_actuator_s",
    "can": "t_can_rx_s",
    "link": "t_ground_link_s",
    "gps": "t_gps_s",
}


class Rig:
    """Healthy sensors at every step unless a test says otherwise."""

    def __init__(self) -> None:
        store = ParamStore()
        self.events = EventRing(64)
        self.fs = Failsafes(store.section(FsParams), store.section(ActParams), self.events)
        self.si = SensorInputs()
        self.nav = NavState()
        self.tg = ActuatorTargets()
        self.ctx = FailsafeInputs()
        self.ctx.at_surface = False
        self.ctx.max_depth_m = 1000.0
        self.fresh = {"pressure", "ahrs", "ctd", "actuator", "can", "link", "gps"}

    def step(self, t: float) -> int:
        si = self.si
        for name in self.fresh:
            setattr(si, _TIME_SLOT[name], t)
        si.m_b_kg = self.tg.m_b_kg if math.isnan(si.m_b_kg) else si.m_b_kg
        if math.isnan(si.r_mrx_m):
            si.r_mrx_m, si.gamma_rad = 0.0, 0.0
        si.gps_fix = 1.0
        self.nav.m_b_kg, self.nav.r_mrx_m, self.nav.gamma_rad = (
            si.m_b_kg,
            si.r_mrx_m,
            si.gamma_rad,
        )  # the estimator
        if math.isnan(si.batt_v):
            si.batt_v, si.batt_wh = 28.0, 1000.0
        return self.fs.update(t, si, self.nav, self.tg, self.ctx)

    def run(self, t0: float, t1: float, dt: float = 0.1) -> None:
        n = round((t1 - t0) / dt)
        for k in range(n + 1):
            self.step(t0 + k * dt)


def test_healthy_vehicle_raises_nothing() -> None:
    rig = Rig()
    rig.run(0.0, 100.0)
    assert rig.fs.latched == 0 and rig.fs.active == 0 and rig.fs.action is FailsafeAction.NONE


def test_leak_glitch_shorter_than_the_filter_does_nothing() -> None:
    rig = Rig()
    rig.run(0.0, 10.0)
    rig.si.leak = 1.0
    rig.run(10.0, 11.5)  # 1.5 s < FS_LEAK_S = 2 s
    assert rig.fs.active & Fault.LEAK and not rig.fs.latched
    rig.si.leak = 0.0
    rig.run(11.6, 30.0)
    assert rig.fs.latched == 0 and rig.fs.action is FailsafeAction.NONE


def test_held_leak_aborts_after_the_filter() -> None:
    rig = Rig()
    rig.si.leak = 1.0
    rig.run(0.0, 1.9)
    assert not rig.fs.latched
    rig.run(2.0, 2.1)
    assert rig.fs.latched == Fault.LEAK and rig.fs.action is FailsafeAction.ABORT
    rig.si.leak = 0.0
    rig.run(2.2, 5.0)
    assert rig.fs.latched == Fault.LEAK, "raised faults stay latched until cleared"
    rig.fs.clear(5.0, int(Fault.LEAK))
    assert rig.fs.latched == 0 and rig.fs.action is FailsafeAction.NONE
    ids = [e[1] for e in rig.events.since(0)]
    assert ids == [EventId.FAULT_RAISED, EventId.FAULT_CLEARED]


def test_depth_limit_needs_persistence_and_uses_the_tighter_limit() -> None:
    rig = Rig()
    rig.nav.depth_m = 1001.0  # mission limit 1000 m < FS_DEPTH_MAX_M 4000 m
    rig.run(0.0, 4.9)
    assert not rig.fs.latched
    rig.run(5.0, 5.1)
    assert rig.fs.latched & Fault.DEPTH_LIMIT and rig.fs.action is FailsafeAction.ABORT


@pytest.mark.parametrize(
    ("sensor", "fault", "action"),
    [
        ("pressure", Fault.PRESSURE_TIMEOUT, FailsafeAction.ABORT),
        ("ahrs", Fault.AHRS_TIMEOUT, FailsafeAction.SURFACE),
        ("can", Fault.CAN_SILENCE, FailsafeAction.ABORT),
        ("ctd", Fault.CTD_TIMEOUT, FailsafeAction.WARN),
    ],
)
def test_sensor_timeouts(sensor: str, fault: Fault, action: FailsafeAction) -> None:
    rig = Rig()
    rig.run(0.0, 10.0)
    rig.fresh.discard(sensor)
    rig.run(10.1, 12.0)  # shorter than every timeout
    assert not rig.fs.latched
    rig.run(12.1, 30.0)
    assert rig.fs.latched == fault
    assert rig.fs.action is action


def test_never_heard_sensor_times_out_from_start_up() -> None:
    rig = Rig()
    rig.fresh.discard("pressure")
    rig.run(0.0, 4.9)
    assert not rig.fs.latched
    rig.run(5.0, 5.5)
    assert rig.fs.latched & Fault.PRESSURE_TIMEOUT


def test_actuator_stall_commanded_motion_without_feedback() -> None:
    rig = Rig()
    rig.si.m_b_kg = 0.0
    rig.tg.m_b_kg = 1.0  # commanded +1 kg, feedback never moves
    rig.run(0.0, 29.0)
    assert not rig.fs.latched
    rig.run(29.1, 31.0)
    assert rig.fs.latched == Fault.ACTUATOR_BUOYANCY and rig.fs.action is FailsafeAction.ABORT


def test_a_ballast_target_held_back_by_the_law_still_stalls_a_stopped_engine() -> None:
    """The vertical law bounds its target's lead over a slow engine's feedback (a few grams): a jammed pump's
    target then sits "at the target" and the stall went unseen (scenarios/pump_jam.toml failed). While the
    law says it holds the target back (``mb_held``), a feedback that does not move is a stall."""
    rig = Rig()
    rig.si.m_b_kg = 0.0
    rig.tg.m_b_kg = 0.005  # held 5 g ahead: inside the at-target band (2 % of the 3 kg span)
    rig.run(0.0, 40.0)
    assert not rig.fs.latched  # without the law's word it is at its target
    rig.ctx.mb_held = True
    rig.run(40.1, 69.0)
    assert not rig.fs.latched
    rig.run(69.1, 71.0)
    assert rig.fs.latched == Fault.ACTUATOR_BUOYANCY and rig.fs.action is FailsafeAction.ABORT


def test_a_held_target_over_a_moving_engine_is_not_a_stall() -> None:
    rig = Rig()
    rig.ctx.mb_held = True  # a slow engine, bounded: it moves, just slower than the parameters say
    for k in range(900):
        rig.si.m_b_kg = k * 0.1 * 1.3e-3  # 1.3 g/s, a quarter of the simulated pump
        rig.tg.m_b_kg = rig.si.m_b_kg + 0.004
        rig.step(k * 0.1)
    assert not rig.fs.latched


def test_moving_actuator_is_not_stalled_and_flags_count() -> None:
    rig = Rig()
    rig.tg.r_mrx_m = 0.15
    for k in range(600):
        rig.si.r_mrx_m = min(0.15, k * 0.0005)  # follows at 5 mm/s
        rig.step(k * 0.1)
    assert not rig.fs.latched
    rig.si.actuator_faults = 4.0  # the rotator's own fault flag
    rig.run(60.0, 61.0)
    assert rig.fs.latched == Fault.ACTUATOR_ROTATOR and rig.fs.action is FailsafeAction.SURFACE


def test_abort_wins_over_surface_and_warn() -> None:
    rig = Rig()
    rig.fresh.discard("ctd")
    rig.si.batt_v = 10.0
    rig.run(0.0, 20.0)
    assert rig.fs.action is FailsafeAction.SURFACE
    rig.si.leak = 1.0
    rig.run(20.1, 23.0)
    assert rig.fs.latched & Fault.LEAK and rig.fs.action is FailsafeAction.ABORT


def test_surface_only_checks_count_from_the_arrival_at_the_surface() -> None:
    rig = Rig()
    rig.fresh -= {"gps", "link"}
    rig.run(0.0, 1000.0)  # submerged: no GPS expected
    assert not rig.fs.latched & Fault.GPS_TIMEOUT
    rig.ctx.at_surface = True
    rig.run(1000.1, 1250.0)
    assert not rig.fs.latched & Fault.GPS_TIMEOUT
    rig.run(1250.1, 1400.0)  # FS_GPS_TO_S = 300 s after surfacing
    assert rig.fs.latched & Fault.GPS_TIMEOUT and rig.fs.action is FailsafeAction.WARN


def test_attitude_excursion_only_in_glide_modes_and_mission_timeout() -> None:
    rig = Rig()
    rig.nav.phi = math.radians(70.0)
    rig.run(0.0, 20.0)
    assert not rig.fs.latched
    rig.ctx.glide_mode = True
    rig.run(20.1, 26.0)
    assert rig.fs.latched & Fault.ATTITUDE_EXCURSION
    rig2 = Rig()
    rig2.ctx.max_duration_s = 100.0
    rig2.ctx.mission_elapsed_s = 101.0
    rig2.run(0.0, 1.0)
    assert rig2.fs.latched & Fault.MISSION_TIMEOUT and rig2.fs.action is FailsafeAction.SURFACE


def test_every_fault_bit_has_one_row_and_actions_are_ordered() -> None:
    bits = [f for f, _ in FAILSAFES]
    assert len(set(bits)) == len(bits) == len([f for f in Fault if f])
    actions = [int(a) for _, a in FAILSAFES]
    assert actions == sorted(actions, reverse=True), "rows are in priority order"


def test_flight_software_aborts_on_a_held_leak_and_ignores_a_glitch() -> None:
    mission = load_mission(PAPER_MISSION)
    fw = standin_flight_software(mission)
    toy = ToyVehicle(fw)
    toy.run(600.0)
    assert fw.mode is DuvMode.GLIDE_DOWN
    toy.leak = 1.0
    toy.run(601.5)  # 1.5 s glitch
    toy.leak = 0.0
    toy.run(700.0)
    assert fw.mode is DuvMode.GLIDE_DOWN and not fw.targets.release_drop_weight
    toy.leak = 1.0
    toy.run(705.0)
    assert fw.mode is DuvMode.ABORT
    assert fw.targets.release_drop_weight
    mb = fw.targets.m_b_kg
    toy.run(710.0)
    assert fw.targets.m_b_kg < mb, "ABORT drives the ballast to full buoyancy"
    assert any(e[1] == EventId.DROP_WEIGHT for e in fw.events.since(0))


def test_flight_software_surfaces_on_an_ahrs_timeout() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION))
    toy = ToyVehicle(fw)
    toy.run(600.0)
    fw.inputs.t_ahrs_s = toy.t_s
    toy.sensors_alive = False
    for _ in range(40):  # keep pressure alive (ABORT otherwise), let the AHRS go silent
        fw.inputs.pressure_dbar = toy.depth_m / 1.0197
        fw.inputs.t_pressure_s = toy.t_s
        fw.inputs.t_can_rx_s = toy.t_s
        fw.inputs.t_actuator_s = toy.t_s
        fw.tick(toy.t_s)
        toy.step(0.5)
    assert fw.failsafes.latched & Fault.AHRS_TIMEOUT
    assert fw.mode is DuvMode.ARGO_ASCENT

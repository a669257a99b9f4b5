"""Armed and disarmed (firmware_py/core/flight.py, modes.py, can_node.py): the core boots DISARMED and nothing
moves or fires until it is armed.

GIVEN the flight software behind its CAN node with a capturing send, on simulated time:
- it boots disarmed; with its nodes silent an arm is DENIED with the silent nodes named, and ``auto`` stays
  disarmed with one ARM_REFUSED per distinct failure set (not per tick);
- with plausible nodes an arm is ACCEPTED; ``auto`` arms itself right after the boot's surface decision;
- disarmed over 10 simulated minutes with a leak injected (an ABORT-class fault) and, separately, silent
  nodes (CAN_SILENCE, PRESSURE_TIMEOUT): zero actuator frames with ENABLE = 1 and zero DROP_WEIGHT_CMD with
  RELEASE = 1, the faults reported as events; the same leak armed does release (the test can fail);
- disarm is refused mid-dive unless forced; force-disarm stops the actuators at once;
- MISSION_START and the armed-only modes are refused while disarmed;
- a mixed bench whose mass node speaks on the bus (MASS_STATUS through the CAN node) but whose buoyancy
  engine is silent is refused with the buoyancy engine named, and not the mass node (and the other way round).
"""

from __future__ import annotations

import math
from pathlib import Path

from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.events import EventId
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.modes import ARMED_MODES, ModeEvent, ModeMachine
from firmware_py.core.results import CommandResult
from firmware_py.events_text import event_text
from firmware_py.main_loop import resolve_arm_at_start
from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812
from protocol.can.tx import TxFrame
from protocol.enums import DuvMode, Fault

ROOT = Path(__file__).resolve().parents[1]
MISSION = load_mission(ROOT / "missions" / "argo_shallow.toml")
ENABLE_FRAMES = {CODECS[n].frame_id: n for n in ("BUOYANCY_CMD", "SHIFTER_CMD", "ROTATOR_CMD")}
DW_ID = CODECS["DROP_WEIGHT_CMD"].frame_id


class Capture:
    """The CAN node's send: counts actuator frames with ENABLE = 1 and DROP_WEIGHT_CMD with RELEASE = 1."""

    def __init__(self) -> None:
        self.enabled = 0
        self.disabled = 0
        self.released = 0

    def __call__(self, frame_id: int, data: bytearray) -> None:
        name = ENABLE_FRAMES.get(frame_id)
        if name is not None:
            _, v = CODECS[name].decode(bytes(data))
            if v["ENABLE"] >= 0.5:
                self.enabled += 1
            else:
                self.disabled += 1
        elif frame_id == DW_ID:
            _, v = CODECS["DROP_WEIGHT_CMD"].decode(bytes(data))
            if v["RELEASE"] >= 0.5:
                self.released += 1


def feed(fw: FlightSoftware, t_s: float, depth_m: float = 0.3, leak: float = 0.0) -> None:
    """Plausible readings of every node (a vertical vehicle near the surface), stamped ``t_s``."""
    si = fw.inputs
    si.pressure_dbar, si.t_pressure_s = depth_m / 0.9934, t_s
    si.q0, si.q1, si.q2, si.q3 = math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0
    si.p_rps = si.q_rps = si.r_rps = 0.0
    si.t_ahrs_s = t_s
    si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5, 15.0, si.pressure_dbar, t_s
    si.leak, si.t_leak_s = leak, t_s
    si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.0, 1.0, 3000.0, t_s
    tg = fw.targets
    si.m_b_kg, si.r_mrx_m, si.gamma_rad, si.t_actuator_s = tg.m_b_kg, tg.r_mrx_m, tg.gamma_rad, t_s
    si.t_buoyancy_s = si.t_mass_s = t_s
    si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.0, 110.0, 1.0, t_s
    si.t_can_rx_s = si.t_ground_link_s = t_s


class Rig:
    """Flight software + CAN node with a capturing send, ticked at 10 Hz on simulated time."""

    def __init__(self, arm_at_start: str = "operator", fed: bool = True) -> None:
        self.fw = build_flight_software(MISSION, arm_at_start=arm_at_start)
        self.cap = Capture()
        self.node = FirmwareCanNode(self.fw, self.cap)
        self.fed = fed
        self.leak = 0.0
        self.t_s = 0.0
        self.n = 0

    def run(self, seconds: float) -> None:
        end = self.n + round(seconds * 10)
        while self.n < end:
            self.n += 1
            self.t_s = self.n / 10.0
            if self.fed:
                feed(self.fw, self.t_s, leak=self.leak)
            self.node.run_tick(self.t_s)

    def events(self, eid: EventId) -> list[tuple[float, int, float, float]]:
        return [e for e in self.fw.events.since(0) if e[1] == eid]


def test_boots_disarmed_and_reports_it_in_telemetry() -> None:
    rig = Rig()
    assert not rig.fw.armed
    rig.run(3.0)
    assert rig.fw.mode is DuvMode.SURFACE and not rig.fw.armed and rig.fw.telemetry.armed is False
    assert rig.cap.enabled == 0 and rig.cap.disabled > 0  # commands go out, disabled


def test_silent_nodes_deny_the_arm_with_the_silent_nodes_named() -> None:
    rig = Rig(fed=False)
    rig.run(3.0)
    assert rig.fw.command_arm(rig.t_s) is CommandResult.DENIED
    failures = rig.fw.prearm_failures()
    for name in ("pressure sensor silent", "AHRS silent", "CTD silent", "buoyancy engine silent"):
        assert name in failures
    assert not rig.fw.armed
    (refused,) = rig.events(EventId.ARM_REFUSED)
    assert event_text(refused[1], refused[2], refused[3]).startswith(
        "arm refused: pressure sensor silent, AHRS"
    )


def test_nodes_present_the_arm_is_accepted() -> None:
    rig = Rig()
    rig.run(3.0)
    assert rig.fw.prearm_failures() == ()
    assert rig.fw.command_arm(rig.t_s) is CommandResult.ACCEPTED and rig.fw.armed
    assert len(rig.events(EventId.ARMED)) == 1
    rig.run(1.0)
    assert rig.cap.enabled > 0


def test_auto_arms_once_the_checks_pass_after_the_boot_decision() -> None:
    rig = Rig("auto", fed=False)
    rig.run(1.0)  # nodes still starting (shorter than any failsafe timeout): no boot decision, no arm
    assert not rig.fw.armed and rig.fw.mode is DuvMode.BOOT
    rig.fed = True
    rig.run(5.0)
    assert rig.fw.armed
    (armed,) = rig.events(EventId.ARMED)
    booted = [e for e in rig.events(EventId.MODE_CHANGED) if e[3] == DuvMode.SURFACE]
    assert armed[0] <= booted[0][0]  # armed at the surface decision, before SURFACE is entered
    assert rig.fw.mode is DuvMode.ARGO_DESCENT  # and the mission started unattended


def test_auto_never_arms_past_silent_nodes_and_says_why() -> None:
    rig = Rig("auto", fed=False)
    rig.run(20.0)
    rig.fed = True  # the nodes come up late: their silence latched faults that the operator must clear
    rig.run(20.0)
    assert not rig.fw.armed
    assert any(f.startswith("fault latched: ") and "CAN_SILENCE" in f for f in rig.fw.prearm_failures())
    assert rig.cap.enabled == 0 and rig.cap.released == 0


def test_auto_reports_each_distinct_failure_set_once() -> None:
    rig = Rig("auto")
    rig.fw.set_link_security(key_set=True, store_ok=False)  # a check that stays failed
    rig.run(30.0)
    assert not rig.fw.armed
    refused = rig.events(EventId.ARM_REFUSED)
    assert len(refused) == 1  # 30 s of ticks, one report
    rig.fw.set_link_security(key_set=True, store_ok=True)
    rig.run(1.0)
    assert rig.fw.armed


def _ten_minutes_disarmed(rig: Rig) -> None:
    rig.run(60.0)
    rig.leak = 1.0  # an ABORT-class fault while disarmed
    rig.run(540.0)


def test_disarmed_ten_minutes_with_a_leak_enables_nothing_and_releases_nothing() -> None:
    rig = Rig()
    _ten_minutes_disarmed(rig)
    assert rig.fw.failsafes.latched & Fault.LEAK  # detected and reported ...
    assert any(int(e[2]) == int(Fault.LEAK) for e in rig.events(EventId.FAULT_RAISED))
    assert rig.cap.enabled == 0 and rig.cap.released == 0  # ... but nothing moved, nothing fired
    assert rig.fw.mode is not DuvMode.ABORT and not rig.fw.targets.release_drop_weight
    assert rig.cap.disabled >= 3 * 5999


def test_disarmed_ten_minutes_with_silent_nodes_enables_nothing_and_releases_nothing() -> None:
    rig = Rig(fed=False)
    rig.run(600.0)
    latched = rig.fw.failsafes.latched
    assert latched & Fault.CAN_SILENCE and latched & Fault.PRESSURE_TIMEOUT
    assert rig.cap.enabled == 0 and rig.cap.released == 0
    assert rig.fw.mode is DuvMode.BOOT


def test_the_same_leak_armed_does_release() -> None:
    """The counter-case: the counting above would see a release and enable frames if the gate were missing."""
    rig = Rig()
    rig.run(3.0)
    assert rig.fw.command_arm(rig.t_s) is CommandResult.ACCEPTED
    rig.leak = 1.0
    rig.run(10.0)
    assert any(e[3] == DuvMode.ABORT for e in rig.events(EventId.MODE_CHANGED))
    assert rig.cap.released > 0 and rig.cap.enabled > 0


def test_disarm_is_refused_mid_dive_unless_forced() -> None:
    rig = Rig("auto")
    rig.run(30.0)
    assert rig.fw.armed and rig.fw.mode is DuvMode.ARGO_DESCENT
    assert rig.fw.command_disarm(rig.t_s) is CommandResult.DENIED and rig.fw.armed
    assert rig.fw.command_disarm(rig.t_s, force=True) is CommandResult.ACCEPTED and not rig.fw.armed
    enabled = rig.cap.enabled
    rig.run(5.0)
    assert rig.cap.enabled == enabled  # force-disarm: the actuators stop at once
    # not armed again by "auto": a disarm cancels it
    assert not rig.fw.armed and len(rig.events(EventId.ARMED)) == 1
    (dis,) = rig.events(EventId.DISARMED)
    assert event_text(dis[1], dis[2], dis[3]) == "disarmed (forced) in ARGO_DESCENT"


def test_disarm_at_the_surface_before_the_mission_is_accepted() -> None:
    rig = Rig()
    rig.fw.auto_start = False
    rig.run(3.0)
    assert rig.fw.command_arm(rig.t_s) is CommandResult.ACCEPTED
    assert rig.fw.command_disarm(rig.t_s) is CommandResult.ACCEPTED and not rig.fw.armed


def test_mission_start_and_armed_modes_are_refused_while_disarmed() -> None:
    rig = Rig()
    rig.fw.auto_start = False
    rig.run(3.0)
    assert rig.fw.command_start_mission(rig.t_s) is CommandResult.DENIED
    assert rig.fw.command_abort(rig.t_s) is CommandResult.DENIED
    assert rig.fw.mode is DuvMode.SURFACE and not rig.fw.sequencer.started
    rig.fw.command_arm(rig.t_s)
    assert rig.fw.command_start_mission(rig.t_s) is CommandResult.ACCEPTED


def test_the_mode_table_gate_covers_every_actuating_mode() -> None:
    from firmware_py.core.events import EventRing

    m = ModeMachine(EventRing(8))
    assert m.ctx.armed  # the table alone reads as before
    m.ctx.armed = False
    m.ctx.at_surface = True
    m.ctx.sensors_ok = True
    assert m.dispatch(0.0, ModeEvent.ABORT) is CommandResult.DENIED
    assert m.dispatch(0.0, ModeEvent.BOOT_DONE, DuvMode.ARGO_ASCENT) is CommandResult.DENIED
    assert m.dispatch(0.0, ModeEvent.BOOT_DONE, DuvMode.SURFACE) is CommandResult.ACCEPTED
    assert DuvMode.ABORT in ARMED_MODES and DuvMode.SURFACE not in ARMED_MODES


def test_the_executables_default_is_operator_unless_the_mission_says() -> None:
    assert resolve_arm_at_start("mission", None) == "operator"
    assert resolve_arm_at_start("mission", "auto") == "auto"
    assert resolve_arm_at_start("auto", "operator") == "auto"
    assert build_flight_software(MISSION).arm_at_start == "auto"  # the harness's default


def _status_frames(rig: Rig, names: tuple[str, ...], seconds: float) -> None:
    """``seconds`` at 10 Hz, the other nodes fed, ``names`` (actuator status frames) sent on the bus."""
    frames: list[tuple[int, bytes]] = []
    tx = [TxFrame(n, lambda i, d: frames.append((i, bytes(d)))) for n in names]
    for t in tx:
        if t.codec.name == "MASS_STATUS":
            t.values[F.MASS_STATUS.GAMMA] = 0.0
    end = rig.n + round(seconds * 10)
    while rig.n < end:
        rig.n += 1
        rig.t_s = rig.n / 10.0
        feed(rig.fw, rig.t_s)
        si = rig.fw.inputs
        si.t_actuator_s = si.t_buoyancy_s = si.t_mass_s = math.nan  # only the CAN node may stamp them
        rig.node.on_time(rig.t_s)  # nothing fresh: keeps them NaN until the frames below arrive
        for t in tx:
            t.emit()
        for frame_id, data in frames:
            rig.node.handle(frame_id, data)
        frames.clear()
        rig.node.run_tick(rig.t_s)


def test_a_silent_actuator_node_is_named_on_a_mixed_bench() -> None:
    rig = Rig()
    _status_frames(rig, ("MASS_STATUS",), 3.0)  # the mass node speaks; the buoyancy engine does not
    assert rig.fw.command_arm(rig.t_s) is CommandResult.DENIED
    failures = rig.fw.prearm_failures()
    assert "buoyancy engine silent" in failures and "mass shifter and rotator silent" not in failures
    rig = Rig()
    _status_frames(rig, ("BUOYANCY_STATUS",), 3.0)
    assert rig.fw.command_arm(rig.t_s) is CommandResult.DENIED
    failures = rig.fw.prearm_failures()
    assert "mass shifter and rotator silent" in failures and "buoyancy engine silent" not in failures
    rig = Rig()
    _status_frames(rig, ("BUOYANCY_STATUS", "MASS_STATUS"), 3.0)
    assert rig.fw.prearm_failures() == ()
    assert rig.fw.command_arm(rig.t_s) is CommandResult.ACCEPTED

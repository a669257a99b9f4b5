"""Arming over MAVLink: MAV_CMD_COMPONENT_ARM_DISARM, the PreArm STATUSTEXTs, HEARTBEAT's SAFETY_ARMED flag.

GIVEN the paper mission's flight software waiting for the operator (``arm_at_start="operator"``) behind the
MAVLink endpoint, on simulated time, with a pymavlink ground station (its real codec) on a memory link:
WHEN a check fails (the CTD is silent) an arm is COMMAND_ACK DENIED after one CRITICAL STATUSTEXT
"PreArm: <reason>" per failed check (PX4's wording), exactly the core's ``prearm_failures()``; WHEN every
check passes it is ACCEPTED and every later HEARTBEAT carries MAV_MODE_FLAG_SAFETY_ARMED; force arm (param2
21196) arms despite failures; disarm clears the flag; a disarm mid-dive is refused unless forced; SET_MODE and
MISSION_START are refused while disarmed; a force code other than the spec's (ArduPilot's 2989, which
MAVProxy's ``arm throttle force`` sends) is refused and arms nothing.
"""

from __future__ import annotations

from typing import Any

import pytest

from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MISSION, MOD, Bench, feed_sensors

ARM = int(MOD.MAV_CMD_COMPONENT_ARM_DISARM)
ARMED_FLAG = int(MOD.MAV_MODE_FLAG_SAFETY_ARMED)
FORCE = 21196.0


def _operator_fw() -> FlightSoftware:
    return build_flight_software(load_mission(MISSION), auto_start=False, arm_at_start="operator")


class _ArmBench(Bench):
    """:class:`Bench` with an operator-armed vehicle; ``ctd`` feeds the CTD too (else "CTD silent")."""

    def __init__(self) -> None:
        super().__init__()
        from firmware_py.mavlink.endpoint import MavlinkEndpoint
        from tests.helpers.mavlink_bench import T0_UNIX_S, Ground

        self.fw = _operator_fw()
        vehicle_link, ground_link = memory_link_pair()
        self.vehicle_link, self.ground_link = vehicle_link, ground_link
        self.endpoint = MavlinkEndpoint(
            self.fw, vehicle_link, clock_unix_s=lambda: T0_UNIX_S + self.clock_s[0]
        )
        self.ground = Ground(ground_link, None, self.clock_s)
        self.ctd = True

    def step(self, dt_s: float = 0.1) -> list[Any]:
        t = self._k * dt_s
        self.t_s = t
        self.clock_s[0] = t
        feed_sensors(self.fw, t, self.depth_m)
        if self.ctd:
            si = self.fw.inputs
            si.ctd_pres_dbar, si.ctd_temp_c, si.ctd_cond_s_m, si.t_ctd_s = si.pressure_dbar, 25.0, 5.0, t
        self.fw.tick(t)
        self.endpoint.service(t)
        self._k += 1
        return self.ground.poll()


def _acks(msgs: list[Any]) -> list[int]:
    return [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK" and int(m.command) == ARM]


def _heartbeat_armed(msgs: list[Any]) -> list[bool]:
    return [bool(int(m.base_mode) & ARMED_FLAG) for m in msgs if m.get_type() == "HEARTBEAT"]


def _booted(ctd: bool = True) -> _ArmBench:
    b = _ArmBench()
    b.ctd = ctd
    b.run(5.0)  # boot: the surface vote, then SURFACE, disarmed (operator)
    assert b.fw.mode is DuvMode.SURFACE and not b.fw.armed
    return b


def test_a_refused_arm_is_denied_with_one_prearm_statustext_per_failed_check_before_the_ack() -> None:
    b = _booted(ctd=False)
    b.run(3.0)
    failures = b.fw.prearm_failures()
    assert "CTD silent" in failures
    b.ground.command(ARM, 1.0, 0.0)
    msgs = b.step()
    kinds = [
        "PREARM" if m.get_type() == "STATUSTEXT" and str(m.text).startswith("PreArm: ") else m.get_type()
        for m in msgs
        if m.get_type() in ("COMMAND_ACK", "STATUSTEXT")
    ]
    prearm = [m for m in msgs if m.get_type() == "STATUSTEXT" and str(m.text).startswith("PreArm: ")]
    assert [str(m.text) for m in prearm] == [f"PreArm: {f}" for f in failures]  # one per check, in order
    assert all(int(m.severity) == int(MOD.MAV_SEVERITY_CRITICAL) for m in prearm)
    # the reasons arrive before the ACK (the core's ARM_REFUSED event text may follow it)
    assert kinds.index("COMMAND_ACK") > max(i for i, k in enumerate(kinds) if k == "PREARM")
    assert _acks(msgs) == [int(MOD.MAV_RESULT_DENIED)]
    assert not b.fw.armed
    assert not any(_heartbeat_armed(b.run(2.0)))


def test_arm_then_disarm_accepted_and_the_heartbeat_flag_follows() -> None:
    b = _booted()
    assert b.fw.prearm_failures() == ()
    assert not any(_heartbeat_armed(b.run(2.0)))
    b.ground.command(ARM, 1.0, 0.0)
    msgs = b.step()
    assert _acks(msgs) == [int(MOD.MAV_RESULT_ACCEPTED)] and b.fw.armed
    after = _heartbeat_armed(b.run(3.0))
    assert after and all(after)
    b.ground.command(ARM, 0.0, 0.0)
    assert _acks(b.step()) == [int(MOD.MAV_RESULT_ACCEPTED)] and not b.fw.armed
    after = _heartbeat_armed(b.run(3.0))
    assert after and not any(after)


def test_force_arm_arms_despite_failed_checks() -> None:
    b = _booted(ctd=False)
    b.ground.command(ARM, 1.0, FORCE)
    msgs = b.step()
    assert _acks(msgs) == [int(MOD.MAV_RESULT_ACCEPTED)] and b.fw.armed
    assert not [m for m in msgs if m.get_type() == "STATUSTEXT" and str(m.text).startswith("PreArm")]
    assert all(_heartbeat_armed(b.run(2.0)))


def test_a_force_code_other_than_the_specs_is_refused_and_arms_nothing() -> None:
    b = _booted(ctd=False)
    for p2 in (2989.0, 1.0, 21197.0, float("nan")):  # ArduPilot's force-arm code, junk, out of range, NaN
        b.ground.command(ARM, 1.0, p2)
        msgs = b.step()
        assert _acks(msgs) == [int(MOD.MAV_RESULT_DENIED)], p2
        assert not b.fw.armed
    b.ground.command(ARM, 2.0, 0.0)  # param1 is 0 or 1
    assert _acks(b.step()) == [int(MOD.MAV_RESULT_DENIED)] and not b.fw.armed


def test_mission_start_and_set_mode_are_refused_while_disarmed() -> None:
    b = _booted()
    b.ground.command(int(MOD.MAV_CMD_MISSION_START), 0.0, 0.0)
    msgs = b.step()
    acks = [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]
    assert acks == [int(MOD.MAV_RESULT_DENIED)] and b.fw.mode is DuvMode.SURFACE
    custom = float(MOD.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    b.ground.command(int(MOD.MAV_CMD_DO_SET_MODE), custom, float(DuvMode.ARGO_DESCENT))
    msgs = b.step()
    assert [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK"] == [int(MOD.MAV_RESULT_DENIED)]
    assert b.fw.mode is DuvMode.SURFACE
    # armed, the same mission start is accepted: the refusal was the arming, not the command
    b.ground.command(ARM, 1.0, 0.0)
    b.step()
    b.ground.command(int(MOD.MAV_CMD_MISSION_START), 0.0, 0.0)
    msgs = b.step()
    assert [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK"] == [int(MOD.MAV_RESULT_ACCEPTED)]


def test_disarm_mid_dive_is_refused_unless_forced() -> None:
    b = _booted()
    b.ground.command(ARM, 1.0, 0.0)
    b.step()
    b.ground.command(int(MOD.MAV_CMD_MISSION_START), 0.0, 0.0)
    b.step()
    b.run(2.0)
    assert b.fw.mode is not DuvMode.SURFACE and b.fw.armed  # diving
    b.ground.command(ARM, 0.0, 0.0)
    msgs = b.step()
    assert _acks(msgs) == [int(MOD.MAV_RESULT_DENIED)] and b.fw.armed
    assert any(str(m.text).startswith("disarm in ") for m in msgs if m.get_type() == "STATUSTEXT")
    b.ground.command(ARM, 0.0, FORCE)
    assert _acks(b.step()) == [int(MOD.MAV_RESULT_ACCEPTED)] and not b.fw.armed
    assert not any(_heartbeat_armed(b.run(2.0)))


def test_duv_gcs_cmd_arm_prints_the_prearm_reasons_exits_1_and_force_arms(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from tests.test_gcs_commands import Rig, _args
    from tools.cli import gcs_cmd

    rig = Rig(armed=False)  # the paper mission on plausible sensors but a silent CTD: "CTD silent"
    assert gcs_cmd.run_cmd(_args(command_name="arm", force=False), rig.client) == 1
    out = capsys.readouterr().out
    assert "arm: COMMAND_ACK DENIED" in out and "  vehicle: PreArm: CTD silent" in out
    assert not rig.fw.armed and " DISARMED " in rig.station.status_line()
    assert gcs_cmd.run_cmd(_args(command_name="arm", force=True), rig.client) == 0
    assert "arm (forced): COMMAND_ACK ACCEPTED" in capsys.readouterr().out
    for _ in range(20):  # the next HEARTBEATs
        rig.step()
    rig.station.poll()
    assert rig.fw.armed and " ARMED " in rig.station.status_line()
    assert gcs_cmd.run_cmd(_args(command_name="disarm", force=False), rig.client) == 0
    for _ in range(20):
        rig.step()
    rig.station.poll()
    assert not rig.fw.armed and " DISARMED " in rig.station.status_line()

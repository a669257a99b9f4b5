"""Standard modes, AUTOPILOT_VERSION, legacy SET_MODE, HEARTBEAT fields and mission ends, read by pymavlink.

GIVEN the paper mission's flight software behind the endpoint on a memory link, in simulated time, and a
ground side that decodes with pymavlink's own ``development`` dialect (a codec nobody here wrote), WHEN it
requests AVAILABLE_MODES (all, and one index), CURRENT_MODE, AUTOPILOT_VERSION (by REQUEST_MESSAGE and by
MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES) and sends the legacy SET_MODE message, THEN the answers carry our mode
names and numbers, properties derived from the mode table, truthful capability bits, and SET_MODE acts as
DO_SET_MODE does; pymavlink's ``mavutil`` names no custom mode through another autopilot's table; and the
SYS_STATUS GEOFENCE health bit is set (no fence: no breach for MAVProxy's fence module to announce).
"""

from __future__ import annotations

from typing import Any

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import development as dev

from firmware_py.mavlink.standard_modes import (
    CURRENT_MODE_PERIOD_S,
    N_MODES,
    PROTOCOL_CAPABILITIES,
    capability_bits,
)
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import Bench

REQUEST_MESSAGE = int(dev.MAV_CMD_REQUEST_MESSAGE)
NOT_SELECTABLE = int(dev.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE)
ADVANCED = int(dev.MAV_MODE_PROPERTY_ADVANCED)


class DevGround:
    """Decodes what the vehicle sent with pymavlink's bundled development dialect."""

    def __init__(self) -> None:
        self.mav = dev.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True

    def decode(self, bench: Bench, msgs: list[Any]) -> list[Any]:
        out: list[Any] = []
        for m in msgs:
            for d in self.mav.parse_buffer(bytes(m.get_msgbuf())) or []:
                if d.get_type() != "BAD_DATA":
                    out.append(d)
        return out


def _of(kind: str, msgs: list[Any]) -> list[Any]:
    return [m for m in msgs if m.get_type() == kind]


@pytest.fixture
def bench() -> Bench:
    b = Bench()
    b.boot_to_surface()
    return b


def test_available_modes_all_carry_our_names_numbers_and_properties(bench: Bench) -> None:
    bench.ground.command(REQUEST_MESSAGE, float(dev.MAVLINK_MSG_ID_AVAILABLE_MODES), 0.0)
    got = DevGround().decode(bench, bench.step())
    acks = _of("COMMAND_ACK", got)
    assert [(a.command, a.result) for a in acks] == [(REQUEST_MESSAGE, dev.MAV_RESULT_ACCEPTED)]
    modes = _of("AVAILABLE_MODES", got)
    assert [m.mode_index for m in modes] == list(range(1, N_MODES + 1))
    assert len(DuvMode) == N_MODES
    for m in modes:
        mode = DuvMode(m.custom_mode)
        assert m.mode_name == mode.name and m.number_modes == N_MODES
        assert m.mode_index == int(mode) + 1
        assert m.standard_mode == dev.MAV_STANDARD_MODE_NON_STANDARD
    props = {DuvMode(m.custom_mode): m.properties for m in modes}
    # what an operator request can enter (the mode table's SET_MODE rows, and ABORT) is selectable
    for mode in (DuvMode.SURFACE, DuvMode.SAFE, DuvMode.ARGO_ASCENT, DuvMode.ABORT):
        assert not props[mode] & NOT_SELECTABLE, mode
    for mode in (DuvMode.BOOT, DuvMode.ARGO_DESCENT, DuvMode.ARGO_PARK, DuvMode.GLIDE_DOWN, DuvMode.TO_GLIDE):
        assert props[mode] & NOT_SELECTABLE, mode
    assert props[DuvMode.ABORT] & ADVANCED and not props[DuvMode.SURFACE] & ADVANCED


def test_available_modes_one_index_and_out_of_range_denied(bench: Bench) -> None:
    g = DevGround()
    bench.ground.command(REQUEST_MESSAGE, float(dev.MAVLINK_MSG_ID_AVAILABLE_MODES), 3.0)
    got = g.decode(bench, bench.step())
    modes = _of("AVAILABLE_MODES", got)
    assert [(m.mode_index, m.mode_name) for m in modes] == [(3, "ARGO_DESCENT")]
    for bad in (float(N_MODES + 1), 1.5, float("nan")):
        bench.ground.command(REQUEST_MESSAGE, float(dev.MAVLINK_MSG_ID_AVAILABLE_MODES), bad)
        got = g.decode(bench, bench.step())
        assert [a.result for a in _of("COMMAND_ACK", got)] == [dev.MAV_RESULT_DENIED]
        assert not _of("AVAILABLE_MODES", got)


def test_current_mode_on_change_and_at_half_a_hertz(bench: Bench) -> None:
    g = DevGround()
    got = g.decode(bench, bench.run(20.0))
    cur = _of("CURRENT_MODE", got)
    assert all(c.custom_mode == int(DuvMode.SURFACE) for c in cur)
    expected = 20.0 / CURRENT_MODE_PERIOD_S
    assert expected - 1 <= len(cur) <= expected + 1
    bench.ground.command(int(dev.MAV_CMD_DO_SET_MODE), 1.0, float(DuvMode.SAFE))
    got = g.decode(bench, bench.step())
    cur = _of("CURRENT_MODE", got)  # at once, not at the next period
    assert [(c.custom_mode, c.intended_custom_mode) for c in cur] == [(int(DuvMode.SAFE), int(DuvMode.SAFE))]
    bench.ground.command(REQUEST_MESSAGE, float(dev.MAVLINK_MSG_ID_AVAILABLE_MODES_MONITOR))
    mon = _of("AVAILABLE_MODES_MONITOR", g.decode(bench, bench.step()))
    assert [m.seq for m in mon] == [0]  # the set never changes in this firmware


@pytest.mark.parametrize("how", ["capabilities", "request_message"])
def test_autopilot_version_answers_with_truthful_capabilities(bench: Bench, how: str) -> None:
    if how == "capabilities":
        cmd = int(dev.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES)
        bench.ground.command(cmd, 1.0)
    else:
        cmd = REQUEST_MESSAGE
        bench.ground.command(cmd, float(dev.MAVLINK_MSG_ID_AUTOPILOT_VERSION))
    got = DevGround().decode(bench, bench.step())
    assert [(a.command, a.result) for a in _of("COMMAND_ACK", got)] == [(cmd, dev.MAV_RESULT_ACCEPTED)]
    (av,) = _of("AUTOPILOT_VERSION", got)
    assert av.capabilities == capability_bits()
    assert av.capabilities & dev.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert av.capabilities & dev.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    # nothing the vehicle lacks: no FTP, no attitude/position targets; MISSION_INT only with its table row
    for absent in ("FTP", "SET_ATTITUDE_TARGET", "SET_POSITION_TARGET_GLOBAL_INT", "TERRAIN"):
        assert not av.capabilities & getattr(dev, f"MAV_PROTOCOL_CAPABILITY_{absent}")
    mission_int = int(dev.MAV_PROTOCOL_CAPABILITY_MISSION_INT)
    assert bool(av.capabilities & mission_int) == any(b == mission_int for b, _ in PROTOCOL_CAPABILITIES)
    if av.capabilities & mission_int:  # claimed: a ground station's MISSION_REQUEST_LIST gets its count
        bench.ground.send(bench.ground.mav.mission_request_list_encode(1, 1, 0))
        assert _of("MISSION_COUNT", DevGround().decode(bench, bench.step()))


def test_capabilities_request_with_a_bad_param_is_denied(bench: Bench) -> None:
    bench.ground.command(int(dev.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES), 0.0)
    got = DevGround().decode(bench, bench.step())
    assert [a.result for a in _of("COMMAND_ACK", got)] == [dev.MAV_RESULT_DENIED]
    assert not _of("AUTOPILOT_VERSION", got)


def test_legacy_set_mode_message_acts_like_do_set_mode(bench: Bench) -> None:
    g = bench.ground
    custom = int(dev.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    g.send(g.mav.set_mode_encode(1, custom, int(DuvMode.GLIDE_DOWN)))  # not allowed from SURFACE
    got = bench.step()
    assert [(a.command, a.result) for a in g.of("COMMAND_ACK", got)] == [(11, dev.MAV_RESULT_DENIED)]
    assert any("GLIDE_DOWN" in t.text for t in g.of("STATUSTEXT", got))
    assert bench.mode() is DuvMode.SURFACE
    g.send(g.mav.set_mode_encode(7, custom, int(DuvMode.SAFE)))  # another vehicle's: ignored
    assert not g.of("COMMAND_ACK", bench.step()) and bench.mode() is DuvMode.SURFACE
    g.send(g.mav.set_mode_encode(1, 0, int(DuvMode.SAFE)))  # no custom-mode flag: refused, as DO_SET_MODE
    assert [a.result for a in g.of("COMMAND_ACK", bench.step())] == [dev.MAV_RESULT_DENIED]
    g.send(g.mav.set_mode_encode(1, custom, 99))  # out of the DuvMode range: the validator refuses it
    assert [a.result for a in g.of("COMMAND_ACK", bench.step())] == [dev.MAV_RESULT_DENIED]
    assert bench.mode() is DuvMode.SURFACE
    g.send(g.mav.set_mode_encode(1, custom, int(DuvMode.SAFE)))
    got = bench.step()
    assert [(a.command, a.result) for a in g.of("COMMAND_ACK", got)] == [(11, dev.MAV_RESULT_ACCEPTED)]
    assert bench.mode() is DuvMode.SAFE


def test_no_tool_names_our_modes_through_another_autopilots_table(bench: Bench) -> None:
    got = DevGround().decode(bench, bench.run(2.0))
    hb = _of("HEARTBEAT", got)[-1]
    assert hb.autopilot == dev.MAV_AUTOPILOT_GENERIC
    assert mavutil.mode_mapping_bynumber(hb.type) is None  # ArduSub's for SUBMARINE: "ACRO" for SURFACE
    assert mavutil.mode_string_v10(hb) == f"Mode({int(DuvMode.SURFACE)})"
    sys_status = _of("SYS_STATUS", got)[-1]
    fence = int(dev.MAV_SYS_STATUS_GEOFENCE)
    assert not sys_status.onboard_control_sensors_present & fence
    assert sys_status.onboard_control_sensors_health & fence  # MAVProxy: clear = "fence breach"


def test_operator_ascent_ends_in_surface_and_a_failsafe_in_safe() -> None:
    from firmware_py.core.modes import ModeEvent

    for how, end in (("operator", DuvMode.SURFACE), ("failsafe", DuvMode.SAFE)):
        b = Bench()
        b.boot_to_surface()
        assert b.fw.command_start_mission(b.t_s).name == "ACCEPTED"
        b.depth_m = 20.0
        b.run(5.0)
        assert b.mode() is DuvMode.ARGO_DESCENT
        if how == "operator":
            b.ground.send(b.ground.mav.set_mode_encode(1, 1, int(DuvMode.ARGO_ASCENT)))
        else:
            b.fw.modes.dispatch(b.t_s, ModeEvent.FAULT)
        b.run(2.0)
        assert b.mode() is DuvMode.ARGO_ASCENT
        b.depth_m = 0.3
        got = DevGround().decode(b, b.run(30.0))
        assert b.mode() is end, how
        assert b.fw.sequencer.done
        assert _of("CURRENT_MODE", got)[-1].custom_mode == int(end)
        b.run(30.0)
        assert b.mode() is end  # a deliberate final state: nothing moves it on its own

"""Command answers first on the ``surface`` link: a command sent at a surfacing is answered within seconds.

Before: the surface link model (tools/gcs/linkmodel.py) queued the vehicle's COMMAND_ACK, AUTOPILOT_VERSION,
PARAM_VALUE and the log list's LOG_ENTRY / DUV_LOG_SUMMARY as science, first in, first out, behind the dive's
CTD samples, which a surfacing does not drain (the paper mission ends with 195 kB queued). A ground station
waits seconds for a COMMAND_ACK (``duv gcs cmd``: 3 s, three sends) and then calls the command failed: every
command sent at a surfacing "failed", and was answered a surfacing later, or never. A REQUEST_MESSAGE's ACK
also came after the message it asked for (AVAILABLE_MODES was already first out). Now they are control
(``REPLY_MSG_IDS``): first out, in the order sent; acks and parameter values are never merged with a copy
still waiting (``PER_REQUEST_MSG_IDS``: two commands, two acks), AUTOPILOT_VERSION and the log list are.

GIVEN the paper mission's flight software (force-armed, started) behind the vehicle's MAVLink endpoint and a
ground station on pymavlink's own ``all`` dialect (MAVProxy's default) over the surface link model at
300 B/s, in simulated time, WHEN the vehicle surfaces from a 30-minute dive with 0.5 Hz CTD samples queued
and the ground sends a command on the first HEARTBEAT it hears, THEN the answer arrives within 2 s of the
send, and the CTD backlog still arrives whole and in order behind it (and is not drained in the window).
The last test is a property of the queue itself (Hypothesis): any mix of replies and science queued while
submerged comes out replies first, in order, per-request ones all kept, then the science in order.
"""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import all as mav_all

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.standard_modes import N_MODES
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tests.helpers.onboard_log import onboard_log_bytes
from tools.gcs.linkmodel import SurfaceLink, SurfaceLinkConfig, frame_msg_id, frame_payload, surface_link_pair

DT_S = 0.1
DIVE_S = 1800.0
#: a ground station's patience: ``duv gcs cmd``'s --timeout is 3 s, QGroundControl's about as long
ANSWER_S = 2.0
DUV_CTD_SAMPLE = pm.MSG_ID_DUV_CTD_SAMPLE
MAV_CMD_DO_SET_MODE = int(mav_all.MAV_CMD_DO_SET_MODE)
MAV_CMD_REQUEST_MESSAGE = int(mav_all.MAV_CMD_REQUEST_MESSAGE)
ACCEPTED = int(mav_all.MAV_RESULT_ACCEPTED)
CUSTOM = float(mav_all.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)  # DO_SET_MODE p1: p2 is our DuvMode


class _Rig:
    """The vehicle (armed, the paper mission started) and an ``all``-dialect ground over a surface link."""

    def __init__(self, log: bytes | None = None) -> None:
        self.fw = paper_flight_software()
        self.t = 0.0
        self.k = 0
        self.depth_m = 0.3
        veh, self.gnd = memory_link_pair(1 << 16)
        self.down, self.upl = surface_link_pair(
            veh, self.gnd, lambda: self.depth_m < 1.0, lambda: self.t, SurfaceLinkConfig(bytes_per_s=300.0)
        )
        self.endpoint = MavlinkEndpoint(
            self.fw, self.down, log_source=(lambda: log) if log is not None else None
        )
        self.mav = mav_all.MAVLink(None, srcSystem=255, srcComponent=190)
        #: (arrival time, message) of everything the ground decoded after the surfacing
        self.got: list[tuple[float, Any]] = []
        self.ctd_seq: list[int] = []
        self.t_up = -1.0

    def step(self) -> None:
        self.k += 1
        self.t = round(self.k * DT_S, 9)
        feed_sensors(self.fw, self.t, self.depth_m)
        si = self.fw.inputs
        if self.k % 20 == 0:  # the CTD at 0.5 Hz: one DUV_CTD_SAMPLE each, queued while submerged
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5, 15.0, si.pressure_dbar, self.t
        self.fw.tick(self.t)
        self.endpoint.service(self.t)
        self.down.pump()
        self.upl.pump()
        while (data := self.gnd.recv()) is not None:
            if frame_msg_id(data) == DUV_CTD_SAMPLE:  # not in `all` (MAVProxy's module registers it)
                self.ctd_seq.append(int.from_bytes(frame_payload(data)[4:8], "little"))
            if self.t_up >= 0.0:
                self.got.extend((self.t, m) for m in self.mav.parse_buffer(data) or [])

    def run_until(self, t_end: float) -> None:
        while self.t < t_end - 1e-9:
            self.step()

    def dive_and_surface(self) -> None:
        """Boot and start at the surface, dive DIVE_S (CTD queued), ascend; until a HEARTBEAT says SURFACE."""
        self.run_until(2.0)
        self.fw.command_arm(self.t, force=True)
        self.fw.command_start_mission(self.t)
        self.run_until(10.0)  # the boot's messages go while still up
        self.depth_m = 100.0
        self.run_until(10.0 + DIVE_S)
        self.fw.command_set_mode(self.t, DuvMode.ARGO_ASCENT)
        self.depth_m = 0.3
        self.t_up = self.t
        while not any(int(m.custom_mode) == DuvMode.SURFACE for _, m in self.of("HEARTBEAT")):
            self.step()  # the operator sees the vehicle at the surface (~5 s after the ascent)

    def send(self, msg: Any) -> float:
        self.upl.send(msg.pack(self.mav))
        return self.t

    def command(self, cmd: int, *params: float) -> float:
        p = list(params) + [0.0] * (7 - len(params))
        return self.send(self.mav.command_long_encode(1, 1, cmd, 0, *p))

    def of(self, kind: str, since: float = -1.0) -> list[tuple[float, Any]]:
        return [(t, m) for t, m in self.got if m.get_type() == kind and t > since]

    def first(self, kind: str, since: float, t_max: float) -> tuple[float, Any]:
        """The first ``kind`` after ``since``, stepping up to ``t_max``; fails when none came."""
        while not self.of(kind, since) and self.t < t_max:
            self.step()
        hits = self.of(kind, since)
        assert hits, f"no {kind} within {t_max - since:.0f} s of the request"
        return hits[0]

    def assert_backlog_behind(self) -> None:
        """The science behind: in order, nothing lost, the rest still waiting (else it shows nothing)."""
        queued = self.endpoint.telemetry.ctd_seq
        assert queued >= DIVE_S / 2.0 - 1
        assert self.down.pending_of(DUV_CTD_SAMPLE) > 0, "the backlog drained: the test shows nothing"
        assert self.ctd_seq == list(range(1, len(self.ctd_seq) + 1)) and self.ctd_seq
        assert len(self.ctd_seq) + self.down.pending_of(DUV_CTD_SAMPLE) == queued
        assert self.down.counters.dropped == 0


def test_a_mode_command_at_the_surfacing_is_acked_within_seconds() -> None:
    rig = _Rig()
    rig.dive_and_surface()
    # the operator stops the mission on hearing the vehicle: DO_SET_MODE, custom mode SAFE (accepted)
    t_sent = rig.command(MAV_CMD_DO_SET_MODE, CUSTOM, float(DuvMode.SAFE))
    t_ack, ack = rig.first("COMMAND_ACK", t_sent, t_sent + 120.0)
    assert t_ack - t_sent <= ANSWER_S, t_ack - t_sent  # before: behind ~40 kB of CTD, not within 120 s
    assert int(ack.command) == MAV_CMD_DO_SET_MODE and int(ack.result) == ACCEPTED
    assert (int(ack.target_system), int(ack.target_component)) == (255, 190)
    assert rig.fw.mode is DuvMode.SAFE
    # a refused one too (SAFE -> GLIDE_DOWN): its ACK and the WARNING saying why, both within seconds
    t_sent = rig.command(MAV_CMD_DO_SET_MODE, CUSTOM, float(DuvMode.GLIDE_DOWN))
    t_ack, ack = rig.first("COMMAND_ACK", t_sent, t_sent + 120.0)
    assert t_ack - t_sent <= ANSWER_S and int(ack.result) != ACCEPTED
    rig.run_until(t_ack + ANSWER_S)
    assert any("GLIDE_DOWN" in str(m.text) for t, m in rig.of("STATUSTEXT", t_sent) if t <= t_ack + ANSWER_S)
    rig.run_until(rig.t_up + 120.0)  # current_crossing's surface leg
    rig.assert_backlog_behind()


def test_a_request_messages_ack_comes_first_then_the_message_within_seconds() -> None:
    rig = _Rig()
    rig.dive_and_surface()
    av = int(mav_all.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    t_sent = rig.command(MAV_CMD_REQUEST_MESSAGE, float(av))
    t_ver, ver = rig.first("AUTOPILOT_VERSION", t_sent, t_sent + 120.0)
    assert t_ver - t_sent <= ANSWER_S, t_ver - t_sent
    assert int(ver.capabilities) & int(mav_all.MAV_PROTOCOL_CAPABILITY_MAVLINK2)
    acks = rig.of("COMMAND_ACK", t_sent)
    assert acks and acks[0][0] <= t_ver and int(acks[0][1].command) == MAV_CMD_REQUEST_MESSAGE
    # the mode list (already first out) now comes after its ACK, as sent: before, the ACK came a backlog later
    modes = int(mav_all.MAVLINK_MSG_ID_AVAILABLE_MODES)
    t_sent = rig.command(MAV_CMD_REQUEST_MESSAGE, float(modes), 0.0)
    rig.run_until(t_sent + 10.0)
    kinds = [
        m.get_type() for t, m in rig.got if t > t_sent and m.get_type() in ("COMMAND_ACK", "AVAILABLE_MODES")
    ]
    assert kinds == ["COMMAND_ACK"] + ["AVAILABLE_MODES"] * N_MODES, kinds
    # asked again while the first answer still waits (a ground station on every HEARTBEAT): one copy
    t_sent = rig.command(MAV_CMD_REQUEST_MESSAGE, float(av))
    rig.command(MAV_CMD_REQUEST_MESSAGE, float(av))
    rig.run_until(t_sent + 10.0)
    assert len(rig.of("COMMAND_ACK", t_sent)) == 2  # two commands, two acks
    assert len(rig.of("AUTOPILOT_VERSION", t_sent)) == 1  # the same version, not sent twice
    rig.run_until(rig.t_up + 120.0)
    rig.assert_backlog_behind()


def test_a_parameter_set_and_the_whole_list_arrive_within_a_surfacing() -> None:
    rig = _Rig()
    rig.dive_and_surface()
    t_sent = rig.send(
        rig.mav.param_set_encode(1, 1, b"FS_LINK_TO_S", 1200.0, int(mav_all.MAV_PARAM_TYPE_REAL32))
    )
    t_val, val = rig.first("PARAM_VALUE", t_sent, t_sent + 120.0)
    assert t_val - t_sent <= ANSWER_S, t_val - t_sent
    assert str(val.param_id) == "FS_LINK_TO_S" and float(val.param_value) == 1200.0
    # the whole list (MAVProxy's param module fetches it on connecting): 46 x ~37 B, ~6 s at 300 B/s
    t_sent = rig.send(rig.mav.param_request_list_encode(1, 1))
    n = len(rig.fw.params.defs)
    while len({int(m.param_index) for _, m in rig.of("PARAM_VALUE", t_sent)}) < n and rig.t < t_sent + 120.0:
        rig.step()
    values = rig.of("PARAM_VALUE", t_sent)
    assert {int(m.param_index) for _, m in values} == set(range(n))
    assert values[-1][0] - t_sent <= n * 40 / 300.0 + ANSWER_S, values[-1][0] - t_sent
    rig.run_until(rig.t_up + 120.0)
    rig.assert_backlog_behind()


def test_the_log_list_is_answered_within_seconds() -> None:
    log = onboard_log_bytes(300)
    rig = _Rig(log=log)
    rig.dive_and_surface()
    t_sent = rig.send(rig.mav.log_request_list_encode(1, 1, 0, 0xFFFF))
    t_entry, entry = rig.first("LOG_ENTRY", t_sent, t_sent + 120.0)
    assert t_entry - t_sent <= ANSWER_S, t_entry - t_sent
    assert int(entry.size) == len(log) and int(entry.num_logs) == 1
    rig.run_until(rig.t_up + 120.0)
    rig.assert_backlog_behind()


# ---------------------------------------------------------------------------------------------- the queue
_MAV = mav_all.MAVLink(None, srcSystem=1, srcComponent=1)


def _frame(msg: Any) -> bytes:
    return bytes(msg.pack(_MAV))


def _ctd(seq: int) -> bytes:
    """A DUV_CTD_SAMPLE frame (our dialect: `all` does not know it) carrying ``seq``."""
    mav = pm.new_mavlink(1, 1)
    return bytes(mav.duv_ctd_sample_encode(0, seq, 4.5, 15.0, 10.0, 9.9, 0, 0, 0).pack(mav))


#: one of: ("ctd",), ("ack", command, result), ("param", index, value), ("version",)
_ITEM = st.one_of(
    st.just(("ctd",)),
    st.tuples(st.just("ack"), st.sampled_from([176, 400, 512]), st.integers(0, 4)),
    st.tuples(st.just("param"), st.integers(0, 2), st.sampled_from([1.0, 2.0])),
    st.just(("version",)),
)


class _Sink:
    def __init__(self) -> None:
        self.got: list[bytes] = []

    def send(self, data: bytes) -> None:
        self.got.append(bytes(data))

    def recv(self) -> bytes | None:
        return None


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(_ITEM, max_size=40))
def test_replies_queued_while_submerged_go_first_in_order_and_acks_are_never_merged(items: list[Any]) -> None:
    t = [0.0]
    up = [False]
    sink = _Sink()
    link = SurfaceLink(sink, lambda: up[0], lambda: t[0])
    replies: list[bytes] = []
    science: list[bytes] = []
    seq = 0
    for item in items:
        if item[0] == "ctd":
            seq += 1
            data = _ctd(seq)
            science.append(data)
        elif item[0] == "ack":
            data = _frame(_MAV.command_ack_encode(item[1], item[2], 0, 0, 255, 190))
            replies.append(data)
        elif item[0] == "param":
            data = _frame(_MAV.param_value_encode(f"P{item[1]}".encode(), item[2], 9, 3, item[1]))
            replies.append(data)
        else:
            data = _frame(_MAV.autopilot_version_encode(4, 1, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0))
            if data not in replies:  # a copy of one still waiting is not queued again
                replies.append(data)
        link.send(data)
        t[0] += 1.0
    assert not sink.got  # submerged: nothing crossed
    up[0] = True
    while link.pending:
        t[0] += 1.0
        link.pump()
    ids = {frame_msg_id(d) for d in replies}
    # replies first, in the order sent, every ack and every value kept (set 1, 2, 1 answers 1, 2, 1)
    assert [d for d in sink.got if frame_msg_id(d) in ids] == replies
    assert sink.got == replies + science
    assert link.counters.dropped == 0

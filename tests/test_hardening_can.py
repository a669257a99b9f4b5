"""Hardening of the CAN side: no frame from a faulty or hostile bus can crash or mislead the nodes (issue 13).

Each test reproduces a failure of the code before the fix: frames replayed 2-15 transmissions late passed
the 4-bit counter; one out-of-range DEPTH frame released the drop weight; SYNC had no integrity check, and a
random one moved the firmware's clock by weeks.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.can_node import FirmwareCanNode
from firmware_py.safety import (
    DEPTH_TRIP_FRAMES,
    DISAGREE_TRIP_S,
    STATE_MONITORING,
    STATE_TRIPPED,
    SafetyNode,
)
from protocol.can import CODECS, IMPLAUSIBLE, REPLAYED, CanReceiver
from protocol.can.status import OK, accepted
from protocol.can.sync import MAX_TIME_JUMP_S
from protocol.can.tx import TxFrame
from tests.helpers.mavlink_bench import paper_flight_software


def _sender(name: str) -> tuple[TxFrame, list[bytes]]:
    out: list[bytes] = []
    tx = TxFrame(name, lambda _i, d: out.append(bytes(d)))
    return tx, out


# --- freshness: a counter window and an age ----------------------------------------------------------------


@pytest.mark.parametrize("age", range(2, 16))
def test_a_frame_replayed_2_to_15_transmissions_late_is_refused(age: int) -> None:
    """The attacker records DEPTH frames and replays one, right after a genuine frame (same instant)."""
    tx, wire = _sender("DEPTH")
    rx = CanReceiver(("DEPTH",))
    fid = CODECS["DEPTH"].frame_id
    period = CODECS["DEPTH"].cycle_time_s
    assert period is not None
    n = 40
    for k in range(n):
        tx.values[0] = 100.0 + k
        tx.emit()
        assert rx.feed(fid, wire[-1], k * period) == OK
    replay = wire[n - 1 - age]
    status = rx.feed(fid, replay, (n - 1) * period)
    # before the fix: accepted (MISSING) for every age but 16 * n; 15 late (the next counter value, the 4-bit
    # counter's blind spot) is refused since DEPTH carries SEQ (tests/test_hardening_replay.py)
    assert status == REPLAYED
    assert rx.values["DEPTH"][0] == 100.0 + n - 1  # the values were not touched
    tx.emit()  # the stream goes on unharmed
    assert rx.feed(fid, wire[-1], n * period) == OK


def test_a_real_gap_longer_than_the_window_resynchronises() -> None:
    tx, wire = _sender("DEPTH")
    rx = CanReceiver(("DEPTH",))
    fid = CODECS["DEPTH"].frame_id
    tx.emit()
    rx.feed(fid, wire[-1], 0.0)
    for _ in range(10):  # 10 frames lost on the bus
        tx.emit()
    statuses = []
    for k in range(6):
        tx.emit()
        statuses.append(rx.feed(fid, wire[-1], 1.1 + 0.1 * k))
    assert statuses[0] == REPLAYED and all(accepted(s) for s in statuses[3:])


# --- the safety node trips on persistent, plausible evidence only ------------------------------------------


class _Bus:
    """The safety node's view of a small bus: SYNC clock, DEPTH sensor, CTD, the firmware's heartbeat."""

    def __init__(self, max_depth_m: float = 100.0) -> None:
        self.sent: list[tuple[int, bytes]] = []
        self.node = SafetyNode(lambda i, d: self.sent.append((i, bytes(d))), max_depth_m=max_depth_m)
        self.tx = {n: _sender(n) for n in ("SYNC", "DEPTH", "CTD", "FW_HEARTBEAT")}
        self.k = 0

    def emit(self, name: str, **values: float) -> None:
        tx, wire = self.tx[name]
        for sig, v in values.items():
            tx.values[tx.codec.index(sig)] = v
        tx.emit()
        self.node.handle(tx.codec.frame_id, wire[-1])

    def step(self, pressure_dbar: float | None, ctd_dbar: float | None = None) -> None:
        self.emit("FW_HEARTBEAT", MODE=2)
        if pressure_dbar is not None:
            self.emit("DEPTH", PRESSURE=pressure_dbar)
        if ctd_dbar is not None:
            self.emit("CTD", PRESSURE=ctd_dbar, TEMPERATURE=10.0, CONDUCTIVITY=4.0)
        self.emit("SYNC", STEP=float(self.k % 65536), SIM_TIME=self.k * 0.1)
        self.k += 1


def test_one_over_limit_depth_frame_does_not_release_the_weight() -> None:
    bus = _Bus(max_depth_m=100.0)
    for _ in range(50):
        bus.step(50.0)
    bus.step(4000.0)  # one frame (a bit flip that passed the CRC, or a forged one)
    for _ in range(100):
        bus.step(50.0)
    assert bus.node.state == STATE_MONITORING  # before the fix: tripped on that one frame
    assert bus.node.depth_implausible == 1 and bus.node.rx.counts[IMPLAUSIBLE] == 1


def test_a_jump_to_over_limit_that_stays_is_only_believed_at_a_plausible_rate() -> None:
    bus = _Bus(max_depth_m=100.0)
    for _ in range(20):
        bus.step(50.0)
    for _ in range(50):  # 5 s of a stuck-high sensor (or a forger): 5 dbar/s cannot reach it
        bus.step(150.0)
    assert bus.node.state == STATE_MONITORING


def test_a_genuine_descent_past_the_limit_trips_after_persistent_evidence() -> None:
    bus = _Bus(max_depth_m=100.0)
    limit = bus.node.max_depth_dbar
    p = limit - 5.0
    tripped_at = -1
    for k in range(200):
        p += 0.05  # 0.5 dbar/s down
        bus.step(p)
        if bus.node.state == STATE_TRIPPED and tripped_at < 0:
            tripped_at = k
    over_from = math.ceil((limit - (limit - 5.0)) / 0.05)
    assert bus.node.state == STATE_TRIPPED and bus.node.trip_reason == "depth limit"
    assert over_from + DEPTH_TRIP_FRAMES - 1 <= tripped_at <= over_from + DEPTH_TRIP_FRAMES + 2


def test_a_disagreeing_ctd_delays_the_trip() -> None:
    bus = _Bus(max_depth_m=100.0)
    limit = bus.node.max_depth_dbar
    for _ in range(20):
        bus.step(limit - 1.0, ctd_dbar=20.0)
    steps_over = 0
    while bus.node.state == STATE_MONITORING and steps_over < 1000:
        bus.step(limit + 1.0, ctd_dbar=20.0)  # depth over the limit, the CTD says 20 dbar
        steps_over += 1
    assert steps_over * 0.1 >= DISAGREE_TRIP_S - 0.2 and bus.node.state == STATE_TRIPPED


# --- SYNC: protected and plausible -------------------------------------------------------------------------


def test_sync_is_an_end_to_end_protected_frame() -> None:
    assert CODECS["SYNC"].has_crc and CODECS["SYNC"].length == 8


def _fw_node() -> tuple[FirmwareCanNode, list[tuple[int, bytes]]]:
    sent: list[tuple[int, bytes]] = []
    return FirmwareCanNode(paper_flight_software(), lambda i, d: sent.append((i, bytes(d)))), sent


def test_a_sync_that_jumps_the_clock_is_refused_and_counted() -> None:
    node, _ = _fw_node()
    tx, wire = _sender("SYNC")
    fid = CODECS["SYNC"].frame_id
    for k in range(20):
        tx.values[0], tx.values[1] = float(k), k * 0.1
        tx.emit()
        node.handle(fid, wire[-1])
    t_before = node.t_s
    tx.values[0], tx.values[1] = 20.0, 50 * 86_400.0  # intact CRC and counter, 50 days ahead
    tx.emit()
    node.handle(fid, wire[-1])
    assert node.t_s == t_before  # before the fix: 50 days, and every timeout failsafe at once
    assert node.rx.counts[IMPLAUSIBLE] == 1 and node.fw.failsafes.latched == 0
    tx.values[0], tx.values[1] = 20.0, 2.0  # the next genuine SYNC is taken
    tx.emit()
    node.handle(fid, wire[-1])
    assert node.t_s == pytest.approx(2.0)


def test_the_sync_step_is_unwrapped_past_16_bits() -> None:
    node, sent = _fw_node()
    tx, wire = _sender("SYNC")
    fid = CODECS["SYNC"].frame_id
    done = CODECS["STEP_DONE"]
    for k in range(65530, 65545):
        tx.values[0], tx.values[1] = float(k % 65536), k * 0.1
        tx.emit()
        node.handle(fid, wire[-1])
    echoed = [done.decode(d)[1]["STEP"] for i, d in sent if i == done.frame_id]
    assert echoed[-1] == 65544 and echoed == sorted(echoed)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(min_size=8, max_size=8))
def test_a_random_sync_payload_never_moves_the_clock_far(payload: bytes) -> None:
    node, _ = _fw_node()
    tx, wire = _sender("SYNC")
    fid = CODECS["SYNC"].frame_id
    for k in range(5):
        tx.values[0], tx.values[1] = float(k), k * 0.1
        tx.emit()
        node.handle(fid, wire[-1])
    node.handle(fid, payload)
    assert 0.4 <= node.t_s <= 0.4 + MAX_TIME_JUMP_S


# --- the whole CAN receive path: random frames never raise -------------------------------------------------


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(st.sampled_from(sorted(c.frame_id for c in CODECS.values())), st.binary(max_size=8)))
)
def test_random_frames_through_the_firmware_and_safety_nodes_never_raise(
    frames: list[tuple[int, bytes]],
) -> None:
    node, _ = _fw_node()
    safety = SafetyNode(lambda _i, _d: None)
    for fid, data in frames:
        node.handle(fid, data)
        safety.handle(fid, data)
    node.run_tick(node.t_s + 0.1)
    assert safety.state == STATE_MONITORING  # random frames are no evidence of anything

"""Freshness that a replay cannot fake (issue 27, item 2).

Before the fix the only freshness on the bus was the 4-bit rolling counter, which repeats every 16 frames:
an attacker who killed the firmware and replayed its last 16 FW_HEARTBEAT frames in a loop kept the counter
consecutive, the safety node never tripped "firmware silent" and the drop weight stayed on; one frame
replayed exactly 15 transmissions late, right before the genuine one, was accepted. Now the frames a safety
function trusts (FW_HEARTBEAT, DEPTH, LEAK, DROP_WEIGHT_STATUS) carry SEQ, the counter's wrap count, and every
CanReceiver refuses a frame whose freshness value SEQ * 16 + COUNTER does not move forward.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.can_node import FirmwareCanNode
from firmware_py.safety import STATE_MONITORING, SafetyNode
from protocol.can import CODECS, REPEATED, REPLAYED, CanReceiver
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import freshness_value
from protocol.can.status import MISSING, OK, accepted
from protocol.can.tx import TxFrame
from tests.helpers.mavlink_bench import paper_flight_software

_HB = CODECS["FW_HEARTBEAT"].frame_id
_RELEASE = CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id
#: The frames a safety function trusts and that carry SEQ (docs/security.md, "The CAN bus").
_FRESH_FRAMES = ("FW_HEARTBEAT", "DEPTH", "LEAK", "DROP_WEIGHT_STATUS")


def _sender(name: str) -> tuple[TxFrame, list[bytes]]:
    out: list[bytes] = []
    return TxFrame(name, lambda _i, d: out.append(bytes(d))), out


class _Vehicle:
    """The real firmware CAN node and the safety node on one bus, clocked by SYNC at 10 Hz."""

    def __init__(self, timeout_s: float = 30.0) -> None:
        self.to_safety: list[tuple[int, bytes]] = []
        self.from_safety: list[tuple[int, bytes]] = []
        self.heartbeats: list[bytes] = []  # what an attacker on the bus records
        self.fw = FirmwareCanNode(paper_flight_software(), self._fw_send)
        self.safety = SafetyNode(lambda i, d: self.from_safety.append((i, bytes(d))), timeout_s=timeout_s)
        self.sync, self._sync_wire = _sender("SYNC")
        self.k = 0
        self.t_s = 0.0

    def _fw_send(self, frame_id: int, data: bytearray) -> None:
        if frame_id == _HB:
            self.heartbeats.append(bytes(data))
        self.to_safety.append((frame_id, bytes(data)))

    def step(self, firmware_alive: bool = True, inject: list[bytes] | None = None) -> None:
        """One 0.1 s step: injected heartbeats go out, the firmware ticks (if alive), then SYNC."""
        self.t_s = self.k * 0.1
        for data in inject or ():
            self.to_safety.append((_HB, data))
        if firmware_alive:
            self.fw.run_tick(self.t_s)
        for frame_id, data in self.to_safety:
            self.safety.handle(frame_id, data)
        self.to_safety.clear()
        self.sync.values[0], self.sync.values[1] = float(self.k % 65536), self.t_s
        self.sync.emit()
        self.safety.handle(CODECS["SYNC"].frame_id, self._sync_wire[-1])
        self.k += 1


# --- the watchdog: a loop of recorded heartbeats is not a live firmware ------------------------------------


def test_a_loop_of_the_last_16_heartbeats_trips_firmware_silent_and_releases_the_weight() -> None:
    bus = _Vehicle(timeout_s=30.0)
    while bus.t_s < 60.0:  # a minute of genuine flight software
        bus.step()
    assert bus.safety.state == STATE_MONITORING and len(bus.heartbeats) >= 16
    recorded = bus.heartbeats[-16:]
    t_last_genuine = bus.safety.t_last_fw_s
    # the firmware is killed; the attacker replays its last 16 heartbeats at their own 1 Hz rate, forever
    tripped_at = -1.0
    for n in range(1200):  # 120 s
        replay = [recorded[(n // 10) % 16]] if n % 10 == 0 else None
        bus.step(firmware_alive=False, inject=replay)
        if tripped_at < 0.0 and bus.safety.state != STATE_MONITORING:
            tripped_at = bus.t_s
    # before the fix: the 4-bit counter stayed consecutive, every replay was taken, no trip ever
    assert bus.safety.trip_reason == "firmware silent"
    deadline = t_last_genuine + bus.safety.timeout_s
    assert deadline - 1e-9 <= tripped_at <= deadline + 1.0  # within the timeout and one heartbeat period
    assert bus.safety.rx.health["FW_HEARTBEAT"].counts[REPLAYED] >= 100  # every replay refused
    releases = [CODECS["SAFETY_DROP_WEIGHT_CMD"].decode(d)[1] for i, d in bus.from_safety if i == _RELEASE]
    assert releases and all(r["RELEASE"] == 1 and int(r["ARM_KEY"]) == DROP_WEIGHT_ARM_KEY for r in releases)


def test_a_heartbeat_replayed_15_transmissions_late_is_refused() -> None:
    """The round-2 blind spot: 15 late is the next 4-bit counter value, injected right before the genuine."""
    bus = _Vehicle()
    while len(bus.heartbeats) < 40:
        bus.step()
    health = bus.safety.rx.health["FW_HEARTBEAT"]
    taken = health.counts[OK]
    replay = bus.heartbeats[-1 - 15]
    while bus.k % 10 != 0:  # up to the step at which the next genuine heartbeat goes out (1 Hz)
        bus.step()
    before = len(bus.heartbeats)
    bus.step(inject=[replay])  # the replay goes out right before the genuine heartbeat
    assert len(bus.heartbeats) == before + 1
    # before the fix: the replay was accepted and the genuine heartbeat after it refused as REPEATED
    assert health.counts[REPLAYED] == 1 and health.counts[REPEATED] == 0
    assert health.counts[OK] == taken + 1  # the genuine one was taken


@pytest.mark.parametrize("age", [*range(2, 18), 31, 32, 33, 255, 256])
def test_no_old_heartbeat_is_taken_whatever_its_age(age: int) -> None:
    tx, wire = _sender("FW_HEARTBEAT")
    rx = CanReceiver(("FW_HEARTBEAT",))
    n = 300
    for k in range(n):
        tx.emit()
        assert rx.feed(_HB, wire[-1], float(k)) == OK
    status = rx.feed(_HB, wire[n - 1 - age], n - 0.5)
    # before the fix: 15, 31 and 255 late were taken (the next 4-bit counter value); 16 * n late is a repeat
    assert status == (REPEATED if age % 16 == 0 else REPLAYED)
    tx.emit()
    assert rx.feed(_HB, wire[-1], float(n)) == OK


# --- every frame a safety function trusts ------------------------------------------------------------------


@pytest.mark.parametrize("name", _FRESH_FRAMES)
def test_a_loop_of_a_senders_last_16_frames_is_refused(name: str) -> None:
    """A DEPTH loop would hide a real descent (and PRESSURE_TIMEOUT); a LEAK loop a real leak."""
    tx, wire = _sender(name)
    fid = CODECS[name].frame_id
    rx = CanReceiver((name,))
    for k in range(50):
        tx.values[0] = float(k % 3)
        tx.emit()
        assert accepted(rx.feed(fid, wire[-1], 0.1 * k))
    kept = list(rx.values[name])
    recorded = wire[-16:]
    statuses = [rx.feed(fid, recorded[j % 16], 5.0 + 0.1 * j) for j in range(160)]
    assert not any(accepted(s) for s in statuses)  # before the fix: accepted (a consecutive counter)
    assert statuses.count(REPLAYED) == 150  # the rest: the last genuine frame again, REPEATED
    assert rx.values[name] == kept
    rx.poll(60.0)  # gone stale: a replay that waits for it does not start over either
    assert rx.feed(fid, recorded[0], 60.0) == REPLAYED
    tx.emit()  # the sender comes back: its next frame is taken at once
    assert accepted(rx.feed(fid, wire[-1], 61.0))


def test_the_firmware_loses_a_depth_sensor_whose_frames_are_replayed() -> None:
    node = FirmwareCanNode(paper_flight_software(), lambda _i, _d: None)
    depth, dw = _sender("DEPTH")
    sync, sw = _sender("SYNC")
    fid, sid = CODECS["DEPTH"].frame_id, CODECS["SYNC"].frame_id
    for k in range(400):
        t = 0.1 * k
        if k < 200:
            depth.values[0] = 50.0 + 0.01 * k
            depth.emit()
            node.handle(fid, dw[-1])
        else:  # the sensor died at 20 s; its last 16 frames go round
            node.handle(fid, dw[-16 + (k % 16)])
        sync.values[0], sync.values[1] = float(k), t
        sync.emit()
        node.handle(sid, sw[-1])
    # before the fix the firmware's pressure stayed "fresh" on the replays: no PRESSURE_TIMEOUT, ever
    assert node.fw.inputs.t_pressure_s == pytest.approx(19.9)
    counts = node.rx.health["DEPTH"].counts
    assert counts[REPLAYED] + counts[REPEATED] == 200


def test_a_forged_leap_ahead_cannot_lock_out_the_genuine_frames() -> None:
    """A frame whose freshness value jumps further than the time allows is refused (a random payload that
    passes CRC-8 by chance, or a forger): otherwise every genuine frame after it would look old."""
    tx, wire = _sender("FW_HEARTBEAT")
    rx = CanReceiver(("FW_HEARTBEAT",))
    for k in range(20):
        tx.emit()
        rx.feed(_HB, wire[-1], float(k))
    codec = CODECS["FW_HEARTBEAT"]
    values = list(tx.values)
    values[codec.seq_index] += 1000.0
    forged = codec.new_buffer()
    codec.encode_into(values, forged, tx.counter + 1)
    assert rx.feed(_HB, forged, 19.5) == REPLAYED
    tx.emit()
    assert rx.feed(_HB, wire[-1], 20.0) == OK


def test_a_real_gap_is_still_taken_and_counted_missing() -> None:
    tx, wire = _sender("DEPTH")
    rx = CanReceiver(("DEPTH",))
    fid = CODECS["DEPTH"].frame_id
    tx.emit()
    rx.feed(fid, wire[-1], 0.0)
    for _ in range(40):  # 4 s of frames lost on the bus
        tx.emit()
    tx.emit()
    statuses = [rx.feed(fid, wire[-1], 4.1)]
    for k in range(4):
        tx.emit()
        statuses.append(rx.feed(fid, wire[-1], 4.2 + 0.1 * k))
    # the counter window refuses a 41-frame jump, resynchronises on three in a row; SEQ agrees with the time
    assert statuses[:2] == [REPLAYED, REPLAYED] and all(accepted(s) for s in statuses[2:])
    assert rx.health["DEPTH"].counts[MISSING] >= 40


def test_every_sender_fills_seq_and_the_freshness_value_goes_up_by_one() -> None:
    sent: list[bytes] = []
    node = FirmwareCanNode(paper_flight_software(), lambda i, d: sent.append(bytes(d)) if i == _HB else None)
    for k in range(400):
        node.run_tick(0.1 * k)
    values = [freshness_value("FW_HEARTBEAT", d) for d in sent]
    assert len(values) == 40 and values == list(range(1, 41))  # past the 4-bit counter's wrap, twice


@pytest.mark.parametrize(("restart_at_s", "trips"), [(20.0, False), (60.0, True)])
def test_a_restarted_firmware_is_followed_only_once_its_count_passes_the_old_one(
    restart_at_s: float, trips: bool
) -> None:
    """A restart counts from 1 again, exactly what a replay of its boot looks like: its heartbeats are
    refused until they pass the last one taken (as long as the old run lasted, at 1 Hz). Longer than
    timeout_s, the watchdog trips (the fail-safe side)."""
    bus = _Vehicle(timeout_s=30.0)
    while bus.t_s < restart_at_s:
        bus.step()
    bus.fw = FirmwareCanNode(paper_flight_software(), bus._fw_send)  # a fresh process, same bus
    while bus.t_s < restart_at_s + 45.0:
        bus.step()
    assert bus.safety.trip_reason == ("firmware silent" if trips else "")


# --- property: whatever is replayed, only new frames are taken ----------------------------------------------


@settings(max_examples=200, deadline=None)
@given(st.lists(st.one_of(st.none(), st.integers(min_value=0, max_value=500)), min_size=1, max_size=300))
def test_interleaved_replays_never_pass_and_never_block(ops: list[int | None]) -> None:
    """``None``: the sender's next frame; an int: replay the frame that many transmissions back."""
    tx, wire = _sender("DEPTH")
    rx = CanReceiver(("DEPTH",))
    fid = CODECS["DEPTH"].frame_id
    taken: list[float] = []
    for k, op in enumerate(ops):
        t = 0.1 * k
        if op is None:
            tx.values[0] = float(len(wire))  # the frame's own index as its pressure
            tx.emit()
            assert accepted(rx.feed(fid, wire[-1], t))  # a genuine frame is never blocked
            taken.append(rx.values["DEPTH"][0])
        elif wire:
            status = rx.feed(fid, wire[max(len(wire) - 1 - op, 0)], t)
            assert not accepted(status)  # an old frame is never taken
    assert taken == sorted(set(taken))

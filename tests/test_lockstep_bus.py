"""hil.lockstep_bus: python-can's virtual-bus contract without copies, and the same run frame for frame."""

from __future__ import annotations

import io

import can
import pytest

from firmware_py.core.mission import load_mission
from hil.bus import open_bus
from hil.harness import Harness, RunConfig
from hil.lockstep_bus import LockstepBus
from userinput.errors import ConfigError


def _msg(i: int) -> can.Message:
    return can.Message(timestamp=float(i), arbitration_id=0x100 + i, data=bytes([i]), is_extended_id=False)


def test_every_other_bus_on_the_channel_receives_in_order() -> None:
    a, b, c = (LockstepBus("t1") for _ in range(3))
    other = LockstepBus("t2")
    try:
        for i in range(3):
            a.send(_msg(i))
        for bus in (b, c):
            got = [bus.recv(0.0) for _ in range(3)]
            assert [m.arbitration_id for m in got if m is not None] == [0x100, 0x101, 0x102]
            assert [m.timestamp for m in got if m is not None] == [0.0, 1.0, 2.0]  # sender's timestamps
            assert bus.recv(0.0) is None
        assert a.recv(0.0) is None  # not its own frames
        assert other.recv(0.0) is None  # another channel hears nothing
    finally:
        for bus in (a, b, c, other):
            bus.shutdown()


def test_own_messages_filters_and_shutdown() -> None:
    a = LockstepBus("t3", receive_own_messages=True)
    b = LockstepBus("t3", can_filters=[{"can_id": 0x101, "can_mask": 0x7FF}])
    a.send(_msg(0))
    a.send(_msg(1))
    assert a.pending() == 2 and a.recv(0.0) is not None
    got = b.recv(0.0)
    assert got is not None and got.arbitration_id == 0x101 and b.recv(0.0) is None
    b.shutdown()
    b.shutdown()  # idempotent
    a.send(_msg(2))  # b left the channel: nothing queued for it, nothing raised
    with pytest.raises(can.CanOperationError):
        b.send(_msg(3))
    a.shutdown()


def test_open_bus_names_it_and_rejects_unknown() -> None:
    bus = open_bus("lockstep:t4")
    assert isinstance(bus, LockstepBus)
    bus.shutdown()
    with pytest.raises(ConfigError, match="lockstep"):
        open_bus("loopback")


def _can_log(bus: str) -> str:
    log = io.StringIO()
    h = Harness(
        RunConfig(
            mission=load_mission("missions/hil_short_argo.toml"),
            seed=3,
            bus=bus,
            can_log=log,
            max_duration_s=600.0,
        )
    )
    try:
        h.run()
    finally:
        h.close()
    return log.getvalue()


def test_a_run_on_lockstep_is_the_run_on_virtual_frame_for_frame() -> None:
    virtual, lockstep = _can_log("virtual"), _can_log("lockstep")
    assert virtual.count("\n") > 50_000  # 600 s of a mission: ~14 frames per 0.1 s step
    assert lockstep == virtual


def test_send_frame_and_drain_keep_the_contract() -> None:
    a, b = LockstepBus("t5"), LockstepBus("t5", can_filters=[{"can_id": 0x101, "can_mask": 0x7FF}])
    c = LockstepBus("t5")
    try:
        a.send_frame(0x100, b"\x01", 1.5)
        a.send(_msg(1))
        a.send_frame(0x101, b"\x02", 2.5)
        got: list[tuple[int, bytes]] = []
        assert c.drain(lambda i, d: got.append((i, bytes(d)))) == 3
        assert got == [(0x100, b"\x01"), (0x101, bytes([1])), (0x101, b"\x02")]  # in send order
        # recv turns a queued tuple into the message the sender would have built; filters still apply
        msg = b.recv(0.0)
        assert msg is not None and msg.arbitration_id == 0x101 and msg.timestamp == 1.0
        msg = b.recv(0.0)
        assert msg is not None and (msg.arbitration_id, bytes(msg.data), msg.timestamp) == (
            0x101,
            b"\x02",
            2.5,
        )
        assert not msg.is_extended_id and b.recv(0.0) is None and a.recv(0.0) is None
        a.send_frame(0x100, b"\x03", 3.0)
        a.send_frame(0x101, b"\x04", 3.0)
        seen: list[int] = []
        assert b.drain(lambda i, d: seen.append(i)) == 1 and seen == [0x101]
    finally:
        for bus in (a, b, c):
            bus.shutdown()
    with pytest.raises(can.CanOperationError):
        a.send_frame(0x100, b"", 0.0)


def test_duv_run_outputs_are_the_same_on_both_buses_and_move_with_the_seed() -> None:
    """can.log, onboard.log, summary.json (but its wall time and bus) and every trace column, by SHA-256.

    A fault scenario (leak, 316 s simulated) through ``duv run``'s own code, ground station included. The
    firmware's tick timer is the lockstep execution-time model (tests/test_lockstep_tick_timer.py), so this
    holds on a loaded machine too.
    """
    from tools.bench.identity import fingerprint

    lockstep = fingerprint("scenarios/leak.toml", seed=0, bus="lockstep")
    virtual = fingerprint("scenarios/leak.toml", seed=0, bus="virtual")
    assert lockstep["can_frames_sent"] > 40_000 and len(lockstep["trace"]) > 20
    assert {k: v for k, v in lockstep.items() if k != "bus"} == {
        k: v for k, v in virtual.items() if k != "bus"
    }
    other = fingerprint("scenarios/leak.toml", seed=1, bus="lockstep")  # the check can fail: a seed moves it
    assert other["can_log"] != lockstep["can_log"] and other["summary"] != lockstep["summary"]
    assert other["trace"]["depth_m"] != lockstep["trace"]["depth_m"]


def test_filters_act_when_a_frame_is_queued_as_python_can_would_decide() -> None:
    strict = [{"can_id": 0x101, "can_mask": 0x7FF, "extended": False}]
    a = LockstepBus("t6")
    b = LockstepBus("t6", can_filters=strict)  # type: ignore[list-item]
    d = LockstepBus("t6", can_filters=[{"can_id": 0x101, "can_mask": 0x7FF}])  # any id ending in 0x101
    c = LockstepBus("t6")
    try:
        for frame_id in (0x100, 0x101, 0x1234_5101, 0x101):
            a.send_frame(frame_id, b"\x01", 0.0)
        assert b.pending() == 2 and d.pending() == 3 and c.pending() == 4  # rejected ones never queued
        for bus in (b, d):
            msg = can.Message(arbitration_id=0x1234_5101, is_extended_id=True, data=b"")
            assert bus._matches_filters(msg) == (bus is d)  # the verdicts are python-can's own
        a.send(_msg(0))  # a can.Message is queued and tested on receipt
        assert b.pending() == 3
        got = [m.arbitration_id for m in iter(lambda: b.recv(0.0), None)]
        assert got == [0x101, 0x101]
        c.set_filters(strict)  # type: ignore[arg-type]
        assert c.pending() == 3  # the queued tuples filtered again (two left), the message kept for recv
        c.set_filters(None)
        a.send_frame(0x100, b"", 1.0)
        seen: list[int] = []
        assert c.drain(lambda i, _d: seen.append(i)) == 4 and seen == [0x101, 0x101, 0x100, 0x100]
    finally:
        for bus in (a, b, c, d):
            bus.shutdown()

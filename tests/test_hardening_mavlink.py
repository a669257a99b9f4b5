"""Hardening of the MAVLink endpoint: no datagram can crash, silence or mislead the vehicle (issue 13).

Each test reproduces an attack that worked on the endpoint before the split into services, and fails there:
NaN/inf command parameters reached an unguarded ``int()``; SET_MESSAGE_INTERVAL could silence HEARTBEAT;
frames of unknown ids counted as ground-link activity; any datagram redirected the telemetry; a signed frame
stamped in the future locked out the real ground station, and a captured one replayed after a restart; a
short datagram swallowed the next ones; a flood of large datagrams was parsed without bound.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import protocol.mavlink as pm
from firmware_py.mavlink.commands import COMMANDS
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.receiver import RX_BUDGET_BYTES, RX_MAX_DATAGRAM_BYTES
from firmware_py.mavlink.streams import MIN_HEARTBEAT_HZ
from firmware_py.udp_link import memory_link_pair, open_udp_link
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import KEY, MOD, T0_UNIX_S, Bench, Ground

ACK = "COMMAND_ACK"
NASTY = [math.nan, math.inf, -math.inf, 3e38, -3e38, 2.5, 4294967296.0]


def _bench(key: bytes | None = None) -> Bench:
    bench = Bench(key=key)
    bench.boot_to_surface()
    bench.ground.received.clear()
    return bench


def _acks(msgs: list[Any]) -> list[tuple[int, int]]:
    return [(int(m.command), int(m.result)) for m in msgs if m.get_type() == ACK]


def _texts(msgs: list[Any]) -> list[str]:
    return [str(m.text) for m in msgs if m.get_type() == "STATUSTEXT"]


# --- 1. commands as declared data: one validator before any handler ----------------------------------------


def test_every_accepted_command_is_declared() -> None:
    assert set(COMMANDS) == set(pm.ACCEPTED_COMMANDS)
    for spec in COMMANDS.values():
        assert all(1 <= p.index <= 7 and p.lo <= p.hi for p in spec.params)
    # only GET_HOME_POSITION reads no parameter (its seven are reserved)
    assert [c for c, s in COMMANDS.items() if not s.params] == [MOD.MAV_CMD_GET_HOME_POSITION]


def test_a_command_reading_no_parameter_ignores_nan_in_all_seven() -> None:
    bench = _bench()
    bench.run(1.0)  # the first fix: the home is known
    bench.ground.command(MOD.MAV_CMD_GET_HOME_POSITION, *([math.nan] * 7))
    msgs = bench.step()
    assert _acks(msgs) == [(MOD.MAV_CMD_GET_HOME_POSITION, MOD.MAV_RESULT_ACCEPTED)]
    assert len(bench.ground.of("HOME_POSITION", msgs)) == 1 and bench.endpoint.counters.cmds_invalid == 0


@pytest.mark.parametrize("cmd", sorted(pm.ACCEPTED_COMMANDS))
@pytest.mark.parametrize("slot", [0, 1])
@pytest.mark.parametrize("bad", NASTY)
def test_nan_inf_and_out_of_range_params_are_denied_never_raised(cmd: int, slot: int, bad: float) -> None:
    spec = COMMANDS[cmd]
    if slot >= len(spec.params):
        pytest.skip("the command reads fewer parameters")
    p = spec.params[slot]
    if p.check(bad) == "":
        pytest.skip("an acceptable value for this parameter")
    bench = _bench()
    params = [0.0] * 7
    for q in spec.params:  # every other declared parameter valid
        params[q.index - 1] = max(q.lo, min(q.hi, 1.0))
    params[p.index - 1] = bad
    bench.ground.command(cmd, *params)
    msgs = bench.step()  # before the fix: ValueError/OverflowError out of service(), the process died
    assert _acks(msgs) == [(cmd, MOD.MAV_RESULT_DENIED)]
    assert any(p.name in t for t in _texts(msgs))
    assert bench.endpoint.counters.cmds_invalid == 1
    assert bench.mode() is DuvMode.SURFACE  # nothing happened
    assert bench.ground.of("HEARTBEAT", bench.run(2.0))  # and the vehicle is still alive


def test_command_int_goes_through_the_same_table() -> None:
    bench = _bench()
    g = bench.ground
    g.send(g.mav.command_int_encode(1, 1, 0, MOD.MAV_CMD_DO_SET_MODE, 0, 0, 1, math.nan, 0, 0, 0, 0, 0))
    assert _acks(bench.step()) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_DENIED)]
    g.send(g.mav.command_int_encode(1, 1, 0, MOD.MAV_CMD_DO_SET_MODE, 0, 0, 1, DuvMode.SAFE, 0, 0, 0, 0, 0))
    assert _acks(bench.step()) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)]
    assert bench.mode() is DuvMode.SAFE


def test_undeclared_params_may_be_anything() -> None:
    bench = _bench()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE, math.nan, math.inf, math.nan, 0, math.nan)
    assert _acks(bench.step()) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)]


# --- streams: HEARTBEAT's floor holds at run time too -------------------------------------------------------


@pytest.mark.parametrize("interval_us", [1e9, 2e7, 1e6 / MIN_HEARTBEAT_HZ * 1.01])
def test_set_message_interval_cannot_push_heartbeat_below_its_floor(interval_us: float) -> None:
    bench = _bench()
    bench.ground.command(MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAVLINK_MSG_ID_HEARTBEAT, interval_us)
    msgs = bench.run(10.0)
    assert (MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAV_RESULT_DENIED) in _acks(msgs)
    assert bench.endpoint.stream_hz(MOD.MAVLINK_MSG_ID_HEARTBEAT) == 1.0
    assert len(bench.ground.of("HEARTBEAT", msgs)) == 10


def test_heartbeat_at_its_floor_is_accepted() -> None:
    bench = _bench()
    bench.ground.command(
        MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAVLINK_MSG_ID_HEARTBEAT, 1e6 / MIN_HEARTBEAT_HZ
    )
    assert (MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAV_RESULT_ACCEPTED) in _acks(bench.step())
    assert bench.endpoint.stream_hz(MOD.MAVLINK_MSG_ID_HEARTBEAT) == pytest.approx(MIN_HEARTBEAT_HZ)


# --- 3. link discipline ------------------------------------------------------------------------------------


def _unknown_id_frame(ground: Ground) -> bytes:
    """A v2 frame whose message id (bytes 7..9) is one the dialect does not define."""
    data = bytearray(ground.pack(ground.mav.heartbeat_encode(6, 8, 0, 0, 4)))
    unknown = 1_234_567  # 24-bit id, not in common.xml or duv.xml
    assert unknown not in pm.mavlink_module().mavlink_map
    data[7:10] = unknown.to_bytes(3, "little")
    return bytes(data)


def test_unknown_ids_are_dropped_and_counted_not_link_activity() -> None:
    bench = _bench()
    fw = bench.fw
    bench.ground.send(bench.ground.mav.heartbeat_encode(6, 8, 0, 0, 4))  # one genuine frame at t = 1 s
    bench.run(1.0)
    t_link = fw.inputs.t_ground_link_s
    assert t_link == pytest.approx(1.0)
    ok0 = bench.endpoint.counters.rx_ok
    for _ in range(30):  # 3 s of forged frames only
        bench.ground_link.send(_unknown_id_frame(bench.ground))
        bench.step()
    c = bench.endpoint.counters
    assert c.rx_unknown_id == 30 and c.rx_ok == ok0
    assert fw.inputs.t_ground_link_s == t_link  # before the fix: refreshed, hiding GROUND_LINK_LOST


def test_in_udp_listen_mode_only_an_accepted_frame_moves_the_reply_address() -> None:
    fw_bench = Bench(key=KEY)
    vehicle = open_udp_link("udp:127.0.0.1:0")  # listen, answer whoever sent (latest)
    ground_link = open_udp_link(f"udpout:127.0.0.1:{vehicle.local_address[1]}")
    attacker = open_udp_link(f"udpout:127.0.0.1:{vehicle.local_address[1]}")
    try:
        ep = MavlinkEndpoint(fw_bench.fw, vehicle, key=KEY, clock_unix_s=lambda: T0_UNIX_S)
        ground = Ground(ground_link, KEY)
        ground.send(ground.mav.heartbeat_encode(6, 8, 0, 0, 4))
        _service_until(ep, lambda: vehicle.peer is not None)
        assert vehicle.peer == ground_link.local_address
        # garbage, an unsigned command and a wrongly keyed one: all refused, none may take the telemetry
        attacker.send(b"\xfe\x00garbage")
        forger = Ground(attacker, None)
        forger.send(forger.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, 0, 0, 0, 0, 0))
        forger = Ground(attacker, bytes(32))
        forger.send(forger.mav.heartbeat_encode(6, 8, 0, 0, 4))
        _service_until(ep, lambda: ep.counters.rx_unsigned_rejected + ep.counters.rx_bad_signature >= 2)
        assert vehicle.peer == ground_link.local_address  # before the fix: the attacker's address
    finally:
        for link in (vehicle, ground_link, attacker):
            link.close()


def _service_until(ep: MavlinkEndpoint, done: Any, tries: int = 400) -> None:
    """Service the endpoint until ``done()`` (loopback UDP delivers within microseconds; no sleeping)."""
    for _ in range(tries):
        ep.service(0.0)
        if done():
            return
        time.sleep(0)  # yield the GIL only; real time does not matter here
    raise AssertionError("the endpoint never got there")


def test_each_datagram_is_parsed_on_its_own() -> None:
    bench = _bench()
    bench.ground_link.send(b"\xfd\x21\x00")  # the start of a v2 frame with a 33-byte payload, then nothing
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE)
    msgs = bench.step()  # before the fix: the command was swallowed into the phantom frame, uncounted
    assert _acks(msgs) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)]
    assert bench.endpoint.counters.rx_truncated == 1 and bench.mode() is DuvMode.SAFE


def test_a_flood_of_large_datagrams_is_bounded_per_call_and_counted() -> None:
    bench = _bench()
    mav = bench.endpoint._mav
    for _ in range(200):
        bench.ground_link.send(bytes([0xFD]) + bytes(60_000))
    for _ in range(200):
        bench.ground_link.send(bytes([0xFD, 0xFF]) + bytes(RX_MAX_DATAGRAM_BYTES - 2))
    before = mav.total_bytes_received
    bench.step()
    parsed = mav.total_bytes_received - before
    assert parsed <= RX_BUDGET_BYTES  # before the fix: 64 x 60 kB = 3.8 MB parsed in one call
    c = bench.endpoint.counters
    assert c.rx_oversize + c.rx_over_budget + c.rx_truncated == 64  # every datagram read is accounted for
    while bench.vehicle_link.pending():
        bench.step()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE)
    assert _acks(bench.step()) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)]


# --- signing: a bound on the future, timestamps persisted ---------------------------------------------


def test_a_correctly_signed_frame_from_the_future_cannot_lock_out_fresh_frames() -> None:
    bench = _bench(KEY)
    ahead = Ground(bench.ground_link, KEY, [86_400.0])  # the right key, a clock a day ahead
    ahead.send(ahead.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, 0, 0, 0, 0, 0))
    msgs = bench.run(0.5)
    assert _acks(msgs) == [] and bench.endpoint.counters.rx_bad_signature == 1
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE)  # the real ground station, fresh
    msgs = bench.run(0.5)  # before the fix: refused as a replay until its clock caught up a day later
    assert _acks(msgs) == [(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)]


def _signed_endpoint(bench: Bench, store: Path) -> tuple[MavlinkEndpoint, Any]:
    vehicle_link, ground_link = memory_link_pair()
    ep = MavlinkEndpoint(
        bench.fw,
        vehicle_link,
        key=KEY,
        clock_unix_s=lambda: T0_UNIX_S + bench.clock_s[0],
        signing_store=store,
    )
    return ep, ground_link


def test_a_command_captured_before_a_restart_does_not_replay_after_it(tmp_path: Path) -> None:
    store = tmp_path / "signing.txt"
    bench = _bench(KEY)
    ep, ground_link = _signed_endpoint(bench, store)
    ground = Ground(ground_link, KEY, bench.clock_s)
    captured = ground.pack(ground.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, *[0] * 5))
    ground_link.send(captured)
    ep.service(bench.t_s)
    assert ep.counters.cmds_accepted == 1 and bench.mode() is DuvMode.SAFE and store.exists()
    bench.fw.command_set_mode(bench.t_s, DuvMode.SURFACE)
    # restart 5 s later (well inside pymavlink's one-minute window for streams it has not seen)
    bench.clock_s[0] += 5.0
    ep2, ground_link2 = _signed_endpoint(bench, store)
    ground_link2.send(captured)
    ep2.service(bench.t_s + 5.0)
    assert ep2.counters.cmds_accepted == 0 and ep2.counters.rx_bad_signature == 1
    assert bench.mode() is DuvMode.SURFACE
    # the vehicle's own timestamp never goes below the stored one
    assert ep2._mav.signing.timestamp >= ep._mav.signing.timestamp


def test_a_corrupt_signing_store_is_a_one_line_config_error(tmp_path: Path) -> None:
    from userinput.errors import ConfigError

    store = tmp_path / "signing.txt"
    store.write_bytes(b"own \xff\xfe\n")
    bench = Bench()
    with pytest.raises(ConfigError, match=r"signing\.txt"):
        _signed_endpoint(bench, store)


# --- property: no datagram raises out of service() ----------------------------------------------------------

_TEMPLATES = None


def _templates() -> list[bytes]:
    global _TEMPLATES
    if _TEMPLATES is None:
        g = Ground(memory_link_pair()[1])
        m = g.mav
        _TEMPLATES = [
            g.pack(m.command_long_encode(1, 1, c, 0, 1, 10, 0, 0, 0, 0, 0))
            for c in sorted(pm.ACCEPTED_COMMANDS)
        ] + [
            g.pack(m.param_set_encode(1, 1, b"EST_KD", 1.0, 9)),
            g.pack(m.param_request_read_encode(1, 1, b"EST_KD", -1)),
            g.pack(m.param_request_list_encode(1, 1)),
            g.pack(m.log_request_list_encode(1, 1, 0, 0xFFFF)),
            g.pack(m.log_request_data_encode(1, 1, 1, 0, 0xFFFFFFFF)),
            g.pack(m.heartbeat_encode(6, 8, 0, 0, 4)),
        ]
    return _TEMPLATES


@st.composite
def _datagram(draw: st.DrawFn) -> bytes:
    kind = draw(st.integers(0, 2))
    if kind == 0:
        return draw(st.binary(max_size=400))
    frame = bytearray(draw(st.sampled_from(_templates())))
    if kind == 1:  # mutate a valid frame: flip bytes (payload floats become NaN, inf, huge)
        for _ in range(draw(st.integers(1, 6))):
            i = draw(st.integers(0, len(frame) - 1))
            frame[i] = draw(st.integers(0, 255))
        return bytes(frame)
    cut = draw(st.integers(0, len(frame)))
    return bytes(frame[:cut])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_datagram(), max_size=30))
def test_no_datagram_sequence_raises_out_of_service(datagrams: list[bytes]) -> None:
    bench = Bench()
    bench.boot_to_surface()
    for d in datagrams:
        bench.ground_link.send(d)
    bench.run(1.0)
    c = bench.endpoint.counters
    assert bench.fw.mode in DuvMode and c.tx_messages > 0
    assert bench.ground.of("HEARTBEAT", bench.run(1.0))

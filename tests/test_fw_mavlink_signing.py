"""The endpoint with a signing key: signed commands work; unsigned, wrongly keyed, tampered and replayed ones
are dropped and counted, never acknowledged; everything the vehicle sends is signed."""

from __future__ import annotations

from typing import Any

import pytest
from pymavlink.generator.mavcrc import x25crc

from protocol.enums import DuvMode
from protocol.mavlink.signing import disable_signing
from tests.helpers.mavlink_bench import KEY, MOD, Bench

OTHER_KEY = bytes(range(1, 33))


def _signed_bench(ground_key: bytes | None = None) -> Bench:
    bench = Bench(key=KEY, ground_key=ground_key)
    bench.boot_to_surface()
    bench.ground.received.clear()
    return bench


def _set_safe(bench: Bench) -> bytes:
    g = bench.ground
    return g.pack(g.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, DuvMode.SAFE, 0, 0, 0, 0, 0))


def _acks(msgs: list[Any]) -> list[int]:
    return [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]


def test_signed_command_is_accepted_and_the_vehicle_signs_what_it_sends() -> None:
    bench = _signed_bench()
    sig = bench.ground.mav.signing
    good0 = sig.goodsig_count
    bench.ground_link.send(_set_safe(bench))
    msgs = bench.run(1.0)
    assert _acks(msgs) == [MOD.MAV_RESULT_ACCEPTED] and bench.mode() is DuvMode.SAFE
    c = bench.endpoint.counters
    assert (c.rx_ok, c.cmds_accepted, c.rx_bad_signature, c.rx_unsigned_rejected) == (1, 1, 0, 0)
    assert sig.goodsig_count - good0 == len(msgs) > 0 and sig.badsig_count == 0


def test_unsigned_command_is_rejected_and_counted() -> None:
    bench = _signed_bench()
    disable_signing(bench.ground.mav)
    bench.ground_link.send(_set_safe(bench))
    bench.ground.mav.signing.secret_key = KEY  # read the vehicle's (signed) replies
    msgs = bench.run(1.0)
    assert _acks(msgs) == [] and bench.mode() is DuvMode.SURFACE
    c = bench.endpoint.counters
    assert (c.rx_unsigned_rejected, c.rx_bad_signature, c.rx_ok) == (1, 0, 0)


def test_wrongly_keyed_command_is_rejected_and_counted() -> None:
    bench = _signed_bench(ground_key=OTHER_KEY)
    bench.ground_link.send(_set_safe(bench))
    bench.run(1.0)
    assert bench.mode() is DuvMode.SURFACE
    c = bench.endpoint.counters
    assert (c.rx_bad_signature, c.rx_unsigned_rejected, c.rx_ok, c.cmds_accepted) == (1, 0, 0, 0)


# header (sequence), payload (the mode), then the signature block: link id, timestamp, signature
@pytest.mark.parametrize("offset", [4, 12, -13, -10, -1])
def test_tampered_command_with_a_recomputed_crc_fails_the_signature(offset: int) -> None:
    bench = _signed_bench()
    frame = bytearray(_set_safe(bench))
    frame[offset] ^= 0x01
    end = 10 + frame[1]  # the CRC covers header and payload: an attacker can always fix it
    crc = x25crc(frame[1:end])
    crc.accumulate(bytes([MOD.MAVLink_command_long_message.crc_extra]))
    frame[end : end + 2] = crc.crc.to_bytes(2, "little")
    bench.ground_link.send(bytes(frame))
    msgs = bench.run(0.5)
    assert _acks(msgs) == [] and bench.mode() is DuvMode.SURFACE
    c = bench.endpoint.counters
    assert c.rx_bad_signature == 1 and c.rx_ok == 0


def test_replayed_command_is_rejected() -> None:
    bench = _signed_bench()
    frame = _set_safe(bench)
    bench.ground_link.send(frame)
    bench.run(0.5)
    assert bench.mode() is DuvMode.SAFE
    g = bench.ground
    g.send(g.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, DuvMode.SURFACE, 0, 0, 0, 0, 0))
    bench.run(0.5)
    assert bench.mode() is DuvMode.SURFACE
    bench.ground_link.send(frame)  # the recorded "go to SAFE" again
    bench.run(0.5)
    assert bench.mode() is DuvMode.SURFACE
    assert bench.endpoint.counters.rx_bad_signature == 1 and bench.endpoint.counters.cmds_accepted == 2


def test_a_forged_future_timestamp_does_not_lock_out_the_real_ground_station() -> None:
    # pymavlink alone records a frame's timestamp before checking its signature; the endpoint checks first
    bench = _signed_bench()
    forger = Bench(key=OTHER_KEY).ground  # same system/component/link id, wrong key, a day ahead
    forger.clock_s[0] = 86_400.0
    forged = forger.pack(forger.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, *[0] * 5))
    bench.ground_link.send(forged)
    bench.run(0.5)
    bench.ground_link.send(_set_safe(bench))
    msgs = bench.run(0.5)
    assert _acks(msgs) == [MOD.MAV_RESULT_ACCEPTED] and bench.mode() is DuvMode.SAFE
    assert bench.endpoint.counters.rx_bad_signature == 1


def test_signing_timestamp_follows_the_injected_clock() -> None:
    bench = _signed_bench()
    bench.run(1.0)  # past the boot's burst of messages (each one moves the timestamp a tick ahead)
    ts0 = bench.endpoint._mav.signing.timestamp
    bench.run(10.0)
    ts1 = bench.endpoint._mav.signing.timestamp
    # 10 s of simulated time = 1,000,000 ticks of 10 us, plus one tick per message sent
    sent = bench.endpoint.counters.tx_messages
    assert 1_000_000 <= ts1 - ts0 <= 1_000_000 + sent

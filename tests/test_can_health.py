"""CanReceiver health: corrupted, stale, repeated and missing frames are counted; fuzzing never raises."""

from __future__ import annotations

import numpy as np

from protocol.can import (
    BAD_CRC,
    BAD_LENGTH,
    BY_ID,
    CODECS,
    MISSING,
    N_STATUS,
    OK,
    OUT_OF_RANGE,
    REPEATED,
    REPLAYED,
    SATURATED,
    STALE,
    UNKNOWN_ID,
    CanReceiver,
    frames,
)

# Independent reference: bitwise CRC-8 SAE J1850 (no tables).


def _crc_ref(data: bytes) -> int:
    reg = 0xFF
    for byte in data:
        reg ^= byte
        for _ in range(8):
            reg = ((reg << 1) ^ 0x1D) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


def _frame(name: str, values: list[float], counter: int = 0) -> bytes:
    codec = CODECS[name]
    buf = codec.new_buffer()
    codec.encode_into(values, buf, counter)
    return bytes(buf)


def test_reference_crc_agrees_with_the_codec() -> None:
    assert _crc_ref(b"123456789") == 0x4B
    data = _frame("FW_HEARTBEAT", [3.0, 5.0, 2.0, 1.0], 9)
    fid = CODECS["FW_HEARTBEAT"].frame_id
    assert data[-1] == _crc_ref(bytes([fid & 0xFF, fid >> 8]) + data[:-1])


def test_counter_sequence_repeated_missing_and_values() -> None:
    rx = CanReceiver(["SHIFTER_CMD"])
    fid = frames.SHIFTER_CMD.FRAME_ID
    vals = rx.values["SHIFTER_CMD"]
    health = rx.health["SHIFTER_CMD"]
    assert rx.feed(fid, _frame("SHIFTER_CMD", [0.1, 1.0], 0), 0.0) == OK
    assert rx.feed(fid, _frame("SHIFTER_CMD", [0.2, 1.0], 1), 0.1) == OK
    assert vals[frames.SHIFTER_CMD.TARGET_R_MRX] == 0.2
    # same counter again, different content: dropped, values untouched
    assert rx.feed(fid, _frame("SHIFTER_CMD", [-0.2, 1.0], 1), 0.2) == REPEATED
    assert vals[frames.SHIFTER_CMD.TARGET_R_MRX] == 0.2
    # counter 1 -> 5: three frames lost, the frame itself accepted
    assert rx.feed(fid, _frame("SHIFTER_CMD", [0.05, 1.0], 5), 0.3) == MISSING
    assert vals[frames.SHIFTER_CMD.TARGET_R_MRX] == 0.05
    # wrap 15 -> 0 is no gap
    for c in range(6, 16):
        assert rx.feed(fid, _frame("SHIFTER_CMD", [0.0, 1.0], c), 0.4) == OK
    assert rx.feed(fid, _frame("SHIFTER_CMD", [0.0, 1.0], 0), 0.5) == OK
    assert health.counts[REPEATED] == 1 and health.counts[MISSING] == 3
    assert health.counts[OK] == 2 + 1 + 10 + 1
    assert rx.counts == health.counts
    assert rx.node_counts("FIRMWARE") == health.counts
    assert rx.node_counts("AHRS") == [0] * N_STATUS


def test_stale_in_simulated_time_and_resync() -> None:
    rx = CanReceiver(["SHIFTER_CMD", "AHRS_EULER", "DROP_WEIGHT_CMD"])
    period = CODECS["SHIFTER_CMD"].cycle_time_s
    assert period == 0.1
    fid = frames.SHIFTER_CMD.FRAME_ID
    rx.feed(fid, _frame("SHIFTER_CMD", [0.1, 1.0], 4), 1.0)
    shifter = rx.health["SHIFTER_CMD"]
    assert rx.poll(0.1) == 0
    assert rx.poll(1.0 + 0.29) == 1  # AHRS_EULER never arrived: stale 3 periods (0.15 s) after t = 0
    assert rx.health["AHRS_EULER"].stale and not shifter.stale
    assert rx.poll(1.0 + 0.31) == 1 and shifter.stale
    assert rx.poll(5.0) == 0  # counted once per episode
    assert shifter.counts[STALE] == 1
    assert rx.health["DROP_WEIGHT_CMD"].counts[STALE] == 0  # event frames have no timeout
    # after staleness the counter resynchronises: the same counter is accepted, not REPEATED
    assert rx.feed(fid, _frame("SHIFTER_CMD", [0.1, 1.0], 4), 6.0) == OK
    assert not shifter.stale and shifter.age_s(6.5) == 0.5


def test_saturated_and_out_of_range_are_counted() -> None:
    rx = CanReceiver()
    fid = frames.GPS_STATUS.FRAME_ID
    # SATS raw 200 > 64 (Saturate); HDOP raw 20000 > 99.99 (Saturate)
    data = bytes([2, 200]) + (20000).to_bytes(2, "little")
    assert rx.feed(fid, data, 0.0) == SATURATED
    assert rx.values["GPS_STATUS"][frames.GPS_STATUS.SATS] == 64.0
    fix_bad = bytes([7, 5, 0, 0])  # FIX 7 is outside 0..3 (Reject)
    assert rx.feed(fid, fix_bad, 0.1) == OUT_OF_RANGE
    assert rx.health["GPS_STATUS"].counts[SATURATED] == 1
    assert rx.health["GPS_STATUS"].counts[OUT_OF_RANGE] == 1
    assert rx.health["GPS_STATUS"].counts[OK] == 1


def test_100k_random_frames_never_raise_and_are_counted_exactly() -> None:
    rng = np.random.default_rng(20240617)
    rx = CanReceiver()
    known = sorted(BY_ID)
    expected = [0] * N_STATUS
    n = 100_000
    ids = np.where(rng.random(n) < 0.5, rng.choice(known, n), rng.integers(0, 0x800, n))
    lengths = rng.integers(0, 10, n)
    blobs = rng.integers(0, 256, (n, 9), dtype=np.uint8)
    for k in range(n):
        fid = int(ids[k])
        length = int(lengths[k])
        if fid in BY_ID and rng.random() < 0.3:
            length = BY_ID[fid].length  # enough right-length frames to reach the CRC and range checks
        data = blobs[k, :length].tobytes()
        codec = BY_ID.get(fid)
        if codec is not None and codec.has_crc and length == codec.length and rng.random() < 0.5:
            data = data[:-1] + bytes([_crc_ref(bytes([fid & 0xFF, fid >> 8]) + data[:-1])])
        status = rx.feed(fid, data, k * 1e-3)
        # independent expectation for the parts that do not depend on value ranges
        if codec is None:
            assert status == UNKNOWN_ID
        elif length != codec.length:
            assert status == BAD_LENGTH
        elif codec.has_crc and data[-1] != _crc_ref(bytes([fid & 0xFF, fid >> 8]) + data[:-1]):
            assert status == BAD_CRC
        else:
            assert status in (OK, SATURATED, MISSING, OUT_OF_RANGE, REPEATED, REPLAYED)
        expected[status] += 1
    counts = rx.counts
    assert counts[UNKNOWN_ID] == expected[UNKNOWN_ID] == sum(1 for f in ids if int(f) not in BY_ID)
    assert counts[BAD_LENGTH] == expected[BAD_LENGTH] > 0
    assert counts[BAD_CRC] == expected[BAD_CRC] > 0
    assert counts[OUT_OF_RANGE] == expected[OUT_OF_RANGE] > 0
    assert counts[REPEATED] == expected[REPEATED]
    assert counts[REPLAYED] == expected[REPLAYED]
    accepted = expected[OK] + expected[SATURATED] + expected[MISSING]
    assert counts[OK] == accepted > 0
    assert counts[SATURATED] == expected[SATURATED]
    dropped = sum(counts[s] for s in (BAD_LENGTH, BAD_CRC, OUT_OF_RANGE, UNKNOWN_ID, REPEATED, REPLAYED))
    assert dropped + accepted == n
    assert sum(h.counts[BAD_CRC] for h in rx.health.values()) == counts[BAD_CRC]

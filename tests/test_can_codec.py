"""The hot CAN codecs: agreement with cantools, saturation, robustness, no allocation, DBC rules."""

from __future__ import annotations

import gc
import math
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from protocol import enums
from protocol.can import (
    BAD_CRC,
    BAD_LENGTH,
    CODECS,
    DATABASE,
    OK,
    OUT_OF_RANGE,
    SATURATED,
    FrameCodec,
    SignalSpec,
    frame_crc,
    frames,
)

ALL = sorted(CODECS.values(), key=lambda c: c.frame_id)


def _cantools_values(codec: FrameCodec, physical: list[float], counter: int) -> dict[str, float]:
    values = dict(zip(codec.signal_names, physical, strict=True))
    if codec.has_crc:
        values["COUNTER"] = counter
        values["CRC"] = 0
    return values


def _with_crc(codec: FrameCodec, data: bytes) -> bytes:
    if not codec.has_crc:
        return data
    return data[:-1] + bytes([frame_crc(codec.frame_id, data[:-1])])


def _raw_values(codec: FrameCodec) -> st.SearchStrategy[list[int]]:
    return st.tuples(*(st.integers(s.raw_min, s.raw_max) for s in codec.signals)).map(list)


def _physical(spec: SignalSpec, raw: int) -> float:
    return raw * spec.scale + spec.offset


@pytest.mark.parametrize("codec", ALL, ids=lambda c: c.name)
@settings(max_examples=60, deadline=None)
@given(data=st.data(), counter=st.integers(0, 15))
def test_hot_encode_agrees_with_cantools_decode(codec: FrameCodec, data: st.DataObject, counter: int) -> None:
    raws = data.draw(_raw_values(codec))
    values = [_physical(s, r) for s, r in zip(codec.signals, raws, strict=True)]
    buf = codec.new_buffer()
    codec.encode_into(values, buf, counter)
    message = DATABASE.get_message_by_frame_id(codec.frame_id)
    decoded = message.decode(bytes(buf), decode_choices=False)
    for spec, value in zip(codec.signals, values, strict=True):
        assert abs(decoded[spec.name] - value) <= spec.scale * 1.000001, spec.name
    if codec.has_crc:
        assert decoded["COUNTER"] == counter
        assert decoded["CRC"] == frame_crc(codec.frame_id, bytes(buf[:-1]))


@pytest.mark.parametrize("codec", ALL, ids=lambda c: c.name)
@settings(max_examples=60, deadline=None)
@given(data=st.data(), counter=st.integers(0, 15))
def test_cantools_encode_agrees_with_hot_decode(codec: FrameCodec, data: st.DataObject, counter: int) -> None:
    raws = data.draw(_raw_values(codec))
    values = [_physical(s, r) for s, r in zip(codec.signals, raws, strict=True)]
    message = DATABASE.get_message_by_frame_id(codec.frame_id)
    wire = _with_crc(codec, message.encode(_cantools_values(codec, values, counter), strict=False))
    out = codec.new_values()
    assert codec.decode_into(wire, out) == OK
    for spec, value, got in zip(codec.signals, values, out, strict=True):
        assert abs(got - value) <= spec.scale * 1.000001, spec.name
    if codec.has_crc:
        assert codec.last_counter == counter


@pytest.mark.parametrize("codec", ALL, ids=lambda c: c.name)
def test_boundaries_round_trip_exactly_in_raw(codec: FrameCodec) -> None:
    """Minimum and maximum of every signal (signed, scaled, offset, 24-bit) survive a round trip."""
    for attr in ("raw_min", "raw_max"):
        values = [_physical(s, getattr(s, attr)) for s in codec.signals]
        buf = codec.new_buffer()
        codec.encode_into(values, buf, 15)
        message = DATABASE.get_message_by_frame_id(codec.frame_id)
        raw = message.decode(bytes(buf), decode_choices=False, scaling=False)
        for spec in codec.signals:
            assert raw[spec.name] == getattr(spec, attr), spec.name
        out = codec.new_values()
        assert codec.decode_into(bytes(buf), out) == OK


def test_encode_saturates_at_dbc_limits_and_survives_nan_inf() -> None:
    codec = CODECS["SHIFTER_CMD"]
    i = frames.SHIFTER_CMD.TARGET_R_MRX
    buf = codec.new_buffer()
    out = codec.new_values()
    for value, expected in ((5.0, 0.3), (-5.0, -0.3), (math.inf, 0.3), (-math.inf, -0.3), (math.nan, 0.0)):
        vals = codec.new_values()
        vals[i] = value
        codec.encode_into(vals, buf)
        assert codec.decode_into(bytes(buf), out) == OK
        assert out[i] == pytest.approx(expected, abs=1e-9)


def test_wrap_signal_wraps_angles_on_encode() -> None:
    codec = CODECS["ROTATOR_CMD"]
    i = frames.ROTATOR_CMD.TARGET_GAMMA
    buf = codec.new_buffer()
    out = codec.new_values()
    vals = codec.new_values()
    vals[i] = 2 * math.pi + 0.5
    codec.encode_into(vals, buf)
    codec.decode_into(bytes(buf), out)
    assert out[i] == pytest.approx(0.5, abs=2e-4)
    vals[i] = -0.25
    codec.encode_into(vals, buf)
    codec.decode_into(bytes(buf), out)
    assert out[i] == pytest.approx(2 * math.pi - 0.25, abs=2e-4)


def test_decode_rejects_and_saturates_by_policy() -> None:
    # SHIFTER_CMD.TARGET_R_MRX is Reject: raw 4000 (0.4 m) is outside +-0.3 m.
    cmd = CODECS["SHIFTER_CMD"]
    payload = (4000).to_bytes(2, "little", signed=True) + b"\x01\x00"
    wire = payload + bytes([frame_crc(cmd.frame_id, payload)])
    out = cmd.new_values()
    out[0] = 123.0
    assert cmd.decode_into(wire, out) == OUT_OF_RANGE
    assert out[0] == 123.0  # untouched
    # MASS_STATUS.R_MRX is Saturate: clamped to 0.3 m, frame accepted as SATURATED.
    status = CODECS["MASS_STATUS"]
    payload = (4000).to_bytes(2, "little", signed=True) + b"\x00\x00\x00\x00\x00"
    wire = payload + bytes([frame_crc(status.frame_id, payload)])
    out = status.new_values()
    assert status.decode_into(wire, out) == SATURATED
    assert out[frames.MASS_STATUS.R_MRX] == pytest.approx(0.3)


def test_bad_length_and_bad_crc_never_raise_and_leave_values() -> None:
    codec = CODECS["BUOYANCY_CMD"]
    buf = codec.new_buffer()
    vals = codec.new_values()
    vals[frames.BUOYANCY_CMD.TARGET_M_B] = 0.5
    codec.encode_into(vals, buf, 7)
    out = [9.0] * len(vals)
    assert codec.decode_into(bytes(buf[:-1]), out) == BAD_LENGTH
    assert codec.decode_into(bytes(buf) + b"\x00", out) == BAD_LENGTH
    assert codec.decode_into(b"", out) == BAD_LENGTH
    for bit in range(8 * len(buf)):
        corrupt = bytearray(buf)
        corrupt[bit // 8] ^= 1 << (bit % 8)
        assert codec.decode_into(bytes(corrupt), out) == BAD_CRC, bit
    assert out == [9.0] * len(vals)
    assert codec.decode_into(memoryview(bytes(buf)), out) == OK  # any bytes-like input


def test_crc_binds_the_frame_id() -> None:
    """The same payload on another id with the same layout fails: SHIFTER_CMD bytes are no ROTATOR_CMD."""
    shifter, rotator = CODECS["SHIFTER_CMD"], CODECS["ROTATOR_CMD"]
    assert shifter.length == rotator.length
    buf = shifter.new_buffer()
    shifter.encode_into([0.1, 1.0], buf, 3)
    assert rotator.decode_into(bytes(buf), rotator.new_values()) == BAD_CRC


def test_encode_and_decode_allocate_nothing() -> None:
    work = []
    for codec in ALL:
        vals = codec.new_values()
        for i, s in enumerate(codec.signals):
            vals[i] = s.minimum + 0.37 * (s.maximum - s.minimum)
        buf = codec.new_buffer()
        codec.encode_into(vals, buf, 1)
        work.append((codec, vals, buf, bytes(buf)))

    def run(n: int) -> None:
        for k in range(n):
            for codec, vals, buf, data in work:
                codec.encode_into(vals, buf, k & 15)
                codec.decode_into(data, vals)

    run(200)
    gc.collect()
    gc.disable()
    try:
        before = sys.getallocatedblocks()
        run(5000)
        after = sys.getallocatedblocks()
    finally:
        gc.enable()
    assert after - before < 20  # 5000 x 41 frames x 2 calls: ~0 blocks kept


def test_dbc_contract() -> None:
    ids = [c.frame_id for c in ALL]
    assert len(set(ids)) == len(ids)
    assert all(0 < i <= 0x7FF and 1 <= c.length <= 8 for i, c in zip(ids, ALL, strict=True))
    assert all(c.cycle_time_s is not None or c.min_interval_s is not None for c in ALL)
    for c in ALL:
        assert len(c.senders) == 1, f"{c.name}: one sender per id"
    # safety and lockstep frames outrank everything else
    top = {
        "SAFETY_DROP_WEIGHT_CMD",
        "DROP_WEIGHT_CMD",
        "LEAK",
        "DROP_WEIGHT_STATUS",
        "SAFETY_HEARTBEAT",
        "FW_HEARTBEAT",
        "SYNC",
        "STEP_DONE",
    }
    assert max(CODECS[n].frame_id for n in top) < min(c.frame_id for c in ALL if c.name not in top)
    for name in (
        "BUOYANCY_CMD",
        "SHIFTER_CMD",
        "ROTATOR_CMD",
        "LEAK",
        "FW_HEARTBEAT",
        "SAFETY_HEARTBEAT",
        "DROP_WEIGHT_CMD",
        "SAFETY_DROP_WEIGHT_CMD",
        "DROP_WEIGHT_STATUS",
    ):
        assert CODECS[name].has_crc, name


def test_enum_value_tables_match_protocol_enums() -> None:
    mode = next(s for s in CODECS["FW_HEARTBEAT"].signals if s.name == "MODE")
    assert dict(mode.choices) == {m.value: m.name for m in enums.DuvMode}
    for codec in ALL:
        for s in codec.signals:
            if s.name in ("NODE", "SOURCE"):
                named = {k: v for k, v in s.choices.items() if k != 0}
                assert named == {n.value: n.name for n in enums.NodeId}, codec.name
    for node in enums.NodeId:
        assert CODECS[f"NODE_HB_{node.name}"].frame_id == 0x700 + node.value
        assert CODECS[f"DIAG_{node.name}"].frame_id == 0x680 + node.value
    faults = next(s for s in CODECS["FW_HEARTBEAT"].signals if s.name == "FAULTS")
    assert int(max(enums.Fault)) <= faults.raw_max


def test_generated_index_constants_match_codecs() -> None:
    for codec in ALL:
        cls = getattr(frames, codec.name)
        assert (codec.frame_id, codec.length) == (cls.FRAME_ID, cls.LENGTH)
        for i, name in enumerate(codec.signal_names):
            assert getattr(cls, name) == i == codec.index(name)

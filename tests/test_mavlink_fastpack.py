"""firmware_py/mavlink/fastpack.py against pymavlink: the same frames, signed or not, the same codec state.

The vehicle's streamed telemetry goes through :class:`StreamPacker`; a ground station decodes it with
pymavlink. Every streamed message type is packed both ways from the same fields (Hypothesis draws them over
each field's whole wire type) on two codecs in the same state, and the bytes and the state after must match.
"""

from __future__ import annotations

import struct
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import protocol.mavlink as pm
from firmware_py.mavlink import telemetry
from firmware_py.mavlink.fastpack import StreamPacker
from protocol.mavlink.signing import SigningClock, configure_signing

_mod = pm.mavlink_module()

PACKERS: list[StreamPacker] = sorted(
    (v for v in vars(telemetry).values() if isinstance(v, StreamPacker)), key=lambda p: p.msg_id
)

_INTS = {
    "uint8_t": (0, 2**8 - 1),
    "int8_t": (-(2**7), 2**7 - 1),
    "uint16_t": (0, 2**16 - 1),
    "int16_t": (-(2**15), 2**15 - 1),
    "uint32_t": (0, 2**32 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
    "uint64_t": (0, 2**64 - 1),
    "int64_t": (-(2**63), 2**63 - 1),
}


class _Capture:
    def __init__(self) -> None:
        self.frames: list[bytes] = []

    def write(self, buf: bytes | bytearray) -> None:
        self.frames.append(bytes(buf))


def _scalar(kind: str) -> st.SearchStrategy[Any]:
    if kind in _INTS:
        lo, hi = _INTS[kind]
        return st.one_of(st.integers(lo, hi), st.sampled_from([0, lo, hi]))
    if kind == "float":
        return st.one_of(st.floats(width=32), st.sampled_from([0.0, -0.0]))
    if kind == "double":
        return st.floats()
    raise AssertionError(f"field type {kind} is not covered by this test")


def _fields(cls: type[Any]) -> st.SearchStrategy[tuple[Any, ...]]:
    parts = []
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))  # wire order, unlike types
    for name, kind in zip(cls.fieldnames, cls.fieldtypes, strict=True):
        length = lengths[name]
        parts.append(st.lists(_scalar(kind), min_size=length, max_size=length) if length else _scalar(kind))
    return st.tuples(*parts)


def _codec(signed: bool, seq: int, stamp: int) -> Any:
    mav = pm.new_mavlink(7, 1)
    mav.file = _Capture()
    mav.seq = seq
    if signed:
        configure_signing(mav, bytes(range(32)), 3, SigningClock(lambda: 1.8e9))
        mav.signing.timestamp = stamp
    return mav


def _state(mav: Any) -> tuple[Any, ...]:
    return (mav.seq, mav.total_packets_sent, mav.total_bytes_sent, mav.signing.timestamp)


def test_every_streamed_message_has_a_packer() -> None:
    names = {p.cls.msgname for p in PACKERS}
    assert len(PACKERS) == 12
    assert {"ATTITUDE", "HEARTBEAT", "BATTERY_STATUS", "DUV_CTD_SAMPLE", "DUV_ACTUATOR_STATE"} <= names


@pytest.mark.parametrize("packer", PACKERS, ids=[p.cls.msgname for p in PACKERS])
@settings(max_examples=120, deadline=None)
@given(data=st.data())
def test_the_same_frame_and_state_as_pymavlink(packer: StreamPacker, data: st.DataObject) -> None:
    fields = data.draw(_fields(packer.cls))
    signed = data.draw(st.booleans())
    seq = data.draw(st.sampled_from([0, 1, 254, 255]))
    stamp = data.draw(st.integers(0, 2**48 - 2))
    cut = data.draw(st.integers(0, len(packer.defaults)))  # leave out trailing defaulted fields
    args = fields[: len(fields) - cut] if cut else fields
    ref, ours = _codec(signed, seq, stamp), _codec(signed, seq, stamp)
    try:
        ref.send(getattr(ref, packer.encode_name)(*args))
    except (struct.error, OverflowError) as exc:  # a value its wire type cannot hold: both refuse it
        with pytest.raises(type(exc)):
            packer.send(ours, *args)
        return
    packer.send(ours, *args)
    assert ours.file.frames == ref.file.frames
    assert _state(ours) == _state(ref)
    (msg,) = pm.parse_bytes(pm.new_mavlink(200, 1), ours.file.frames[0]) if not signed else (None,)
    if msg is not None:
        assert msg.get_type() == packer.cls.msgname


def test_a_send_callback_gets_the_message_object() -> None:
    """With a send callback set (it wants pymavlink's object), the packer sends through pymavlink."""
    mav = _codec(False, 0, 0)
    seen: list[Any] = []
    mav.set_send_callback(lambda m: seen.append(m))
    packer = next(p for p in PACKERS if p.cls.msgname == "ATTITUDE")
    packer.send(mav, 5, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0)
    assert [m.get_type() for m in seen] == ["ATTITUDE"] and len(mav.file.frames) == 1


def test_char_arrays_are_refused() -> None:
    with pytest.raises(ValueError, match="char arrays"):
        StreamPacker(_mod.MAVLink_statustext_message)

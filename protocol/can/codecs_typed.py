"""The frame codecs: GENERATED from protocol/duv.dbc by ``duv can docs``. Do not edit.

protocol.can.codegen_typed writes it; protocol.can.codec binds its functions to the frame codecs at
import; the native build compiles it. tests/test_can_codegen.py fails when this file is not what the
generator writes for the DBC.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from protocol.can.crc import TABLE8 as _T8
from protocol.can.crc import TABLE16 as _T16

Buffer = bytes | bytearray | memoryview

_CODEC_SAFETY_DROP_WEIGHT_CMD: Any = None
_CODEC_DROP_WEIGHT_CMD: Any = None
_CODEC_LEAK: Any = None
_CODEC_DROP_WEIGHT_STATUS: Any = None
_CODEC_SAFETY_HEARTBEAT: Any = None
_CODEC_FW_HEARTBEAT: Any = None
_CODEC_SYNC: Any = None
_CODEC_BUOYANCY_CMD: Any = None
_CODEC_SHIFTER_CMD: Any = None
_CODEC_ROTATOR_CMD: Any = None
_CODEC_BUOYANCY_STATUS: Any = None
_CODEC_MASS_STATUS: Any = None
_CODEC_DEPTH: Any = None


def bind(codecs: Mapping[str, Any]) -> None:
    """Give each protected frame's decoder its codec: it keeps the rolling counter there."""
    global _CODEC_SAFETY_DROP_WEIGHT_CMD, _CODEC_DROP_WEIGHT_CMD, _CODEC_LEAK, _CODEC_DROP_WEIGHT_STATUS, _CODEC_SAFETY_HEARTBEAT, _CODEC_FW_HEARTBEAT, _CODEC_SYNC, _CODEC_BUOYANCY_CMD, _CODEC_SHIFTER_CMD, _CODEC_ROTATOR_CMD, _CODEC_BUOYANCY_STATUS, _CODEC_MASS_STATUS, _CODEC_DEPTH
    _CODEC_SAFETY_DROP_WEIGHT_CMD = codecs.get("SAFETY_DROP_WEIGHT_CMD")
    _CODEC_DROP_WEIGHT_CMD = codecs.get("DROP_WEIGHT_CMD")
    _CODEC_LEAK = codecs.get("LEAK")
    _CODEC_DROP_WEIGHT_STATUS = codecs.get("DROP_WEIGHT_STATUS")
    _CODEC_SAFETY_HEARTBEAT = codecs.get("SAFETY_HEARTBEAT")
    _CODEC_FW_HEARTBEAT = codecs.get("FW_HEARTBEAT")
    _CODEC_SYNC = codecs.get("SYNC")
    _CODEC_BUOYANCY_CMD = codecs.get("BUOYANCY_CMD")
    _CODEC_SHIFTER_CMD = codecs.get("SHIFTER_CMD")
    _CODEC_ROTATOR_CMD = codecs.get("ROTATOR_CMD")
    _CODEC_BUOYANCY_STATUS = codecs.get("BUOYANCY_STATUS")
    _CODEC_MASS_STATUS = codecs.get("MASS_STATUS")
    _CODEC_DEPTH = codecs.get("DEPTH")


def _rhe(x: float) -> int:
    """``round(x)`` for a finite float: the nearest integer, ties to even.

    Exact: ``t`` is ``floor(x)`` and ``x - t`` is computed without rounding error (both have the exponent of
    ``x`` or smaller), so the comparison with 0.5 sees the float's exact fraction, as ``round()`` does.
    """
    t = int(x)
    if t > x:
        t -= 1
    d = x - t
    if d > 0.5:
        return t + 1
    if d < 0.5:
        return t
    return t + (t & 1)


def encode_SAFETY_DROP_WEIGHT_CMD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 1.0:
        r0 = _rhe(x0)
    elif x0 > 1.0:
        r0 = 1
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 1.0 <= x1 <= 10.0:
        r1 = _rhe(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 1.0:
        r1 = 1
    else:
        r1 = 1
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 62720]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_SAFETY_DROP_WEIGHT_CMD(data: Buffer, values: list[float]) -> int:
    return _decode_SAFETY_DROP_WEIGHT_CMD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_SAFETY_DROP_WEIGHT_CMD(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 62720]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 1:
        return 5
    r1 = b1
    if r1 < 1 or r1 > 10:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_SAFETY_DROP_WEIGHT_CMD.last_counter = b6 & 15
    return st


def encode_DROP_WEIGHT_CMD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 1.0:
        r0 = _rhe(x0)
    elif x0 > 1.0:
        r0 = 1
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 1.0 <= x1 <= 10.0:
        r1 = _rhe(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 1.0:
        r1 = 1
    else:
        r1 = 1
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 47360]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_DROP_WEIGHT_CMD(data: Buffer, values: list[float]) -> int:
    return _decode_DROP_WEIGHT_CMD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DROP_WEIGHT_CMD(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 47360]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 1:
        return 5
    r1 = b1
    if r1 < 1 or r1 > 10:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_DROP_WEIGHT_CMD.last_counter = b6 & 15
    return st


def encode_LEAK(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 255.0:
        r0 = _rhe(x0)
    elif x0 > 255.0:
        r0 = 255
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 100.0:
        r1 = _rhe(x1)
    elif x1 > 100.0:
        r1 = 100
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 65535.0:
        r2 = _rhe(x2)
    elif x2 > 65535.0:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    c = _T16[((b0 << 8) | b1) ^ 27904]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T8[c ^ b4]
    buf[5] = c ^ 255


def decode_LEAK(data: Buffer, values: list[float]) -> int:
    return _decode_LEAK(data if isinstance(data, bytes) else bytes(data), values)


def _decode_LEAK(data: bytes, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    c = _T16[((b0 << 8) | b1) ^ 27904]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T8[c ^ b4]
    if c ^ 255 != data[5]:
        return 4
    st = 0
    r0 = b0
    r1 = b1
    if r1 > 100:
        r1 = 100
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    r2 = b2 | (b3 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_LEAK.last_counter = b4 & 15
    return st


def encode_DROP_WEIGHT_STATUS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 3.0:
        r0 = _rhe(x0)
    elif x0 > 3.0:
        r0 = 3
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 10.0:
        r1 = _rhe(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 65535.0:
        r2 = _rhe(x2)
    elif x2 > 65535.0:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    c = _T16[((b0 << 8) | b1) ^ 8448]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T8[c ^ b4]
    buf[5] = c ^ 255


def decode_DROP_WEIGHT_STATUS(data: Buffer, values: list[float]) -> int:
    return _decode_DROP_WEIGHT_STATUS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DROP_WEIGHT_STATUS(data: bytes, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    c = _T16[((b0 << 8) | b1) ^ 8448]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T8[c ^ b4]
    if c ^ 255 != data[5]:
        return 4
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 3:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 10:
        return 5
    r2 = b2 | (b3 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_DROP_WEIGHT_STATUS.last_counter = b4 & 15
    return st


def encode_SAFETY_HEARTBEAT(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 0.0 <= x0 <= 5.0:
        r0 = _rhe(x0)
    elif x0 > 5.0:
        r0 = 5
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 1.0:
        r1 = _rhe(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 655.35:
        r2 = _rhe(x2 / 0.01)
    elif x2 > 655.35:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 3.0:
        r3 = _rhe(x3)
    elif x3 > 3.0:
        r3 = 3
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = r3 & 255
    b5 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    c = _T16[((b0 << 8) | b1) ^ 55296]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    buf[6] = c ^ 255


def decode_SAFETY_HEARTBEAT(data: Buffer, values: list[float]) -> int:
    return _decode_SAFETY_HEARTBEAT(data if isinstance(data, bytes) else bytes(data), values)


def _decode_SAFETY_HEARTBEAT(data: bytes, values: list[float]) -> int:
    if len(data) != 7:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    c = _T16[((b0 << 8) | b1) ^ 55296]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    if c ^ 255 != data[6]:
        return 4
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 5:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 1:
        return 5
    r2 = b2 | (b3 << 8)
    r3 = b4
    if r3 < 0 or r3 > 3:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 0.01
    values[3] = r3 * 1.0
    _CODEC_SAFETY_HEARTBEAT.last_counter = b5 & 15
    return st


def encode_FW_HEARTBEAT(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 0.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 65535.0:
        r1 = _rhe(x1)
    elif x1 > 65535.0:
        r1 = 65535
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = (r1 >> 8) & 255
    b3 = r2 & 255
    b4 = r3 & 255
    b5 = (r3 >> 8) & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 37888]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_FW_HEARTBEAT(data: Buffer, values: list[float]) -> int:
    return _decode_FW_HEARTBEAT(data if isinstance(data, bytes) else bytes(data), values)


def _decode_FW_HEARTBEAT(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 37888]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 10:
        return 5
    r1 = b1 | (b2 << 8)
    r2 = b3
    r3 = b4 | (b5 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    _CODEC_FW_HEARTBEAT.last_counter = b6 & 15
    return st


def encode_SYNC(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    r0: int
    if 0.0 <= x0 <= 65535.0:
        r0 = _rhe(x0)
    elif x0 > 65535.0:
        r0 = 65535
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 4294967.295:
        r1 = _rhe(x1 / 0.001)
    elif x1 > 4294967.295:
        r1 = 4294967295
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = (r1 >> 16) & 255
    b5 = (r1 >> 24) & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 13312]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_SYNC(data: Buffer, values: list[float]) -> int:
    return _decode_SYNC(data if isinstance(data, bytes) else bytes(data), values)


def _decode_SYNC(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 13312]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    r1 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    values[0] = r0 * 1.0
    values[1] = r1 * 0.001
    _CODEC_SYNC.last_counter = b6 & 15
    return st


def encode_STEP_DONE(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 4294967295.0:
        r0 = _rhe(x0)
    elif x0 > 4294967295.0:
        r0 = 4294967295
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 1.0 <= x2 <= 10.0:
        r2 = _rhe(x2)
    elif x2 > 10.0:
        r2 = 10
    elif x2 < 1.0:
        r2 = 1
    else:
        r2 = 1
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = (r0 >> 16) & 255
    b3 = (r0 >> 24) & 255
    b4 = r1 & 255
    b5 = r2 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5


def decode_STEP_DONE(data: Buffer, values: list[float]) -> int:
    return _decode_STEP_DONE(data if isinstance(data, bytes) else bytes(data), values)


def _decode_STEP_DONE(data: bytes, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    st = 0
    r0 = b0 | (b1 << 8) | (b2 << 16) | (b3 << 24)
    r1 = b4
    r2 = b5
    if r2 < 1 or r2 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    return st


def encode_BUOYANCY_CMD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    r0: int
    if -2.0 <= x0 <= 2.0:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 2.0:
        r0 = 20000
    elif x0 < -2.0:
        r0 = -20000
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 1.0:
        r1 = _rhe(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    c = _T16[((b0 << 8) | b1) ^ 23552]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    buf[4] = c ^ 255


def decode_BUOYANCY_CMD(data: Buffer, values: list[float]) -> int:
    return _decode_BUOYANCY_CMD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_BUOYANCY_CMD(data: bytes, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    c = _T16[((b0 << 8) | b1) ^ 23552]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    if r0 < -20000 or r0 > 20000:
        return 5
    r1 = b2
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_BUOYANCY_CMD.last_counter = b3 & 15
    return st


def encode_SHIFTER_CMD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    r0: int
    if -0.3 <= x0 <= 0.3:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 0.3:
        r0 = 3000
    elif x0 < -0.3:
        r0 = -3000
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 1.0:
        r1 = _rhe(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    c = _T16[((b0 << 8) | b1) ^ 4096]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    buf[4] = c ^ 255


def decode_SHIFTER_CMD(data: Buffer, values: list[float]) -> int:
    return _decode_SHIFTER_CMD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_SHIFTER_CMD(data: bytes, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    c = _T16[((b0 << 8) | b1) ^ 4096]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    if r0 < -3000 or r0 > 3000:
        return 5
    r1 = b2
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_SHIFTER_CMD.last_counter = b3 & 15
    return st


def encode_ROTATOR_CMD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    r0: int
    if -1e15 < x0 < 1e15:
        r0 = (_rhe(x0 / 0.0001)) % 62832
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 1.0:
        r1 = _rhe(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    c = _T16[((b0 << 8) | b1) ^ 50176]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    buf[4] = c ^ 255


def decode_ROTATOR_CMD(data: Buffer, values: list[float]) -> int:
    return _decode_ROTATOR_CMD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_ROTATOR_CMD(data: bytes, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    c = _T16[((b0 << 8) | b1) ^ 50176]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 < 0 or r0 > 62831:
        r0 = (r0 - 0) % 62832 + 0
    r1 = b2
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_ROTATOR_CMD.last_counter = b3 & 15
    return st


def encode_BUOYANCY_STATUS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if -2.0 <= x0 <= 2.0:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 2.0:
        r0 = 20000
    elif x0 < -2.0:
        r0 = -20000
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 3.0:
        r1 = _rhe(x1 / 0.0001)
    elif x1 > 3.0:
        r1 = 30000
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4.0:
        r2 = _rhe(x2)
    elif x2 > 4.0:
        r2 = 4
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = r3 & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 38144]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_BUOYANCY_STATUS(data: Buffer, values: list[float]) -> int:
    return _decode_BUOYANCY_STATUS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_BUOYANCY_STATUS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 38144]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    if r0 > 20000:
        r0 = 20000
        st = 1
    elif r0 < -20000:
        r0 = -20000
        st = 1
    r1 = b2 | (b3 << 8)
    if r1 > 30000:
        r1 = 30000
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    r2 = b4
    if r2 < 0 or r2 > 4:
        return 5
    r3 = b5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    _CODEC_BUOYANCY_STATUS.last_counter = b6 & 15
    return st


def encode_MASS_STATUS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if -0.3 <= x0 <= 0.3:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 0.3:
        r0 = 3000
    elif x0 < -0.3:
        r0 = -3000
    else:
        r0 = 0
    r1: int
    if -1e15 < x1 < 1e15:
        r1 = (_rhe(x1 / 0.0001)) % 62832
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 3.0:
        r2 = _rhe(x2)
    elif x2 > 3.0:
        r2 = 3
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = r3 & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 55552]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_MASS_STATUS(data: Buffer, values: list[float]) -> int:
    return _decode_MASS_STATUS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_MASS_STATUS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 55552]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    if r0 > 3000:
        r0 = 3000
        st = 1
    elif r0 < -3000:
        r0 = -3000
        st = 1
    r1 = b2 | (b3 << 8)
    if r1 < 0 or r1 > 62831:
        r1 = (r1 - 0) % 62832 + 0
    r2 = b4
    if r2 < 0 or r2 > 3:
        return 5
    r3 = b5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    _CODEC_MASS_STATUS.last_counter = b6 & 15
    return st


def encode_DEPTH(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if -10.0 <= x0 <= 7000.0:
        r0 = _rhe((x0 - -10.0) / 0.01)
    elif x0 > 7000.0:
        r0 = 701000
    elif x0 < -10.0:
        r0 = 0
    else:
        r0 = 1000
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 65535.0:
        r2 = _rhe(x2)
    elif x2 > 65535.0:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = (r0 >> 16) & 255
    b3 = r1 & 255
    b4 = r2 & 255
    b5 = (r2 >> 8) & 255
    b6 = counter & 15
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    c = _T16[((b0 << 8) | b1) ^ 31488]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    buf[7] = c ^ 255


def decode_DEPTH(data: Buffer, values: list[float]) -> int:
    return _decode_DEPTH(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DEPTH(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    c = _T16[((b0 << 8) | b1) ^ 31488]
    c = _T16[((b2 << 8) | b3) ^ (c << 8)]
    c = _T16[((b4 << 8) | b5) ^ (c << 8)]
    c = _T8[c ^ b6]
    if c ^ 255 != data[7]:
        return 4
    st = 0
    r0 = b0 | (b1 << 8) | (b2 << 16)
    if r0 > 701000:
        r0 = 701000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
    r1 = b3
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b4 | (b5 << 8)
    values[0] = r0 * 0.01 + -10.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_DEPTH.last_counter = b6 & 15
    return st


def encode_AHRS_QUAT(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if -1.0 <= x0 <= 0.999969482421875:
        r0 = _rhe(x0 / 3.0517578125e-05)
    elif x0 > 0.999969482421875:
        r0 = 32767
    elif x0 < -1.0:
        r0 = -32768
    else:
        r0 = 0
    r1: int
    if -1.0 <= x1 <= 0.999969482421875:
        r1 = _rhe(x1 / 3.0517578125e-05)
    elif x1 > 0.999969482421875:
        r1 = 32767
    elif x1 < -1.0:
        r1 = -32768
    else:
        r1 = 0
    r2: int
    if -1.0 <= x2 <= 0.999969482421875:
        r2 = _rhe(x2 / 3.0517578125e-05)
    elif x2 > 0.999969482421875:
        r2 = 32767
    elif x2 < -1.0:
        r2 = -32768
    else:
        r2 = 0
    r3: int
    if -1.0 <= x3 <= 0.999969482421875:
        r3 = _rhe(x3 / 3.0517578125e-05)
    elif x3 > 0.999969482421875:
        r3 = 32767
    elif x3 < -1.0:
        r3 = -32768
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = (r2 >> 8) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_AHRS_QUAT(data: Buffer, values: list[float]) -> int:
    return _decode_AHRS_QUAT(data if isinstance(data, bytes) else bytes(data), values)


def _decode_AHRS_QUAT(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    r1 = b2 | (b3 << 8)
    if r1 >= 32768:
        r1 -= 65536
    r2 = b4 | (b5 << 8)
    if r2 >= 32768:
        r2 -= 65536
    r3 = b6 | (b7 << 8)
    if r3 >= 32768:
        r3 -= 65536
    values[0] = r0 * 3.0517578125e-05
    values[1] = r1 * 3.0517578125e-05
    values[2] = r2 * 3.0517578125e-05
    values[3] = r3 * 3.0517578125e-05
    return st


def encode_AHRS_EULER(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if -3.1416 <= x0 <= 3.1416:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 3.1416:
        r0 = 31416
    elif x0 < -3.1416:
        r0 = -31416
    else:
        r0 = 0
    r1: int
    if -1.5708 <= x1 <= 1.5708:
        r1 = _rhe(x1 / 0.0001)
    elif x1 > 1.5708:
        r1 = 15708
    elif x1 < -1.5708:
        r1 = -15708
    else:
        r1 = 0
    r2: int
    if -1e15 < x2 < 1e15:
        r2 = (_rhe(x2 / 0.0001)) % 62832
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 4.0:
        r3 = _rhe(x3)
    elif x3 > 4.0:
        r3 = 4
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = (r2 >> 8) & 255
    b6 = r3 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6


def decode_AHRS_EULER(data: Buffer, values: list[float]) -> int:
    return _decode_AHRS_EULER(data if isinstance(data, bytes) else bytes(data), values)


def _decode_AHRS_EULER(data: bytes, values: list[float]) -> int:
    if len(data) != 7:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    if r0 > 31416:
        r0 = 31416
        st = 1
    elif r0 < -31416:
        r0 = -31416
        st = 1
    r1 = b2 | (b3 << 8)
    if r1 >= 32768:
        r1 -= 65536
    if r1 > 15708:
        r1 = 15708
        st = 1
    elif r1 < -15708:
        r1 = -15708
        st = 1
    r2 = b4 | (b5 << 8)
    if r2 < 0 or r2 > 62831:
        r2 = (r2 - 0) % 62832 + 0
    r3 = b6
    if r3 < 0 or r3 > 4:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 0.0001
    values[3] = r3 * 1.0
    return st


def encode_AHRS_RATES(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if -3.2768 <= x0 <= 3.2767:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 3.2767:
        r0 = 32767
    elif x0 < -3.2768:
        r0 = -32768
    else:
        r0 = 0
    r1: int
    if -3.2768 <= x1 <= 3.2767:
        r1 = _rhe(x1 / 0.0001)
    elif x1 > 3.2767:
        r1 = 32767
    elif x1 < -3.2768:
        r1 = -32768
    else:
        r1 = 0
    r2: int
    if -3.2768 <= x2 <= 3.2767:
        r2 = _rhe(x2 / 0.0001)
    elif x2 > 3.2767:
        r2 = 32767
    elif x2 < -3.2768:
        r2 = -32768
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = (r2 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5


def decode_AHRS_RATES(data: Buffer, values: list[float]) -> int:
    return _decode_AHRS_RATES(data if isinstance(data, bytes) else bytes(data), values)


def _decode_AHRS_RATES(data: bytes, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 >= 32768:
        r0 -= 65536
    r1 = b2 | (b3 << 8)
    if r1 >= 32768:
        r1 -= 65536
    r2 = b4 | (b5 << 8)
    if r2 >= 32768:
        r2 -= 65536
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 0.0001
    return st


def encode_CTD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 10.0:
        r0 = _rhe(x0 / 0.0001)
    elif x0 > 10.0:
        r0 = 100000
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if -5.0 <= x1 <= 45.0:
        r1 = _rhe((x1 - -5.0) / 0.001)
    elif x1 > 45.0:
        r1 = 50000
    elif x1 < -5.0:
        r1 = 0
    else:
        r1 = 5000
    r2: int
    if -10.0 <= x2 <= 7000.0:
        r2 = _rhe((x2 - -10.0) / 0.01)
    elif x2 > 7000.0:
        r2 = 701000
    elif x2 < -10.0:
        r2 = 0
    else:
        r2 = 1000
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = (r0 >> 16) & 255
    b3 = r1 & 255
    b4 = (r1 >> 8) & 255
    b5 = r2 & 255
    b6 = (r2 >> 8) & 255
    b7 = (r2 >> 16) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_CTD(data: Buffer, values: list[float]) -> int:
    return _decode_CTD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_CTD(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0 | (b1 << 8) | (b2 << 16)
    if r0 > 100000:
        r0 = 100000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
    r1 = b3 | (b4 << 8)
    if r1 > 50000:
        r1 = 50000
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    r2 = b5 | (b6 << 8) | (b7 << 16)
    if r2 > 701000:
        r2 = 701000
        st = 1
    elif r2 < 0:
        r2 = 0
        st = 1
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.001 + -5.0
    values[2] = r2 * 0.01 + -10.0
    return st


def encode_GPS_POS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    r0: int
    if -90.0 <= x0 <= 90.0:
        r0 = _rhe(x0 / 1e-07)
    elif x0 > 90.0:
        r0 = 900000000
    elif x0 < -90.0:
        r0 = -900000000
    else:
        r0 = 0
    r1: int
    if -180.0 <= x1 <= 180.0:
        r1 = _rhe(x1 / 1e-07)
    elif x1 > 180.0:
        r1 = 1800000000
    elif x1 < -180.0:
        r1 = -1800000000
    else:
        r1 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = (r0 >> 16) & 255
    b3 = (r0 >> 24) & 255
    b4 = r1 & 255
    b5 = (r1 >> 8) & 255
    b6 = (r1 >> 16) & 255
    b7 = (r1 >> 24) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_GPS_POS(data: Buffer, values: list[float]) -> int:
    return _decode_GPS_POS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_GPS_POS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0 | (b1 << 8) | (b2 << 16) | (b3 << 24)
    if r0 >= 2147483648:
        r0 -= 4294967296
    if r0 < -900000000 or r0 > 900000000:
        return 5
    r1 = b4 | (b5 << 8) | (b6 << 16) | (b7 << 24)
    if r1 >= 2147483648:
        r1 -= 4294967296
    if r1 < -1800000000 or r1 > 1800000000:
        return 5
    values[0] = r0 * 1e-07
    values[1] = r1 * 1e-07
    return st


def encode_GPS_STATUS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    r0: int
    if 0.0 <= x0 <= 3.0:
        r0 = _rhe(x0)
    elif x0 > 3.0:
        r0 = 3
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if 0.0 <= x1 <= 64.0:
        r1 = _rhe(x1)
    elif x1 > 64.0:
        r1 = 64
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 99.99:
        r2 = _rhe(x2 / 0.01)
    elif x2 > 99.99:
        r2 = 9999
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3


def decode_GPS_STATUS(data: Buffer, values: list[float]) -> int:
    return _decode_GPS_STATUS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_GPS_STATUS(data: bytes, values: list[float]) -> int:
    if len(data) != 4:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    st = 0
    r0 = b0
    if r0 < 0 or r0 > 3:
        return 5
    r1 = b1
    if r1 > 64:
        r1 = 64
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    r2 = b2 | (b3 << 8)
    if r2 > 9999:
        r2 = 9999
        st = 1
    elif r2 < 0:
        r2 = 0
        st = 1
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 0.01
    return st


def encode_POWER(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 0.0 <= x0 <= 60.0:
        r0 = _rhe(x0 / 0.001)
    elif x0 > 60.0:
        r0 = 60000
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    r1: int
    if -32.768 <= x1 <= 32.767:
        r1 = _rhe(x1 / 0.001)
    elif x1 > 32.767:
        r1 = 32767
    elif x1 < -32.768:
        r1 = -32768
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 6553.5:
        r2 = _rhe(x2 / 0.1)
    elif x2 > 6553.5:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 100.0:
        r3 = _rhe(x3 / 0.5)
    elif x3 > 100.0:
        r3 = 200
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = (r0 >> 8) & 255
    b2 = r1 & 255
    b3 = (r1 >> 8) & 255
    b4 = r2 & 255
    b5 = (r2 >> 8) & 255
    b6 = r3 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6


def decode_POWER(data: Buffer, values: list[float]) -> int:
    return _decode_POWER(data if isinstance(data, bytes) else bytes(data), values)


def _decode_POWER(data: bytes, values: list[float]) -> int:
    if len(data) != 7:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    st = 0
    r0 = b0 | (b1 << 8)
    if r0 > 60000:
        r0 = 60000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
    r1 = b2 | (b3 << 8)
    if r1 >= 32768:
        r1 -= 65536
    r2 = b4 | (b5 << 8)
    r3 = b6
    if r3 > 200:
        r3 = 200
        st = 1
    elif r3 < 0:
        r3 = 0
        st = 1
    values[0] = r0 * 0.001
    values[1] = r1 * 0.001
    values[2] = r2 * 0.1
    values[3] = r3 * 0.5
    return st


def encode_DIAG_FIRMWARE(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_FIRMWARE(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_FIRMWARE(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_FIRMWARE(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_SAFETY(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_SAFETY(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_SAFETY(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_SAFETY(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_BUOYANCY(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_BUOYANCY(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_BUOYANCY(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_BUOYANCY(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_MASS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_MASS(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_MASS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_MASS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_DEPTH(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_DEPTH(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_DEPTH(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_DEPTH(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_AHRS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_AHRS(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_AHRS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_AHRS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_CTD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_CTD(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_CTD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_CTD(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_GPS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_GPS(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_GPS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_GPS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_POWER(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_POWER(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_POWER(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_POWER(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_PLANT_CLOCK(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    x4: float = values[4]
    x5: float = values[5]
    x6: float = values[6]
    x7: float = values[7]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 255.0:
        r1 = _rhe(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 255.0:
        r2 = _rhe(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 255.0:
        r3 = _rhe(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    r4: int
    if 0.0 <= x4 <= 255.0:
        r4 = _rhe(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    r5: int
    if 0.0 <= x5 <= 255.0:
        r5 = _rhe(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    r6: int
    if 0.0 <= x6 <= 255.0:
        r6 = _rhe(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    r7: int
    if 0.0 <= x7 <= 255.0:
        r7 = _rhe(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = r3 & 255
    b4 = r4 & 255
    b5 = r5 & 255
    b6 = r6 & 255
    b7 = r7 & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_DIAG_PLANT_CLOCK(data: Buffer, values: list[float]) -> int:
    return _decode_DIAG_PLANT_CLOCK(data if isinstance(data, bytes) else bytes(data), values)


def _decode_DIAG_PLANT_CLOCK(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    r2 = b2
    r3 = b3
    r4 = b4
    r5 = b5
    r6 = b6
    r7 = b7
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_NODE_HB_FIRMWARE(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_FIRMWARE(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_FIRMWARE(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_FIRMWARE(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_SAFETY(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_SAFETY(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_SAFETY(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_SAFETY(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_BUOYANCY(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_BUOYANCY(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_BUOYANCY(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_BUOYANCY(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_MASS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_MASS(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_MASS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_MASS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_DEPTH(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_DEPTH(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_DEPTH(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_DEPTH(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_AHRS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_AHRS(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_AHRS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_AHRS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_CTD(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_CTD(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_CTD(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_CTD(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_GPS(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_GPS(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_GPS(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_GPS(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_POWER(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_POWER(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_POWER(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_POWER(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_PLANT_CLOCK(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:
    x0: float = values[0]
    x1: float = values[1]
    x2: float = values[2]
    x3: float = values[3]
    r0: int
    if 1.0 <= x0 <= 10.0:
        r0 = _rhe(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    r1: int
    if 0.0 <= x1 <= 4.0:
        r1 = _rhe(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    r2: int
    if 0.0 <= x2 <= 4294967295.0:
        r2 = _rhe(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    r3: int
    if 0.0 <= x3 <= 65535.0:
        r3 = _rhe(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    b0 = r0 & 255
    b1 = r1 & 255
    b2 = r2 & 255
    b3 = (r2 >> 8) & 255
    b4 = (r2 >> 16) & 255
    b5 = (r2 >> 24) & 255
    b6 = r3 & 255
    b7 = (r3 >> 8) & 255
    buf[0] = b0
    buf[1] = b1
    buf[2] = b2
    buf[3] = b3
    buf[4] = b4
    buf[5] = b5
    buf[6] = b6
    buf[7] = b7


def decode_NODE_HB_PLANT_CLOCK(data: Buffer, values: list[float]) -> int:
    return _decode_NODE_HB_PLANT_CLOCK(data if isinstance(data, bytes) else bytes(data), values)


def _decode_NODE_HB_PLANT_CLOCK(data: bytes, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    b0 = data[0]
    b1 = data[1]
    b2 = data[2]
    b3 = data[3]
    b4 = data[4]
    b5 = data[5]
    b6 = data[6]
    b7 = data[7]
    st = 0
    r0 = b0
    if r0 < 1 or r0 > 10:
        return 5
    r1 = b1
    if r1 < 0 or r1 > 4:
        return 5
    r2 = b2 | (b3 << 8) | (b4 << 16) | (b5 << 24)
    r3 = b6 | (b7 << 8)
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st

"""The frame codecs as one module: GENERATED from protocol/duv.dbc by ``duv can docs``.

Do not edit. Each function is the source protocol.can.codec generates for a frame at import
(``FrameCodec.source``), with its struct and CRC helpers as module globals and type annotations, so
that the native build (duv_native) compiles it. protocol.can.codec uses these functions only while
``SOURCE_SHA256`` equals the digest of its own generated sources; the two are the same code.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping
from typing import Any, Final

from protocol.can.crc import TABLE8 as _T8
from protocol.can.crc import TABLE16 as _T16

SOURCE_SHA256: Final = "20bfc24d12a4cfb71a00ca6ff20360f5a7a6af76f6b0e44f4762d836ca761512"

Buffer = bytes | bytearray | memoryview

_CRC_WORDS_4 = struct.Struct(">HB").unpack_from
_CRC_WORDS_5 = struct.Struct(">HH").unpack_from
_CRC_WORDS_6 = struct.Struct(">HHB").unpack_from
_CRC_WORDS_8 = struct.Struct(">HHHB").unpack_from
_PACK_SAFETY_DROP_WEIGHT_CMD = struct.Struct("<BBIB").pack_into
_UNPACK_SAFETY_DROP_WEIGHT_CMD = struct.Struct("<BBIB").unpack_from
_PACK_DROP_WEIGHT_CMD = struct.Struct("<BBIB").pack_into
_UNPACK_DROP_WEIGHT_CMD = struct.Struct("<BBIB").unpack_from
_PACK_LEAK = struct.Struct("<BBB").pack_into
_UNPACK_LEAK = struct.Struct("<BBB").unpack_from
_PACK_DROP_WEIGHT_STATUS = struct.Struct("<BBB").pack_into
_UNPACK_DROP_WEIGHT_STATUS = struct.Struct("<BBB").unpack_from
_PACK_SAFETY_HEARTBEAT = struct.Struct("<BBHB").pack_into
_UNPACK_SAFETY_HEARTBEAT = struct.Struct("<BBHB").unpack_from
_PACK_FW_HEARTBEAT = struct.Struct("<BHBB").pack_into
_UNPACK_FW_HEARTBEAT = struct.Struct("<BHBB").unpack_from
_PACK_SYNC = struct.Struct("<HIB").pack_into
_UNPACK_SYNC = struct.Struct("<HIB").unpack_from
_PACK_STEP_DONE = struct.Struct("<IBB").pack_into
_UNPACK_STEP_DONE = struct.Struct("<IBB").unpack_from
_PACK_BUOYANCY_CMD = struct.Struct("<hBB").pack_into
_UNPACK_BUOYANCY_CMD = struct.Struct("<hBB").unpack_from
_PACK_SHIFTER_CMD = struct.Struct("<hBB").pack_into
_UNPACK_SHIFTER_CMD = struct.Struct("<hBB").unpack_from
_PACK_ROTATOR_CMD = struct.Struct("<HBB").pack_into
_UNPACK_ROTATOR_CMD = struct.Struct("<HBB").unpack_from
_PACK_BUOYANCY_STATUS = struct.Struct("<hHBBB").pack_into
_UNPACK_BUOYANCY_STATUS = struct.Struct("<hHBBB").unpack_from
_PACK_MASS_STATUS = struct.Struct("<hHBBB").pack_into
_UNPACK_MASS_STATUS = struct.Struct("<hHBBB").unpack_from
_PACK_DEPTH = struct.Struct("<HBBB").pack_into
_UNPACK_DEPTH = struct.Struct("<HBBB").unpack_from
_PACK_AHRS_QUAT = struct.Struct("<hhhh").pack_into
_UNPACK_AHRS_QUAT = struct.Struct("<hhhh").unpack_from
_PACK_AHRS_EULER = struct.Struct("<hhHB").pack_into
_UNPACK_AHRS_EULER = struct.Struct("<hhHB").unpack_from
_PACK_AHRS_RATES = struct.Struct("<hhh").pack_into
_UNPACK_AHRS_RATES = struct.Struct("<hhh").unpack_from
_PACK_CTD = struct.Struct("<HBHHB").pack_into
_UNPACK_CTD = struct.Struct("<HBHHB").unpack_from
_PACK_GPS_POS = struct.Struct("<ii").pack_into
_UNPACK_GPS_POS = struct.Struct("<ii").unpack_from
_PACK_GPS_STATUS = struct.Struct("<BBH").pack_into
_UNPACK_GPS_STATUS = struct.Struct("<BBH").unpack_from
_PACK_POWER = struct.Struct("<HhHB").pack_into
_UNPACK_POWER = struct.Struct("<HhHB").unpack_from
_PACK_DIAG_FIRMWARE = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_FIRMWARE = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_SAFETY = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_SAFETY = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_BUOYANCY = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_BUOYANCY = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_MASS = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_MASS = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_DEPTH = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_DEPTH = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_AHRS = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_AHRS = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_CTD = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_CTD = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_GPS = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_GPS = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_POWER = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_POWER = struct.Struct("<BBBBBBBB").unpack_from
_PACK_DIAG_PLANT_CLOCK = struct.Struct("<BBBBBBBB").pack_into
_UNPACK_DIAG_PLANT_CLOCK = struct.Struct("<BBBBBBBB").unpack_from
_PACK_NODE_HB_FIRMWARE = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_FIRMWARE = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_SAFETY = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_SAFETY = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_BUOYANCY = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_BUOYANCY = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_MASS = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_MASS = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_DEPTH = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_DEPTH = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_AHRS = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_AHRS = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_CTD = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_CTD = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_GPS = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_GPS = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_POWER = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_POWER = struct.Struct("<BBIH").unpack_from
_PACK_NODE_HB_PLANT_CLOCK = struct.Struct("<BBIH").pack_into
_UNPACK_NODE_HB_PLANT_CLOCK = struct.Struct("<BBIH").unpack_from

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
    """Give each protected frame's decoder its codec (it keeps the rolling counter there)."""
    global _CODEC_SAFETY_DROP_WEIGHT_CMD, _CODEC_DROP_WEIGHT_CMD, _CODEC_LEAK, _CODEC_DROP_WEIGHT_STATUS, _CODEC_SAFETY_HEARTBEAT, _CODEC_FW_HEARTBEAT, _CODEC_SYNC, _CODEC_BUOYANCY_CMD, _CODEC_SHIFTER_CMD, _CODEC_ROTATOR_CMD, _CODEC_BUOYANCY_STATUS, _CODEC_MASS_STATUS, _CODEC_DEPTH
    _CODEC_SAFETY_DROP_WEIGHT_CMD = codecs["SAFETY_DROP_WEIGHT_CMD"]
    _CODEC_DROP_WEIGHT_CMD = codecs["DROP_WEIGHT_CMD"]
    _CODEC_LEAK = codecs["LEAK"]
    _CODEC_DROP_WEIGHT_STATUS = codecs["DROP_WEIGHT_STATUS"]
    _CODEC_SAFETY_HEARTBEAT = codecs["SAFETY_HEARTBEAT"]
    _CODEC_FW_HEARTBEAT = codecs["FW_HEARTBEAT"]
    _CODEC_SYNC = codecs["SYNC"]
    _CODEC_BUOYANCY_CMD = codecs["BUOYANCY_CMD"]
    _CODEC_SHIFTER_CMD = codecs["SHIFTER_CMD"]
    _CODEC_ROTATOR_CMD = codecs["ROTATOR_CMD"]
    _CODEC_BUOYANCY_STATUS = codecs["BUOYANCY_STATUS"]
    _CODEC_MASS_STATUS = codecs["MASS_STATUS"]
    _CODEC_DEPTH = codecs["DEPTH"]


def encode_SAFETY_DROP_WEIGHT_CMD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 1.0:
        r0 = round(x0)
    elif x0 > 1.0:
        r0 = 1
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 1.0 <= x1 <= 10.0:
        r1 = round(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 1.0:
        r1 = 1
    else:
        r1 = 1
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    _PACK_SAFETY_DROP_WEIGHT_CMD(buf, 0, r0, r1, r2, counter & 15)
    w0, w1, w2, wb = _CRC_WORDS_8(buf, 0)
    c = _T16[w0 ^ 62720]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[7] = c ^ 255


def decode_SAFETY_DROP_WEIGHT_CMD(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    w0, w1, w2, wb = _CRC_WORDS_8(data, 0)
    c = _T16[w0 ^ 62720]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[7]:
        return 4
    r0, r1, r2, rc = _UNPACK_SAFETY_DROP_WEIGHT_CMD(data, 0)
    st = 0
    if r0 < 0 or r0 > 1:
        return 5
    if r1 < 1 or r1 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_SAFETY_DROP_WEIGHT_CMD.last_counter = rc & 15
    return st


def encode_DROP_WEIGHT_CMD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 1.0:
        r0 = round(x0)
    elif x0 > 1.0:
        r0 = 1
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 1.0 <= x1 <= 10.0:
        r1 = round(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 1.0:
        r1 = 1
    else:
        r1 = 1
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    _PACK_DROP_WEIGHT_CMD(buf, 0, r0, r1, r2, counter & 15)
    w0, w1, w2, wb = _CRC_WORDS_8(buf, 0)
    c = _T16[w0 ^ 47360]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[7] = c ^ 255


def decode_DROP_WEIGHT_CMD(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    w0, w1, w2, wb = _CRC_WORDS_8(data, 0)
    c = _T16[w0 ^ 47360]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[7]:
        return 4
    r0, r1, r2, rc = _UNPACK_DROP_WEIGHT_CMD(data, 0)
    st = 0
    if r0 < 0 or r0 > 1:
        return 5
    if r1 < 1 or r1 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_DROP_WEIGHT_CMD.last_counter = rc & 15
    return st


def encode_LEAK(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if 0.0 <= x0 <= 255.0:
        r0 = round(x0)
    elif x0 > 255.0:
        r0 = 255
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 100.0:
        r1 = round(x1)
    elif x1 > 100.0:
        r1 = 100
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_LEAK(buf, 0, r0, r1, counter & 15)
    w0, wb = _CRC_WORDS_4(buf, 0)
    c = _T16[w0 ^ 27904]
    c = _T8[c ^ wb]
    buf[3] = c ^ 255


def decode_LEAK(data: Buffer, values: list[float]) -> int:
    if len(data) != 4:
        return 3
    w0, wb = _CRC_WORDS_4(data, 0)
    c = _T16[w0 ^ 27904]
    c = _T8[c ^ wb]
    if c ^ 255 != data[3]:
        return 4
    r0, r1, rc = _UNPACK_LEAK(data, 0)
    st = 0
    if r1 > 100:
        r1 = 100
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    _CODEC_LEAK.last_counter = rc & 15
    return st


def encode_DROP_WEIGHT_STATUS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if 0.0 <= x0 <= 3.0:
        r0 = round(x0)
    elif x0 > 3.0:
        r0 = 3
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 10.0:
        r1 = round(x1)
    elif x1 > 10.0:
        r1 = 10
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_DROP_WEIGHT_STATUS(buf, 0, r0, r1, counter & 15)
    w0, wb = _CRC_WORDS_4(buf, 0)
    c = _T16[w0 ^ 8448]
    c = _T8[c ^ wb]
    buf[3] = c ^ 255


def decode_DROP_WEIGHT_STATUS(data: Buffer, values: list[float]) -> int:
    if len(data) != 4:
        return 3
    w0, wb = _CRC_WORDS_4(data, 0)
    c = _T16[w0 ^ 8448]
    c = _T8[c ^ wb]
    if c ^ 255 != data[3]:
        return 4
    r0, r1, rc = _UNPACK_DROP_WEIGHT_STATUS(data, 0)
    st = 0
    if r0 < 0 or r0 > 3:
        return 5
    if r1 < 0 or r1 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    _CODEC_DROP_WEIGHT_STATUS.last_counter = rc & 15
    return st


def encode_SAFETY_HEARTBEAT(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 4.0:
        r0 = round(x0)
    elif x0 > 4.0:
        r0 = 4
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 1.0:
        r1 = round(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 655.35:
        r2 = round(x2 / 0.01)
    elif x2 > 655.35:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    _PACK_SAFETY_HEARTBEAT(buf, 0, r0, r1, r2, counter & 15)
    w0, w1, wb = _CRC_WORDS_6(buf, 0)
    c = _T16[w0 ^ 55296]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[5] = c ^ 255


def decode_SAFETY_HEARTBEAT(data: Buffer, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    w0, w1, wb = _CRC_WORDS_6(data, 0)
    c = _T16[w0 ^ 55296]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[5]:
        return 4
    r0, r1, r2, rc = _UNPACK_SAFETY_HEARTBEAT(data, 0)
    st = 0
    if r0 < 0 or r0 > 4:
        return 5
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 0.01
    _CODEC_SAFETY_HEARTBEAT.last_counter = rc & 15
    return st


def encode_FW_HEARTBEAT(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 65535.0:
        r1 = round(x1)
    elif x1 > 65535.0:
        r1 = 65535
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    _PACK_FW_HEARTBEAT(buf, 0, r0, r1, r2, counter & 15)
    w0, w1, wb = _CRC_WORDS_6(buf, 0)
    c = _T16[w0 ^ 37888]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[5] = c ^ 255


def decode_FW_HEARTBEAT(data: Buffer, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    w0, w1, wb = _CRC_WORDS_6(data, 0)
    c = _T16[w0 ^ 37888]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[5]:
        return 4
    r0, r1, r2, rc = _UNPACK_FW_HEARTBEAT(data, 0)
    st = 0
    if r0 < 0 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    _CODEC_FW_HEARTBEAT.last_counter = rc & 15
    return st


def encode_SYNC(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if 0.0 <= x0 <= 65535.0:
        r0 = round(x0)
    elif x0 > 65535.0:
        r0 = 65535
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 4294967.295:
        r1 = round(x1 / 0.001)
    elif x1 > 4294967.295:
        r1 = 4294967295
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_SYNC(buf, 0, r0, r1, counter & 15)
    w0, w1, w2, wb = _CRC_WORDS_8(buf, 0)
    c = _T16[w0 ^ 13312]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[7] = c ^ 255


def decode_SYNC(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    w0, w1, w2, wb = _CRC_WORDS_8(data, 0)
    c = _T16[w0 ^ 13312]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[7]:
        return 4
    r0, r1, rc = _UNPACK_SYNC(data, 0)
    st = 0
    values[0] = r0 * 1.0
    values[1] = r1 * 0.001
    _CODEC_SYNC.last_counter = rc & 15
    return st


def encode_STEP_DONE(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 4294967295.0:
        r0 = round(x0)
    elif x0 > 4294967295.0:
        r0 = 4294967295
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 1.0 <= x2 <= 10.0:
        r2 = round(x2)
    elif x2 > 10.0:
        r2 = 10
    elif x2 < 1.0:
        r2 = 1
    else:
        r2 = 1
    _PACK_STEP_DONE(buf, 0, r0, r1, r2)


def decode_STEP_DONE(data: Buffer, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    r0, r1, r2 = _UNPACK_STEP_DONE(data, 0)
    st = 0
    if r2 < 1 or r2 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    return st


def encode_BUOYANCY_CMD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if -2.0 <= x0 <= 2.0:
        r0 = round(x0 / 0.0001)
    elif x0 > 2.0:
        r0 = 20000
    elif x0 < -2.0:
        r0 = -20000
    else:
        r0 = 0
    if 0.0 <= x1 <= 1.0:
        r1 = round(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_BUOYANCY_CMD(buf, 0, r0, r1, counter & 15)
    w0, w1 = _CRC_WORDS_5(buf, 0)
    c = _T16[w0 ^ 23552]
    c = _T16[w1 ^ (c << 8)]
    buf[4] = c ^ 255


def decode_BUOYANCY_CMD(data: Buffer, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    w0, w1 = _CRC_WORDS_5(data, 0)
    c = _T16[w0 ^ 23552]
    c = _T16[w1 ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    r0, r1, rc = _UNPACK_BUOYANCY_CMD(data, 0)
    st = 0
    if r0 < -20000 or r0 > 20000:
        return 5
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_BUOYANCY_CMD.last_counter = rc & 15
    return st


def encode_SHIFTER_CMD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if -0.3 <= x0 <= 0.3:
        r0 = round(x0 / 0.0001)
    elif x0 > 0.3:
        r0 = 3000
    elif x0 < -0.3:
        r0 = -3000
    else:
        r0 = 0
    if 0.0 <= x1 <= 1.0:
        r1 = round(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_SHIFTER_CMD(buf, 0, r0, r1, counter & 15)
    w0, w1 = _CRC_WORDS_5(buf, 0)
    c = _T16[w0 ^ 4096]
    c = _T16[w1 ^ (c << 8)]
    buf[4] = c ^ 255


def decode_SHIFTER_CMD(data: Buffer, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    w0, w1 = _CRC_WORDS_5(data, 0)
    c = _T16[w0 ^ 4096]
    c = _T16[w1 ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    r0, r1, rc = _UNPACK_SHIFTER_CMD(data, 0)
    st = 0
    if r0 < -3000 or r0 > 3000:
        return 5
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_SHIFTER_CMD.last_counter = rc & 15
    return st


def encode_ROTATOR_CMD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if -1e15 < x0 < 1e15:
        r0 = (round(x0 / 0.0001)) % 62832
    else:
        r0 = 0
    if 0.0 <= x1 <= 1.0:
        r1 = round(x1)
    elif x1 > 1.0:
        r1 = 1
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_ROTATOR_CMD(buf, 0, r0, r1, counter & 15)
    w0, w1 = _CRC_WORDS_5(buf, 0)
    c = _T16[w0 ^ 50176]
    c = _T16[w1 ^ (c << 8)]
    buf[4] = c ^ 255


def decode_ROTATOR_CMD(data: Buffer, values: list[float]) -> int:
    if len(data) != 5:
        return 3
    w0, w1 = _CRC_WORDS_5(data, 0)
    c = _T16[w0 ^ 50176]
    c = _T16[w1 ^ (c << 8)]
    if c ^ 255 != data[4]:
        return 4
    r0, r1, rc = _UNPACK_ROTATOR_CMD(data, 0)
    st = 0
    if r0 < 0 or r0 > 62831:
        r0 = (r0 - 0) % 62832 + 0
    if r1 < 0 or r1 > 1:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 1.0
    _CODEC_ROTATOR_CMD.last_counter = rc & 15
    return st


def encode_BUOYANCY_STATUS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if -2.0 <= x0 <= 2.0:
        r0 = round(x0 / 0.0001)
    elif x0 > 2.0:
        r0 = 20000
    elif x0 < -2.0:
        r0 = -20000
    else:
        r0 = 0
    if 0.0 <= x1 <= 3.0:
        r1 = round(x1 / 0.0001)
    elif x1 > 3.0:
        r1 = 30000
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4.0:
        r2 = round(x2)
    elif x2 > 4.0:
        r2 = 4
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_BUOYANCY_STATUS(buf, 0, r0, r1, r2, r3, counter & 15)
    w0, w1, w2, wb = _CRC_WORDS_8(buf, 0)
    c = _T16[w0 ^ 38144]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[7] = c ^ 255


def decode_BUOYANCY_STATUS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    w0, w1, w2, wb = _CRC_WORDS_8(data, 0)
    c = _T16[w0 ^ 38144]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[7]:
        return 4
    r0, r1, r2, r3, rc = _UNPACK_BUOYANCY_STATUS(data, 0)
    st = 0
    if r0 > 20000:
        r0 = 20000
        st = 1
    elif r0 < -20000:
        r0 = -20000
        st = 1
    if r1 > 30000:
        r1 = 30000
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    if r2 < 0 or r2 > 4:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    _CODEC_BUOYANCY_STATUS.last_counter = rc & 15
    return st


def encode_MASS_STATUS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if -0.3 <= x0 <= 0.3:
        r0 = round(x0 / 0.0001)
    elif x0 > 0.3:
        r0 = 3000
    elif x0 < -0.3:
        r0 = -3000
    else:
        r0 = 0
    if -1e15 < x1 < 1e15:
        r1 = (round(x1 / 0.0001)) % 62832
    else:
        r1 = 0
    if 0.0 <= x2 <= 3.0:
        r2 = round(x2)
    elif x2 > 3.0:
        r2 = 3
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_MASS_STATUS(buf, 0, r0, r1, r2, r3, counter & 15)
    w0, w1, w2, wb = _CRC_WORDS_8(buf, 0)
    c = _T16[w0 ^ 55552]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[7] = c ^ 255


def decode_MASS_STATUS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    w0, w1, w2, wb = _CRC_WORDS_8(data, 0)
    c = _T16[w0 ^ 55552]
    c = _T16[w1 ^ (c << 8)]
    c = _T16[w2 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[7]:
        return 4
    r0, r1, r2, r3, rc = _UNPACK_MASS_STATUS(data, 0)
    st = 0
    if r0 > 3000:
        r0 = 3000
        st = 1
    elif r0 < -3000:
        r0 = -3000
        st = 1
    if r1 < 0 or r1 > 62831:
        r1 = (r1 - 0) % 62832 + 0
    if r2 < 0 or r2 > 3:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    _CODEC_MASS_STATUS.last_counter = rc & 15
    return st


def encode_DEPTH(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if -10.0 <= x0 <= 7000.0:
        r0 = round((x0 - -10.0) / 0.01)
    elif x0 > 7000.0:
        r0 = 701000
    elif x0 < -10.0:
        r0 = 0
    else:
        r0 = 1000
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    _PACK_DEPTH(buf, 0, r0 & 65535, r0 >> 16, r1, counter & 15)
    w0, w1, wb = _CRC_WORDS_6(buf, 0)
    c = _T16[w0 ^ 31488]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    buf[5] = c ^ 255


def decode_DEPTH(data: Buffer, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    w0, w1, wb = _CRC_WORDS_6(data, 0)
    c = _T16[w0 ^ 31488]
    c = _T16[w1 ^ (c << 8)]
    c = _T8[c ^ wb]
    if c ^ 255 != data[5]:
        return 4
    r0, h0, r1, rc = _UNPACK_DEPTH(data, 0)
    st = 0
    r0 += h0 << 16
    if r0 > 701000:
        r0 = 701000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 0.01 + -10.0
    values[1] = r1 * 1.0
    _CODEC_DEPTH.last_counter = rc & 15
    return st


def encode_AHRS_QUAT(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if -1.0 <= x0 <= 0.999969482421875:
        r0 = round(x0 / 3.0517578125e-05)
    elif x0 > 0.999969482421875:
        r0 = 32767
    elif x0 < -1.0:
        r0 = -32768
    else:
        r0 = 0
    if -1.0 <= x1 <= 0.999969482421875:
        r1 = round(x1 / 3.0517578125e-05)
    elif x1 > 0.999969482421875:
        r1 = 32767
    elif x1 < -1.0:
        r1 = -32768
    else:
        r1 = 0
    if -1.0 <= x2 <= 0.999969482421875:
        r2 = round(x2 / 3.0517578125e-05)
    elif x2 > 0.999969482421875:
        r2 = 32767
    elif x2 < -1.0:
        r2 = -32768
    else:
        r2 = 0
    if -1.0 <= x3 <= 0.999969482421875:
        r3 = round(x3 / 3.0517578125e-05)
    elif x3 > 0.999969482421875:
        r3 = 32767
    elif x3 < -1.0:
        r3 = -32768
    else:
        r3 = 0
    _PACK_AHRS_QUAT(buf, 0, r0, r1, r2, r3)


def decode_AHRS_QUAT(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_AHRS_QUAT(data, 0)
    st = 0
    values[0] = r0 * 3.0517578125e-05
    values[1] = r1 * 3.0517578125e-05
    values[2] = r2 * 3.0517578125e-05
    values[3] = r3 * 3.0517578125e-05
    return st


def encode_AHRS_EULER(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if -3.1416 <= x0 <= 3.1416:
        r0 = round(x0 / 0.0001)
    elif x0 > 3.1416:
        r0 = 31416
    elif x0 < -3.1416:
        r0 = -31416
    else:
        r0 = 0
    if -1.5708 <= x1 <= 1.5708:
        r1 = round(x1 / 0.0001)
    elif x1 > 1.5708:
        r1 = 15708
    elif x1 < -1.5708:
        r1 = -15708
    else:
        r1 = 0
    if -1e15 < x2 < 1e15:
        r2 = (round(x2 / 0.0001)) % 62832
    else:
        r2 = 0
    if 0.0 <= x3 <= 4.0:
        r3 = round(x3)
    elif x3 > 4.0:
        r3 = 4
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_AHRS_EULER(buf, 0, r0, r1, r2, r3)


def decode_AHRS_EULER(data: Buffer, values: list[float]) -> int:
    if len(data) != 7:
        return 3
    r0, r1, r2, r3 = _UNPACK_AHRS_EULER(data, 0)
    st = 0
    if r0 > 31416:
        r0 = 31416
        st = 1
    elif r0 < -31416:
        r0 = -31416
        st = 1
    if r1 > 15708:
        r1 = 15708
        st = 1
    elif r1 < -15708:
        r1 = -15708
        st = 1
    if r2 < 0 or r2 > 62831:
        r2 = (r2 - 0) % 62832 + 0
    if r3 < 0 or r3 > 4:
        return 5
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 0.0001
    values[3] = r3 * 1.0
    return st


def encode_AHRS_RATES(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if -3.2768 <= x0 <= 3.2767:
        r0 = round(x0 / 0.0001)
    elif x0 > 3.2767:
        r0 = 32767
    elif x0 < -3.2768:
        r0 = -32768
    else:
        r0 = 0
    if -3.2768 <= x1 <= 3.2767:
        r1 = round(x1 / 0.0001)
    elif x1 > 3.2767:
        r1 = 32767
    elif x1 < -3.2768:
        r1 = -32768
    else:
        r1 = 0
    if -3.2768 <= x2 <= 3.2767:
        r2 = round(x2 / 0.0001)
    elif x2 > 3.2767:
        r2 = 32767
    elif x2 < -3.2768:
        r2 = -32768
    else:
        r2 = 0
    _PACK_AHRS_RATES(buf, 0, r0, r1, r2)


def decode_AHRS_RATES(data: Buffer, values: list[float]) -> int:
    if len(data) != 6:
        return 3
    r0, r1, r2 = _UNPACK_AHRS_RATES(data, 0)
    st = 0
    values[0] = r0 * 0.0001
    values[1] = r1 * 0.0001
    values[2] = r2 * 0.0001
    return st


def encode_CTD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 10.0:
        r0 = round(x0 / 0.0001)
    elif x0 > 10.0:
        r0 = 100000
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if -5.0 <= x1 <= 45.0:
        r1 = round((x1 - -5.0) / 0.001)
    elif x1 > 45.0:
        r1 = 50000
    elif x1 < -5.0:
        r1 = 0
    else:
        r1 = 5000
    if -10.0 <= x2 <= 7000.0:
        r2 = round((x2 - -10.0) / 0.01)
    elif x2 > 7000.0:
        r2 = 701000
    elif x2 < -10.0:
        r2 = 0
    else:
        r2 = 1000
    _PACK_CTD(buf, 0, r0 & 65535, r0 >> 16, r1, r2 & 65535, r2 >> 16)


def decode_CTD(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, h0, r1, r2, h2 = _UNPACK_CTD(data, 0)
    st = 0
    r0 += h0 << 16
    if r0 > 100000:
        r0 = 100000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
    if r1 > 50000:
        r1 = 50000
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
    r2 += h2 << 16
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


def encode_GPS_POS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1 = values
    if -90.0 <= x0 <= 90.0:
        r0 = round(x0 / 1e-07)
    elif x0 > 90.0:
        r0 = 900000000
    elif x0 < -90.0:
        r0 = -900000000
    else:
        r0 = 0
    if -180.0 <= x1 <= 180.0:
        r1 = round(x1 / 1e-07)
    elif x1 > 180.0:
        r1 = 1800000000
    elif x1 < -180.0:
        r1 = -1800000000
    else:
        r1 = 0
    _PACK_GPS_POS(buf, 0, r0, r1)


def decode_GPS_POS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1 = _UNPACK_GPS_POS(data, 0)
    st = 0
    if r0 < -900000000 or r0 > 900000000:
        return 5
    if r1 < -1800000000 or r1 > 1800000000:
        return 5
    values[0] = r0 * 1e-07
    values[1] = r1 * 1e-07
    return st


def encode_GPS_STATUS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2 = values
    if 0.0 <= x0 <= 3.0:
        r0 = round(x0)
    elif x0 > 3.0:
        r0 = 3
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if 0.0 <= x1 <= 64.0:
        r1 = round(x1)
    elif x1 > 64.0:
        r1 = 64
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 99.99:
        r2 = round(x2 / 0.01)
    elif x2 > 99.99:
        r2 = 9999
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    _PACK_GPS_STATUS(buf, 0, r0, r1, r2)


def decode_GPS_STATUS(data: Buffer, values: list[float]) -> int:
    if len(data) != 4:
        return 3
    r0, r1, r2 = _UNPACK_GPS_STATUS(data, 0)
    st = 0
    if r0 < 0 or r0 > 3:
        return 5
    if r1 > 64:
        r1 = 64
        st = 1
    elif r1 < 0:
        r1 = 0
        st = 1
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


def encode_POWER(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 0.0 <= x0 <= 60.0:
        r0 = round(x0 / 0.001)
    elif x0 > 60.0:
        r0 = 60000
    elif x0 < 0.0:
        r0 = 0
    else:
        r0 = 0
    if -32.768 <= x1 <= 32.767:
        r1 = round(x1 / 0.001)
    elif x1 > 32.767:
        r1 = 32767
    elif x1 < -32.768:
        r1 = -32768
    else:
        r1 = 0
    if 0.0 <= x2 <= 6553.5:
        r2 = round(x2 / 0.1)
    elif x2 > 6553.5:
        r2 = 65535
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 100.0:
        r3 = round(x3 / 0.5)
    elif x3 > 100.0:
        r3 = 200
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_POWER(buf, 0, r0, r1, r2, r3)


def decode_POWER(data: Buffer, values: list[float]) -> int:
    if len(data) != 7:
        return 3
    r0, r1, r2, r3 = _UNPACK_POWER(data, 0)
    st = 0
    if r0 > 60000:
        r0 = 60000
        st = 1
    elif r0 < 0:
        r0 = 0
        st = 1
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


def encode_DIAG_FIRMWARE(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_FIRMWARE(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_FIRMWARE(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_FIRMWARE(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_SAFETY(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_SAFETY(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_SAFETY(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_SAFETY(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_BUOYANCY(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_BUOYANCY(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_BUOYANCY(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_BUOYANCY(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_MASS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_MASS(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_MASS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_MASS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_DEPTH(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_DEPTH(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_DEPTH(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_DEPTH(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_AHRS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_AHRS(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_AHRS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_AHRS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_CTD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_CTD(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_CTD(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_CTD(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_GPS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_GPS(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_GPS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_GPS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_POWER(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_POWER(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_POWER(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_POWER(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_DIAG_PLANT_CLOCK(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3, x4, x5, x6, x7 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 255.0:
        r1 = round(x1)
    elif x1 > 255.0:
        r1 = 255
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 255.0:
        r2 = round(x2)
    elif x2 > 255.0:
        r2 = 255
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 255.0:
        r3 = round(x3)
    elif x3 > 255.0:
        r3 = 255
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    if 0.0 <= x4 <= 255.0:
        r4 = round(x4)
    elif x4 > 255.0:
        r4 = 255
    elif x4 < 0.0:
        r4 = 0
    else:
        r4 = 0
    if 0.0 <= x5 <= 255.0:
        r5 = round(x5)
    elif x5 > 255.0:
        r5 = 255
    elif x5 < 0.0:
        r5 = 0
    else:
        r5 = 0
    if 0.0 <= x6 <= 255.0:
        r6 = round(x6)
    elif x6 > 255.0:
        r6 = 255
    elif x6 < 0.0:
        r6 = 0
    else:
        r6 = 0
    if 0.0 <= x7 <= 255.0:
        r7 = round(x7)
    elif x7 > 255.0:
        r7 = 255
    elif x7 < 0.0:
        r7 = 0
    else:
        r7 = 0
    _PACK_DIAG_PLANT_CLOCK(buf, 0, r0, r1, r2, r3, r4, r5, r6, r7)


def decode_DIAG_PLANT_CLOCK(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3, r4, r5, r6, r7 = _UNPACK_DIAG_PLANT_CLOCK(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    values[4] = r4 * 1.0
    values[5] = r5 * 1.0
    values[6] = r6 * 1.0
    values[7] = r7 * 1.0
    return st


def encode_NODE_HB_FIRMWARE(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_FIRMWARE(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_FIRMWARE(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_FIRMWARE(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_SAFETY(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_SAFETY(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_SAFETY(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_SAFETY(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_BUOYANCY(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_BUOYANCY(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_BUOYANCY(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_BUOYANCY(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_MASS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_MASS(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_MASS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_MASS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_DEPTH(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_DEPTH(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_DEPTH(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_DEPTH(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_AHRS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_AHRS(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_AHRS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_AHRS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_CTD(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_CTD(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_CTD(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_CTD(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_GPS(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_GPS(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_GPS(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_GPS(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_POWER(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_POWER(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_POWER(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_POWER(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st


def encode_NODE_HB_PLANT_CLOCK(values: list[float], buf: bytearray, counter: int = 0) -> None:
    x0, x1, x2, x3 = values
    if 1.0 <= x0 <= 10.0:
        r0 = round(x0)
    elif x0 > 10.0:
        r0 = 10
    elif x0 < 1.0:
        r0 = 1
    else:
        r0 = 1
    if 0.0 <= x1 <= 4.0:
        r1 = round(x1)
    elif x1 > 4.0:
        r1 = 4
    elif x1 < 0.0:
        r1 = 0
    else:
        r1 = 0
    if 0.0 <= x2 <= 4294967295.0:
        r2 = round(x2)
    elif x2 > 4294967295.0:
        r2 = 4294967295
    elif x2 < 0.0:
        r2 = 0
    else:
        r2 = 0
    if 0.0 <= x3 <= 65535.0:
        r3 = round(x3)
    elif x3 > 65535.0:
        r3 = 65535
    elif x3 < 0.0:
        r3 = 0
    else:
        r3 = 0
    _PACK_NODE_HB_PLANT_CLOCK(buf, 0, r0, r1, r2, r3)


def decode_NODE_HB_PLANT_CLOCK(data: Buffer, values: list[float]) -> int:
    if len(data) != 8:
        return 3
    r0, r1, r2, r3 = _UNPACK_NODE_HB_PLANT_CLOCK(data, 0)
    st = 0
    if r0 < 1 or r0 > 10:
        return 5
    if r1 < 0 or r1 > 4:
        return 5
    values[0] = r0 * 1.0
    values[1] = r1 * 1.0
    values[2] = r2 * 1.0
    values[3] = r3 * 1.0
    return st

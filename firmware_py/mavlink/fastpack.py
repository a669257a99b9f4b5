"""The vehicle's streamed MAVLink messages packed in one step: pymavlink's bytes, without its message objects.

pymavlink's ``mav.send(mav.attitude_encode(...))`` builds a message object, packs its payload, builds a header
object, packs that, and signs, in ~20 interpreted calls; the vehicle does that ~12 times a simulated second
(108,000 times in the paper mission). :class:`StreamPacker` packs the same frame from the message class's
own definition (its ``unpacker`` struct, field order, CRC extra and defaults, from pymavlink's generated
dialect): the MAVLink 2 header, the payload with its trailing zero bytes cut, the X.25 CRC with the CRC extra
and, when ``mav.signing.sign_outgoing``, the signature with the link id and the next timestamp. It then does
what ``MAVLink.send`` does after packing: write to ``mav.file``, advance ``mav.seq`` and the packet and byte
counts. The frames are byte-identical to pymavlink's, signed or not, and leave ``mav`` in the same state
(tests/test_mavlink_fastpack.py, with Hypothesis); the ground station decodes them with pymavlink.

Only messages without ``char`` arrays take this path (strings stay with pymavlink: STATUSTEXT, parameters),
and a codec with a ``send_callback`` (which wants the message object) is sent through pymavlink as well.

Packing never raises on a value (defence in depth behind the callers' own clamps): when the fields do not fit
their wire types, :meth:`StreamPacker.saturate` rewrites them by one rule and the frame is packed from that
(counted in :attr:`StreamPacker.saturated`). Integer fields: clamped to the type's range, a non-integral
number truncated toward zero, NaN 0, +-inf the type's bounds, anything else 0. Float fields: beyond the
type's largest finite value +-inf, anything not a number NaN. Values that fit are untouched (the frames
stay pymavlink's, byte for byte).
"""

from __future__ import annotations

import hashlib
import inspect
import math
import struct
from typing import Any, Final

from protocol.mavlink._generated import duv as _dialect

_HEADER: Final = struct.Struct("<BBBBBBBHB")
_SIGN_HEAD: Final = struct.Struct("<BQ")
_CRC: Final = struct.Struct("<H")
_MARKER_V2: Final = 253
_IFLAG_SIGNED: Final = int(_dialect.MAVLINK_IFLAG_SIGNED)


#: Integer wire types and their ranges (MAVLink's C types).
_INT_RANGES: Final[dict[str, tuple[int, int]]] = {
    "uint8_t": (0, (1 << 8) - 1),
    "int8_t": (-(1 << 7), (1 << 7) - 1),
    "uint16_t": (0, (1 << 16) - 1),
    "int16_t": (-(1 << 15), (1 << 15) - 1),
    "uint32_t": (0, (1 << 32) - 1),
    "int32_t": (-(1 << 31), (1 << 31) - 1),
    "uint64_t": (0, (1 << 64) - 1),
    "int64_t": (-(1 << 63), (1 << 63) - 1),
}
#: Largest finite value of the float wire types.
_FLOAT_MAX: Final[dict[str, float]] = {"float": 3.4028234663852886e38, "double": 1.7976931348623157e308}


def saturate_value(value: Any, kind: str) -> Any:
    """``value`` as the wire type ``kind`` can hold it (the rule in the module docstring)."""
    rng = _INT_RANGES.get(kind)
    if rng is not None:
        lo, hi = rng
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return 0
        if isinstance(value, float):
            if value != value:
                return 0
            if math.isinf(value):
                return hi if value > 0.0 else lo
            value = int(value)
        return lo if value < lo else (hi if value > hi else value)
    top = _FLOAT_MAX.get(kind)
    if top is not None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return math.nan
        try:
            x = float(value)
        except OverflowError:  # an int beyond any double
            return math.inf if value > 0 else -math.inf
        if x > top:
            return math.inf
        if x < -top:
            return -math.inf
        return x
    return value


_MCRF4XX: Final[Any] = _dialect.mcrf4xx  # fastcrc's, as pymavlink uses it (None without fastcrc)


def _crc16(data: bytes, crc: int) -> int:
    """X.25 (CRC-16/MCRF4XX) from register ``crc``, as pymavlink's ``x25crc`` computes it."""
    if _MCRF4XX is not None:
        return int(_MCRF4XX(data, crc))
    acc = _dialect.x25crc()
    acc.crc = crc
    acc.accumulate(data)
    return int(acc.crc)


class StreamPacker:
    """Packs and sends one message type (``cls``, a pymavlink message class) from its fields in the order
    of its ``MAVLink.<name>_encode``; fields left out take that method's defaults (MAVLink 2 extensions)."""

    __slots__ = (
        "cls",
        "encode_name",
        "msg_id",
        "crc_extra",
        "extra",
        "payload",
        "n_fields",
        "defaults",
        "order",
        "arrays",
        "scalars",
        "kinds",
        "saturated",
    )

    def __init__(self, cls: type[Any]) -> None:
        # pymavlink lists fieldtypes in declaration order but array_lengths in wire order
        types = dict(zip(cls.fieldnames, cls.fieldtypes, strict=True))
        lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))
        if any(types[n].startswith("char") and lengths[n] > 0 for n in cls.fieldnames):
            raise ValueError(f"{cls.msgname}: char arrays are packed by pymavlink, not here")
        self.cls = cls
        self.msg_id: int = int(cls.id)
        self.crc_extra: int = int(cls.crc_extra)
        self.payload: struct.Struct = cls.unpacker
        names: list[str] = list(cls.fieldnames)
        #: ``MAVLink.<name>_encode``: its arguments are the fields, its defaults the ones left out here.
        self.encode_name = f"{cls.msgname.lower()}_encode"
        params = list(inspect.signature(getattr(_dialect.MAVLink, self.encode_name)).parameters.values())[1:]
        if [p.name for p in params] != names:
            raise ValueError(f"{cls.msgname}: {self.encode_name} arguments are not its field names")
        self.n_fields = len(names)
        #: Defaults of the trailing fields a caller may leave out (empty tuple: every field required).
        self.defaults: tuple[Any, ...] = tuple(p.default for p in params if p.default is not p.empty)
        #: Position in the caller's arguments of each field in wire order, and its array length (0: scalar).
        self.order: tuple[int, ...] = tuple(names.index(n) for n in cls.ordered_fieldnames)
        self.arrays: tuple[int, ...] = tuple(int(lengths[n]) for n in cls.ordered_fieldnames)
        self.scalars: bool = not any(self.arrays)  # the common case: reorder only
        self.extra: bytes = bytes([self.crc_extra])
        #: Wire type of each field, in the caller's (declaration) order.
        self.kinds: tuple[str, ...] = tuple(str(types[n]) for n in names)
        #: Frames packed from saturated fields (values their wire types could not hold).
        self.saturated = 0

    def saturate(self, fields: tuple[Any, ...]) -> tuple[Any, ...]:
        """``fields`` (caller's order) with every value saturated to its wire type (module docstring)."""
        out: list[Any] = []
        for value, kind in zip(fields, self.kinds, strict=False):
            if isinstance(value, (list, tuple)):
                out.append([saturate_value(v, kind) for v in value])
            else:
                out.append(saturate_value(value, kind))
        return tuple(out)

    def _wire_values(self, fields: tuple[Any, ...]) -> list[Any]:
        n = len(fields)
        if n == self.n_fields and self.scalars:
            return [fields[i] for i in self.order]
        if n < self.n_fields:
            missing = self.n_fields - n
            if missing > len(self.defaults):
                raise TypeError(f"{self.cls.msgname}: {self.n_fields} fields, got {n}")
            fields = fields + self.defaults[len(self.defaults) - missing :]
        out: list[Any] = []
        for i, length in zip(self.order, self.arrays, strict=True):
            if length:
                out.extend(fields[i][:length])
            else:
                out.append(fields[i])
        return out

    def pack(self, mav: Any, *fields: Any) -> bytes:
        """The frame ``mav.send(mav.<name>_encode(*fields))`` would write; consumes a signing timestamp when
        signing."""
        try:
            payload = self.payload.pack(*self._wire_values(fields))
        except (struct.error, OverflowError):
            # a value its wire type cannot hold: saturate (never raise out of the telemetry path)
            self.saturated += 1
            payload = self.payload.pack(*self._wire_values(self.saturate(fields)))
        plen = len(payload)
        while plen > 1 and payload[plen - 1] == 0:  # MAVLink 2 cuts trailing zero bytes
            plen -= 1
        signing = mav.signing
        signed = bool(signing.sign_outgoing)
        msg_id = self.msg_id
        header = _HEADER.pack(
            _MARKER_V2,
            plen,
            _IFLAG_SIGNED if signed else 0,
            0,
            mav.seq,
            mav.srcSystem,
            mav.srcComponent,
            msg_id & 0xFFFF,
            msg_id >> 16,
        )
        body = header[1:] + payload[:plen]  # what the CRC covers, with the CRC extra after it
        frame = header[:1] + body + _CRC.pack(_crc16(body + self.extra, 0xFFFF))
        if signed:
            frame += _SIGN_HEAD.pack(signing.link_id, signing.timestamp)[:7]
            h = hashlib.new("sha256")
            h.update(signing.secret_key)
            h.update(frame)
            frame += h.digest()[:6]
            signing.timestamp += 1
        return frame

    def send(self, mav: Any, *fields: Any) -> None:
        """``mav.send(mav.<name>_encode(*fields))``: the same bytes and the same codec state after it."""
        if mav.send_callback is not None:  # it wants the message object: let pymavlink make one
            encode = getattr(mav, self.encode_name)
            try:
                mav.send(encode(*fields))
            except (struct.error, OverflowError):  # raised while packing the payload, before any state moved
                self.saturated += 1
                mav.send(encode(*self.saturate(fields)))
            return
        buf = self.pack(mav, *fields)
        mav.file.write(buf)
        mav.seq = (mav.seq + 1) % 256
        mav.total_packets_sent += 1
        mav.total_bytes_sent += len(buf)

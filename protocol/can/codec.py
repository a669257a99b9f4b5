"""Hot CAN codecs compiled from protocol/duv.dbc at import.

cantools parses the DBC once; each frame then gets an ``encode_into``/``decode_into`` pair generated as plain
Python source with its constants folded in (scale, offset, raw limits, struct layout, CRC seed), the way
``collections.namedtuple`` builds its classes. A call does one ``struct`` pack/unpack, a few compares and,
for end-to-end protected frames, four or five table lookups; it allocates nothing that outlives the call.

DBC conventions this module relies on (checked at import; a DBC that breaks them raises ConfigError):
- standard 11-bit ids, no multiplexing, no floats;
- every signal little-endian, byte aligned, 8/16/24/32 bits, laid out contiguously from bit 0;
- end-to-end protected frames end with ``COUNTER`` (8-bit slot, 4-bit value in the low nibble) and ``CRC``
  (the last byte); see :mod:`protocol.can.crc`;
- an end-to-end frame a safety function trusts also carries ``SEQ`` right before ``COUNTER`` (unsigned,
  16/24/32 bits, scale 1, offset 0, full range): the rolling counter's wrap count, so that the freshness value
  ``SEQ * 16 + COUNTER`` (modulo ``16 << bits``) increases by one per transmission. The 4-bit counter alone
  repeats every 16 frames: a loop of the last 16 frames, or one frame replayed exactly 15 late, looked fresh.
  :class:`~protocol.can.tx.TxFrame` fills it, :class:`~protocol.can.health.Receiver` refuses a frame whose
  freshness value does not increase;
- the signal attribute ``DuvRangePolicy`` says what happens outside [minimum, maximum]:
  ``Reject`` (default; decode drops the frame with OUT_OF_RANGE), ``Saturate`` (decode clamps and returns
  SATURATED), ``Wrap`` (angles: encode and decode wrap modulo the range). Encoding always saturates at the DBC
  limits (or wraps); NaN encodes as the raw value of 0.0 clamped into range.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Protocol, cast

import cantools

from protocol.can import crc as _crc
from protocol.can.status import BAD_CRC, BAD_LENGTH, OK, OUT_OF_RANGE, SATURATED
from userinput.errors import ConfigError

#: The CAN database (single source of truth for every frame).
DBC_PATH: Final = Path(__file__).resolve().parent.parent / "duv.dbc"

#: Key a DROP_WEIGHT_CMD / SAFETY_DROP_WEIGHT_CMD must carry in ARM_KEY; the release node ignores any other.
DROP_WEIGHT_ARM_KEY: Final = 0x5AFE0D0A

COUNTER_SIGNAL: Final = "COUNTER"
SEQ_SIGNAL: Final = "SEQ"
CRC_SIGNAL: Final = "CRC"
COUNTER_MODULO: Final = 16

POLICIES: Final = ("reject", "saturate", "wrap")

Buffer = bytes | bytearray | memoryview


class EncodeFn(Protocol):
    """``encode_into(values, buf, counter=0)``: physical values -> wire bytes in ``buf[:length]``."""

    def __call__(self, values: Sequence[float], buf: bytearray, counter: int = 0) -> None: ...


class DecodeFn(Protocol):
    """``decode_into(data, values) -> status``: wire bytes -> physical values (written only if accepted)."""

    def __call__(self, data: Buffer, values: list[float]) -> int: ...


@dataclass(frozen=True)
class SignalSpec:
    """One payload signal as the codec sees it (COUNTER and CRC are not payload signals)."""

    name: str
    start_byte: int
    bits: int
    signed: bool
    scale: float
    offset: float
    minimum: float
    maximum: float
    unit: str
    comment: str
    choices: Mapping[int, str]
    policy: str  # "reject" | "saturate" | "wrap"
    raw_min: int
    raw_max: int

    @property
    def full_range(self) -> bool:
        """True when [raw_min, raw_max] is the whole range of the raw type (no range check needed)."""
        lo, hi = _type_range(self.bits, self.signed)
        return self.raw_min == lo and self.raw_max == hi

    def to_raw(self, value: float) -> int:
        """Physical -> raw exactly as the hot encoder does (saturate or wrap; NaN -> raw of 0.0)."""
        if self.policy == "wrap":
            if math.isfinite(value):
                return (round((value - self.offset) / self.scale) - self.raw_min) % (
                    self.raw_max - self.raw_min + 1
                ) + self.raw_min
            return self.raw_min
        if self.minimum <= value <= self.maximum:
            return round((value - self.offset) / self.scale)
        if value > self.maximum:
            return self.raw_max
        if value < self.minimum:
            return self.raw_min
        return self._raw_nan()

    def _raw_nan(self) -> int:
        zero = min(max(0.0, self.minimum), self.maximum)
        return round((zero - self.offset) / self.scale)


class FrameCodec:
    """Encoder/decoder of one DBC frame; values are physical, in ``signal_names`` order.

    ``encode_into`` and ``decode_into`` are generated per frame (see the module docstring). After an accepted
    decode of an end-to-end protected frame ``last_counter`` holds its rolling counter (0..15).
    """

    encode_into: EncodeFn
    decode_into: DecodeFn

    def __init__(self, message: Any, policy_names: Sequence[str]) -> None:
        self.name: str = message.name
        self.frame_id: int = message.frame_id
        self.length: int = message.length
        self.senders: tuple[str, ...] = tuple(message.senders)
        self.receivers: tuple[str, ...] = tuple(sorted({r for s in message.signals for r in s.receivers}))
        self.comment: str = message.comment or ""
        attrs = {k: v.value for k, v in message.dbc.attributes.items()} if message.dbc else {}
        cycle_ms = int(attrs.get("GenMsgCycleTime", 0))
        delay_ms = int(attrs.get("GenMsgDelayTime", 0))
        #: Nominal period (None for pure event frames).
        self.cycle_time_s: float | None = cycle_ms / 1000.0 if cycle_ms > 0 else None
        #: Minimum interval between event transmissions: the declared worst-case event rate (None: cyclic).
        self.min_interval_s: float | None = delay_ms / 1000.0 if delay_ms > 0 else None
        self.last_counter: int = 0
        self.has_crc: bool = CRC_SIGNAL in [s.name for s in message.signals]
        self.signals: tuple[SignalSpec, ...] = self._build_specs(message, policy_names)
        self.signal_names: tuple[str, ...] = tuple([spec.name for spec in self.signals])
        self._index: dict[str, int] = {n: i for i, n in enumerate(self.signal_names)}
        #: Position of SEQ in the values (-1: the frame has none) and the modulo of the freshness value
        #: ``SEQ * 16 + COUNTER`` (0 without SEQ); see the module docstring.
        self.seq_index: int = -1
        self.freshness_modulo: int = 0
        if SEQ_SIGNAL in self.signal_names:
            seq = self.signals[-1]
            self.seq_index = len(self.signals) - 1
            self.freshness_modulo = COUNTER_MODULO << seq.bits
        self.source: str = _generate(self)
        namespace: dict[str, Any] = {
            "_pack_into": struct.Struct(_layout(self)).pack_into,
            "_unpack_from": struct.Struct(_layout(self)).unpack_from,
            "_crc_words": struct.Struct(_crc_layout(self.length)).unpack_from,
            "_T8": _crc.TABLE8,
            "_T16": _crc.TABLE16,
            "_codec": self,
        }
        exec(compile(self.source, f"<codec {self.name}>", "exec"), namespace)
        #: The ``exec``'d functions; ``encode_into``/``decode_into`` are these or their compiled twins in
        #: protocol/can/codecs_typed.py (see :data:`TYPED_UNBOUND_REASON`).
        self.exec_encode_into = cast(EncodeFn, namespace["encode_into"])
        self.exec_decode_into = cast(DecodeFn, namespace["decode_into"])
        self.encode_into = self.exec_encode_into
        self.decode_into = self.exec_decode_into

    def _build_specs(self, message: Any, policy_names: Sequence[str]) -> tuple[SignalSpec, ...]:
        where = f"{DBC_PATH.name}: frame {message.name}"
        if message.is_extended_frame or message.frame_id > 0x7FF:
            raise ConfigError(where, "frame_id", "must be a standard 11-bit id")
        if message.is_multiplexed():
            raise ConfigError(where, "signals", "multiplexing is not supported by the hot codec")
        names = [s.name for s in message.signals]
        if self.has_crc and names[-2:] != [COUNTER_SIGNAL, CRC_SIGNAL]:
            raise ConfigError(where, "signals", "an end-to-end frame must end with COUNTER then CRC")
        if SEQ_SIGNAL in names:
            seq = message.get_signal_by_name(SEQ_SIGNAL)
            if not self.has_crc or names[-3:-2] != [SEQ_SIGNAL]:
                raise ConfigError(where, SEQ_SIGNAL, "must come right before COUNTER in an end-to-end frame")
            if (
                seq.length < 16
                or seq.is_signed
                or float(seq.scale) != 1.0
                or float(seq.offset) != 0.0
                or (seq.minimum is not None and float(seq.minimum) != 0.0)
                or (seq.maximum is not None and float(seq.maximum) != float((1 << seq.length) - 1))
            ):
                raise ConfigError(
                    where, SEQ_SIGNAL, "must be unsigned, >= 16 bits, scale 1, offset 0, full range"
                )
        bit = 0
        specs: list[SignalSpec] = []
        for sig in message.signals:
            if sig.byte_order != "little_endian" or sig.start != bit or sig.length not in (8, 16, 24, 32):
                raise ConfigError(
                    where, sig.name, "must be little-endian, byte aligned, contiguous, 8/16/24/32 bit"
                )
            if sig.is_float:
                raise ConfigError(where, sig.name, "float signals are not supported")
            bit += sig.length
            if sig.name in (COUNTER_SIGNAL, CRC_SIGNAL):
                if sig.length != 8 or sig.is_signed:
                    raise ConfigError(where, sig.name, "must be an unsigned 8-bit slot")
                continue
            policy_raw = sig.dbc.attributes.get("DuvRangePolicy") if sig.dbc else None
            policy = "reject" if policy_raw is None else str(policy_names[int(policy_raw.value)]).lower()
            scale = float(sig.scale)
            offset = float(sig.offset)
            lo_t, hi_t = _type_range(sig.length, sig.is_signed)
            minimum = float(sig.minimum) if sig.minimum is not None else lo_t * scale + offset
            maximum = float(sig.maximum) if sig.maximum is not None else hi_t * scale + offset
            raw_min = round((minimum - offset) / scale)
            raw_max = round((maximum - offset) / scale)
            if not lo_t <= raw_min <= raw_max <= hi_t or scale <= 0.0:
                raise ConfigError(where, sig.name, f"raw range must fit the {sig.length}-bit type, scale > 0")
            specs.append(
                SignalSpec(
                    name=sig.name,
                    start_byte=sig.start // 8,
                    bits=sig.length,
                    signed=bool(sig.is_signed),
                    scale=scale,
                    offset=offset,
                    minimum=minimum,
                    maximum=maximum,
                    unit=sig.unit or "",
                    comment=sig.comment or "",
                    choices={int(k): str(v) for k, v in (sig.choices or {}).items()},
                    policy=policy,
                    raw_min=raw_min,
                    raw_max=raw_max,
                )
            )
        if bit != 8 * message.length:
            raise ConfigError(
                where, "length", f"signals cover {bit} bits, the frame has {8 * message.length}"
            )
        return tuple(specs)

    def new_values(self) -> list[float]:
        """A fresh list of physical values (0.0), one per signal, for ``encode_into``/``decode_into``."""
        return [0.0] * len(self.signals)

    def new_buffer(self) -> bytearray:
        """A zeroed buffer of this frame's length for ``encode_into``."""
        return bytearray(self.length)

    def index(self, signal: str) -> int:
        """Position of ``signal`` in the values list (do this once at set-up, not per frame)."""
        try:
            return self._index[signal]
        except KeyError:
            raise ConfigError(self.name, signal, f"must be one of {', '.join(self.signal_names)}") from None

    # Convenience wrappers for tools and tests (they allocate; not for hot paths).
    def encode(self, values: Mapping[str, float], counter: int = 0) -> bytes:
        """Encode from a name -> physical value mapping (missing signals encode as 0.0)."""
        vals = self.new_values()
        for name, value in values.items():
            vals[self.index(name)] = float(value)
        buf = self.new_buffer()
        self.encode_into(vals, buf, counter)
        return bytes(buf)

    def decode(self, data: Buffer) -> tuple[int, dict[str, float]]:
        """Decode to ``(status, {name: physical value})``; the dict is empty when the frame is dropped."""
        vals = self.new_values()
        status = self.decode_into(data, vals)
        if status > SATURATED:
            return status, {}
        return status, dict(zip(self.signal_names, vals, strict=True))

    def __repr__(self) -> str:
        return f"FrameCodec({self.name}, 0x{self.frame_id:03X}, {self.length} bytes)"


def _type_range(bits: int, signed: bool) -> tuple[int, int]:
    if signed:
        return -(1 << (bits - 1)), (1 << (bits - 1)) - 1
    return 0, (1 << bits) - 1


_FMT: Final = {
    (8, False): "B",
    (8, True): "b",
    (16, False): "H",
    (16, True): "h",
    (32, False): "I",
    (32, True): "i",
}


def _layout(codec: FrameCodec) -> str:
    """struct format of the frame without its CRC byte (24-bit signals: low 16 bits 'H', high 'B'/'b')."""
    parts = ["<"]
    for s in codec.signals:
        parts.append(("Hb" if s.signed else "HB") if s.bits == 24 else _FMT[(s.bits, s.signed)])
    if codec.has_crc:
        parts.append("B")  # the COUNTER slot
    return "".join(parts)


def _crc_layout(length: int) -> str:
    """Big-endian 16-bit words over the bytes the CRC covers (all but the last byte), plus an odd byte."""
    covered = max(length - 1, 0)
    return ">" + "H" * (covered // 2) + "B" * (covered % 2)


def _crc_lines(codec: FrameCodec, src: str, indent: str) -> list[str]:
    covered = codec.length - 1
    n_words, odd = covered // 2, covered % 2
    names = [f"w{i}" for i in range(n_words)] + (["wb"] if odd else [])
    lines = [f"{indent}{', '.join(names)}{',' if len(names) == 1 else ''} = _crc_words({src}, 0)"]
    seed = _crc.frame_seed(codec.frame_id)
    for i in range(n_words):
        reg = repr(seed << 8) if i == 0 else "(c << 8)"
        lines.append(f"{indent}c = _T16[w{i} ^ {reg}]")
    if odd:
        lines.append(f"{indent}c = _T8[{'c' if n_words else repr(seed)} ^ wb]")
    return lines


def _float(x: float) -> str:
    return repr(float(x))


def _encode_signal(s: SignalSpec, i: int, round_fn: str = "round") -> list[str]:
    """Source lines giving ``r{i}``, the raw value of physical ``x{i}`` (``round_fn`` rounds half to even)."""
    if s.offset == 0.0:
        scaled = f"x{i}" if s.scale == 1.0 else f"x{i} / {_float(s.scale)}"
    else:
        scaled = f"(x{i} - {_float(s.offset)}) / {_float(s.scale)}"
    lines = []
    if s.policy == "wrap":
        modulus = s.raw_max - s.raw_min + 1
        shift = "" if s.raw_min == 0 else f" - {s.raw_min}"
        back = "" if s.raw_min == 0 else f" + {s.raw_min}"
        lines += [
            f"    if -1e15 < x{i} < 1e15:",
            f"        r{i} = ({round_fn}({scaled}){shift}) % {modulus}{back}",
            "    else:",
            f"        r{i} = {s.raw_min}",
        ]
        return lines
    lines += [
        f"    if {_float(s.minimum)} <= x{i} <= {_float(s.maximum)}:",
        f"        r{i} = {round_fn}({scaled})",
        f"    elif x{i} > {_float(s.maximum)}:",
        f"        r{i} = {s.raw_max}",
        f"    elif x{i} < {_float(s.minimum)}:",
        f"        r{i} = {s.raw_min}",
        "    else:",
        f"        r{i} = {s._raw_nan()}",
    ]
    return lines


def _decode_check(s: SignalSpec, i: int) -> list[str]:
    """Source lines applying the range policy to raw ``r{i}`` (may ``return`` a status)."""
    if s.full_range:
        return []
    lo, hi = s.raw_min, s.raw_max
    if s.policy == "reject":
        return [f"    if r{i} < {lo} or r{i} > {hi}:", f"        return {OUT_OF_RANGE}"]
    if s.policy == "saturate":
        return [
            f"    if r{i} > {hi}:",
            f"        r{i} = {hi}",
            f"        st = {SATURATED}",
            f"    elif r{i} < {lo}:",
            f"        r{i} = {lo}",
            f"        st = {SATURATED}",
        ]
    modulus = hi - lo + 1
    return [f"    if r{i} < {lo} or r{i} > {hi}:", f"        r{i} = (r{i} - {lo}) % {modulus} + {lo}"]


def _generate(codec: FrameCodec) -> str:
    """Python source of ``encode_into`` and ``decode_into`` for one frame."""
    pack_args: list[str] = []
    unpack_names: list[str] = []
    for i, s in enumerate(codec.signals):
        if s.bits == 24:
            pack_args += [f"r{i} & 65535", f"r{i} >> 16"]
            unpack_names += [f"r{i}", f"h{i}"]
        else:
            pack_args.append(f"r{i}")
            unpack_names.append(f"r{i}")
    if codec.has_crc:
        pack_args.append("counter & 15")
        unpack_names.append("rc")
    last = codec.length - 1

    enc = ["def encode_into(values, buf, counter=0):"]
    names = [f"x{i}" for i in range(len(codec.signals))]
    enc.append(f"    {', '.join(names)}{',' if len(names) == 1 else ''} = values")
    for i, s in enumerate(codec.signals):
        enc += _encode_signal(s, i)
    enc.append(f"    _pack_into(buf, 0, {', '.join(pack_args)})")
    if codec.has_crc:
        enc += _crc_lines(codec, "buf", "    ")
        enc.append(f"    buf[{last}] = c ^ {_crc.XOR_OUT}")

    dec = [
        "def decode_into(data, values):",
        f"    if len(data) != {codec.length}:",
        f"        return {BAD_LENGTH}",
    ]
    if codec.has_crc:
        dec += _crc_lines(codec, "data", "    ")
        dec += [f"    if c ^ {_crc.XOR_OUT} != data[{last}]:", f"        return {BAD_CRC}"]
    dec.append(
        f"    {', '.join(unpack_names)}{',' if len(unpack_names) == 1 else ''} = _unpack_from(data, 0)"
    )
    dec.append(f"    st = {OK}")
    for i, s in enumerate(codec.signals):
        if s.bits == 24:
            dec.append(f"    r{i} += h{i} << 16")
        dec += _decode_check(s, i)
    for i, s in enumerate(codec.signals):
        off = "" if s.offset == 0.0 else f" + {_float(s.offset)}"
        dec.append(f"    values[{i}] = r{i} * {_float(s.scale)}{off}")
    if codec.has_crc:
        dec.append("    _codec.last_counter = rc & 15")
    dec.append("    return st")
    return "\n".join(enc) + "\n\n\n" + "\n".join(dec) + "\n"


def _load() -> tuple[Any, dict[str, FrameCodec]]:
    try:
        db: Any = cantools.database.load_file(str(DBC_PATH), strict=True)
    except FileNotFoundError:
        raise ConfigError(str(DBC_PATH), "file", "the CAN database must exist") from None
    definition = db.dbc.attribute_definitions.get("DuvRangePolicy") if db.dbc else None
    policy_names: Sequence[str] = tuple(definition.choices) if definition is not None else ("Reject",)
    for name in policy_names:
        if name.lower() not in POLICIES:
            raise ConfigError(str(DBC_PATH), "DuvRangePolicy", f"choices must be among {POLICIES}")
    codecs = {m.name: FrameCodec(m, policy_names) for m in db.messages}
    return db, codecs


#: The cantools database (for tools and tests; hot paths use the codecs).
DATABASE: Any
#: Every frame codec by DBC message name.
CODECS: dict[str, FrameCodec]
DATABASE, CODECS = _load()
#: Every frame codec by 11-bit frame id.
BY_ID: dict[int, FrameCodec] = {c.frame_id: c for c in CODECS.values()}


def _bind_typed(codecs: Mapping[str, FrameCodec]) -> str:
    """Run protocol/can/codecs_typed.py's functions in place of the ``exec``'d ones when the native build is
    loaded and that module is the generator's output for these codecs; returns why not ("" when bound).

    Interpreted, the ``exec``'d functions are the faster of the two (they lean on ``struct``); compiled, the
    typed ones are (plain C arithmetic). Both give the same bytes, values and status.
    """
    import duv_native

    if not duv_native.STATUS.active:
        return "the native build is not loaded"
    try:
        from protocol.can import codecs_typed as gen
    except ImportError:  # not written yet: duv can docs writes it
        return "protocol/can/codecs_typed.py is missing (duv can docs)"
    from protocol.can.codegen_typed import body_digest, render_body

    if body_digest(render_body(codecs.values())) != gen.BODY_SHA256:
        return "protocol/can/codecs_typed.py is not current (duv can docs)"
    gen.bind(codecs)
    for c in codecs.values():
        c.encode_into = cast(EncodeFn, getattr(gen, f"encode_{c.name}"))
        c.decode_into = cast(DecodeFn, getattr(gen, f"decode_{c.name}"))
    return ""


#: Why the codecs run the ``exec``'d functions ("" when they run protocol/can/codecs_typed.py's, compiled).
TYPED_UNBOUND_REASON: str = _bind_typed(CODECS)

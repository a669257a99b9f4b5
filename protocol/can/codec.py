"""The hot CAN codecs of protocol/duv.dbc: one :class:`FrameCodec` per frame.

cantools parses the DBC once at import; each frame's :class:`SignalSpec` list is checked against the
conventions below. The per-frame ``encode_into``/``decode_into`` are the functions of
protocol/can/codecs_typed.py, generated from these specs by protocol.can.codegen_typed (``duv can docs``)
and committed: constants folded in (scale, offset, raw limits, CRC seed), each byte by shift and mask, so a
call does a few compares and, for end-to-end protected frames, four or five table lookups, and allocates
nothing that outlives the call. The same code runs interpreted and compiled by the native build. Import
binds them by name; nothing is generated, exec'd or hashed here (tests/test_can_codegen.py catches a
committed module that drifted from the DBC).

DBC conventions this module relies on (checked at import; a DBC that breaks them raises ConfigError):
- standard 11-bit ids, no multiplexing, no floats;
- every signal little-endian, byte aligned, 8/16/24/32 bits, laid out contiguously from bit 0;
- end-to-end protected frames end with ``COUNTER`` (8-bit slot, 4-bit value in the low nibble) and ``CRC``
  (the last byte); see :mod:`protocol.can.crc`;
- an end-to-end frame a safety function trusts also carries ``SEQ`` right before ``COUNTER`` (unsigned,
  16/24/32 bits, scale 1, offset 0, full range): the rolling counter's wrap count, so that the freshness value
  ``SEQ * 16 + COUNTER`` (modulo ``16 << bits``) increases by one per transmission. The 4-bit counter alone
  repeats every 16 frames: a loop of the last 16 frames, or one frame replayed exactly 15 late, looked fresh.
  :class:`~protocol.can.tx.TxFrame` fills it, :class:`~protocol.can.health.CanReceiver` refuses a frame whose
  freshness value does not increase;
- the signal attribute ``DuvRangePolicy`` says what happens outside [minimum, maximum]:
  ``Reject`` (default; decode drops the frame with OUT_OF_RANGE), ``Saturate`` (decode clamps and returns
  SATURATED), ``Wrap`` (angles: encode and decode wrap modulo the range). Encoding always saturates at the DBC
  limits (or wraps); NaN encodes as the raw value of 0.0 clamped into range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Protocol, cast

import cantools

from protocol.can import codecs_typed as _generated
from protocol.can.status import SATURATED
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
        return self.raw_nan()

    def raw_nan(self) -> int:
        """The raw value NaN encodes as: that of 0.0 clamped into [minimum, maximum]."""
        zero = min(max(0.0, self.minimum), self.maximum)
        return round((zero - self.offset) / self.scale)


class FrameCodec:
    """Encoder/decoder of one DBC frame; values are physical, in ``signal_names`` order.

    ``encode_into`` and ``decode_into`` are the frame's functions in protocol/can/codecs_typed.py (see the
    module docstring). After an accepted decode of an end-to-end protected frame ``last_counter`` holds its
    rolling counter (0..15).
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
        # A frame new to the DBC has no generated functions until ``duv can docs`` writes them (which needs
        # this module to import): it gets ones that refuse to run, and the drift test fails meanwhile.
        self.encode_into = cast(EncodeFn, getattr(_generated, f"encode_{self.name}", _not_generated))
        self.decode_into = cast(DecodeFn, getattr(_generated, f"decode_{self.name}", _not_generated))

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


def _not_generated(*args: object) -> Any:
    raise RuntimeError("protocol/can/codecs_typed.py has no codec for this frame: run duv can docs")


def _type_range(bits: int, signed: bool) -> tuple[int, int]:
    if signed:
        return -(1 << (bits - 1)), (1 << (bits - 1)) - 1
    return 0, (1 << bits) - 1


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
_generated.bind(CODECS)  # each protected frame's decoder keeps its rolling counter in its FrameCodec

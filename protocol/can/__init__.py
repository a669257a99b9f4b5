"""The CAN wire contract: protocol/duv.dbc and the hot codecs, counters/CRC, receiver health, bus budget.

Public surface::

    CODECS: dict[str, FrameCodec]      # by DBC frame name
    BY_ID: dict[int, FrameCodec]       # by 11-bit id
    class FrameCodec:
        name: str; frame_id: int; length: int; signal_names: tuple[str, ...]; has_crc: bool
        senders: tuple[str, ...]; cycle_time_s: float | None; min_interval_s: float | None
        signals: tuple[SignalSpec, ...]; last_counter: int
        def new_values(self) -> list[float]           # physical values in signal order (COUNTER/CRC excluded)
        def new_buffer(self) -> bytearray
        def encode_into(self, values, buf: bytearray, counter: int = 0) -> None  # saturates; COUNTER+CRC
        def decode_into(self, data, values: list[float]) -> int  # a Status code, never raises
        def index(self, signal: str) -> int
        def encode(self, mapping, counter=0) -> bytes  # convenience, allocates
        def decode(self, data) -> tuple[int, dict[str, float]]  # convenience, allocates
    frames.<FRAME>.<SIGNAL>: int       # generated index constants, e.g. values[frames.AHRS_EULER.PITCH]
    Status / OK ... STALE              # status codes (protocol.can.status)
    CanReceiver, FrameHealth           # dispatch by id + per-frame health (protocol.can.health)
    crc8, frame_crc                    # CRC-8 SAE J1850 (protocol.can.crc)
    format_candump_line, parse_candump_line   # candump text (protocol.can.candump)

Hot-path use: build codecs/receivers and look up values lists and indices at set-up; per frame only
``encode_into``/``decode_into``/``CanReceiver.feed`` run, and they allocate nothing that outlives the call.
``FrameCodec.last_counter`` is shared state: one thread per codec set.
"""

from __future__ import annotations

from protocol.can import frames
from protocol.can.candump import format_candump_line, parse_candump_line
from protocol.can.codec import (
    BY_ID,
    CODECS,
    DATABASE,
    DBC_PATH,
    DROP_WEIGHT_ARM_KEY,
    FrameCodec,
    SignalSpec,
)
from protocol.can.crc import crc8, frame_crc
from protocol.can.health import CanReceiver, FrameHealth
from protocol.can.status import (
    BAD_CRC,
    BAD_LENGTH,
    IMPLAUSIBLE,
    MISSING,
    N_STATUS,
    OK,
    OUT_OF_RANGE,
    REPEATED,
    REPLAYED,
    SATURATED,
    STALE,
    UNKNOWN_ID,
    Status,
    accepted,
)

__all__ = [
    "BAD_CRC",
    "BAD_LENGTH",
    "BY_ID",
    "CODECS",
    "DATABASE",
    "DBC_PATH",
    "DROP_WEIGHT_ARM_KEY",
    "IMPLAUSIBLE",
    "MISSING",
    "N_STATUS",
    "OK",
    "OUT_OF_RANGE",
    "REPEATED",
    "REPLAYED",
    "SATURATED",
    "STALE",
    "UNKNOWN_ID",
    "CanReceiver",
    "FrameCodec",
    "FrameHealth",
    "SignalSpec",
    "Status",
    "accepted",
    "crc8",
    "format_candump_line",
    "frame_crc",
    "frames",
    "parse_candump_line",
]

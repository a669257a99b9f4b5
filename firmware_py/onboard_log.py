"""The onboard log: append-only, CRC-framed binary records (CTD samples, events, mission progress).

Record = magic (2 bytes, 0xD5 0x56) | type (u8) | length (u16, payload bytes) | payload | CRC-32 (u32, over
type, length and payload); little endian. A reader scans for the magic and accepts a record only when it is
complete and its CRC matches; anything else advances one byte (resynchronisation). So a cut at any byte (power
loss in the middle of a write) loses at most the record being written, and records appended after a torn one
are found.

Write policy: each record goes to the injected file object in one ``write`` and is flushed to the OS at once
(a firmware crash loses nothing); ``sync()`` (``os.fsync`` on the vehicle) runs after a PROGRESS record at
most every LOG_FSYNC_S seconds of mission time (0: after every record), bounding what a power cut can lose to
that window and sparing the flash. Write errors are counted and reported once as an event, never raised into
the loop.

On restart, :func:`last_progress` gives the leg index, yo count and mission time to resume from.
"""

from __future__ import annotations

import math
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import IO

from firmware_py.events import EventId, EventRing
from protocol.enums import DuvMode

MAGIC = 0x56D5  # bytes D5 56 on disk
_HEADER = struct.Struct("<HBH")
_CRC = struct.Struct("<I")
MAX_PAYLOAD = 256


class RecordType(IntEnum):
    """Record types; numbers are on disk: never renumber."""

    BOOT = 1
    CTD = 2
    EVENT = 3
    PROGRESS = 4


_PAYLOADS: dict[RecordType, struct.Struct] = {
    RecordType.BOOT: struct.Struct("<dI"),  # t_s, boot counter
    RecordType.CTD: struct.Struct(
        "<ddddd"
    ),  # t_s, conductivity S/m, temperature degC, pressure dbar, depth m
    RecordType.EVENT: struct.Struct("<dHdd"),  # t_s, event id, a0, a1
    # t_s, mission elapsed s, leg index, yo count, mode, leg elapsed s, flags
    RecordType.PROGRESS: struct.Struct("<ddHHBdB"),
}


@dataclass(frozen=True)
class Progress:
    """Where the mission was when the record was written."""

    t_s: float
    mission_elapsed_s: float
    leg_index: int
    yo_count: int
    mode: int
    leg_elapsed_s: float
    flags: int


@dataclass(frozen=True)
class LogRecord:
    """One decoded record: its type, its byte offset in the file and its payload fields."""

    type: RecordType
    offset: int
    fields: tuple[float | int, ...]


def _noop() -> None:
    return None


class OnboardLog:
    """Writer: packs into preallocated buffers, one write + flush per record."""

    __slots__ = (
        "file",
        "sync",
        "fsync_interval_s",
        "events",
        "_buf",
        "_mv",
        "_last_sync_t",
        "records",
        "bytes_written",
        "errors",
        "_ok",
    )

    def __init__(
        self,
        file: IO[bytes],
        events: EventRing,
        sync: Callable[[], None] = _noop,
        fsync_interval_s: float = 10.0,
    ) -> None:
        self.file = file
        self.sync = sync
        self.fsync_interval_s = fsync_interval_s
        self.events = events
        self._buf = bytearray(_HEADER.size + MAX_PAYLOAD + _CRC.size)
        self._mv = memoryview(self._buf)
        self._last_sync_t = -1e300
        self.records = 0
        self.bytes_written = 0
        self.errors = 0
        self._ok = True

    def _finish(self, rtype: int, n: int) -> int:
        buf = self._buf
        _HEADER.pack_into(buf, 0, MAGIC, rtype, n)
        end = _HEADER.size + n
        _CRC.pack_into(buf, end, zlib.crc32(self._mv[2:end]))
        total = end + _CRC.size
        try:
            self.file.write(self._mv[:total])
            self.file.flush()
        except (OSError, ValueError):
            self.errors += 1
            if self._ok:
                self._ok = False
                self.events.push(0.0, EventId.LOG_WRITE_FAILED, 0.0, 0.0)
            return 0
        self.records += 1
        self.bytes_written += total
        return total

    def boot(self, t_s: float, counter: int) -> int:
        """Log a boot (start of a run or a restart)."""
        _PAYLOADS[RecordType.BOOT].pack_into(self._buf, _HEADER.size, t_s, counter)
        n = self._finish(RecordType.BOOT, _PAYLOADS[RecordType.BOOT].size)
        self._sync_now(t_s)
        return n

    def ctd(self, t_s: float, cond_s_m: float, temp_c: float, pres_dbar: float, depth_m: float) -> int:
        """Log one CTD sample."""
        s = _PAYLOADS[RecordType.CTD]
        s.pack_into(self._buf, _HEADER.size, t_s, cond_s_m, temp_c, pres_dbar, depth_m)
        return self._finish(RecordType.CTD, s.size)

    def event(self, t_s: float, event_id: int, a0: float, a1: float) -> int:
        """Log one event."""
        s = _PAYLOADS[RecordType.EVENT]
        s.pack_into(self._buf, _HEADER.size, t_s, event_id, a0, a1)
        return self._finish(RecordType.EVENT, s.size)

    def progress(
        self,
        t_s: float,
        mission_elapsed_s: float,
        leg_index: int,
        yo_count: int,
        mode: int,
        leg_elapsed_s: float,
        flags: int,
    ) -> int:
        """Log mission progress (the resume point); fsync per the policy."""
        s = _PAYLOADS[RecordType.PROGRESS]
        s.pack_into(
            self._buf, _HEADER.size, t_s, mission_elapsed_s, leg_index, yo_count, mode, leg_elapsed_s, flags
        )
        n = self._finish(RecordType.PROGRESS, s.size)
        if t_s - self._last_sync_t >= self.fsync_interval_s:
            self._sync_now(t_s)
        return n

    def _sync_now(self, t_s: float) -> None:
        self._last_sync_t = t_s
        try:
            self.sync()
        except OSError:
            self.errors += 1


def read_records(data: bytes) -> tuple[list[LogRecord], int]:
    """Decode every intact record; returns (records, bytes skipped as damaged). Host side (allocates)."""
    out: list[LogRecord] = []
    skipped = 0
    i = 0
    n = len(data)
    hs, cs = _HEADER.size, _CRC.size
    while i + hs + cs <= n:
        magic, rtype, length = _HEADER.unpack_from(data, i)
        end = i + hs + length
        ok = magic == MAGIC and length <= MAX_PAYLOAD and end + cs <= n
        if ok:
            (crc,) = _CRC.unpack_from(data, end)
            ok = crc == zlib.crc32(data[i + 2 : end])
        if ok:
            try:
                rt = RecordType(rtype)
                st = _PAYLOADS[rt]
                ok = st.size == length
            except ValueError:
                ok = False
        if not ok:
            i += 1
            skipped += 1
            continue
        out.append(LogRecord(rt, i, st.unpack_from(data, i + hs)))
        i = end + cs
    skipped += n - i if i < n else 0
    return out, skipped


def last_progress(records: list[LogRecord]) -> Progress | None:
    """The newest plausible PROGRESS record (the resume point), or None."""
    for rec in reversed(records):
        if rec.type is RecordType.PROGRESS:
            t, el, leg, yo, mode, leg_el, flags = rec.fields
            # an intact CRC says the bytes are what was written, not that they make sense: a record with
            # NaN or negative times (the mission clock would never time out) or no such mode is skipped
            times = (float(t), float(el), float(leg_el))
            if not all(math.isfinite(x) and x >= 0.0 for x in times) or not 0 <= int(mode) < len(DuvMode):
                continue
            return Progress(float(t), float(el), int(leg), int(yo), int(mode), float(leg_el), int(flags))
    return None

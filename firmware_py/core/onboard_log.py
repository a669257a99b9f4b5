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

Index (what the ground link serves without reading the log): the writer keeps a :class:`LogIndex` as it
writes (size, CRC-32 of every byte so far, intact records, CTD samples), so LOG_REQUEST_LIST is answered in
O(1) however long the log is. A log file that already exists is indexed once at start-up
(:func:`recover_index`, before the loop); :meth:`LogIndex.extend` scans in bounded slices, and its counts
are exactly what :func:`read_records` finds in the same bytes (a torn tail stays undecided until the bytes
after it decide it). :class:`LogView` is what the MAVLink log service is given: the index and a
positional reader.
"""

from __future__ import annotations

import math
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import IO

from firmware_py.core.events import EventId, EventRing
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


_MAGIC_BYTES = b"\xd5\x56"
#: The longest record on disk [bytes]: an undecided tail is always shorter.
RECORD_MAX_BYTES = 5 + MAX_PAYLOAD + 4
_CTD = int(RecordType.CTD)
_TYPE_SIZES: dict[int, int] = {int(t): st.size for t, st in _PAYLOADS.items()}


class LogIndex:
    """What LOG_ENTRY and DUV_LOG_SUMMARY need, kept as the log grows instead of re-read per request.

    ``size``: bytes of the log covered; ``crc32``: CRC-32 of those bytes; ``records``, ``ctd_samples``,
    ``skipped``: intact records, CTD records among them and damaged bytes in the decided part
    ``[0, scan_pos)``. The rest, ``[scan_pos, size)``, is a tail shorter than one record that the bytes after
    it will decide (a record being written, or a torn one): it is kept (``tail``) and counted as
    :func:`read_records` would count it now (``tail_ctd``), so :attr:`ctd_total` always equals the CTD
    records :func:`read_records` finds in the first ``size`` bytes. ``broken``: a write failed, the file may
    hold bytes the index never saw (the log service then re-indexes the file itself).
    """

    __slots__ = (
        "size",
        "crc32",
        "records",
        "ctd_samples",
        "skipped",
        "scan_pos",
        "tail",
        "tail_ctd",
        "broken",
    )

    def __init__(self) -> None:
        self.size = 0
        self.crc32 = 0
        self.records = 0
        self.ctd_samples = 0
        self.skipped = 0
        self.scan_pos = 0
        self.tail = b""
        self.tail_ctd = 0
        self.broken = False

    @property
    def ctd_total(self) -> int:
        """CTD records in the first ``size`` bytes, as :func:`read_records` counts them."""
        return self.ctd_samples + self.tail_ctd

    def note_record(self, record: bytes | memoryview, rtype: int) -> None:
        """The writer appended one whole, intact record (the per-record path: no scan, no re-read)."""
        if self.scan_pos == self.size:
            self.crc32 = zlib.crc32(record, self.crc32)
            self.size += len(record)
            self.scan_pos = self.size
            self.records += 1
            if rtype == _CTD:
                self.ctd_samples += 1
            return
        # after a torn tail (recovered at start-up): the new bytes decide it; tail + record < 2 records
        data = self.tail + bytes(record)
        self.crc32 = zlib.crc32(record, self.crc32)
        self.size += len(record)
        self._parse(data, self.scan_pos)

    def extend(self, read_at: Callable[[int, int], bytes], end: int, limit: int) -> int:
        """Index up to ``limit`` more bytes of the log towards offset ``end``; returns the bytes read.

        ``read_at(offset, n)`` returns the log's bytes there (fewer at its end). One call reads at most the
        undecided tail plus ``limit`` bytes and parses only those: the bounded slice a service call may spend.
        """
        new = min(end - self.size, limit)
        if new <= 0:
            return 0
        start = self.scan_pos
        want = self.size + new - start
        data = read_at(start, want)
        got = len(data)
        if got < want:  # the source ended early (shorter than said): index what there is
            new = got - (self.size - start)
            if new <= 0:
                return got
        self.crc32 = zlib.crc32(memoryview(data)[self.size - start : self.size - start + new], self.crc32)
        self.size += new
        self._parse(data, start)
        return got

    def _parse(self, data: bytes, base: int) -> None:
        """Decide records from ``scan_pos`` up to ``size``; ``data[k]`` is the byte at offset ``base + k``."""
        hs, cs = _HEADER.size, _CRC.size
        end_abs = self.size
        i = self.scan_pos - base
        n = end_abs - base
        while i + 2 <= n:
            j = data.find(_MAGIC_BYTES, i, n)
            if j < 0:  # no record starts before the last byte, which the next byte decides
                self.skipped += n - 1 - i
                i = n - 1
                break
            self.skipped += j - i
            i = j
            if i + hs + cs > n:
                break  # undecided: the header or CRC is not all there yet
            _magic, rtype, length = _HEADER.unpack_from(data, i)
            if length > MAX_PAYLOAD:
                self.skipped += 1
                i += 1
                continue
            rec_end = i + hs + length
            if rec_end + cs > n:
                break  # undecided: a record still being written, or torn
            (crc,) = _CRC.unpack_from(data, rec_end)
            if crc != zlib.crc32(memoryview(data)[i + 2 : rec_end]) or _TYPE_SIZES.get(rtype, -1) != length:
                self.skipped += 1
                i += 1
                continue
            self.records += 1
            if rtype == _CTD:
                self.ctd_samples += 1
            i = rec_end + cs
        self.scan_pos = base + i
        tail = bytes(data[i:n])
        if tail != self.tail:
            self.tail = tail
            self.tail_ctd = sum(1 for r in read_records(tail)[0] if r.type is RecordType.CTD) if tail else 0


def recover_index(read_at: Callable[[int, int], bytes], size: int, slice_bytes: int = 1 << 20) -> LogIndex:
    """Index an existing log of ``size`` bytes once (start-up, before the loop), ``slice_bytes`` at a time."""
    index = LogIndex()
    while index.size < size:
        if index.extend(read_at, size, slice_bytes) == 0:
            break
    return index


class LogView:
    """The onboard log as the ground link serves it: the writer's index and a positional reader.

    ``log``: the writer (its :attr:`OnboardLog.index` is read at each request, so an index recovered at
    start-up and assigned to it is seen). ``read_at(offset, n)``: the log's bytes (at most ``n``; fewer at its
    end). ``file_size()``: the bytes in the file now (only needed when a write failed: then the index may
    have missed bytes, and the log service re-indexes the file in slices). Calling the view returns the whole
    log, for consumers of the older ``Callable[[], bytes]`` contract (not the log service: it never does).
    """

    __slots__ = ("log", "read_at", "file_size")

    def __init__(
        self, log: OnboardLog, read_at: Callable[[int, int], bytes], file_size: Callable[[], int]
    ) -> None:
        self.log = log
        self.read_at = read_at
        self.file_size = file_size

    @property
    def index(self) -> LogIndex:
        """The writer's index."""
        return self.log.index

    def __call__(self) -> bytes:
        return self.read_at(0, self.file_size())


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
        "index",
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
        #: Kept as records are written (the file's earlier bytes: assign :func:`recover_index`'s result
        #: before more records are written).
        self.index = LogIndex()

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
            self.index.broken = True  # part of the record may be in the file: the index no longer knows
            if self._ok:
                self._ok = False
                self.events.push(0.0, EventId.LOG_WRITE_FAILED, 0.0, 0.0)
            return 0
        self.records += 1
        self.bytes_written += total
        self.index.note_record(self._mv[:total], rtype)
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

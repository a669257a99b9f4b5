"""The LOG_* protocol serving the onboard science log (the whole onboard log file, append-only).

LOG_REQUEST_LIST -> LOG_ENTRY + DUV_LOG_SUMMARY (size, CRC-32, CTD samples); LOG_REQUEST_DATA -> LOG_DATA
chunks paced at :data:`LOG_CHUNKS_PER_SERVICE` per service call; the ground re-requests what it missed;
LOG_REQUEST_END stops.

Bounded work per request (docs/security.md): a request only records what was asked (O(1), however many
arrive in one service call); :meth:`LogService.send_burst`, once per service call, does the work within a
budget: at most :data:`LOG_CHUNKS_PER_SERVICE` LOG_DATA + one LOG_ENTRY/DUV_LOG_SUMMARY pair sent, at most
``LOG_CHUNKS_PER_SERVICE * LOG_CHUNK_BYTES`` bytes read for data and :data:`LOG_SCAN_BYTES_PER_SERVICE` bytes
read and parsed for indexing. Pending requests are bounded: LIST requests coalesce into one pending answer
(``lists_coalesced``), a DATA request replaces the one in progress (as ArduPilot does).

Two kinds of source:

* a :class:`~firmware_py.core.onboard_log.LogView` (the flight executable): the writer's index answers LIST at
  once; data is read with ``pread`` in slices. If a write failed (the index may have missed bytes) the
  service re-indexes the file itself, in slices, as for the second kind.
* any ``Callable[[], bytes]`` returning the log so far (the harness, tests): called once per pending LIST, and
  its new bytes indexed in slices of :data:`LOG_SCAN_BYTES_PER_SERVICE` (append-only: bytes indexed for an
  earlier snapshot are not scanned again); the answer goes when the index has caught up.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Final

from firmware_py.core.onboard_log import RECORD_MAX_BYTES, LogIndex, LogView
from firmware_py.mavlink.counters import EndpointCounters

# LOG_CHUNK_BYTES (LOG_DATA's payload) and SCIENCE_LOG_ID are the wire's, shared with the ground station's
# downloader (protocol/mavlink/log_transfer.py); re-exported for the vehicle's modules.
from protocol.mavlink.log_transfer import LOG_CHUNK_BYTES as LOG_CHUNK_BYTES
from protocol.mavlink.log_transfer import SCIENCE_LOG_ID as SCIENCE_LOG_ID

#: LOG_DATA chunks sent per service call while answering LOG_REQUEST_DATA (90 bytes each: 9 kB/s at 10 Hz).
LOG_CHUNKS_PER_SERVICE: Final[int] = 10
#: Bytes of the log read and parsed per service call to index it (a snapshot source, or after a write error):
#: a few ms of Python per call (worst 4.8 ms measured); a one-day log (5.5 MB) is indexed in ~170 calls, once
#: (later only the new bytes).
LOG_SCAN_BYTES_PER_SERVICE: Final[int] = 32768
#: Most bytes one service call reads from the log (data slice + index slice with its undecided tail).
LOG_READ_BYTES_PER_SERVICE: Final[int] = (
    LOG_CHUNKS_PER_SERVICE * LOG_CHUNK_BYTES + LOG_SCAN_BYTES_PER_SERVICE + RECORD_MAX_BYTES
)
#: Most messages one service call sends (the LIST answer pair and the data chunks).
LOG_MSGS_PER_SERVICE: Final[int] = LOG_CHUNKS_PER_SERVICE + 2
_SLICE_BYTES: Final[int] = LOG_CHUNKS_PER_SERVICE * LOG_CHUNK_BYTES
_EMPTY_CHUNK: Final[bytes] = bytes(LOG_CHUNK_BYTES)


class LogService:
    """Serves ``source`` (a :class:`LogView`, or a callable giving the log's bytes so far; None: no log
    offered) over LOG_*; see the module docstring. The work counters (``bytes_read``, ``max_call_bytes``,
    ``max_call_msgs``, ``lists_received``, ``lists_coalesced``, ``lists_answered``) are what the regression
    tests check and the bench reports."""

    def __init__(self, mav: Any, counters: EndpointCounters, source: Callable[[], bytes] | None) -> None:
        self._mav = mav
        self.counters = counters
        self.source = source
        self._view: LogView | None = source if isinstance(source, LogView) else None
        #: The index this service keeps itself (a snapshot source, or a view whose writer's index broke).
        self.own_index = LogIndex()
        self._data = b""  # a snapshot source's bytes being served (the latest snapshot)
        self._target = -1  # end offset the own index is catching up to for a pending LIST, -1 none
        self._list_pending = False
        #: Offset of the next LOG_DATA, -1 idle.
        self.next_offset = -1
        self._end = 0
        self._req_ofs = -1  # a LOG_REQUEST_DATA not yet started (handled in send_burst), -1 none
        self._req_count = 0
        self._call_bytes = 0
        self.bytes_read = 0
        self.max_call_bytes = 0
        self.max_call_msgs = 0
        self.lists_received = 0
        self.lists_coalesced = 0
        self.lists_answered = 0

    # ------------------------------------------------------------------ requests: O(1) each
    def request_end(self) -> None:
        """LOG_REQUEST_END: stop sending."""
        self.next_offset = -1
        self._req_ofs = -1

    def request_list(self) -> None:
        """LOG_REQUEST_LIST: answered by the next :meth:`send_burst` (requests pending meanwhile coalesce)."""
        self.lists_received += 1
        if self._list_pending:
            self.lists_coalesced += 1
        self._list_pending = True

    def request_data(self, log_id: int, ofs: int, count: int) -> None:
        """LOG_REQUEST_DATA: serve ``count`` bytes from ``ofs`` (replaces a request in progress)."""
        if log_id != SCIENCE_LOG_ID or self.source is None:
            return
        self._req_ofs = max(0, ofs)
        self._req_count = max(0, count)

    # ------------------------------------------------------------------ reading, counted
    def _read_view(self, ofs: int, n: int) -> bytes:
        assert self._view is not None
        try:
            data = self._view.read_at(ofs, n)
        except OSError:
            data = b""
        self._call_bytes += len(data)
        return data

    def _read_snapshot(self, ofs: int, n: int) -> bytes:
        data = self._data[ofs : ofs + n]
        self._call_bytes += len(data)
        return data

    def _own(self) -> bool:
        """Whether the own index serves (not the writer's)."""
        return self._view is None or self._view.index.broken

    def _index(self) -> LogIndex:
        view = self._view
        if view is None or view.index.broken:
            return self.own_index
        return view.index

    def _snapshot(self) -> None:
        """A snapshot source: take the log's bytes so far (append-only: a later one extends the earlier)."""
        assert self.source is not None
        try:
            data = self.source()
        except OSError:
            return  # keep the previous snapshot; the ground asks again
        old = self._data
        if len(data) < len(old):
            return
        idx = self.own_index
        k = idx.scan_pos
        lo = max(0, k - RECORD_MAX_BYTES)
        if data[lo:k] != old[lo:k]:  # not an extension of what was indexed (another log): index it afresh
            self.own_index = LogIndex()
        self._data = bytes(data)

    def _served_size(self) -> int:
        """Bytes a LOG_REQUEST_DATA may read: the index's size (a snapshot: the snapshot's size)."""
        if self._view is None:
            return len(self._data)
        return self._index().size

    # ------------------------------------------------------------------ the bounded work, once per call
    def send_burst(self) -> None:
        """This call's share of the work: the LIST answer when ready, then up to
        :data:`LOG_CHUNKS_PER_SERVICE` LOG_DATA chunks (see the module docstring for the budget)."""
        self._call_bytes = 0
        msgs = 0
        if self._list_pending:
            msgs += self._serve_list()
        if self._req_ofs >= 0:
            msgs += self._start_data()
        msgs += self._send_chunks()
        self.bytes_read += self._call_bytes
        if self._call_bytes > self.max_call_bytes:
            self.max_call_bytes = self._call_bytes
        if msgs > self.max_call_msgs:
            self.max_call_msgs = msgs

    def _serve_list(self) -> int:
        mav = self._mav
        if self.source is None:
            self._list_pending = False
            mav.send(mav.log_entry_encode(0, 0, 0, 0, 0))
            self.lists_answered += 1
            return 1
        if self._own():
            idx = self.own_index
            if self._target < 0:  # a new pending LIST: the end it must cover
                if self._view is None:
                    self._snapshot()
                    idx = self.own_index
                    self._target = len(self._data)
                else:
                    try:
                        self._target = self._view.file_size()
                    except OSError:
                        self._target = idx.size
            read = self._read_view if self._view is not None else self._read_snapshot
            idx.extend(read, self._target, LOG_SCAN_BYTES_PER_SERVICE)
            if idx.size < self._target:
                return 0  # more slices in the next calls; LISTs arriving meanwhile coalesce into this one
            self._target = -1
        idx = self._index()
        self._list_pending = False
        size = idx.size
        samples = idx.ctd_total
        mav.send(mav.log_entry_encode(SCIENCE_LOG_ID, 1, SCIENCE_LOG_ID, 0, size))
        mav.send(
            mav.duv_log_summary_encode(SCIENCE_LOG_ID, size, idx.crc32, samples, 1 if samples else 0, samples)
        )
        self.lists_answered += 1
        return 2

    def _start_data(self) -> int:
        ofs, count = self._req_ofs, self._req_count
        self._req_ofs = -1
        if self._view is None and not self._data:
            self._snapshot()  # a DATA before any LIST: serve the log as it is now
        size = self._served_size()
        if ofs >= size:  # past the end: one empty chunk says so
            self._mav.send(self._mav.log_data_encode(SCIENCE_LOG_ID, ofs, 0, _EMPTY_CHUNK))
            self.next_offset = -1
            return 1
        self.next_offset = ofs  # a new request replaces the one in progress (ArduPilot does the same)
        self._end = min(size, ofs + count)
        return 0

    def _send_chunks(self) -> int:
        ofs = self.next_offset
        if ofs < 0:
            return 0
        mav = self._mav
        end = self._end
        read = self._read_view if self._view is not None else self._read_snapshot
        block = read(ofs, min(end - ofs, _SLICE_BYTES))  # one read per call for all its chunks
        if not block:  # the file could not be read: try again next call
            return 0
        base = ofs
        sent = 0
        for _ in range(LOG_CHUNKS_PER_SERVICE):
            chunk = block[ofs - base : ofs - base + LOG_CHUNK_BYTES]
            n = len(chunk)
            if n == 0:
                break
            mav.send(mav.log_data_encode(SCIENCE_LOG_ID, ofs, n, chunk + _EMPTY_CHUNK[n:]))
            self.counters.log_chunks_sent += 1
            sent += 1
            ofs += n
            if ofs >= end:
                self.next_offset = -1
                return sent
        self.next_offset = ofs
        return sent

"""The LOG_* protocol serving the onboard science log (the whole onboard log file, append-only).

LOG_REQUEST_LIST -> LOG_ENTRY + DUV_LOG_SUMMARY (size, CRC-32); LOG_REQUEST_DATA -> LOG_DATA chunks paced at
:data:`LOG_CHUNKS_PER_SERVICE` per service call; the ground re-requests what it missed; LOG_REQUEST_END stops.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from typing import Any, Final

from firmware_py.mavlink.counters import EndpointCounters
from firmware_py.onboard_log import RecordType, read_records

#: LOG_DATA chunks sent per service call while answering LOG_REQUEST_DATA (90 bytes each: 9 kB/s at 10 Hz).
LOG_CHUNKS_PER_SERVICE: Final[int] = 10
#: LOG_DATA payload size [bytes] (MAVLink common.xml).
LOG_CHUNK_BYTES: Final[int] = 90
#: The one log the vehicle offers: the whole onboard log (append-only, so a later snapshot extends it).
SCIENCE_LOG_ID: Final[int] = 1


class LogService:
    """Serves ``source()`` (the onboard log's bytes so far; None: no log offered) over LOG_*."""

    def __init__(self, mav: Any, counters: EndpointCounters, source: Callable[[], bytes] | None) -> None:
        self._mav = mav
        self.counters = counters
        self.source = source
        self._data = b""  # the snapshot being served (taken at LOG_REQUEST_LIST)
        #: Offset of the next LOG_DATA, -1 idle.
        self.next_offset = -1
        self._end = 0

    def request_end(self) -> None:
        """LOG_REQUEST_END: stop sending."""
        self.next_offset = -1

    def _snapshot(self) -> None:
        if self.source is None:
            return
        try:
            data = self.source()
        except OSError:
            return  # keep the previous snapshot; the ground asks again
        if len(data) >= len(self._data):  # append-only: a later snapshot extends the earlier one
            self._data = bytes(data)

    def request_list(self) -> None:
        """LOG_REQUEST_LIST: LOG_ENTRY and DUV_LOG_SUMMARY of a fresh snapshot (num_logs 0 without one)."""
        mav = self._mav
        if self.source is None:
            mav.send(mav.log_entry_encode(0, 0, 0, 0, 0))
            return
        self._snapshot()
        data = self._data
        size = len(data)
        samples = sum(1 for r in read_records(data)[0] if r.type is RecordType.CTD)
        mav.send(mav.log_entry_encode(SCIENCE_LOG_ID, 1, SCIENCE_LOG_ID, 0, size))
        mav.send(
            mav.duv_log_summary_encode(
                SCIENCE_LOG_ID, size, zlib.crc32(data), samples, 1 if samples else 0, samples
            )
        )

    def request_data(self, log_id: int, ofs: int, count: int) -> None:
        """LOG_REQUEST_DATA: serve ``count`` bytes from ``ofs`` (replaces a request in progress)."""
        if log_id != SCIENCE_LOG_ID or self.source is None:
            return
        if not self._data:
            self._snapshot()
        size = len(self._data)
        if ofs >= size:  # past the end: one empty chunk says so
            self._mav.send(self._mav.log_data_encode(log_id, ofs, 0, bytes(LOG_CHUNK_BYTES)))
            self.next_offset = -1
            return
        self.next_offset = ofs  # a new request replaces the one in progress (ArduPilot does the same)
        self._end = min(size, ofs + count)

    def send_burst(self) -> None:
        """Up to :data:`LOG_CHUNKS_PER_SERVICE` LOG_DATA chunks of the request in progress."""
        ofs = self.next_offset
        if ofs < 0:
            return
        data = self._data
        mav = self._mav
        end = self._end
        for _ in range(LOG_CHUNKS_PER_SERVICE):
            chunk = data[ofs : min(end, ofs + LOG_CHUNK_BYTES)]
            n = len(chunk)
            mav.send(mav.log_data_encode(SCIENCE_LOG_ID, ofs, n, chunk + bytes(LOG_CHUNK_BYTES - n)))
            self.counters.log_chunks_sent += 1
            ofs += n
            if ofs >= end:
                self.next_offset = -1
                return
        self.next_offset = ofs

"""Science-log download over the common LOG_* protocol, lossless over a lossy link, resumable.

The ground drives it (docs/protocol_mavlink.md): LOG_REQUEST_LIST until LOG_ENTRY and DUV_LOG_SUMMARY (size,
CRC-32 of the whole log) arrive; then LOG_REQUEST_DATA for the ranges still missing, one request at a time.
A request is over when its last chunk arrives or the stream has been silent for ``idle_s``; then the next
missing range is asked for. Lost requests, lost chunks and link drops only cost time: what arrived is kept
(per 90-byte chunk) and only the holes are asked for again. The reassembled file must match the CRC-32, else
everything is fetched again. :meth:`LogDownloader.save_partial` / ``resume_from`` carry a download across
ground-station restarts (``FILE.part`` holds the bytes, ``FILE.part.map`` one byte per chunk).

What the link says is not trusted with memory or disk: a LOG_ENTRY announcing more than ``max_bytes``
(:data:`MAX_LOG_BYTES` by default; ``duv gcs log download --max-log-bytes``) is refused before anything is
allocated (:attr:`LogDownloader.oversize`; a spoofed size of 2^32-1 used to allocate 4 GiB at once), and with
``path`` the bytes stream into ``FILE.part`` (sparse, written chunk by chunk, renamed to FILE when the CRC-32
matches) instead of living in memory. A LOG_DATA whose count does not fit its chunk is ignored.

Time comes from the caller (``step(now_s)``): simulated in tests, monotonic on the command line.
"""

from __future__ import annotations

import os
import zlib
from pathlib import Path
from typing import IO, Any, Final

from protocol.mavlink.log_transfer import LOG_CHUNK_BYTES, SCIENCE_LOG_ID
from tools.gcs.station import GroundStation

#: Longest single LOG_REQUEST_DATA [chunks]: bounds what one lost request or a link drop wastes.
MAX_REQUEST_CHUNKS: Final[int] = 256
#: Holes closer than this many held chunks are fetched in one request (resending a few is cheaper than a
#: round trip per hole).
MERGE_GAP_CHUNKS: Final[int] = 4
#: Largest onboard log the ground accepts [bytes] unless told otherwise: the onboard science log grows by
#: about 3 MB a day (CTD at 1 Hz, events, progress), so 256 MiB is months of records with room to spare.
MAX_LOG_BYTES: Final[int] = 256 * 1024 * 1024
#: Block size of the streamed CRC-32 over the part file.
_CRC_BLOCK: Final[int] = 1 << 20


class LogDownloader:
    """Download the vehicle's science log through ``station``; see the module docstring.

    ``retry_s``: resend LOG_REQUEST_LIST this often until answered. ``idle_s``: a request whose stream has
    been silent this long is over (its missing chunks are asked for again). ``max_bytes``: a larger
    announced log is refused (:attr:`oversize`). ``path``: stream the bytes into ``path``'s part file
    (and resume from it); without it they are held in :attr:`data`.
    """

    def __init__(
        self,
        station: GroundStation,
        *,
        log_id: int = SCIENCE_LOG_ID,
        retry_s: float = 1.0,
        idle_s: float = 0.5,
        resume_from: Path | None = None,
        max_bytes: int = MAX_LOG_BYTES,
        path: Path | None = None,
    ) -> None:
        self.station = station
        self.max_bytes = max_bytes
        self.oversize = -1  # the last announced size over max_bytes (refused), -1 none
        self.path = path
        self._fh: IO[bytes] | None = None
        self._writes = 0  # part-file writes so far: the streamed CRC-32 is recomputed only after one
        self._crc_at = (-1, False)
        self.log_id = log_id
        self.retry_s = retry_s
        self.idle_s = idle_s
        self.size = -1  # unknown until LOG_ENTRY
        self.crc32 = -1  # unknown until DUV_LOG_SUMMARY
        self.sample_count = -1
        self.data = bytearray()
        self.have = bytearray()  # one flag per chunk
        self.missing = 0
        self.requests_sent = 0
        self.chunks_received = 0
        self.duplicates = 0
        self.crc_failures = 0
        self.no_log = False  # the vehicle said it has none
        self._req_end = -1  # chunk index just past the request in flight, -1 none
        self._last_activity_s = float("-inf")
        self._list_sent_s = float("-inf")
        self._resume = resume_from if path is None else (path if _part(path).exists() else None)
        station.listeners.append(self._on_message)

    # ------------------------------------------------------------------ state
    @property
    def n_chunks(self) -> int:
        """Chunks in the log (0 until its size is known)."""
        return 0 if self.size < 0 else (self.size + LOG_CHUNK_BYTES - 1) // LOG_CHUNK_BYTES

    @property
    def complete(self) -> bool:
        """Every byte arrived and the whole file matches the vehicle's CRC-32."""
        return self.size >= 0 and self.crc32 >= 0 and self.missing == 0 and self._crc_ok()

    @property
    def received_bytes(self) -> int:
        """Bytes held so far."""
        if self.size < 0:
            return 0
        n = self.n_chunks
        held = sum(self.have)
        if n and self.have[n - 1]:
            held -= 1
            return held * LOG_CHUNK_BYTES + (self.size - (n - 1) * LOG_CHUNK_BYTES)
        return held * LOG_CHUNK_BYTES

    def _crc_ok(self) -> bool:
        if self._fh is None:
            return zlib.crc32(bytes(self.data)) == self.crc32
        if self._crc_at[0] == self._writes:
            return self._crc_at[1]
        self._fh.flush()
        self._fh.seek(0)
        crc = 0
        while block := self._fh.read(_CRC_BLOCK):
            crc = zlib.crc32(block, crc)
        self._crc_at = (self._writes, crc == self.crc32)
        return self._crc_at[1]

    def _open_part(self) -> IO[bytes]:
        assert self.path is not None
        part = _part(self.path)
        if self._fh is None:
            self._fh = open(part, "r+b" if part.exists() else "w+b")  # noqa: SIM115 - held open
        return self._fh

    def _set_size(self, size: int) -> None:
        if size == self.size:
            return
        if not 0 <= size <= self.max_bytes:
            self.oversize = size  # nothing allocated, nothing requested
            return
        if size < self.size:  # the log is append-only: a smaller one is another log; start over
            self.data = bytearray()
            self.have = bytearray()
            if self._fh is not None:
                self._fh.truncate(0)
                self._writes += 1
        old_n = len(self.have)
        if old_n and self.size % LOG_CHUNK_BYTES:
            self.have[old_n - 1] = 0  # the old last chunk was short: fetch it again in full
        self.size = size
        n = self.n_chunks
        if self.path is None:
            self.data.extend(bytes(size - len(self.data)))
        self.have.extend(bytes(n - old_n))
        self.missing = n - sum(self.have)
        if self.path is not None:
            fh = self._open_part()
            held = fh.seek(0, os.SEEK_END)  # a resumed part file: what an earlier run wrote
            fh.truncate(size)  # sparse: no memory, and disk only for what arrives
            self._writes += 1
            if self._resume is not None:
                self._load_map(self._resume, min(held, size))
                self._resume = None
        elif self._resume is not None:
            self._load_partial(self._resume)
            self._resume = None

    # ------------------------------------------------------------------ messages
    def _on_message(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "LOG_ENTRY":
            if int(msg.num_logs) == 0:
                self.no_log = True
            elif int(msg.id) == self.log_id:
                self._set_size(int(msg.size))
        elif kind == "DUV_LOG_SUMMARY" and int(msg.id) == self.log_id:
            self.crc32 = int(msg.crc32)
            self.sample_count = int(msg.sample_count)
        elif kind == "LOG_DATA" and int(msg.id) == self.log_id and self.size >= 0:
            self._on_data(int(msg.ofs), int(msg.count), msg.data)

    def _on_data(self, ofs: int, count: int, payload: Any) -> None:
        self._last_activity_s = self._now_s
        if count == 0 or ofs % LOG_CHUNK_BYTES or ofs + count > self.size:
            if ofs >= self.size:
                self._req_end = -1  # the vehicle says: past the end
            return
        if count != min(LOG_CHUNK_BYTES, self.size - ofs) or len(payload) < count:
            return  # not a whole chunk: it would shift the bytes after it (or hold a hole)
        i = ofs // LOG_CHUNK_BYTES
        self.chunks_received += 1
        if self.have[i]:
            self.duplicates += 1
        else:
            chunk = bytes(payload[:count])
            if self._fh is not None:
                self._fh.seek(ofs)
                self._fh.write(chunk)
                self._writes += 1
            else:
                self.data[ofs : ofs + count] = chunk
            self.have[i] = 1
            self.missing -= 1
        if i + 1 >= self._req_end:
            self._req_end = -1  # the request's last chunk: ask for the next range now

    # ------------------------------------------------------------------ driving
    _now_s: float = 0.0

    def step(self, now_s: float) -> bool:
        """Send whatever request is due at ``now_s``; returns True when the download is complete."""
        self._now_s = now_s
        st = self.station
        if self.oversize >= 0 and self.size < 0:
            return False  # refused: see `oversize`; the caller reports it
        if self.size < 0 or self.crc32 < 0:
            if now_s - self._list_sent_s >= self.retry_s:
                st.send(st.mav.log_request_list_encode(st.target_system, st.target_component, 0, 0xFFFF))
                self._list_sent_s = now_s
            return False
        if self.missing == 0:
            if self._crc_ok():
                if self._req_end != -2:
                    st.send(st.mav.log_request_end_encode(st.target_system, st.target_component))
                    self._req_end = -2  # done: the end was sent once
                return True
            self.crc_failures += 1  # should not happen (each chunk has a frame CRC): fetch it all again
            self.have = bytearray(self.n_chunks)
            self.missing = self.n_chunks
            self._req_end = -1
        if self._req_end >= 0 and now_s - self._last_activity_s < self.idle_s:
            return False  # a request is being answered
        first, end = self._next_range()
        st.send(
            st.mav.log_request_data_encode(
                st.target_system,
                st.target_component,
                self.log_id,
                first * LOG_CHUNK_BYTES,
                min(self.size, end * LOG_CHUNK_BYTES) - first * LOG_CHUNK_BYTES,
            )
        )
        self.requests_sent += 1
        self._req_end = end
        self._last_activity_s = now_s
        return False

    def _next_range(self) -> tuple[int, int]:
        """The first missing chunk and the end of the range to ask for (holes merged across small gaps)."""
        have = self.have
        n = len(have)
        first = have.index(0)
        end = first + 1
        gap = 0
        k = first + 1
        limit = min(n, first + MAX_REQUEST_CHUNKS)
        while k < limit:
            if have[k]:
                gap += 1
                if gap > MERGE_GAP_CHUNKS:
                    break
            else:
                gap = 0
                end = k + 1
            k += 1
        return first, end

    # ------------------------------------------------------------------ files
    def save(self, path: Path) -> None:
        """Write the complete, verified log to ``path`` (and remove any partial files).

        Streamed to ``self.path``'s part file: the part file is renamed (``path`` must be ``self.path``)."""
        if not self.complete:
            raise RuntimeError("the log is not complete")
        if self._fh is not None:
            if path != self.path:
                raise ValueError(f"streamed to {self.path}, not {path}")
            self._fh.close()
            self._fh = None
            os.replace(_part(path), path)
        else:
            path.write_bytes(bytes(self.data))
        for extra in (_part(path), _map(path)):
            extra.unlink(missing_ok=True)

    def save_partial(self, path: Path) -> None:
        """Keep what arrived so far, so a later run can resume (``resume_from=path``, or ``path=path``)."""
        if self.size < 0:
            return
        if self._fh is not None:
            self._fh.flush()  # the bytes before the map that says they are there
            os.fsync(self._fh.fileno())
        else:
            _part(path).write_bytes(bytes(self.data))
        tmp = _map(path).with_name(_map(path).name + ".tmp")
        tmp.write_bytes(bytes(self.have))
        os.replace(tmp, _map(path))

    def close(self) -> None:
        """Close the part file (streamed downloads); what arrived stays in it."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def _load_map(self, path: Path, held_bytes: int) -> None:
        """A streamed resume: the bytes are already in the part file; the map says which chunks are good."""
        try:
            have = _map(path).read_bytes()
        except OSError:
            return
        n = min(len(have), len(self.have), held_bytes // LOG_CHUNK_BYTES)
        for i in range(n):  # whole chunks only; the old last chunk may have been short
            if have[i] and not self.have[i]:
                self.have[i] = 1
                self.missing -= 1

    def _load_partial(self, path: Path) -> None:
        try:
            data = _part(path).read_bytes()
            have = _map(path).read_bytes()
        except OSError:
            return
        n = min(len(have), len(self.have), len(data) // LOG_CHUNK_BYTES)
        for i in range(n):  # whole chunks only; the old last chunk may have been short
            if have[i] and not self.have[i]:
                self.data[i * LOG_CHUNK_BYTES : (i + 1) * LOG_CHUNK_BYTES] = data[
                    i * LOG_CHUNK_BYTES : (i + 1) * LOG_CHUNK_BYTES
                ]
                self.have[i] = 1
                self.missing -= 1


def _part(path: Path) -> Path:
    return path.with_name(path.name + ".part")


def _map(path: Path) -> Path:
    return path.with_name(path.name + ".part.map")

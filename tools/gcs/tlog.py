"""The telemetry log (tlog) as MAVProxy and QGroundControl write it: per record, 8-byte big-endian Unix
microseconds, then one MAVLink frame (v1 or v2, signed or not).

:class:`TlogLink` writes one (a send-only link the firmware's endpoint sends into); :func:`read_tlog` reads
one back record by record and refuses a truncated or corrupt file instead of skipping bytes.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

_STAMP = struct.Struct(">Q")


class TlogLink:
    """A send-only :class:`~firmware_py.udp_link.Link` that appends every datagram to a tlog file."""

    def __init__(self, fh: BinaryIO, clock_unix_s: Callable[[], float]) -> None:
        self._fh = fh
        self._clock = clock_unix_s
        self.datagrams = 0
        self.bytes = 0

    def send(self, data: bytes) -> None:
        self._fh.write(_STAMP.pack(round(self._clock() * 1e6)))
        self._fh.write(data)
        self.datagrams += 1
        self.bytes += len(data)

    def recv(self) -> bytes | None:
        return None  # the fleet's ground link is one-way (telemetry and science down, no commands up)


def frame_length(buf: bytes | memoryview, i: int) -> int:
    """Length of the MAVLink frame starting at ``buf[i]`` (v1 or v2, signed or not); 0 if it is not one."""
    stx = buf[i]
    if stx == 0xFD:  # v2: STX len incompat compat seq sys comp msgid(3) payload crc(2) [signature(13)]
        return 12 + buf[i + 1] + (13 if buf[i + 2] & 0x01 else 0)
    if stx == 0xFE:  # v1: STX len seq sys comp msgid payload crc(2)
        return 8 + buf[i + 1]
    return 0


def read_tlog(path: Path) -> Iterator[tuple[int, bytes]]:
    """(Unix microseconds, frame) of every record of a tlog written by :class:`TlogLink`."""
    data = path.read_bytes()
    i = 0
    n = len(data)
    while i + 8 < n:
        (t_us,) = _STAMP.unpack_from(data, i)
        size = frame_length(data, i + 8)
        if size == 0 or i + 8 + size > n:
            raise ValueError(f"{path}: record at byte {i} is not a MAVLink frame (truncated or corrupt log)")
        yield t_us, data[i + 8 : i + 8 + size]
        i += 8 + size


def frame_system_id(frame: bytes) -> int:
    """The sender's system id in a MAVLink v1 or v2 frame."""
    return frame[5] if frame[0] == 0xFD else frame[3]

"""can.log in candump ``-L`` text, written in batches: the harness logs ~14 frames per 0.1 s step.

A line is ``(T) vcan0 III#DATA``, exactly :func:`protocol.can.candump.format_candump_line`'s, but built from
pieces that repeat: the time prefix is formatted once per distinct time (every frame of a lockstep step
shares it), the ``vcan0 III#`` head once per frame id, and lines are joined and written every
:data:`BATCH_LINES` frames (and on :meth:`CandumpLog.flush`) instead of two ``write`` calls per frame.
The file is byte-for-byte what the per-frame writer produced; tests/test_canlog.py holds it to that.
"""

from __future__ import annotations

from typing import IO

#: Lines held before they are written (about 10 s of simulated time; ~130 kB of text).
BATCH_LINES = 4096


class CandumpLog:
    """A buffered candump ``-L`` writer on a text stream; call :meth:`flush` before reading the stream."""

    __slots__ = ("_out", "_channel", "_lines", "_t", "_prefix", "_heads", "lines_written")

    def __init__(self, out: IO[str], channel: str = "vcan0") -> None:
        self._out = out
        self._channel = channel
        self._lines: list[str] = []
        self._t = float("nan")  # never equal to a time, so the first frame formats its prefix
        self._prefix = ""
        self._heads: dict[int, str] = {}
        #: Frames logged so far (flushed or not).
        self.lines_written = 0

    def write(self, t_s: float, frame_id: int, data: bytes | bytearray) -> None:
        """Log one frame stamped ``t_s`` (simulated seconds)."""
        if t_s != self._t:
            self._t = t_s
            self._prefix = f"({t_s:.6f}) "
        head = self._heads.get(frame_id)
        if head is None:
            ident = f"{frame_id:03X}" if frame_id <= 0x7FF else f"{frame_id:08X}"
            head = self._heads[frame_id] = f"{self._channel} {ident}#"
        lines = self._lines
        lines.append(self._prefix + head + data.hex().upper())
        self.lines_written += 1
        if len(lines) >= BATCH_LINES:
            self.flush()

    def flush(self) -> None:
        """Write the held lines (each with its newline) to the stream."""
        if self._lines:
            self._lines.append("")  # the last line's newline
            self._out.write("\n".join(self._lines))
            self._lines.clear()

"""hil.canlog: the batched candump writer writes exactly the per-frame formatter's lines."""

from __future__ import annotations

import io

from hil.canlog import BATCH_LINES, CandumpLog
from protocol.can.candump import format_candump_line, parse_candump_line


def _frames(n: int) -> list[tuple[float, int, bytes]]:
    """Frames with repeating times (one lockstep step shares a time), short and extended ids, empty data."""
    out = []
    for i in range(n):
        t = (i // 14) * 0.1  # 14 frames per step
        frame_id = (0x080 + 7 * i) % 0x800 if i % 97 else 0x18FF_0000 + i  # every 97th: a 29-bit id
        out.append((t, frame_id, bytes((i * 31 + k) % 256 for k in range(i % 9))))
    return out


def test_batched_log_is_the_per_frame_log_byte_for_byte() -> None:
    frames = _frames(2 * BATCH_LINES + 123)  # across two batch boundaries and a partial batch
    expected = "".join(format_candump_line(t, "vcan0", i, d) + "\n" for t, i, d in frames)
    out = io.StringIO()
    log = CandumpLog(out)
    for t, i, d in frames:
        log.write(t, i, d)
    log.flush()
    assert out.getvalue() == expected
    assert log.lines_written == len(frames)
    t97, id97, data97 = frames[97]
    assert parse_candump_line(out.getvalue().splitlines()[97]) == (round(t97, 6), "vcan0", id97, data97)


def test_lines_are_held_until_a_batch_fills_or_flush() -> None:
    out = io.StringIO()
    log = CandumpLog(out)
    log.write(1.5, 0x123, b"\x01\x02")
    assert out.getvalue() == ""  # held: a reader must flush first
    log.flush()
    log.flush()  # nothing more held: writes nothing
    assert out.getvalue() == "(1.500000) vcan0 123#0102\n"
    for _ in range(BATCH_LINES):
        log.write(1.6, 0x124, b"")
    assert out.getvalue().count("\n") == 1 + BATCH_LINES  # a full batch goes out by itself

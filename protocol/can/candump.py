"""candump text format: read and write.

Written: the log format of ``candump -L`` (also what ``canplayer`` and ``cantools decode`` read)::

    (1700000000.000000) vcan0 123#DEADBEEF

Read: that format (11-bit ``123#``, 29-bit ``12345678#``, CAN FD ``123##<flags><data>``) and the screen format
of ``candump`` with or without a timestamp::

    (1700000000.000000)  vcan0  123   [4]  DE AD BE EF
    vcan0  123   [4]  DE AD BE EF

Remote frames and anything else return None (the caller counts them as bad lines). Never raises.
"""

from __future__ import annotations

_HEX = frozenset("0123456789abcdefABCDEF")


def format_candump_line(t_s: float, channel: str, frame_id: int, data: bytes | bytearray | memoryview) -> str:
    """One ``candump -L`` line (no newline); 11-bit ids as 3 hex digits, larger ids as 8 (extended)."""
    ident = f"{frame_id:03X}" if frame_id <= 0x7FF else f"{frame_id:08X}"
    return f"({t_s:.6f}) {channel} {ident}#{bytes(data).hex().upper()}"


def _hex_bytes(text: str) -> bytes | None:
    if len(text) % 2 or not set(text) <= _HEX:
        return None
    return bytes.fromhex(text)


def _parse_id(text: str) -> int | None:
    if not text or len(text) not in (3, 8) or not set(text) <= _HEX:
        return None
    value = int(text, 16)
    return value if len(text) == 8 or value <= 0x7FF else None


def parse_candump_line(line: str) -> tuple[float, str, int, bytes] | None:
    """``(t_s, channel, frame_id, data)`` of one line, or None if it is no data frame (t_s 0.0 if absent)."""
    parts = line.split()
    if not parts:
        return None
    t_s = 0.0
    if parts[0].startswith("(") and parts[0].endswith(")"):
        try:
            t_s = float(parts[0][1:-1])
        except ValueError:
            return None
        parts = parts[1:]
    if t_s != t_s or t_s in (float("inf"), float("-inf")):
        return None
    if len(parts) == 2 and "#" in parts[1]:
        channel, frame = parts
        ident, _, payload = frame.partition("#")
        if payload.startswith("#"):  # CAN FD: one flags nibble, then data
            if len(payload) < 2 or payload[1] not in _HEX:
                return None
            payload = payload[2:]
        frame_id = _parse_id(ident)
        data = _hex_bytes(payload)
        if frame_id is None or data is None or len(data) > 64:
            return None
        return t_s, channel, frame_id, data
    if len(parts) >= 3 and parts[2].startswith("[") and parts[2].endswith("]"):
        channel, ident = parts[0], parts[1]
        try:
            dlc = int(parts[2][1:-1])
        except ValueError:
            return None
        frame_id = _parse_id(ident)
        data = _hex_bytes("".join(parts[3:]))
        if frame_id is None or data is None or len(data) != dlc or any(len(p) != 2 for p in parts[3:]):
            return None
        return t_s, channel, frame_id, data
    return None

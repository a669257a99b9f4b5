"""Text that arrives over the link, made safe to print or record.

A STATUSTEXT echoes what the vehicle was sent (an unknown parameter name, say), and a PARAM_VALUE carries a
name: either can hold terminal escape sequences, carriage returns, bidirectional overrides. The ground
station passes every such text through :func:`printable` when it decodes it, and the recorder again before
it writes a text log line, so nothing from the link reaches a terminal or a recording raw.
"""

from __future__ import annotations

from typing import Final

#: Longest text from the link kept for display (STATUSTEXT carries 50 characters, a param id 16).
MAX_LINK_TEXT: Final[int] = 200


def printable(text: str, limit: int = MAX_LINK_TEXT) -> str:
    """``text`` from the link, safe to print or record: every non-printable character (control characters,
    escape sequences, bidirectional overrides, line separators) as a ``\\xNN`` / ``\\uNNNN`` escape, at most
    ``limit`` characters. Printable text comes back unchanged."""
    if text.isprintable() and len(text) <= limit:
        return text
    out = "".join(
        c if c.isprintable() else (f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")
        for c in text[:limit]
    )
    return out[:limit] + ("..." if len(text) > limit or len(out) > limit else "")

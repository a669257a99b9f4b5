"""The one error type for bad input (files, command-line values, parameters).

Every layer raises :class:`ConfigError` for input a user can fix; the ``duv`` command line turns it into one
line on stderr and exit code 2. It lives here, in the bottom layer, so that every package may raise it.
"""

from __future__ import annotations

#: Longest ``field`` / ``allowed`` text kept in the message: an echoed value (a 400-level nested array, a
#: megabyte string) is cut there, so the error stays one line. Long enough for what a user must read whole,
#: such as python-can's list of interface names (~300 characters).
MAX_PART_CHARS = 600


def _one_line(text: str, limit: int = MAX_PART_CHARS) -> str:
    flat = " ".join(str(text).split()) if ("\n" in text or "\r" in text) else str(text)
    return flat if len(flat) <= limit else flat[: limit - 15] + f"... ({len(flat)} chars)"


class ConfigError(ValueError):
    """Bad user input: names the source (file or option), the field and what is allowed.

    ``str(err)`` is the single line the command line prints, e.g.
    ``sim/params/x.toml: field 'mass.m_mr': must be in [1, 100] kg (got 250)``. Newlines are folded and a
    ``field`` or ``allowed`` longer than :data:`MAX_PART_CHARS` is cut (echoed values can be huge).
    """

    def __init__(self, source: str, field: str, allowed: str) -> None:
        self.source = source
        self.field = _one_line(field)
        self.allowed = _one_line(allowed)
        super().__init__(f"{source}: field '{self.field}': {self.allowed}")

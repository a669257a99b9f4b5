"""Unknown keys in input files, named with the nearest valid one.

A misspelled key (``pitch_dwn_deg``, a ``[limit]`` table) is the commonest mistake in a hand-written file;
"unknown key" or "pitch_down_deg required" alone leaves the user to find it. :func:`unknown_key` builds the
one-line :class:`~userinput.errors.ConfigError` every reader raises for it: the key's path, the nearest valid
key (``difflib``'s ratio, cutoff 0.6) when one is close, and the allowed keys.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from userinput.errors import ConfigError

#: difflib's similarity cutoff: "pitch_dwn_deg" -> "pitch_down_deg" (0.96), "limit" -> "limits" (0.91);
#: "leg" is not offered for "check" (0.25).
CUTOFF = 0.6


def nearest(key: str, allowed: Iterable[str]) -> str | None:
    """The valid key closest to ``key`` (None when none is close enough)."""
    match = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1, cutoff=CUTOFF)
    return match[0] if match else None


def unknown_key(source: str, field: str, key: str, allowed: Iterable[str], what: str = "key") -> ConfigError:
    """The error for an unknown ``key`` at ``field`` (its full path) of ``source``.

    ``what``: "key", "table", "factor" (the word the message uses).
    """
    names = sorted({str(a) for a in allowed})
    hint = nearest(key, names)
    said = f"unknown {what}; did you mean '{hint}'?" if hint is not None else f"unknown {what}"
    return ConfigError(source, field, f"{said} allowed: {', '.join(names) or 'none'}")

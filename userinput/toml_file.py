"""Read a TOML file the way every loader here does: a parsed table, or one ConfigError naming the file.

Every way a file can be bad ends in the same one-line ConfigError (the command line prints it and exits 2):
unreadable, not UTF-8, not valid TOML, nested deeper than :data:`MAX_NESTING` (no configuration of ours
nests more than a few levels; a file nested thousands of levels deep would exhaust the parser's recursion),
or holding an integer beyond +-:data:`MAX_INT` (TOML integers are unbounded; ``float()`` of a 400-digit one
raises OverflowError in any reader that checks a range).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Final

from userinput.errors import ConfigError

#: Deepest nesting of tables and arrays accepted (ours use at most 4).
MAX_NESTING: Final[int] = 32
#: Largest integer magnitude accepted (2^53: every integer up to it is exact as a float).
MAX_INT: Final[int] = 2**53
#: Largest file accepted [bytes]: a mission, scenario or parameter file is a few kB.
MAX_FILE_BYTES: Final[int] = 16 * 1024 * 1024


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse ``path``; an unreadable, undecodable, invalid or too deeply nested file is a ConfigError."""
    source = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ConfigError(source, "-", f"cannot read: {exc.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(source, "-", f"larger than {MAX_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(source, "-", f"not UTF-8 text (byte {exc.start})") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(source, "-", f"not valid TOML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise ConfigError(source, "-", f"nested deeper than {MAX_NESTING} levels") from None
    depth = nesting_depth(table)
    if depth > MAX_NESTING:
        raise ConfigError(source, "-", f"nested {depth} levels deep; at most {MAX_NESTING} allowed")
    huge = _huge_int_key(table)
    if huge:
        raise ConfigError(source, huge, f"integer beyond +-2^53 (at most {MAX_INT})")
    return table


def _huge_int_key(table: dict[str, Any]) -> str:
    """The dotted key of the first integer beyond +-MAX_INT ('' when there is none)."""
    stack: list[tuple[object, str]] = [(table, "")]
    while stack:
        item, key = stack.pop()
        if isinstance(item, dict):
            stack.extend((v, f"{key}.{k}" if key else str(k)) for k, v in item.items())
        elif isinstance(item, list):
            stack.extend((v, f"{key}[{i}]") for i, v in enumerate(item))
        elif isinstance(item, int) and not isinstance(item, bool) and abs(item) > MAX_INT:
            return key or "-"
    return ""


def nesting_depth(value: object, limit: int = MAX_NESTING + 1) -> int:
    """Levels of tables/arrays in ``value`` (a scalar is 0), counted iteratively up to ``limit``."""
    deepest = 0
    stack: list[tuple[object, int]] = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: list[object] = list(item.values())
        elif isinstance(item, list):
            children = list(item)
        else:
            continue
        depth += 1
        if depth > deepest:
            deepest = depth
            if deepest >= limit:
                return deepest
        stack.extend((child, depth) for child in children)
    return deepest

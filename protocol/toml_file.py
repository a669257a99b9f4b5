"""Read a TOML file the way every loader here does: a parsed table, or one ConfigError naming the file."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from protocol.errors import ConfigError


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse ``path``; an unreadable file or invalid TOML is a ConfigError (field ``-``) with the reason."""
    source = str(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise ConfigError(source, "-", f"cannot read: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(source, "-", f"not valid TOML ({str(exc).splitlines()[0]})") from None

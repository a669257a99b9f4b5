"""Signing timestamps persisted across restarts (the MAVLink 2 signing spec asks for it).

Without them a restarted vehicle forgets the last timestamp it accepted on each (link id, system, component)
stream, and a signed command captured before the restart is accepted again after it. :class:`SigningStore`
keeps a small text file: the vehicle's own timestamp and each stream's last accepted one, one per line::

    own 123456789
    stream 0 255 190 123456700

It is written atomically (a temporary file, then ``os.replace``), so a power cut leaves the old or the new
file, never half of one. At start-up the endpoint restores both (its own timestamp is then never below the
stored one, and a replayed frame of a known stream is refused). A file that exists but cannot be parsed is a
ConfigError at start-up (fail closed, one line naming the file and line): running without replay protection
must be a decision (delete the file), not an accident.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Final

from protocol.mavlink.signing import SIGNING_TIMESTAMP_MAX
from userinput.errors import ConfigError

#: At most this many streams are kept (the newest); a few ground stations and links at most in practice.
MAX_STREAMS: Final[int] = 256
#: Largest store file read [bytes].
MAX_FILE_BYTES: Final[int] = 64 * 1024

Stream = tuple[int, int, int]


class SigningStore:
    """Load and save the signing timestamps at ``path``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def load(self) -> tuple[int, dict[Stream, int]]:
        """(own timestamp, stream -> last accepted timestamp); (0, {}) when the file does not exist yet."""
        source = str(self.path)
        try:
            with open(self.path, "rb") as fh:
                data = fh.read(MAX_FILE_BYTES + 1)
        except FileNotFoundError:
            return 0, {}
        except OSError as exc:
            raise ConfigError(source, "-", f"cannot read the signing store: {exc.strerror}") from None
        if len(data) > MAX_FILE_BYTES:
            raise ConfigError(source, "-", f"signing store larger than {MAX_FILE_BYTES} bytes")
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError:
            raise ConfigError(source, "-", "signing store is not ASCII text") from None
        own = 0
        streams: dict[Stream, int] = {}
        for n, line in enumerate(text.splitlines(), start=1):
            parts = line.split()
            if not parts:
                continue
            try:
                values = [int(p) for p in parts[1:]]
            except ValueError:
                raise ConfigError(source, f"line {n}", "must be integers after the keyword") from None
            if parts[0] == "own" and len(values) == 1 and 0 <= values[0] <= SIGNING_TIMESTAMP_MAX:
                own = values[0]
            elif (
                parts[0] == "stream"
                and len(values) == 4
                and all(0 <= v <= 255 for v in values[:3])
                and 0 <= values[3] <= SIGNING_TIMESTAMP_MAX
            ):
                streams[(values[0], values[1], values[2])] = values[3]
            else:
                raise ConfigError(
                    source, f"line {n}", "must be 'own TS' or 'stream LINK SYS COMP TS' (TS < 2^48)"
                )
        return own, streams

    def save(self, own: int, streams: dict[Stream, int]) -> bool:
        """Write atomically; False (nothing raised) when the file system refuses (the caller counts it)."""
        newest = sorted(streams.items(), key=lambda kv: kv[1])[-MAX_STREAMS:]
        lines = [f"own {int(own)}"] + [f"stream {a} {b} {c} {int(ts)}" for (a, b, c), ts in newest]
        tmp = self.path.with_name(self.path.name + ".tmp")
        try:
            with open(tmp, "w", encoding="ascii") as fh:
                fh.write("\n".join(lines) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except OSError:
            return False
        return True

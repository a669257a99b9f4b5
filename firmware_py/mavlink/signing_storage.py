"""Signing timestamps persisted across restarts (the MAVLink 2 signing spec asks for it).

Without them a restarted vehicle forgets the last timestamp it accepted on each (link id, system, component)
stream, and a signed command captured before the restart is accepted again after it. :class:`SigningStore`
keeps a small text file: the vehicle's own timestamp, each stream's last accepted one, and an end line with
the number of streams (so a file cut at a line boundary is recognised as cut)::

    own 123456789
    stream 0 255 190 123456700
    end 1

It is written atomically (a temporary file, fsync, then ``os.replace``), so a power cut leaves the old or the
new file, never half of one. At start-up the endpoint restores both (its own timestamp is then never below
the stored one, and a replayed frame of a known stream is refused).

Every command-line entry point that takes ``--key`` keeps one (:func:`open_signing_store`): by default
beside the key, ``KEYFILE.sysN.store`` with N the system id of the side keeping it (the vehicle's, 1 by
default; the ground station's, 255), so a vehicle and a ground station, or two vehicles, sharing one key
file on one computer never share a store; ``--signing-store PATH`` names another. A missing store is created
at start-up (so an unwritable place fails then, not silently later). A store that exists but is damaged
(empty, only whitespace, cut short, not the format above) refuses to start: a ConfigError, one line naming
the file and how to reset it (``--reset-signing-store``). Running without replay protection must be a
decision, not an accident.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final

from protocol.mavlink.signing import SIGNING_TIMESTAMP_MAX
from userinput.errors import ConfigError

#: At most this many streams are kept (the newest); a few ground stations and links at most in practice.
MAX_STREAMS: Final[int] = 256
#: Largest store file read [bytes].
MAX_FILE_BYTES: Final[int] = 64 * 1024
#: The command-line flags (named in the errors, so the one-liner says how to recover).
STORE_FLAG: Final[str] = "--signing-store"
RESET_FLAG: Final[str] = "--reset-signing-store"
_RESET_HINT: Final[str] = (
    f"; restore it, or start once with {RESET_FLAG} to begin a new one "
    "(signed frames captured in the minute before could then be replayed)"
)

Stream = tuple[int, int, int]


def _damaged(source: str, where: str, what: str) -> ConfigError:
    return ConfigError(source, where, f"damaged signing store ({what}){_RESET_HINT}")


def default_store_path(key_path: str | Path, system_id: int) -> Path:
    """Where the signing store of ``system_id`` lives by default: ``KEYFILE.sys<N>.store`` beside the key."""
    key = Path(key_path)
    return key.with_name(f"{key.name}.sys{int(system_id)}.store")


class SigningStore:
    """Load and save the signing timestamps at ``path``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def exists(self) -> bool:
        """True when the file is there (damaged or not)."""
        return self.path.exists()

    def load(self) -> tuple[int, dict[Stream, int]]:
        """(own timestamp, stream -> last accepted timestamp); (0, {}) when the file does not exist yet.

        ConfigError (one line naming the file and how to reset it) when it exists but is damaged.
        """
        source = str(self.path)
        try:
            with open(self.path, "rb") as fh:
                data = fh.read(MAX_FILE_BYTES + 1)
        except FileNotFoundError:
            return 0, {}
        except OSError as exc:
            raise ConfigError(source, "-", f"cannot read the signing store: {exc.strerror}") from None
        if len(data) > MAX_FILE_BYTES:
            raise ConfigError(source, "-", f"signing store larger than {MAX_FILE_BYTES} bytes{_RESET_HINT}")
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError:
            raise ConfigError(source, "-", f"signing store is not ASCII text{_RESET_HINT}") from None
        if not text.strip():
            raise _damaged(source, "-", "empty" if not text else "only whitespace")
        if not text.endswith("\n"):
            raise _damaged(source, "-", "cut short: no final newline")
        own = -1
        streams: dict[Stream, int] = {}
        end = -1
        lines = text.splitlines()
        for n, line in enumerate(lines, start=1):
            parts = line.split()
            if end >= 0 or not parts:
                raise _damaged(source, f"line {n}", "blank line or text after 'end'")
            try:
                values = [int(p) for p in parts[1:]]
            except ValueError:
                raise _damaged(source, f"line {n}", "not integers after the keyword") from None
            keyword = parts[0]
            if n == 1:
                if keyword != "own" or len(values) != 1 or not 0 <= values[0] <= SIGNING_TIMESTAMP_MAX:
                    raise _damaged(source, "line 1", "must be 'own TS', TS < 2^48")
                own = values[0]
            elif (
                keyword == "stream"
                and len(values) == 4
                and all(0 <= v <= 255 for v in values[:3])
                and 0 <= values[3] <= SIGNING_TIMESTAMP_MAX
            ):
                streams[(values[0], values[1], values[2])] = values[3]
            elif keyword == "end" and len(values) == 1:
                end = values[0]
            else:
                raise _damaged(source, f"line {n}", "must be 'stream LINK SYS COMP TS' or 'end N'")
        if end < 0:
            raise _damaged(source, "-", "cut short: no 'end' line")
        if end != len(streams) or end != len(lines) - 2:
            raise _damaged(source, "end", f"{end} streams announced, {len(lines) - 2} read")
        return own, streams

    def save(self, own: int, streams: dict[Stream, int]) -> bool:
        """Write atomically; False (nothing raised) when the file system refuses (the caller counts it)."""
        newest = sorted(streams.items(), key=lambda kv: kv[1])[-MAX_STREAMS:]
        lines = [f"own {int(own)}"] + [f"stream {a} {b} {c} {int(ts)}" for (a, b, c), ts in newest]
        lines.append(f"end {len(newest)}")
        tmp = self.path.with_name(self.path.name + ".tmp")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)  # timestamps are not secret, but
            with os.fdopen(fd, "w", encoding="ascii") as fh:  # only their owner should be able to edit them
                fh.write("\n".join(lines) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except OSError:
            return False
        return True


def open_signing_store(path: str | Path, *, reset: bool = False) -> SigningStore:
    """The store at ``path`` for a starting endpoint: created when missing (or when ``reset``), checked.

    ConfigError when it is damaged (and not ``reset``) or cannot be created: the caller refuses to start.
    """
    store = SigningStore(path)
    if (reset or not store.exists()) and not store.save(0, {}):
        raise ConfigError(
            str(path), STORE_FLAG, "cannot create the signing store (is its folder there and writable?)"
        )
    store.load()  # damaged: ConfigError here, before anything runs
    return store


#: Save at least this often [s] while the timestamps change (:class:`SigningPersistence`).
SAVE_PERIOD_S: Final[float] = 10.0


class SigningPersistence:
    """A pymavlink codec's signing timestamps restored from ``store`` now and saved as they change.

    The ground station's form of what :class:`~firmware_py.mavlink.endpoint.MavlinkEndpoint` does: its own
    timestamp (so its next frames are newer than any the vehicle accepted, even if its clock stepped back)
    and the vehicle's streams (so recorded vehicle frames replayed to a restarted station are refused).
    ``clock`` gives seconds (any origin) for the save period. ``advance``: called with the restored own
    timestamp (a :class:`~protocol.mavlink.signing.SigningClock`'s ``advance_to``).
    """

    __slots__ = ("_mav", "store", "_clock", "_saved", "_t_saved", "saves", "save_errors")

    def __init__(
        self, mav: Any, store: SigningStore, clock: Callable[[], float], advance: Callable[[int], None]
    ) -> None:
        self._mav = mav
        self.store = store
        self._clock = clock
        own, streams = store.load()
        advance(own)
        if own > mav.signing.timestamp:
            mav.signing.timestamp = own
        mav.signing.stream_timestamps.update(streams)
        self._saved: tuple[int, dict[Stream, int]] = (own, dict(streams))
        self._t_saved = clock()
        self.saves = 0
        self.save_errors = 0

    def save(self, force: bool = False) -> None:
        """Save when changed and ``force`` (after an acting frame), a new stream appeared, or
        :data:`SAVE_PERIOD_S` passed since the last save; file errors are counted, never raised."""
        sig = self._mav.signing
        now = self._clock()
        state = (int(sig.timestamp), sig.stream_timestamps)
        changed = state[0] != self._saved[0] or state[1] != self._saved[1]
        new_stream = len(state[1]) != len(self._saved[1])  # a new peer: keep it at once
        if not changed or not (force or new_stream or now - self._t_saved >= SAVE_PERIOD_S):
            return
        if self.store.save(state[0], state[1]):
            self.saves += 1
        else:
            self.save_errors += 1
        self._saved = (state[0], dict(state[1]))
        self._t_saved = now

"""MAVLink 2 message signing: key files, link ids, timestamps and configuring a pymavlink codec.

Key file format: **64 hexadecimal characters and a newline** (what :func:`generate_key` writes; readable,
diff-able, copy-pasteable into a ground station). :func:`load_key` also reads the other common form,
**exactly 32 raw bytes** (what some tools store). Anything else is a :class:`ConfigError`.

:func:`load_key` is the one place a key file is read (vehicle and ground alike). It *warns* (one line on
stderr, the key is still used: refusing would ground a vehicle whose operator has no other key at hand) when
the key is weak (:func:`key_weaknesses`: all bytes equal, e.g. all zero; fewer than
:data:`MIN_DISTINCT_BYTES` distinct byte values; 32 raw bytes that are all printable text, i.e. a password
rather than random bytes) or when the file's mode lets group or others read or write it (a key anyone on the
machine can read signs for anyone). ``duv mavlink keygen`` writes neither.

Timestamps: MAVLink's signing timestamp counts 10 microsecond units since 2015-01-01 00:00:00 UTC. Each
side keeps its own monotonically increasing timestamp; :class:`SigningClock` derives it from an injected
clock (wall time on the vehicle, simulated time plus an epoch in the harness) and never lets it go back.
pymavlink adds one per signed message it sends and rejects, per (link id, system, component) stream, any
timestamp not newer than the last one it accepted (replay protection) and new streams more than a minute
older than its own timestamp.

Policy (commands require signing when a key is set): with a key, every incoming message must
carry a valid signature, except the message ids the caller lists in ``allow_unsigned_ids``. pymavlink asks
that callback for *badly* signed messages too, so an allow-listed id is accepted even with a wrong signature:
list only harmless ids (RADIO_STATUS), never COMMAND_LONG or PARAM_SET.
"""

from __future__ import annotations

import binascii
import hashlib
import hmac
import os
import stat
import sys
from collections.abc import Callable, Iterable
from datetime import UTC, datetime
from enum import IntEnum
from pathlib import Path
from typing import Any, Final

from userinput.errors import ConfigError

#: A MAVLink 2 signing key is 32 bytes (SHA-256 secret).
KEY_LEN_BYTES: Final[int] = 32
#: Unix time of the MAVLink signing epoch, 2015-01-01 00:00:00 UTC.
SIGNING_EPOCH_UNIX_S: Final[float] = datetime(2015, 1, 1, tzinfo=UTC).timestamp()
#: Signing timestamp ticks per second (10 us units).
SIGNING_TICKS_PER_S: Final[int] = 100_000
#: The signing timestamp is a 48-bit field.
SIGNING_TIMESTAMP_MAX: Final[int] = (1 << 48) - 1
#: A key with fewer distinct byte values than this is weak (32 random bytes have ~30 on average; fewer than
#: 8 happens by chance with probability below 1e-30).
MIN_DISTINCT_BYTES: Final[int] = 8
#: Warnings already printed by this process, (file, text): a key read again (a fuzz loop) warns once.
_WARNED: set[tuple[str, str]] = set()


class LinkId(IntEnum):
    """MAVLink 2 signing link ids: one per physical link, so each link's timestamps are checked separately."""

    RADIO = 0  # UDP / radio modem at the surface (and the simulator's UDP link)
    SATELLITE = 1  # Iridium-class satellite link at the surface
    BENCH = 2  # serial or USB on the bench / HIL


def load_key(path: str | Path) -> bytes:
    """Read a 32-byte signing key from ``path`` (64 hex characters + optional newline, or 32 raw bytes).

    Raises ConfigError naming the file when it is missing, unreadable, of the wrong length or not hex. A weak
    key or a file readable or writable by group/others is used, with one warning line on stderr (module
    docstring).
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError(
            source, "key", "file not found (create one with `duv mavlink keygen FILE`)"
        ) from None
    except OSError as exc:
        raise ConfigError(source, "key", f"cannot be read ({exc.strerror})") from None
    raw = len(data) == KEY_LEN_BYTES  # raw form (32 hex characters would be a 16-byte key: invalid anyway)
    if raw:
        key = data
    else:
        text = data.strip()
        if len(text) != 2 * KEY_LEN_BYTES:
            raise ConfigError(
                source,
                "key",
                f"must be 64 hex characters (or 32 raw bytes), got {len(data)} bytes",
            )
        try:
            key = binascii.unhexlify(text)
        except (binascii.Error, ValueError):
            raise ConfigError(
                source, "key", f"must be {2 * KEY_LEN_BYTES} hex characters [0-9a-fA-F]"
            ) from None
    problems = key_weaknesses(key, raw=raw)
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        mode = 0
    if mode & 0o077:
        problems.append(f"file mode {mode:04o} lets group/others read or write it (chmod 600 {source})")
    if problems:
        _warn(source, "; ".join(problems) + "; used anyway")
    return key


def key_weaknesses(key: bytes, *, raw: bool = False) -> list[str]:
    """Why ``key`` is weak (empty list: no known weakness). ``raw``: it came as 32 raw bytes (text there is
    a password, not a key)."""
    out: list[str] = []
    distinct = len(set(key))
    if distinct == 1:
        out.append(f"weak key (all {len(key)} bytes are 0x{key[0]:02x})")
    elif distinct < MIN_DISTINCT_BYTES:
        out.append(f"weak key (only {distinct} distinct byte values)")
    elif raw and all(0x20 <= b < 0x7F for b in key):
        out.append("weak key (32 printable characters: a password, not random bytes)")
    if out:
        out[-1] += "; make a new one with `duv mavlink keygen FILE`"
    return out


def _warn(source: str, text: str) -> None:
    """One warning line on stderr, once per (file, text) in this process."""
    if (source, text) in _WARNED:
        return
    _WARNED.add((source, text))
    print(f"warning: {source}: signing key: {text}", file=sys.stderr, flush=True)


def format_key(key: bytes) -> str:
    """The key file text for ``key``: 64 lower-case hex characters and a newline."""
    _check_key(key)
    return key.hex() + "\n"


def generate_key(
    path: str | Path, force: bool = False, urandom: Callable[[int], bytes] = os.urandom
) -> bytes:
    """Create a new random key file at ``path`` (mode 0600) and return the key.

    Refuses (ConfigError) to overwrite an existing file unless ``force``. ``urandom`` is injectable for tests.
    """
    target = Path(path)
    key = urandom(KEY_LEN_BYTES)
    _check_key(key)
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | (0 if force else os.O_EXCL)
    try:
        fd = os.open(target, flags, 0o600)
    except FileExistsError:
        raise ConfigError(str(path), "key", "file exists; pass --force to overwrite it") from None
    except OSError as exc:
        raise ConfigError(str(path), "key", f"cannot be written ({exc.strerror})") from None
    try:
        os.fchmod(fd, stat.S_IRUSR | stat.S_IWUSR)  # also when --force replaced a wider-mode file
        os.write(fd, format_key(key).encode("ascii"))
    finally:
        os.close(fd)
    return key


def _check_key(key: bytes) -> None:
    if len(key) != KEY_LEN_BYTES:
        raise ValueError(f"a signing key is {KEY_LEN_BYTES} bytes (got {len(key)})")


def signing_timestamp(unix_time_s: float) -> int:
    """MAVLink signing timestamp (10 us units since 2015-01-01 UTC) for a Unix time in seconds."""
    ticks = int((unix_time_s - SIGNING_EPOCH_UNIX_S) * SIGNING_TICKS_PER_S)
    if ticks < 0 or ticks > SIGNING_TIMESTAMP_MAX:
        raise ValueError(f"time {unix_time_s} s is outside the MAVLink signing timestamp range")
    return ticks


class SigningClock:
    """A monotonically increasing signing timestamp from an injected clock (Unix seconds).

    ``now()`` never returns less than the previous value: a clock that steps back (GPS time correction, a
    restarted simulation) does not make our messages look like replays.
    """

    __slots__ = ("_clock", "_last")

    def __init__(self, clock_unix_s: Callable[[], float]) -> None:
        self._clock = clock_unix_s
        self._last = 0

    def advance_to(self, ticks: int) -> None:
        """Never return less than ``ticks`` from now on (a timestamp restored from persistent storage)."""
        if ticks > self._last:
            self._last = min(int(ticks), SIGNING_TIMESTAMP_MAX)

    def now(self) -> int:
        """The current signing timestamp (>= every value returned before)."""
        ticks = signing_timestamp(self._clock())
        if ticks > self._last:
            self._last = ticks
        return self._last


def refresh_timestamp(mav: Any, clock: SigningClock) -> None:
    """Advance ``mav``'s signing timestamp to the clock (never back); call before sending, e.g. once a tick.

    pymavlink only adds one per signed message, so without this the timestamp would stay near its start.
    """
    ts = clock.now()
    if ts > mav.signing.timestamp:
        mav.signing.timestamp = ts


def configure_signing(
    mav: Any,
    key: bytes,
    link_id: int,
    clock: SigningClock,
    *,
    sign_outgoing: bool = True,
    allow_unsigned_ids: Iterable[int] = (),
) -> None:
    """Set up signing on a pymavlink ``MAVLink`` codec, for either side (vehicle or ground station).

    Outgoing messages are signed (when ``sign_outgoing``) with ``link_id`` and timestamps from ``clock``.
    Incoming messages must be validly signed, except ids in ``allow_unsigned_ids`` (see the module docstring:
    pymavlink also accepts those with a bad signature). Rejected messages show up as bad data (robust parsing)
    or MAVError, and in ``mav.signing.badsig_count`` / ``reject_count``.
    """
    _check_key(key)
    if not 0 <= link_id <= 255:
        raise ValueError(f"link_id must be in [0, 255] (got {link_id})")
    allowed = frozenset(int(i) for i in allow_unsigned_ids)

    def allow_unsigned(_mav: Any, msg_id: int) -> bool:
        return msg_id in allowed

    mav.signing.secret_key = bytes(key)
    mav.signing.link_id = int(link_id)
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = allow_unsigned
    mav.signing.timestamp = 0
    refresh_timestamp(mav, clock)


def disable_signing(mav: Any) -> None:
    """Back to unsigned operation: no key, nothing signed, everything accepted."""
    mav.signing.secret_key = None
    mav.signing.sign_outgoing = False
    mav.signing.allow_unsigned_callback = None


#: A stream (link id, system, component) first seen more than this before the newest timestamp is a replay of
#: an old recording: one minute in 10-us ticks, as the MAVLink signing spec suggests.
NEW_STREAM_WINDOW_TICKS: Final[int] = 6_000_000
#: A frame stamped more than this ahead of the receiver's own clock is refused (one minute): an authentic
#: frame from a ground station whose clock is far ahead (or a captured one replayed much later with a forged
#: clock) must not drag the receiver's timestamp forward and lock out every later fresh frame.
MAX_AHEAD_TICKS: Final[int] = 6_000_000


def check_signature_first(
    mav: Any,
    msgbuf: bytearray,
    src_system: int,
    src_component: int,
    clock: SigningClock | None = None,
    max_ahead_ticks: int = MAX_AHEAD_TICKS,
) -> bool:
    """pymavlink's signature check with the order fixed: the signature first, then the replay window.

    pymavlink 2.4.50 records a frame's timestamp for its stream *before* comparing the signature, so one
    forged frame with a far-future timestamp would make every genuine frame of that stream look like a
    replay (a denial of service by anyone who can inject a datagram). Here only authentic frames move the
    timestamps. With ``clock`` (the receiver's own :class:`SigningClock`), a frame stamped more than
    ``max_ahead_ticks`` ahead of it is refused too, whatever its signature.
    """
    sig = mav.signing
    key = sig.secret_key
    if key is None:
        return False
    digest = hashlib.sha256(bytes(key) + bytes(msgbuf[:-6])).digest()[:6]
    if not hmac.compare_digest(digest, bytes(msgbuf[-6:])):
        return False
    stream = (int(msgbuf[-13]), src_system, src_component)
    stamp = int.from_bytes(bytes(msgbuf[-12:-6]), "little")
    if clock is not None and stamp > clock.now() + max_ahead_ticks:
        return False  # too far in the future: it would lock out every later frame of its stream
    last = sig.stream_timestamps.get(stream)
    if last is not None:
        if stamp <= last:
            return False  # replay (or reordering) on this stream
    elif stamp + NEW_STREAM_WINDOW_TICKS < sig.timestamp:
        return False  # a "new" stream from more than a minute ago: a recorded frame replayed
    sig.stream_timestamps[stream] = stamp
    if stamp > sig.timestamp:
        sig.timestamp = stamp
    return True


def install_signature_check(
    mav: Any, clock: SigningClock | None = None, max_ahead_ticks: int = MAX_AHEAD_TICKS
) -> None:
    """Replace ``mav``'s signature check with :func:`check_signature_first` (vehicle and ground alike).

    ``clock``: bound how far ahead of it an incoming timestamp may be (see :data:`MAX_AHEAD_TICKS`).
    """

    def check(msgbuf: bytearray, src_system: int, src_component: int) -> bool:
        return check_signature_first(mav, msgbuf, src_system, src_component, clock, max_ahead_ticks)

    setattr(mav, "check_signature", check)  # noqa: B010 - replaces a bound method on this instance only

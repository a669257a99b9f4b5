"""Output directories: never destructive, whole or not at all.

The rule, for every command that writes a directory (``duv run``, ``duv demo``, ``duv hil plant``,
``duv fleet``, ``duv fields``, ``duv campaign``, ``duv sim argo-dive``):

1. Every directory the product writes carries a marker file, :data:`MARKER` (``.duv-output``: JSON with the
   product, the command, the version, the process id and host, and whether it is a staging folder). A
   directory is *ours* when it is a real directory (not a symbolic link) holding a regular-file marker that
   parses as ours.
2. ``--out PATH`` is checked before any work (:func:`check_out_dir`): it may be missing (created), an empty
   directory (used), or ours (replaced). Anything else is a one-line :class:`userinput.errors.ConfigError`,
   exit code 2, before the run starts, and nothing is written: a non-empty directory without the marker, a
   file, a symbolic link to nothing or to a file, a path whose parent is a file, a directory that cannot be
   written, and a PATH that holds the working directory or one of the command's input files (``--out ..``
   from a run folder, ``duv fields RUN --out RUN``). A symbolic link to a directory is judged by that
   directory (and replaced in place, the link stays).
3. Work goes into a staging folder beside PATH (``.NAME.staging-XXXX``, marked as staging with the owner's
   pid). On success the marker is checked again, the old output is moved aside (``.NAME.replaced-PID``), the
   staging folder renamed to PATH and the old one removed. If PATH stopped being ours or empty during the run,
   nothing is removed: the new output is kept beside it (``NAME.new-PID``) and the command says so (exit 2).
4. SIGTERM and SIGHUP (when their handler is the default) raise ``SystemExit(128 + signal)`` while a staging
   folder is open, and SIGINT raises KeyboardInterrupt as usual, so the staging folder is removed on the way
   out; the previous handlers are restored afterwards. A folder a SIGKILL or a crash left behind is removed
   at the next run in that folder: a hidden sibling ``.*.staging-*`` or ``.*.replaced-PID`` carrying our
   staging marker (or our marker, for ``replaced``) whose owner process on this host is gone.
5. Only directories carrying our marker are ever removed, and :func:`shutil.rmtree` is never given a
   symbolic link (it is called on a real directory, whose links it removes without following).

An oracle for a file-system fuzz: whatever the paths, a command either exits 2 with one line before any
work, leaving the file system as it was, or succeeds; and nothing that did not carry the marker is ever
removed or modified (apart from a missing PATH, and its missing parents, being created).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from types import FrameType
from typing import Any

from userinput.errors import ConfigError

#: The marker file every output directory (and staging folder) of ours holds.
MARKER = ".duv-output"
PRODUCT = "duv-flight-software"
#: A marker larger than this is not ours (we write ~300 bytes).
MAX_MARKER_BYTES = 65536
_STAGING = ".staging-"
_REPLACED = ".replaced-"


def _version() -> str:
    try:
        from importlib.metadata import version

        return version(PRODUCT)
    except Exception:  # a checkout without installed metadata still writes a marker
        return "unknown"


def _proc_start(pid: int) -> str | None:
    """The process's start time in clock ticks since boot (Linux), to tell a reused pid from its owner."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[-1].split()
    return fields[19] if len(fields) > 19 else None


def marker_record(command: str, *, staging: bool) -> dict[str, Any]:
    """What :data:`MARKER` holds for a directory written by this process."""
    return {
        "product": PRODUCT,
        "version": _version(),
        "command": command,
        "staging": staging,
        "pid": os.getpid(),
        "pid_start": _proc_start(os.getpid()),
        "host": socket.gethostname(),
        "created_unix_s": round(time.time(), 3),
    }


def write_marker(directory: Path, command: str, *, staging: bool = False) -> None:
    """Mark ``directory`` as ours (atomically: a half-written marker never exists)."""
    tmp = directory / f"{MARKER}.tmp"
    tmp.write_text(json.dumps(marker_record(command, staging=staging), indent=1) + "\n")
    os.replace(tmp, directory / MARKER)


def read_marker(directory: Path) -> dict[str, Any] | None:
    """The marker of ``directory`` if ours (a real directory, a regular-file marker of ours), else None."""
    try:
        if not os.path.isdir(directory) or os.path.islink(directory):
            return None
        m = directory / MARKER
        st = os.lstat(m)
    except OSError:
        return None
    import stat as stat_mod

    if not stat_mod.S_ISREG(st.st_mode) or st.st_size > MAX_MARKER_BYTES:
        return None
    try:
        rec = json.loads(m.read_bytes())
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) and rec.get("product") == PRODUCT else None


def is_ours(directory: Path) -> bool:
    """``directory`` is a real directory carrying our marker."""
    return read_marker(directory) is not None


def _owner_gone(rec: dict[str, Any]) -> bool:
    """The process that wrote ``rec`` no longer runs (on this host; another host's is never judged)."""
    if rec.get("host") != socket.gethostname():
        return False
    pid = rec.get("pid")
    if not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0:
        return False
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False  # alive, another user's
    except OSError:
        return False
    start = rec.get("pid_start")
    return start is not None and _proc_start(pid) not in (None, start)  # the pid was reused


def _remove_ours(directory: Path) -> bool:
    """Remove ``directory`` if it is ours; never through a symbolic link. Returns whether it went."""
    if not is_ours(directory):
        return False
    shutil.rmtree(directory, ignore_errors=True)
    return True


def remove_stale(parent: Path) -> list[Path]:
    """Remove staging folders (and moved-aside old outputs) that a killed run left in ``parent``."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return removed
    for e in entries:
        name = e.name
        if not name.startswith(".") or (_STAGING not in name and _REPLACED not in name):
            continue
        path = Path(e.path)
        rec = read_marker(path)
        if rec is None:
            continue
        if _STAGING in name and rec.get("staging") is True and _owner_gone(rec):
            pass
        elif _REPLACED in name:
            m = re.search(r"\.replaced-(\d+)$", name)
            if m is None or not _owner_gone({"host": socket.gethostname(), "pid": int(m.group(1))}):
                continue
        else:
            continue
        if _remove_ours(path):
            removed.append(path)
    return removed


def _is_within(path: Path, root: Path) -> bool:
    try:
        path.relative_to(root)
    except ValueError:
        return False
    return True


#: Bytes the staging folder's and the aside copy's decorations add to an output's name (a hidden prefix,
#: ``.staging.`` and mkdtemp's random part; ``.new-PID-N``).
_NAME_ROOM = 40


def _name_max(parent: Path) -> int:
    """The longest name (bytes) the file system holding ``parent`` (or its nearest existing parent) takes."""
    anc = parent
    while not os.path.isdir(anc) and anc != anc.parent:
        anc = anc.parent
    try:
        return int(os.pathconf(anc, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def check_out_dir(
    path: Path | str,
    option: str = "--out",
    inputs: Sequence[Path | str] = (),
    *,
    accept: Callable[[Path], bool] | None = None,
) -> Path:
    """Check an output directory before any work; returns the real path to write (see the module rule).

    Raises a one-line ConfigError for anything the command must not replace. ``inputs``: files or
    directories the command reads, which must not lie inside the output. ``accept``: a non-empty
    directory without the marker that this says is ours after all (a campaign directory written before
    markers existed) is accepted.
    """
    text = str(path)
    if not text.strip():
        raise ConfigError(option, repr(text), "must name a directory")
    given = Path(path)
    if os.path.islink(given) and not os.path.exists(given):
        raise ConfigError(option, text, "is a symbolic link to nothing; name a directory")
    real = Path(os.path.realpath(given))
    # The staging folder and the aside copy add a prefix and a suffix to the name: it must leave room for
    # them within the file system's name limit (else the run would end in ENAMETOOLONG after all its work).
    limit = _name_max(real.parent)
    for part in real.parts:
        if len(os.fsencode(part)) > limit:
            raise ConfigError(option, text, f"has a name longer than {limit} bytes; name a shorter one")
    room = limit - _NAME_ROOM
    if len(os.fsencode(real.name)) > room:
        raise ConfigError(option, text, f"has a name longer than {room} bytes; name a shorter one")
    if real.exists():
        if not real.is_dir():
            raise ConfigError(option, text, "is a file, not a directory; name a directory")
    else:
        anc = real.parent
        while not anc.exists():
            anc = anc.parent
        if not anc.is_dir():
            raise ConfigError(option, text, f"cannot be created: {anc} is a file")
        if not os.access(anc, os.W_OK | os.X_OK):
            raise ConfigError(option, text, f"cannot be created: {anc} is not writable")
    cwd = Path(os.path.realpath(os.getcwd()))
    if _is_within(cwd, real):
        raise ConfigError(option, text, "holds the working directory; name a directory below it")
    for item in inputs:
        if _is_within(Path(os.path.realpath(item)), real):
            raise ConfigError(option, text, f"holds the input {item}; name another directory")
    if real.exists():
        if not os.access(real.parent, os.W_OK | os.X_OK):
            raise ConfigError(option, text, f"cannot be replaced: {real.parent} is not writable")
        try:
            empty = not any(os.scandir(real))
        except OSError as exc:
            raise ConfigError(option, text, f"cannot be read ({exc.strerror})") from None
        if not empty and not is_ours(real) and not (accept is not None and accept(real)):
            raise ConfigError(
                option,
                text,
                f"exists and is not a duv output (no {MARKER} marker); remove it yourself or name another "
                "directory",
            )
    return real


def claim_dir(real: Path, command: str | None = None) -> None:
    """Create ``real`` (checked by :func:`check_out_dir`) for a command that resumes into its own directory,
    and mark it ours if it is not yet."""
    real.mkdir(parents=True, exist_ok=True)
    if not is_ours(real):
        write_marker(real, command if command is not None else default_command())


def default_command() -> str:
    """The command line that is running, for the marker."""
    return " ".join(["duv", *sys.argv[1:]])[:2000]


@contextlib.contextmanager
def _cleanup_on_signals() -> Iterator[None]:
    """SIGTERM / SIGHUP raise SystemExit(128 + signal) while inside (main thread, default handlers only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous: dict[int, Any] = {}

    def handler(signum: int, frame: FrameType | None) -> None:
        raise SystemExit(128 + signum)

    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is None:
            continue
        old = signal.getsignal(sig)
        if old in (signal.SIG_DFL, None):
            previous[sig] = old
            signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)


def _keep_beside(tmp: Path, out_dir: Path) -> Path:
    keep = out_dir.with_name(f"{out_dir.name}.new-{os.getpid()}")
    n = 0
    while os.path.lexists(keep):
        n += 1
        keep = out_dir.with_name(f"{out_dir.name}.new-{os.getpid()}-{n}")
    tmp.rename(keep)
    return keep


def _commit(tmp: Path, out_dir: Path, option: str, command: str) -> None:
    """Move the finished staging folder to ``out_dir``, replacing only an empty directory or one of ours."""
    write_marker(tmp, command, staging=False)
    os.chmod(tmp, 0o755)  # mkdtemp makes it private; the finished output is an ordinary directory
    if not os.path.lexists(out_dir):
        try:
            os.rename(tmp, out_dir)
            return
        except OSError:
            pass  # something appeared there meanwhile: judged below
    if os.path.isdir(out_dir) and not os.path.islink(out_dir):
        try:
            empty = not any(os.scandir(out_dir))
        except OSError:
            empty = False
        if empty:
            try:
                os.rename(tmp, out_dir)  # POSIX rename replaces an empty directory, atomically
                return
            except OSError:
                pass  # filled meanwhile: judged below
        if is_ours(out_dir):
            aside = out_dir.with_name(f".{out_dir.name}{_REPLACED}{os.getpid()}")
            if os.path.lexists(aside):
                _remove_ours(aside)
            os.rename(out_dir, aside)
            os.rename(tmp, out_dir)
            _remove_ours(aside)
            return
    keep = _keep_beside(tmp, out_dir)
    raise ConfigError(
        option, str(out_dir), f"changed during the run and is not a duv output now; the new one is in {keep}"
    )


@contextlib.contextmanager
def staged_dir(
    out_dir: Path,
    *,
    command: str | None = None,
    option: str = "--out",
    inputs: Sequence[Path | str] = (),
) -> Iterator[Path]:
    """Yield a fresh staging folder; on success it replaces ``out_dir``; on an exception or signal it goes.

    ``out_dir`` is checked with :func:`check_out_dir` first (callers check it earlier too, before their
    work). ``command``: recorded in the marker (default: this process's command line).
    """
    real = check_out_dir(out_dir, option, inputs)
    cmd = command if command is not None else default_command()
    real.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(real.parent)
    with _cleanup_on_signals():
        tmp = Path(tempfile.mkdtemp(prefix=f".{real.name}{_STAGING}", dir=real.parent))
        try:
            write_marker(tmp, cmd, staging=True)
            yield tmp
            _commit(tmp, real, option, cmd)
        finally:
            if os.path.lexists(tmp) and not _remove_ours(tmp):
                with contextlib.suppress(OSError):
                    os.rmdir(tmp)  # the marker never got written: an empty folder of ours

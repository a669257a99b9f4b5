"""MAVProxy as the ground station of a test: started, waited on with deadlines, always stopped.

Two ways a test flies the vehicle against it:

- in process: the flight software behind a MavlinkEndpoint on :meth:`Mavproxy.link`, stepped in simulated
  time a round at a time in ``for _ in gcs.rounds(LIMIT_S)`` (each round paced on, and ended by, the
  MAVProxy process);
- as the vehicle executable: ``duv run MISSION --mavlink gcs.url`` from :func:`duv_run_argv`, started with
  :func:`vehicle` (stopped on the way out, whatever happened) and waited on with :func:`wait_until`.

Either way :func:`start_mavproxy` hands back the console text (:meth:`Mavproxy.text`) and the tlog
(:attr:`Mavproxy.tlog`, read with :func:`vehicle_messages`), and stops MAVProxy when the ``with`` ends,
also when the test failed inside it.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from firmware_py.udp_link import UdpLink

ROOT = Path(__file__).resolve().parents[2]


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing is bound to right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def vehicle_messages(tlog: Path, system_id: int = 1) -> dict[str, list[Any]]:
    """The messages of vehicle ``system_id`` in a tlog, by type ({} when MAVProxy wrote no tlog)."""
    from pymavlink import mavutil

    out: dict[str, list[Any]] = {}
    if not tlog.exists():
        return out
    conn = mavutil.mavlink_connection(str(tlog))
    try:
        while (msg := conn.recv_match()) is not None:
            if msg.get_srcSystem() == system_id:
                out.setdefault(msg.get_type(), []).append(msg)
    finally:
        conn.close()
    return out


def mavproxy_argv(port: int, tlog: Path, state_dir: Path, modules: str, *extra: str) -> list[str]:
    """MAVProxy as a headless daemon listening on ``port``, logging to ``tlog``, with ``modules`` loaded."""
    return [
        sys.executable,
        "-m",
        "MAVProxy.mavproxy",
        f"--master=udpin:127.0.0.1:{port}",
        "--daemon",
        "--non-interactive",
        f"--default-modules={modules}",
        f"--logfile={tlog}",
        f"--state-basedir={state_dir}",
        *extra,
    ]


def stop(proc: subprocess.Popen[Any]) -> None:
    """Terminate ``proc``; kill it if it has not gone within 10 s (nothing to do if it has exited)."""
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)


def wait_until(done: Callable[[], object], limit_s: float, poll_s: float = 0.5) -> bool:
    """Ask ``done()`` every ``poll_s`` of wall time until it is true or ``limit_s`` is over; whether it was.

    For waiting on real processes (MAVProxy, ``duv run``), whose output comes in wall time: a test on
    simulated time steps its clock instead.
    """
    deadline = time.monotonic() + limit_s
    while True:
        if done():
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(poll_s)


@dataclass
class Mavproxy:
    """A MAVProxy daemon a test started: where it listens, its console and its tlog."""

    port: int
    tlog: Path
    console: Path
    proc: subprocess.Popen[Any]

    @property
    def url(self) -> str:
        """Where a vehicle sends to reach it, as ``duv run --mavlink`` and ``run_fleet(mavlink=)`` take it."""
        return f"udpout:127.0.0.1:{self.port}"

    def text(self) -> str:
        """MAVProxy's console so far (its standard output and error)."""
        return self.console.read_text() if self.console.exists() else ""

    def link(self) -> UdpLink:
        """A vehicle-side UdpLink sending to MAVProxy from an ephemeral port (use it in a ``with``)."""
        return UdpLink(remote=("127.0.0.1", self.port), local=("127.0.0.1", 0))

    def rounds(self, limit_s: float, pause_s: float = 0.1) -> Iterator[None]:
        """One iteration per round of a simulated-time loop, for ``limit_s`` of wall time at the most.

        After each round it waits ``pause_s`` on the MAVProxy process, which paces the loop on it and ends
        the loop at once if MAVProxy has exited (then :meth:`assert_running` says so, with its console).
        """
        deadline = time.monotonic() + limit_s
        while time.monotonic() < deadline:
            yield
            try:
                self.proc.wait(timeout=pause_s)
                return
            except subprocess.TimeoutExpired:
                pass

    def assert_running(self) -> None:
        """Fail, showing the console's end, if MAVProxy has exited."""
        assert self.proc.poll() is None, f"MAVProxy exited early: {self.text()[-2000:]}"


@contextmanager
def start_mavproxy(
    folder: Path, modules: str, *extra: str, env: dict[str, str] | None = None
) -> Iterator[Mavproxy]:
    """MAVProxy headless on a free port (:func:`mavproxy_argv`), its console and tlog in ``folder``.

    ``extra`` are more MAVProxy options (``--cmd=...``, ``--target-system=2``); ``env`` its environment
    (the default: this process's). Stopped when the ``with`` ends, however it ends.
    """
    port = free_udp_port()
    tlog = folder / "mavproxy.tlog"
    console = folder / "mavproxy.out"
    argv = mavproxy_argv(port, tlog, folder, modules, *extra)
    with open(console, "w") as out:
        proc = subprocess.Popen(
            argv, cwd=folder, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT
        )
        try:
            yield Mavproxy(port, tlog, console, proc)
        finally:
            stop(proc)


def duv_run_argv(mission: str | Path, out: Path, mavlink: str, speed: float, *extra: str) -> list[str]:
    """``duv run MISSION --out OUT --quiet --mavlink MAVLINK --speed SPEED EXTRA...``, on this Python."""
    return [
        sys.executable, "-m", "tools", "run", str(mission), "--out", str(out), "--quiet",
        "--mavlink", mavlink, "--speed", f"{speed:g}", *extra,
    ]  # fmt: skip


@contextmanager
def vehicle(
    argv: list[str],
    *,
    stdout: int | IO[Any] | None = subprocess.DEVNULL,
    env: dict[str, str] | None = None,
    text: bool = False,
) -> Iterator[subprocess.Popen[Any]]:
    """The vehicle executable ``argv`` (:func:`duv_run_argv`) started in the repository, stopped on the way
    out of the ``with`` if it still runs. Its standard error goes with ``stdout`` (DEVNULL by default)."""
    stderr = subprocess.DEVNULL if stdout == subprocess.DEVNULL else subprocess.STDOUT
    proc = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=stdout, stderr=stderr, text=text)
    try:
        yield proc
    finally:
        stop(proc)

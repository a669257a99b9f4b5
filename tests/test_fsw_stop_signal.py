"""A stop signal (SIGTERM, SIGINT) that lands inside one of the flight executable's system calls.

The kernel ends some calls with EINTR when a signal is delivered during them, and Python does not retry
them all (PEP 475 does not cover termios): python-can's slcan ``send`` ends with pyserial's ``flush``,
``termios.tcdrain``, which the tty layer ends with a plain EINTR (SA_RESTART does not restart it). A SIGTERM
landing there raised ``CanOperationError`` out of the tick and the executable exited 1 (one CI run of
tests/test_bench_proof.py). :class:`~firmware_py.main_loop.StopFlag` blocks the stop signals and polls them
between ticks, so no system call is ever interrupted by one.

GIVEN an adapter whose calls fail with EINTR exactly when a stop signal is delivered during them (what the
tty layer does), WHEN a SIGTERM or SIGINT arrives during a send of a tick or during the bus's shutdown, THEN
the tick's frames all go out, the loop stops between ticks, ``run`` returns 0 and the onboard log is closed
with every record intact. GIVEN a bus that fails to shut down, THEN the onboard log is closed all the same.
GIVEN the real executable on the emulated slcan adapter under strace, WHEN every ioctl on the adapter from
the first read on arrives with a real SIGTERM (strace's signal injection: the kernel runs the call with the
signal pending), THEN it exits 0 with its log closed (the code before the fix: exit 1, EINTR in tcdrain).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import can
import pytest

from firmware_py.__main__ import main
from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.main_loop import STOP_SIGNALS, FswConfig, StopFlag, run
from tests.helpers.tty_bus import TtyBus, delivered_now

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "argo_shallow.toml")


@pytest.fixture
def stop() -> Iterator[StopFlag]:
    """A StopFlag installed as the executable installs it; pytest's signal handling restored after."""
    before = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    flag = StopFlag()
    flag.install()
    try:
        yield flag
    finally:
        flag.uninstall()
        assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == mask
        assert {sig: signal.getsignal(sig) for sig in STOP_SIGNALS} == before


def _cfg(tmp_path: Path) -> FswConfig:
    return FswConfig(mission=MISSION, log_dir=str(tmp_path / "log"), duration_s=5.0)


def _intact_log(tmp_path: Path) -> None:
    records, skipped = read_records((tmp_path / "log" / "onboard.log").read_bytes())
    assert skipped == 0
    assert records[0].type is RecordType.BOOT


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("at_send", [1, 3])
def test_a_stop_signal_during_a_send_stops_between_ticks(
    tmp_path: Path, stop: StopFlag, capsys: Any, sig: int, at_send: int
) -> None:
    bus = TtyBus(signal_at_send=at_send, send_signal=sig)
    assert run(_cfg(tmp_path), stop, open_bus=lambda spec, config: bus) == 0
    assert stop.signal == sig
    assert bus.sent_after_signal >= 1  # the tick went on: its frames after the signal were sent
    assert bus.shut_down
    err = capsys.readouterr().err
    assert f"stopped by signal {sig} at t = 0.0 s" in err and "onboard log closed" in err
    _intact_log(tmp_path)


def test_a_second_signal_during_the_shutdown_does_not_cut_it_short(
    tmp_path: Path, stop: StopFlag, capsys: Any
) -> None:
    bus = TtyBus(signal_at_send=2, shutdown_signal=signal.SIGINT)  # systemd's SIGTERM, then a Ctrl-C
    assert run(_cfg(tmp_path), stop, open_bus=lambda spec, config: bus) == 0
    assert bus.shut_down
    assert "onboard log closed" in capsys.readouterr().err
    _intact_log(tmp_path)
    stop.uninstall()  # the SIGINT still pending goes to the flag, not to KeyboardInterrupt
    assert stop.signal == signal.SIGINT


def test_the_log_is_closed_when_the_bus_fails_to_shut_down(tmp_path: Path, capsys: Any) -> None:
    bus = TtyBus(shutdown_error=True)
    stopped = StopFlag()
    stopped.signal = signal.SIGTERM  # stopped before the first tick (no signal needed)
    with pytest.raises(can.CanOperationError):
        run(_cfg(tmp_path), stopped, open_bus=lambda spec, config: bus)
    assert "onboard log closed" in capsys.readouterr().err
    _intact_log(tmp_path)


def test_the_flag_blocks_the_stop_signals_and_polls_them() -> None:
    before = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}
    flag = StopFlag()
    flag.install()
    try:
        assert not flag
        for sig in STOP_SIGNALS:
            assert not delivered_now(sig)
        signal.pthread_kill(threading.get_ident(), signal.SIGTERM)
        assert flag.signal == 0  # pending, not delivered: no call was interrupted
        assert flag and flag.signal == signal.SIGTERM  # taken when the loop looks
    finally:
        flag.uninstall()
    for sig in STOP_SIGNALS:
        assert delivered_now(sig)
    assert {sig: signal.getsignal(sig) for sig in STOP_SIGNALS} == before
    flag.uninstall()  # idempotent


def test_main_restores_the_signal_handling_after_its_run(tmp_path: Path) -> None:
    before = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}
    assert main(["--mission", str(tmp_path / "missing.toml"), "--bus", "virtual:stop-signal"]) == 2
    assert {sig: signal.getsignal(sig) for sig in STOP_SIGNALS} == before
    for sig in STOP_SIGNALS:
        assert delivered_now(sig)


def _strace_works() -> bool:
    if shutil.which("strace") is None:
        return False
    probe = subprocess.run(["strace", "-qq", "-o", os.devnull, "true"], capture_output=True, check=False)
    return probe.returncode == 0


@pytest.mark.skipif(not _strace_works(), reason="needs strace (and ptrace) to land a signal in an ioctl")
def test_the_executable_exits_0_when_sigterm_lands_in_its_tcdrain(tmp_path: Path) -> None:
    from hil.slcan_device import SlcanDevice, open_pty

    master, tty = open_pty()
    far = can.Bus(interface="virtual", channel=f"stop-signal-{os.getpid()}")
    dev = SlcanDevice(master, far).start()
    trace = tmp_path / "ioctl.trace"
    # -P: only the adapter's calls; ioctls 1-12 open it (TCGETS.., TCFLSH, the 5 tcdrains of C S6 '' O O),
    # from the 13th (the first read's FIONREAD) on, every one arrives with a real SIGTERM
    argv = [
        *("strace", "-qq", "-o", str(trace), "-P", tty, "-e", "trace=ioctl"),
        *("-e", "inject=ioctl:signal=SIGTERM:when=13+"),
        *(sys.executable, "-m", "firmware_py", "--mission", MISSION, "--bus", f"slcan:{tty}@500000"),
        *("--log-dir", str(tmp_path / "log")),
    ]
    try:
        proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=120, check=False)
    finally:
        dev.stop()
        far.shutdown()
    ioctls = [line for line in trace.read_text().splitlines() if line.startswith("ioctl(")]
    assert sum("TCSBRK" in line for line in ioctls[12:]) >= 2  # a tick's send and the close ran signalled
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "stopped by signal 15" in proc.stderr and "onboard log closed" in proc.stderr
    _intact_log(tmp_path)

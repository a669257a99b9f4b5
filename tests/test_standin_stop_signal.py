"""The HIL node processes (``duv hil node``, ``duv hil safety``, ``duv hil firmware``) take SIGTERM/SIGINT
as the flight executable does.

It may sit on an slcan adapter of its own (docs/hil.md's mixed bench), whose ``send`` ends in
``termios.tcdrain``: a stop signal delivered there ends the call with EINTR and python-can raises
``CanOperationError``. With :class:`~firmware_py.main_loop.StopFlag` the signals are blocked and polled
between frames, so none lands in a call.

GIVEN the stand-in on an adapter that fails a call with EINTR when a signal is delivered during it, WHEN a
SIGTERM or SIGINT arrives during one of its sends (wall clock or SYNC clock), THEN ``run_standin`` returns 0,
says which signal stopped it, shuts its bus down and leaves the process's signal handling as it found it.
GIVEN the safety node, WHEN the signal lands in its first boot heartbeat, THEN it returns 0, says so and
shuts its bus down. GIVEN ``duv hil firmware``, THEN its loop runs with the signals blocked and the flag
takes one. GIVEN a node served from a thread other than the main one, THEN no handler is installed (only the
main thread may) and nothing fails. GIVEN the old handler-only way (the signals not blocked), THEN the same
adapter raises: the test can fail.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from typing import Any

import can
import pytest

from firmware_py.main_loop import STOP_SIGNALS
from hil.standin_node import run_standin
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.tx import TxFrame
from tests.helpers.tty_bus import TtyBus, delivered_now


class SyncTtyBus(TtyBus):
    """A TtyBus that also hears the plant: a SYNC (counter and CRC by TxFrame) at every receive, 0.1 s on."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.last = b""
        self.sync = TxFrame("SYNC", self._keep)
        self.steps = 0

    def _keep(self, frame_id: int, data: bytearray) -> None:
        self.last = bytes(data)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        self.steps += 1
        self.sync.values[F.SYNC.STEP] = float(self.steps)
        self.sync.values[F.SYNC.SIM_TIME] = 0.1 * self.steps
        self.sync.emit()
        return can.Message(arbitration_id=self.sync.codec.frame_id, data=self.last, is_extended_id=False)


@pytest.fixture
def handling() -> Iterator[None]:
    before = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    yield
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == mask
    assert {sig: signal.getsignal(sig) for sig in STOP_SIGNALS} == before


def _ticking_clock() -> Any:
    """A wall clock that moves 0.05 s per reading: the node's 0.1 s status period comes round at once."""
    t = [0.0]

    def clock() -> float:
        t[0] += 0.05
        return t[0]

    return clock


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("at_send", [1, 4])
def test_a_stop_signal_during_a_send_stops_the_node_cleanly(
    handling: None, capsys: Any, sig: int, at_send: int
) -> None:
    bus = TtyBus(signal_at_send=at_send, send_signal=sig)
    code = run_standin(
        "virtual:standin-stop",
        duration_s=60.0,
        wall_clock=_ticking_clock(),
        open_node_bus=lambda spec, config: bus,
    )
    assert code == 0
    assert bus.sent >= at_send and bus.shut_down
    err = capsys.readouterr().err
    assert f"[node buoyancy] stopped by signal {sig}:" in err
    for s in STOP_SIGNALS:
        assert delivered_now(s)


@pytest.mark.parametrize("at_send", [1, 7])
def test_a_stop_signal_during_a_send_stops_the_node_on_the_sync_clock(
    handling: None, capsys: Any, at_send: int
) -> None:
    bus = SyncTtyBus(signal_at_send=at_send)
    code = run_standin(
        "virtual:standin-stop",
        clock="sync",
        wall_clock=_ticking_clock(),
        open_node_bus=lambda spec, config: bus,
    )
    assert code == 0
    assert bus.steps >= 1 and bus.sent >= at_send and bus.shut_down
    assert f"[node buoyancy] stopped by signal {signal.SIGTERM}:" in capsys.readouterr().err


def test_without_a_signal_the_node_runs_to_its_duration(handling: None, capsys: Any) -> None:
    bus = TtyBus()
    assert (
        run_standin(
            "virtual:standin-stop",
            duration_s=2.0,
            wall_clock=_ticking_clock(),
            open_node_bus=lambda spec, config: bus,
        )
        == 0
    )
    assert bus.shut_down and bus.sent >= 20  # BUOYANCY_STATUS every 0.1 s for 2 s
    assert "[node buoyancy] stopped: " in capsys.readouterr().err


def test_the_adapter_raises_when_the_signal_is_not_blocked() -> None:
    """The adapter stand-in is faithful: with only a handler installed (the old way), the send fails."""
    caught: list[int] = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: caught.append(signum))
    try:
        bus = TtyBus(signal_at_send=1)
        with pytest.raises(can.CanOperationError):
            bus.send(can.Message(arbitration_id=1, data=b"", is_extended_id=False))
        assert caught == [signal.SIGTERM]
        bus.shutdown()
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_a_bad_bus_leaves_the_signal_handling_as_it_was(handling: None) -> None:
    def refuse(spec: str | None, config: str | None) -> can.BusABC:
        raise can.CanInterfaceNotImplementedError("no such adapter")

    with pytest.raises(can.CanInterfaceNotImplementedError):
        run_standin("nosuch:x", open_node_bus=refuse)


def test_the_hil_firmware_node_runs_with_the_stop_signals_blocked_and_restores_them(
    handling: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``duv hil firmware`` (hil.node_process.run_firmware) hands the loop an installed StopFlag."""
    import hil.node_process as node_process
    from firmware_py.main_loop import FswConfig, StopFlag

    seen: list[tuple[bool, bool]] = []

    def fake_run(cfg: FswConfig, stop: StopFlag | None = None) -> int:
        assert stop is not None
        signal.pthread_kill(threading.get_ident(), signal.SIGTERM)  # systemd's stop, mid-run
        seen.append((all(not delivered_now(s) for s in STOP_SIGNALS), bool(stop)))
        return 0

    monkeypatch.setattr(node_process, "run", fake_run)
    assert node_process.run_firmware("virtual:hil-fw-stop", "missions/argo_shallow.toml") == 0
    assert seen == [(True, True)]  # blocked during the run, and the flag took the signal
    for s in STOP_SIGNALS:
        assert delivered_now(s)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_stop_signal_during_the_safety_nodes_boot_heartbeat_stops_it_cleanly(
    handling: None, capsys: Any, sig: int
) -> None:
    """``duv hil safety`` (hil.node_process.run_safety): the signal lands in its first send."""
    from hil.node_process import run_safety

    bus = TtyBus(signal_at_send=1, send_signal=sig)
    code = run_safety("virtual:safety-stop", 400.0, 30.0, open_node_bus=lambda spec, config: bus)
    assert code == 0 and bus.sent == 1 and bus.shut_down
    assert f"[safety] stopped by signal {sig}" in capsys.readouterr().err
    for s in STOP_SIGNALS:
        assert delivered_now(s)


def test_a_node_served_from_another_thread_installs_no_handler(handling: None) -> None:
    """Signals reach only the main thread: a node run in a thread gets a flag nothing sets (no ValueError)."""
    from hil.stop_signals import stop_signals

    seen: list[tuple[bool, object]] = []

    def body() -> None:
        with stop_signals() as stop:
            seen.append((bool(stop), signal.getsignal(signal.SIGTERM)))

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [(False, signal.getsignal(signal.SIGTERM))]

"""An slcan adapter whose system calls fail as a tty's do when a signal is delivered during them.

The kernel ends some calls with EINTR when a signal is delivered during them, and Python does not retry
them all (PEP 475 does not cover termios): python-can's slcan ``send`` ends with pyserial's ``flush``,
``termios.tcdrain``, which the tty layer ends with a plain EINTR, and python-can raises
``CanOperationError``. Used by the stop-signal tests of the flight executable and of the stand-in node.
"""

from __future__ import annotations

import errno
import os
import signal
import termios
import threading

import can


def delivered_now(sig: int) -> bool:
    """Whether ``sig``, arriving now, is delivered to this thread (not blocked): what interrupts a call."""
    return sig not in signal.pthread_sigmask(signal.SIG_BLOCK, [])


class TtyBus(can.BusABC):
    """An slcan bus whose system calls behave as a tty's do under a signal: one that arrives during a call
    and is delivered (not blocked) ends it with EINTR, raised as python-can's slcan raises it.

    ``signal_at_send``: the send (1-based) during which ``send_signal`` arrives (0: none);
    ``shutdown_signal``: a signal arriving during the shutdown's close command (0: none);
    ``shutdown_error``: the shutdown fails whatever the signals (an adapter unplugged)."""

    def __init__(
        self,
        signal_at_send: int = 0,
        send_signal: int = signal.SIGTERM,
        shutdown_signal: int = 0,
        shutdown_error: bool = False,
    ) -> None:
        super().__init__(channel="tty-under-signals")
        self.signal_at_send = signal_at_send
        self.send_signal = send_signal
        self.shutdown_signal = shutdown_signal
        self.shutdown_error = shutdown_error
        self.sent = 0
        self.sent_after_signal = 0
        self.shut_down = False

    def _syscall(self, sig: int) -> None:
        """The tcdrain of a write, with ``sig`` arriving (to this thread) while it is in the kernel."""
        signal.pthread_kill(threading.get_ident(), sig)
        if delivered_now(sig):
            raise can.CanOperationError("Could not write to serial device") from termios.error(
                errno.EINTR, os.strerror(errno.EINTR)
            )

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.sent += 1
        if self.sent == self.signal_at_send:
            self._syscall(self.send_signal)
        elif self.signal_at_send and self.sent > self.signal_at_send:
            self.sent_after_signal += 1

    def recv(self, timeout: float | None = None) -> can.Message | None:
        return None  # nothing on the bus: the loop ticks at once

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        return None, False

    def shutdown(self) -> None:
        if self.shutdown_signal:
            self._syscall(self.shutdown_signal)
        if self.shutdown_error:
            super().shutdown()  # released all the same: BusABC.__del__ would warn and shut down again
            raise can.CanOperationError("Could not write to serial device") from OSError(
                errno.EIO, os.strerror(errno.EIO)
            )
        self.shut_down = True
        super().shutdown()

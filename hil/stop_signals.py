"""SIGTERM/SIGINT for the HIL node processes, taken as the flight executable takes them.

:class:`~firmware_py.main_loop.StopFlag` blocks the two signals and polls them between frames, so neither
lands inside an adapter's system call (slcan's ``send`` ends in ``termios.tcdrain``, which a delivered
signal ends with EINTR, and python-can raises it as ``CanOperationError``).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

from firmware_py.main_loop import StopFlag


@contextmanager
def stop_signals() -> Iterator[StopFlag]:
    """A :class:`StopFlag` installed for the block and uninstalled after it (mask and handlers as before).

    Only the main thread can install signal handlers, and only it receives the signals. When a node runs in
    another thread (a test serving several nodes in one process), the flag is not installed and nothing sets
    it: the node stops by its own time-outs, as it did before it had a flag."""
    stop = StopFlag()
    if threading.current_thread() is threading.main_thread():
        stop.install()
    try:
        yield stop
    finally:
        stop.uninstall()

"""An SLCAN (Lawicel) adapter on a pseudo-terminal: a second real CAN interface for tests and bench demos.

A CANable, a USBtin or a Lawicel CANUSB is a serial device speaking ASCII: ``S6\\r`` sets 500 kbit/s, ``O\\r``
opens the channel, ``t1238AABBCC...\\r`` is a frame with 11-bit id 0x123 and 8 data bytes; the device answers
``\\r`` (ok) or ``\\a`` (error) and reports received frames in the same form. :class:`SlcanDevice` is that
device: it owns the master side of a pseudo-terminal pair, and python-can's own ``slcan`` interface opens
the slave side (``--bus slcan:/dev/pts/N@500000``) exactly as it would open ``/dev/ttyACM0``. Its far side is
any python-can bus (``virtual`` in the tests): frames the host transmits go onto it, frames on it go to the
host. So the host's serial driver, pyserial, the ASCII protocol and python-can's parser all run for real.

The device refuses frames before ``O`` and after ``C`` (answers ``\\a``), like the hardware.
"""

from __future__ import annotations

import os
import select
import threading
import tty
from typing import Final

import can

#: Lawicel ``Sn`` codes -> bit rate [bit/s].
BITRATES: Final[dict[str, int]] = {
    "0": 10_000,
    "1": 20_000,
    "2": 50_000,
    "3": 100_000,
    "4": 125_000,
    "5": 250_000,
    "6": 500_000,
    "7": 800_000,
    "8": 1_000_000,
}
_OK: Final[bytes] = b"\r"
_ERR: Final[bytes] = b"\a"


def open_pty() -> tuple[int, str]:
    """A pseudo-terminal pair in raw mode: (master fd, slave path). The slave fd is closed again: the host
    opens it by path, as it would a USB serial port."""
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    os.close(slave)
    return master, path


def encode_frame(msg: can.Message) -> bytes:
    """A received frame as the adapter reports it (``t``/``T``/``r``/``R``)."""
    if msg.is_remote_frame:
        head = f"R{msg.arbitration_id:08X}" if msg.is_extended_id else f"r{msg.arbitration_id:03X}"
        return f"{head}{msg.dlc:d}\r".encode()
    head = f"T{msg.arbitration_id:08X}" if msg.is_extended_id else f"t{msg.arbitration_id:03X}"
    return f"{head}{len(msg.data):d}{bytes(msg.data).hex().upper()}\r".encode()


def decode_frame(line: str) -> can.Message | None:
    """A ``t``/``T`` transmit command as a message, or None when it is malformed."""
    try:
        if line[0] == "t":
            fid, dlc, hexdata, ext = int(line[1:4], 16), int(line[4]), line[5:], False
        elif line[0] == "T":
            fid, dlc, hexdata, ext = int(line[1:9], 16), int(line[9]), line[10:], True
        else:
            return None
        data = bytes.fromhex(hexdata)
    except (ValueError, IndexError):
        return None
    if len(data) != dlc or dlc > 8:
        return None
    return can.Message(arbitration_id=fid, data=data, is_extended_id=ext)


class SlcanDevice:
    """The adapter: serve the pty master in a thread (:meth:`start`), bridge to ``bus``; see the module."""

    def __init__(self, master_fd: int, bus: can.BusABC) -> None:
        self.fd = master_fd
        self.bus = bus
        self.bitrate: int | None = None
        self.is_open = False
        self.commands: list[str] = []  # every command line but frames, in order (tests read it)
        self.to_bus = 0
        self.to_host = 0
        self.errors = 0
        #: Set while the channel is open (after ``O``/``L``, cleared by ``C``): wait on it, do not poll.
        self.opened = threading.Event()
        self.closed = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="slcan-device", daemon=True)
        self._buf = bytearray()

    def start(self) -> SlcanDevice:
        """Begin serving (returns self)."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the master side (the host then sees the device vanish)."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        os.close(self.fd)

    def _reply(self, data: bytes) -> None:
        os.write(self.fd, data)

    def _command(self, line: str) -> None:
        if not line:
            return
        c = line[0]
        if c in "tT":
            msg = decode_frame(line) if self.is_open else None
            if msg is None:
                self.errors += 1
                self._reply(_ERR)
                return
            self.bus.send(msg)
            self.to_bus += 1
            self._reply(b"z\r" if c == "t" else b"Z\r")
            return
        self.commands.append(line)
        if c == "S" and line[1:] in BITRATES and not self.is_open:
            self.bitrate = BITRATES[line[1:]]
        elif c in "OL":
            self.is_open = True
            self.closed.clear()
            self.opened.set()
        elif c == "C":
            self.is_open = False
            self.opened.clear()
            self.closed.set()
        elif c == "V":
            self._reply(b"V1013\r")
            return
        elif c == "N":
            self._reply(b"NDUV0\r")
            return
        else:
            self.errors += 1
            self._reply(_ERR)
            return
        self._reply(_OK)

    def _run(self) -> None:
        while not self._stop.is_set():
            # frames from the far bus first, so a busy host cannot starve them
            while self.is_open:
                msg = self.bus.recv(0.0)
                if msg is None:
                    break
                self._reply(encode_frame(msg))
                self.to_host += 1
            ready, _, _ = select.select([self.fd], [], [], 0.001)
            if not ready:
                continue
            try:
                chunk = os.read(self.fd, 4096)
            except OSError:  # the host closed the slave side (EIO until it reopens)
                self._stop.wait(0.01)
                continue
            self._buf.extend(chunk)
            while True:
                i = self._buf.find(b"\r")
                if i < 0:
                    break
                line = self._buf[:i].decode("ascii", "replace")
                del self._buf[: i + 1]
                self._command(line)

"""The datagram link both ends of the MAVLink connection use: the :class:`Link` protocol and its constants.

The wire contract between the vehicle and a ground station, not either end's code: the UDP port ground
stations listen on, the largest datagram, and what a transport must do (whole datagrams, never blocking,
never raising on wire trouble). The vehicle's UDP and in-memory links (firmware_py/udp_link.py) implement it,
and so do the ground station's loss and link models (tools/gcs): the station imports these from here, not
from the flight software.
"""

from __future__ import annotations

from typing import Final, Protocol

#: Where ground stations listen by default (QGroundControl, MAVProxy; ArduPilot/PX4 SITL send here).
GCS_DEFAULT_HOST: Final[str] = "127.0.0.1"
GCS_DEFAULT_PORT: Final[int] = 14550
#: Largest datagram read at once (a UDP datagram cannot be longer).
MAX_DATAGRAM_BYTES: Final[int] = 65535


class Link(Protocol):
    """A non-blocking datagram link: what the MAVLink endpoint needs from a transport."""

    def send(self, data: bytes) -> None:
        """Queue or transmit one datagram; never raises on wire trouble."""

    def recv(self) -> bytes | None:
        """The next datagram that arrived, or ``None`` when nothing is waiting (never blocks)."""

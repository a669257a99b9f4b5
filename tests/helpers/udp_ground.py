"""The ground station's end of a live UDP MAVLink link in a measurement helper (tests/helpers)."""

from __future__ import annotations

import socket
from typing import Any

import protocol.mavlink as pm


def open_ground() -> tuple[socket.socket, int, Any]:
    """A non-blocking UDP socket on 127.0.0.1 (a free port, returned) and a pymavlink codec with the
    ground station's system and component ids: the vehicle's peer, polled from the run's step hook."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    return sock, int(sock.getsockname()[1]), pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)

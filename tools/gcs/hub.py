"""A MAVLink UDP hub for a live fleet: every vehicle's link to one ground station, and its commands back.

The vehicles of a fleet run in worker processes, each with its own MAVLink endpoint (its own system id) on a
UDP socket of its own. A ground station on one port answers only the address it heard last (MAVProxy's
``udpin``), so with several vehicles its commands would reach whichever spoke last. :class:`FleetHub` sits in
between, like mavlink-router: vehicles send to :attr:`vehicle_port`; every datagram goes on to the ground
station from one socket (so it sees one peer with several system ids); every datagram from the ground station
goes to every vehicle, and each endpoint keeps only what is addressed to its system id (or to all, id 0), as
MAVLink routing says. It runs in a thread and never parses a frame.
"""

from __future__ import annotations

import select
import socket
import threading

# The UDP socket class is the vehicle's (one implementation of the link both ends speak: pyproject.toml's
# station contract lists this import); the datagram bound is the wire's.
from firmware_py.udp_link import UdpLink, open_udp_link
from protocol.link import MAX_DATAGRAM_BYTES


class FleetHub:
    """Relay between vehicle sockets and the ground-station link ``gcs_spec`` (``udpout:``/``udp:``)."""

    def __init__(self, gcs_spec: str) -> None:
        self.gcs: UdpLink = open_udp_link(gcs_spec, "--mavlink")
        self._vsock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._vsock.bind(("127.0.0.1", 0))
        self._vsock.setblocking(False)
        self.vehicles: set[tuple[str, int]] = set()
        self.to_gcs = 0
        self.to_vehicles = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="fleet-hub", daemon=True)
        self._thread.start()

    @property
    def vehicle_port(self) -> int:
        """Where the vehicles send (127.0.0.1)."""
        return int(self._vsock.getsockname()[1])

    @property
    def vehicle_spec(self) -> str:
        """The ``--mavlink`` of each vehicle's endpoint."""
        return f"udpout:127.0.0.1:{self.vehicle_port}"

    def _run(self) -> None:
        vs = self._vsock
        while not self._stop.is_set():
            select.select([vs], [], [], 0.01)  # the ground side is polled on the same beat
            while True:
                try:
                    data, addr = vs.recvfrom(MAX_DATAGRAM_BYTES)
                except (BlockingIOError, ConnectionRefusedError):
                    break
                self.vehicles.add((str(addr[0]), int(addr[1])))
                self.gcs.send(data)
                self.to_gcs += 1
            while (up := self.gcs.recv()) is not None:
                for addr in tuple(self.vehicles):
                    try:
                        vs.sendto(up, addr)
                    except OSError:
                        continue
                    self.to_vehicles += 1

    def stats(self) -> dict[str, int]:
        """Datagrams relayed each way and vehicles seen."""
        return {"vehicles": len(self.vehicles), "to_gcs": self.to_gcs, "to_vehicles": self.to_vehicles}

    def close(self) -> None:
        """Stop the thread, close both sockets (idempotent)."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        self._vsock.close()
        self.gcs.close()

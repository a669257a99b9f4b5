"""The firmware side's step: what one pass of the flight loop does, written once for every driver.

:class:`FlightLoop` holds the CAN node (and through it the core) and the MAVLink service, and does the
firmware half of the lockstep step (docs/hil.md, docs/architecture.md "One loop"):

- :meth:`FlightLoop.handle`, one received frame in lockstep: the CAN node decodes it; a SYNC runs the core's
  due ticks and sends the actuator frames, the heartbeats and STEP_DONE (``FirmwareCanNode.handle``), then
  the MAVLink endpoint is serviced at the firmware's time.
- :meth:`FlightLoop.step`, one lockstep step: every frame waiting, in order, through :meth:`handle`.
- :meth:`FlightLoop.frame` and :meth:`FlightLoop.tick`, real time: frames between ticks (a SYNC is
  ignored), and one tick on the vehicle's own clock followed by the MAVLink service.

Its drivers: the flight executable (``firmware_py/main_loop.py``: ``serve_lockstep`` hands each frame it
receives to :meth:`handle`; ``serve_realtime`` calls :meth:`frame` and :meth:`tick`) and the in-process
harness (``hil/harness.py``: each step, :meth:`step` over the firmware's bus, with the MAVLink endpoints of
``duv run``'s ground station and ``--mavlink`` attached by :meth:`add_service`). The onboard log is written by
the core inside its tick (``FlightSoftware.log``), so it needs no call here. Nothing is allocated per frame
or per tick (the handler is a bound method made once, in ``__init__``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

from firmware_py.can_node import FirmwareCanNode
from protocol.can import CODECS

_SYNC_ID: Final[int] = CODECS["SYNC"].frame_id

#: A frame handler: (frame id, payload).
FrameHandler = Callable[[int, bytes | bytearray], None]
#: Something that hands every frame waiting on a bus to a handler and returns how many.
Drain = Callable[[FrameHandler], int]


class _Services:
    """Two services run one after the other (what :meth:`FlightLoop.add_service` chains)."""

    def __init__(self, first: Callable[[float], None], second: Callable[[float], None]) -> None:
        self.first = first
        self.second = second

    def __call__(self, t_s: float) -> None:
        self.first(t_s)
        self.second(t_s)


class FlightLoop:
    """The firmware half of one step: the CAN node, the core behind it, the MAVLink service after a tick.

    ``service``: called with the firmware's time after each tick (``GroundLink.service``: the MAVLink
    endpoint in the control slot, timed by the scheduler), or None without a ground link; the harness's
    in-process ground links attach theirs with :meth:`add_service`.
    """

    def __init__(self, node: FirmwareCanNode, service: Callable[[float], None] | None = None) -> None:
        self.node = node
        self.service = service
        self._sync_id = _SYNC_ID
        #: ``handle`` bound once: the drivers hand it to their bus every step without making a new one.
        self.handler: FrameHandler = self.handle
        # without a service, ``handle`` is the node's own: :meth:`step` hands that over directly (one call
        # less per frame in the harness, the same frames in the same order)
        self._node_handle: FrameHandler = node.handle

    def add_service(self, service: Callable[[float], None]) -> None:
        """Attach one more service, run after those attached before with the same time (the harness's
        in-process ground links: docs/architecture.md, "One loop")."""
        first = self.service
        self.service = service if first is None else _Services(first, service)

    def handle(self, frame_id: int, data: bytes | bytearray) -> None:
        """Lockstep: one received frame to the CAN node; after a SYNC, the MAVLink service."""
        node = self.node
        node.handle(frame_id, data)
        service = self.service
        if service is not None and frame_id == self._sync_id:
            service(node.t_s)

    def step(self, drain: Drain) -> int:
        """Lockstep: every frame ``drain`` holds through :meth:`handle` (the SYNC among them runs the tick);
        returns how many frames."""
        return drain(self.handler if self.service is not None else self._node_handle)

    def frame(self, frame_id: int, data: bytes | bytearray) -> bool:
        """Real time: one frame between ticks to the CAN node; returns False for a SYNC, which is ignored
        (the clock is the vehicle's own)."""
        if frame_id == self._sync_id:
            return False
        self.node.handle(frame_id, data)
        return True

    def tick(self, t_s: float) -> None:
        """Real time: one tick at ``t_s`` on the vehicle's clock, then the MAVLink service."""
        self.node.run_tick(t_s)
        service = self.service
        if service is not None:
            service(t_s)

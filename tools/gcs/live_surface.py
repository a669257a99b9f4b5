"""The surface link model on a live ground link: ``duv run --mavlink ... --link surface [--loss P]``.

In the lockstep path (``duv run``'s own recording station, ``duv gcs``'s in-process rig) both ends of the link
are ours, so each direction is a :class:`~tools.gcs.linkmodel.SurfaceLink` queue. A live ground station
(``duv gcs --connect``, MAVProxy, QGroundControl) owns its end, so the vehicle's end plays both halves:

* **down** (vehicle -> ground): the :class:`SurfaceLink` queue (up only at the surface, ~300 B/s, the same
  drop order and control class), then each datagram lost with probability ``loss`` (seeded).
* **up** (ground -> vehicle): what arrives on the socket goes into a second :class:`SurfaceLink` queue (where
  the ground end's queue stands in the lockstep path: a satellite gateway holding what the ground sent until
  the hull is up), which drains at the surface within the same budget; each datagram leaving it is lost
  with ``loss``.

Time is the run's simulated clock (``clock_s``), so a paced run (``--speed``) shows the ground what the
vehicle would: a ground station against ``duv run`` sees the lossy surface link.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

from protocol.link import Link
from tools.gcs.linkmodel import SurfaceLink, SurfaceLinkConfig
from tools.gcs.lossy import LossyLink


class _Inbox:
    """What crossed the uplink, waiting for the endpoint's next read (a Link's two calls on a deque)."""

    def __init__(self) -> None:
        self._q: deque[bytes] = deque()

    def send(self, data: bytes) -> None:
        self._q.append(bytes(data))

    def recv(self) -> bytes | None:
        return self._q.popleft() if self._q else None


class LiveSurfaceLink:
    """The vehicle's end of a live link behind the surface model (see the module docstring); a Link."""

    def __init__(
        self,
        inner: Link,
        is_up: Callable[[], bool],
        clock_s: Callable[[], float],
        loss: float = 0.0,
        seed: int = 0,
        cfg: SurfaceLinkConfig | None = None,
    ) -> None:
        cfg = cfg if cfg is not None else SurfaceLinkConfig()
        self.inner = inner
        self.lossy_down = LossyLink(inner, loss, seed=seed)  # downlink loss, after the queue
        self.down = SurfaceLink(self.lossy_down, is_up, clock_s, cfg)
        self._inbox = _Inbox()
        self.lossy_up = LossyLink(self._inbox, loss, seed=seed + 1000)
        # the uplink queue stands where the ground end's would in the lockstep path (a satellite gateway
        # holding what the ground sent until the hull is up): the same SurfaceLink, fed by the socket
        self.up = SurfaceLink(self.lossy_up, is_up, clock_s, cfg)

    def send(self, data: bytes) -> None:
        self.down.send(data)

    def recv(self) -> bytes | None:
        """The next datagram that crossed the uplink (the socket drained into the uplink queue first)."""
        self.down.pump()
        while (data := self.inner.recv()) is not None:
            self.up.send(data)
        self.up.pump()
        return self._inbox.recv()

    def pump(self) -> int:
        """Send what the downlink budget allows now."""
        return self.down.pump()

    def stats(self) -> dict[str, object]:
        """Each direction's queue counters and what its loss took (for summary.json)."""
        return {
            "model": "surface",
            "loss": self.lossy_down.loss,
            "downlink": {**self.down.stats(), "lost": self.lossy_down.lost},
            "uplink": {**self.up.stats(), "lost": self.lossy_up.lost},
        }

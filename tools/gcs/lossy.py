"""A link that loses datagrams: random loss from a seeded generator, and a switch for a whole link drop.

Wrap each end of a link pair to lose traffic in both directions (tests, ``duv gcs --loss``).
"""

from __future__ import annotations

import numpy as np

from protocol.link import Link


class LossyLink:
    """``inner``, each sent datagram lost with probability ``loss``; nothing gets through while ``down``."""

    def __init__(self, inner: Link, loss: float, *, seed: int = 0) -> None:
        if not 0.0 <= loss < 1.0:
            raise ValueError(f"loss must be in [0, 1) (got {loss})")
        self.inner = inner
        self.loss = loss
        self.down = False
        self._rng = np.random.default_rng(seed)
        self.sent = 0
        self.lost = 0

    def send(self, data: bytes) -> None:
        """Pass ``data`` on, unless it is lost or the link is down."""
        if self.down or (self.loss > 0.0 and self._rng.random() < self.loss):
            self.lost += 1
            return
        self.sent += 1
        self.inner.send(data)

    def recv(self) -> bytes | None:
        """What the inner link received (loss is applied on the sending side)."""
        if self.down:
            while self.inner.recv() is not None:  # whatever was in flight is gone too
                self.lost += 1
            return None
        return self.inner.recv()

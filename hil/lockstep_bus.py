"""``lockstep``: a python-can bus for the single-threaded lockstep harness, without locks or copies.

python-can's ``virtual`` bus is built for threads: every frame is deep-copied once per receiver and goes
through a locked ``queue.Queue``, about 7 us per frame to two receivers on this machine, which is close to
half of a fleet step. In the lockstep every node runs in one thread, one after another, and no node mutates
a frame after sending it, so none of that is needed. :class:`LockstepBus` keeps the virtual bus's contract
(every other bus on the channel receives each frame, in send order, with the sender's timestamp; own frames
only with ``receive_own_messages``; filters apply) with a plain deque per receiver and the sent message
object shared.

It never blocks: :meth:`LockstepBus.recv` returns ``None`` at once when nothing is queued, whatever the
timeout, because in a single thread nothing can arrive while it waits. Use ``virtual`` when nodes run in
threads (a ``can.Notifier``) and ``socketcan`` across processes. ``tests/test_lockstep_bus.py`` runs one
mission on both in-process buses and requires the same CAN log, frame for frame.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import can

#: channel name -> the receive queues of the buses open on it
_CHANNELS: dict[str, list[deque[can.Message]]] = {}


class LockstepBus(can.BusABC):
    """An in-process CAN bus for one thread; see the module docstring."""

    def __init__(self, channel: str = "duv", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"lockstep bus channel {channel}"
        self.channel_id = channel
        self.receive_own_messages = receive_own_messages
        self._queue: deque[can.Message] = deque()
        self._peers = _CHANNELS.setdefault(channel, [])
        self._peers.append(self._queue)
        self._open = True

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Queue ``msg`` (the object itself, not a copy) on every other bus of the channel."""
        if not self._open:
            raise can.CanOperationError("Cannot operate on a closed bus")
        own = self._queue
        for q in self._peers:
            if q is not own or self.receive_own_messages:
                q.append(msg)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """The oldest queued frame that passes the filters, or ``None`` at once (never waits)."""
        q = self._queue
        filtered = self._filters is not None
        while q:
            msg = q.popleft()
            if not filtered or self._matches_filters(msg):
                return msg
        return None

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        q = self._queue
        return (q.popleft() if q else None), False

    def pending(self) -> int:
        """Frames queued for this bus."""
        return len(self._queue)

    def shutdown(self) -> None:
        """Leave the channel (idempotent)."""
        if self._open:
            self._open = False
            self._peers.remove(self._queue)
            if not self._peers:
                _CHANNELS.pop(self.channel_id, None)
        super().shutdown()

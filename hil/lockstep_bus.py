"""``lockstep``: a python-can bus for the single-threaded lockstep harness, without locks or copies.

python-can's ``virtual`` bus is built for threads: every frame is deep-copied once per receiver and goes
through a locked ``queue.Queue``, about 7 us per frame to two receivers on this machine, which is close to
half of a fleet step. In the lockstep every node runs in one thread, one after another, and no node mutates
a frame after sending it, so none of that is needed. :class:`LockstepBus` keeps the virtual bus's contract
(every other bus on the channel receives each frame, in send order, with the sender's timestamp; own frames
only with ``receive_own_messages``; filters apply) with a plain deque per receiver and the sent message
object shared.

It never blocks: :meth:`LockstepBus.recv` returns ``None`` at once when nothing is queued, whatever the
timeout, because in a single thread nothing can arrive while it waits.

The harness's hot path skips the ``can.Message`` altogether: :meth:`LockstepBus.send_frame` queues a plain
``(frame_id, data, timestamp)`` tuple and :meth:`LockstepBus.drain` hands every queued frame to a
``handle(frame_id, data)`` callback (filters still apply). A tuple met by :meth:`~LockstepBus.recv` becomes
the ``can.Message`` the sender would have built, so a node reading with ``recv`` sees no difference.

Use ``virtual`` when nodes run in threads (a ``can.Notifier``) and ``socketcan`` across processes.
``tests/test_lockstep_bus.py`` runs one mission on both in-process buses and requires the same CAN log, frame
for frame, and the same run outputs (summary, trace, onboard log) through ``duv run``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import can

#: A queued frame: a message, or (frame_id, data, timestamp) from :meth:`LockstepBus.send_frame`.
Queued = can.Message | tuple[int, bytes, float]
#: channel name -> the receive queues of the buses open on it
_CHANNELS: dict[str, list[deque[Queued]]] = {}


def _as_message(item: Queued) -> can.Message:
    if isinstance(item, tuple):
        frame_id, data, t_s = item
        return can.Message(timestamp=t_s, arbitration_id=frame_id, data=data, is_extended_id=frame_id > 0x7FF)
    return item


class LockstepBus(can.BusABC):
    """An in-process CAN bus for one thread; see the module docstring."""

    def __init__(self, channel: str = "duv", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"lockstep bus channel {channel}"
        self.channel_id = channel
        self.receive_own_messages = receive_own_messages
        self._queue: deque[Queued] = deque()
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

    def send_frame(self, frame_id: int, data: bytes, timestamp: float) -> None:
        """Queue one frame without building a ``can.Message`` (the single-thread lockstep's fast path).

        ``data`` must be immutable (``bytes``): every receiver shares it.
        """
        if not self._open:
            raise can.CanOperationError("Cannot operate on a closed bus")
        item = (frame_id, data, timestamp)
        own = self._queue
        for q in self._peers:
            if q is not own or self.receive_own_messages:
                q.append(item)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """The oldest queued frame that passes the filters, or ``None`` at once (never waits)."""
        q = self._queue
        filtered = self._filters is not None
        while q:
            msg = _as_message(q.popleft())
            if not filtered or self._matches_filters(msg):
                return msg
        return None

    def drain(self, handle: Callable[[int, bytes | bytearray], None]) -> int:
        """Hand every queued frame that passes the filters to ``handle(frame_id, data)``, in order.

        Frames ``handle`` causes to be queued on this bus are handed on in the same call. Returns how many.
        """
        q = self._queue
        popleft = q.popleft
        n = 0
        if self._filters is not None:
            while q:
                msg = _as_message(popleft())
                if self._matches_filters(msg):
                    handle(msg.arbitration_id, msg.data)
                    n += 1
            return n
        while q:
            item = popleft()
            if type(item) is tuple:
                handle(item[0], item[1])
            else:
                handle(item.arbitration_id, item.data)  # type: ignore[union-attr]
            n += 1
        return n

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        q = self._queue
        return (_as_message(q.popleft()) if q else None), False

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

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

Filters act like a controller's acceptance filter: a ``send_frame`` tuple a receiver's filters reject is never
queued for it (python-can's own filter test, once per frame id, its verdict kept), so a node that listens to
five ids of fourteen is not handed the other nine to drop. ``set_filters`` re-filters what is queued.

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
#: channel name -> the buses open on it
_CHANNELS: dict[str, list[LockstepBus]] = {}


def _as_message(item: Queued) -> can.Message:
    if isinstance(item, tuple):
        frame_id, data, t_s = item
        return can.Message(timestamp=t_s, arbitration_id=frame_id, data=data, is_extended_id=frame_id > 0x7FF)
    return item


class LockstepBus(can.BusABC):
    """An in-process CAN bus for one thread; see the module docstring."""

    def __init__(self, channel: str = "duv", receive_own_messages: bool = False, **kwargs: Any) -> None:
        self._queue: deque[Queued] = deque()
        #: With filters: frame id -> whether they accept a ``send_frame`` tuple of it; None: no filters.
        self._accepts: dict[int, bool] | None = None
        super().__init__(channel=channel, **kwargs)  # applies ``can_filters`` through _apply_filters
        self.channel_info = f"lockstep bus channel {channel}"
        self.channel_id = channel
        self.receive_own_messages = receive_own_messages
        self._peers = _CHANNELS.setdefault(channel, [])
        self._peers.append(self)
        self._open = True

    def _apply_filters(self, filters: Any) -> None:
        """New filters: forget the kept verdicts and drop the queued tuples they reject."""
        self._accepts = {} if filters else None
        if filters and self._queue:
            kept = [i for i in self._queue if type(i) is not tuple or self._accepts_id(i[0])]
            self._queue.clear()
            self._queue.extend(kept)

    def _accepts_id(self, frame_id: int) -> bool:
        """The filters' verdict on a ``send_frame`` tuple of ``frame_id`` (python-can's test, kept per id)."""
        accepts = self._accepts
        if accepts is None:
            return True
        ok = accepts.get(frame_id)
        if ok is None:
            ok = accepts[frame_id] = self._matches_filters(_as_message((frame_id, b"", 0.0)))
        return ok

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Queue ``msg`` (the object itself, not a copy) on every other bus of the channel."""
        if not self._open:
            raise can.CanOperationError("Cannot operate on a closed bus")
        for bus in self._peers:
            if bus is not self or self.receive_own_messages:
                bus._queue.append(msg)

    def send_frame(self, frame_id: int, data: bytes, timestamp: float) -> None:
        """Queue one frame without building a ``can.Message`` (the single-thread lockstep's fast path).

        ``data`` must be immutable (``bytes``): every receiver shares it. A receiver whose filters reject
        ``frame_id`` does not get it queued.
        """
        if not self._open:
            raise can.CanOperationError("Cannot operate on a closed bus")
        item = (frame_id, data, timestamp)
        for bus in self._peers:
            if bus is self and not self.receive_own_messages:
                continue
            accepts = bus._accepts
            if accepts is not None:
                ok = accepts.get(frame_id)
                if not (bus._accepts_id(frame_id) if ok is None else ok):
                    continue
            bus._queue.append(item)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """The oldest queued frame that passes the filters, or ``None`` at once (never waits)."""
        q = self._queue
        filtered = self._filters is not None
        while q:
            item = q.popleft()
            msg = _as_message(item)
            # a tuple passed the filters when it was queued; a message is tested here
            if not filtered or type(item) is tuple or self._matches_filters(msg):
                return msg
        return None

    def drain(self, handle: Callable[[int, bytes | bytearray], None]) -> int:
        """Hand every queued frame that passes the filters to ``handle(frame_id, data)``, in order.

        Frames ``handle`` causes to be queued on this bus are handed on in the same call. Returns how many.
        """
        q = self._queue
        popleft = q.popleft
        n = 0
        filtered = self._filters is not None
        while q:
            item = popleft()
            if type(item) is tuple:  # passed the filters when it was queued
                handle(item[0], item[1])
            elif not filtered or self._matches_filters(item):  # type: ignore[arg-type]
                handle(item.arbitration_id, item.data)  # type: ignore[union-attr]
            else:
                continue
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
            self._peers.remove(self)
            if not self._peers:
                _CHANNELS.pop(self.channel_id, None)
        super().shutdown()

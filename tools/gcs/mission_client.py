"""The ground side of the MAVLink mission protocol: upload and download with timeouts and retries.

:class:`MissionTransfer` is a state machine over any transport: the caller feeds it every message that
arrives (:meth:`MissionTransfer.handle`) and calls :meth:`MissionTransfer.poll` with the time, and it sends
through the ``send`` function it was given. Time is injected (simulated in tests and lockstep runs, monotonic
live), so retries over a lossy link are deterministic under a seeded link model.

Upload: MISSION_COUNT, then answer each MISSION_REQUEST_INT / MISSION_REQUEST with that item until
MISSION_ACK; MISSION_COUNT is repeated until the first request arrives. Download: MISSION_REQUEST_LIST until
MISSION_COUNT, then MISSION_REQUEST_INT for each item (repeated on timeout), then MISSION_ACK. The vehicle's
answers are docs/missions.md's "Mission protocol and re-tasking"; :func:`upload_udp` / :func:`download_udp`
run one over UDP for ``duv gcs mission``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.mission import MissionItem
from firmware_py.core.mission import tidy_float32 as _t

_mod = pm.mavlink_module()
TYPE_MISSION = int(_mod.MAV_MISSION_TYPE_MISSION)
CANCELLED = int(_mod.MAV_MISSION_OPERATION_CANCELLED)
#: Ground-side timeout before a repeat [s] and the repeats per step before giving up.
TIMEOUT_S = 1.5
RETRIES = 15


class MissionTransfer:
    """One upload (``items`` given) or download (``items`` None) to ``target`` (system, component)."""

    def __init__(
        self,
        send: Callable[[Any], None],
        mav: Any,
        items: tuple[MissionItem, ...] | None,
        target: tuple[int, int] = (pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID),
        mission_type: int = TYPE_MISSION,
        timeout_s: float = TIMEOUT_S,
        retries: int = RETRIES,
        attempts: int = 3,
    ) -> None:
        self.send = send
        self.mav = mav
        self.upload = items is not None
        self.items: list[MissionItem] = list(items) if items is not None else []
        self.target = target
        self.mission_type = mission_type
        self.timeout_s = timeout_s
        self.retries = retries
        #: whole uploads tried before a MISSION_ACK OPERATION_CANCELLED (the vehicle timed out) is final
        self.attempts = attempts
        self.attempt = 1
        self.done = False
        #: MAV_MISSION_RESULT of the finished transfer (-1: gave up without an ACK)
        self.result = -1
        self.texts: list[str] = []
        self._count = -1
        self._next = 0
        self._t_s = -1e18
        self._tries = 0
        self.sent = 0
        self.t_start_s = float("nan")
        self.t_done_s = float("nan")

    def start(self, t_s: float) -> None:
        """Send the first message."""
        self.t_start_s = t_s
        self._kick(t_s)

    def _kick(self, t_s: float) -> None:
        self._t_s = t_s
        ts, tc = self.target
        mav = self.mav
        if self.upload:
            if self._next == 0 and self._count < 0:
                self._tx(mav.mission_count_encode(ts, tc, len(self.items), self.mission_type))
            # else: the vehicle drives the upload; we wait for its (repeated) request
        elif self._count < 0:
            self._tx(mav.mission_request_list_encode(ts, tc, self.mission_type))
        elif self._next < self._count:
            self._tx(mav.mission_request_int_encode(ts, tc, self._next, self.mission_type))

    def _tx(self, msg: Any) -> None:
        self.sent += 1
        self.send(msg)

    def poll(self, t_s: float) -> None:
        """Repeat what went unanswered past the timeout; give up after the retries."""
        if self.done or self.t_start_s != self.t_start_s or t_s - self._t_s < self.timeout_s:
            return  # finished, not started, or not yet timed out
        self._tries += 1
        if self._tries > self.retries:
            self._finish(t_s, -1)
            return
        if self.upload and self._count >= 0:
            # the vehicle re-requests by itself; silence for three timeouts: it gave up (its ACK lost), so
            # start over with MISSION_COUNT
            if self._tries % 3 == 0:
                self._count = -1
                self._next = 0
                self._kick(t_s)
            else:
                self._t_s = t_s
            return
        self._kick(t_s)

    def _finish(self, t_s: float, result: int) -> None:
        self.done = True
        self.result = result
        self.t_done_s = t_s

    def handle(self, msg: Any, t_s: float) -> None:
        """One message from the vehicle."""
        if self.done or self.t_start_s != self.t_start_s:
            return
        kind = msg.get_type()
        if kind == "STATUSTEXT":
            self.texts.append(str(msg.text))
            return
        if getattr(msg, "mission_type", self.mission_type) != self.mission_type:
            return
        ts, tc = self.target
        mav = self.mav
        if self.upload:
            if kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
                seq = int(msg.seq)
                if not 0 <= seq < len(self.items):
                    return
                self._count = len(self.items)
                self._tries = 0
                self._t_s = t_s
                as_int = kind == "MISSION_REQUEST_INT"
                self._tx(pm.encode_mission_item(mav, ts, tc, seq, self.items[seq], as_int, self.mission_type))
            elif kind == "MISSION_ACK":
                if int(msg.type) == CANCELLED and self.attempt < self.attempts:
                    self.attempt += 1  # the vehicle timed out waiting for an item: the whole upload again
                    self._count = -1
                    self._next = 0
                    self._tries = 0
                    self._kick(t_s)
                    return
                self._finish(t_s, int(msg.type))
            return
        if kind == "MISSION_COUNT" and self._count < 0:
            self._count = int(msg.count)
            self.items = []
            self._tries = 0
            if self._count == 0:
                self._tx(mav.mission_ack_encode(ts, tc, 0, self.mission_type))
                self._finish(t_s, 0)
                return
            self._kick(t_s)
        elif kind == "MISSION_ITEM_INT" and self._count >= 0 and int(msg.seq) == self._next:
            self.items.append(
                MissionItem(
                    int(msg.command),
                    int(msg.frame),
                    _t(msg.param1),
                    _t(msg.param2),
                    _t(msg.param3),
                    _t(msg.param4),
                    int(msg.x),
                    int(msg.y),
                    _t(msg.z),
                )
            )
            self._next += 1
            self._tries = 0
            if self._next >= self._count:
                self._tx(mav.mission_ack_encode(ts, tc, 0, self.mission_type))
                self._finish(t_s, 0)
            else:
                self._kick(t_s)
        elif kind == "MISSION_ACK":
            self._finish(t_s, int(msg.type))


def run_transfer(client: Any, items: tuple[MissionItem, ...] | None, timeout_s: float) -> MissionTransfer:
    """Upload ``items`` (or download, None) through a connected :class:`tools.gcs.client.Client`."""
    st = client.station
    tr = MissionTransfer(st.send, st.mav, items, target=(st.target_system, pm.DUV_COMPONENT_ID))
    listener = lambda msg: tr.handle(msg, client.clock())  # noqa: E731
    st.listeners.append(listener)
    try:
        tr.timeout_s = min(TIMEOUT_S, timeout_s)
        tr.start(client.clock())
        while not tr.done:
            st.poll()
            tr.poll(client.clock())
            if not tr.done:
                client.pump()
    finally:
        st.listeners.remove(listener)
    return tr

"""Link models: ``bench`` (always on, unlimited) and ``surface`` (satellite-like, only at the surface).

``surface`` wraps one end of a link (:class:`SurfaceLink`; one per direction, see :func:`surface_link_pair`):
what is sent goes into a bounded outgoing queue, and leaves it only while the injected ``is_up()`` says the
link is up (the hull is at the surface), at most ``bytes_per_s`` on the simulated clock ``clock_s()`` (an
Iridium SBD-ish 300 B/s by default). No sleeping and no wall clock: time only moves when the caller's
clock does, so two runs with one seed send the same bytes at the same simulated times.

The queue keeps three kinds of datagram (one MAVLink frame each, classified by message id):

* **telemetry** (the periodic state streams: HEARTBEAT, ATTITUDE, GLOBAL_POSITION_INT, ...): only the newest
  of each message id is kept; an older one is *superseded* (counted, not an error: a stale attitude is
  worth nothing). While a backlog drains, a telemetry snapshot still goes out every ``telemetry_period_s``
  so the operator sees the vehicle's state: the message ids waiting when it begins, each once (its newest
  version when it goes out), then the backlog again; what arrives meanwhile waits for the next snapshot. With
  no backlog, telemetry flows as it comes (the newest of each id).
* **science** (everything else: DUV_CTD_SAMPLE, STATUSTEXT events, ...): first in, first out, never
  superseded. A STATUSTEXT of severity WARNING or worse (a fault, an unreachable waypoint, a refused arm) goes
  ahead of it with the mission protocol's frames, the mode list (AVAILABLE_MODES) and the direct replies to a
  ground request (COMMAND_ACK, AUTOPILOT_VERSION, HOME_POSITION, PARAM_VALUE, LOG_ENTRY, DUV_LOG_SUMMARY:
  :data:`REPLY_MSG_IDS`), all :data:`CONTROL_MSG_IDS`: behind a dive's CTD samples a warning reached the
  operator a dive late, a ground station never had the whole mode list, and a command's COMMAND_ACK came
  long after the ground station had called the command failed.
* **bulk** (LOG_DATA): sent after science; re-fetchable, because the log downloader re-requests holes. A
  chunk identical to one still waiting is not queued twice (counted as superseded): at 300 B/s the
  downloader's re-requests would otherwise fill the queue with copies. The same holds for the LOG_* requests
  and replies (:data:`IDEMPOTENT_MSG_IDS`): the ground resends LOG_REQUEST_LIST every second while submerged.

When the queue is full (``queue_bytes``) room is made in this order, each counted in :attr:`LinkCounters`
and per message name in ``dropped_by_msg``: an arriving LOG_DATA is refused (the downloader fetches it
again), else the oldest LOG_DATA, else the oldest telemetry, else (an arriving telemetry frame is refused
rather than evict science) the oldest science datagram goes. So a
CTD sample or an event is lost only when the queue holds nothing else, and never silently; every CTD sample
is also in the onboard log, which the science-log download brings home losslessly.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final, Literal

import protocol.mavlink as pm
from protocol.link import Link
from userinput.errors import ConfigError

_mod = pm.mavlink_module()

LinkModel = Literal["bench", "surface"]
#: The link models ``duv run --link`` accepts.
LINK_MODELS: Final[tuple[str, ...]] = ("bench", "surface")

#: Periodic state streams: only the newest of each is worth sending (mode changes also come as events).
TELEMETRY_MSG_IDS: Final[frozenset[int]] = frozenset(
    {
        int(_mod.MAVLINK_MSG_ID_HEARTBEAT),
        int(_mod.MAVLINK_MSG_ID_ATTITUDE),
        int(_mod.MAVLINK_MSG_ID_GLOBAL_POSITION_INT),
        int(_mod.MAVLINK_MSG_ID_SCALED_PRESSURE),
        int(_mod.MAVLINK_MSG_ID_SYS_STATUS),
        int(_mod.MAVLINK_MSG_ID_BATTERY_STATUS),
        int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT),
        pm.MSG_ID_DUV_MODE_DETAIL,
        pm.MSG_ID_DUV_ACTUATOR_STATE,
        pm.MSG_ID_DUV_SCHED_STATS,
        pm.MSG_ID_DUV_CURRENT_ESTIMATE,
        int(_mod.MAVLINK_MSG_ID_DUV_MISSION_STATE),
        int(_mod.MAVLINK_MSG_ID_CURRENT_MODE),  # the standard-modes stream: state, like HEARTBEAT's mode
        int(_mod.MAVLINK_MSG_ID_AVAILABLE_MODES_MONITOR),
    }
)
#: What the vehicle sends only because the ground asked, and what the ground waits for: a command's
#: COMMAND_ACK (``duv gcs cmd`` gives up after 3 s, a ground station retries or reports the command failed
#: within seconds), AUTOPILOT_VERSION (REQUEST_MESSAGE 148, REQUEST_AUTOPILOT_CAPABILITIES), HOME_POSITION
#: (GET_HOME_POSITION, REQUEST_MESSAGE 242), PARAM_VALUE (the
#: answer to PARAM_SET, PARAM_REQUEST_READ and the list: 46 x ~37 B, ~6 s at 300 B/s) and the log list's
#: LOG_ENTRY and DUV_LOG_SUMMARY. In the science FIFO each waited behind the dive's CTD backlog (195 kB when
#: the paper mission ends; a surface window does not drain it): a command sent at a surfacing was answered a
#: surfacing later, or never (tests/test_gcs_acks_surface.py). First out in the control class, in the order
#: sent: the PreArm texts before a refused arm's ACK, a REQUEST_MESSAGE's ACK before the message. The log's
#: LOG_DATA stays bulk, last: the science backlog is the same samples as the log.
REPLY_MSG_IDS: Final[frozenset[int]] = frozenset(
    int(getattr(_mod, f"MAVLINK_MSG_ID_{n}"))
    for n in ("COMMAND_ACK", "AUTOPILOT_VERSION", "HOME_POSITION", "PARAM_VALUE", "LOG_ENTRY")
) | frozenset({pm.MSG_ID_DUV_LOG_SUMMARY})
#: Control frames never merged with a copy still waiting. An ack is per command: two commands, two acks, even
#: when both say DO_SET_MODE ACCEPTED (a ground station counts them against what it sent). A PARAM_VALUE is
#: the value in force when it was sent: set 1, set 2, set 1 answers 1, 2, 1, and merging the last with the
#: first still waiting would leave the ground believing 2.
PER_REQUEST_MSG_IDS: Final[frozenset[int]] = frozenset(
    {int(_mod.MAVLINK_MSG_ID_COMMAND_ACK), int(_mod.MAVLINK_MSG_ID_PARAM_VALUE)}
)
#: The mission protocol's transaction (tools/gcs/mission_client.py, firmware_py/mavlink/mission_protocol.py)
#: the standard-modes mode list and the replies above: first out, ahead of the telemetry snapshot and the
#: science backlog, and (but :data:`PER_REQUEST_MSG_IDS`) never queued twice (a copy of one still waiting is
#: not queued again: the ground's repeated requests). A
#: surfacing starts with the whole dive's CTD samples queued; behind them (~45 s at 300 B/s after a 10-minute
#: dive) every item request timed out: a re-tasking took 106-114 s of a 60-120 s surfacing window with 30 %
#: loss, ~5 s first out (tests/helpers/retask.py).
_PROTOCOL_MSG_IDS: Final[frozenset[int]] = frozenset(
    int(getattr(_mod, f"MAVLINK_MSG_ID_{n}"))
    for n in (
        "MISSION_COUNT",
        "MISSION_REQUEST_LIST",
        "MISSION_REQUEST_INT",
        "MISSION_REQUEST",
        "MISSION_ITEM_INT",
        "MISSION_ITEM",
        "MISSION_ACK",
        "MISSION_CLEAR_ALL",
        "MISSION_SET_CURRENT",
        # the plan's progress (9 bytes): behind the FIFO backlog of every dive, a leg's MISSION_ITEM_REACHED
        # came ~40 minutes of vehicle time late, after the next leg's surfacing (tests/helpers/retask_log.py)
        "MISSION_ITEM_REACHED",
        # the mode list (standard-modes microservice: one frame per mode, ~35 B, 11 in all), a reply the
        # ground station asks for again until it has every mode (tools/mavproxy_duv.py: every 2 s). In the
        # science FIFO each answer waited behind the dive's CTD backlog, which a surface window does not
        # drain: MAVProxy never had the whole list (tests/test_gcs_modes_surface.py)
        "AVAILABLE_MODES",
    )
)
CONTROL_MSG_IDS: Final[frozenset[int]] = _PROTOCOL_MSG_IDS | REPLY_MSG_IDS
_STATUSTEXT_ID: Final[int] = int(_mod.MAVLINK_MSG_ID_STATUSTEXT)
#: MAV_SEVERITY_WARNING: a STATUSTEXT this severe or worse (lower) goes first out.
URGENT_SEVERITY: Final[int] = 4
#: Bulk data the receiver re-requests when it is missing.
BULK_MSG_IDS: Final[frozenset[int]] = frozenset({int(_mod.MAVLINK_MSG_ID_LOG_DATA)})
#: Requests and replies that mean the same when sent twice: a copy of one still waiting is not queued again.
IDEMPOTENT_MSG_IDS: Final[frozenset[int]] = BULK_MSG_IDS | frozenset(
    {
        int(_mod.MAVLINK_MSG_ID_LOG_REQUEST_LIST),
        int(_mod.MAVLINK_MSG_ID_LOG_REQUEST_DATA),
        int(_mod.MAVLINK_MSG_ID_LOG_ENTRY),
        pm.MSG_ID_DUV_LOG_SUMMARY,
        int(_mod.MAVLINK_MSG_ID_PARAM_REQUEST_LIST),
    }
    | (CONTROL_MSG_IDS - PER_REQUEST_MSG_IDS)
)
#: The largest MAVLink 2 frame (signed): the budget must hold at least one.
MAX_FRAME_BYTES: Final[int] = 280

# SurfaceLink's queues, in the order they go out (``_select``)
_CONTROL: Final[int] = 1
_SNAPSHOT: Final[int] = 2  # the telemetry snapshot under way while a backlog drains
_SCIENCE: Final[int] = 3
_BULK: Final[int] = 4
_STREAM: Final[int] = 5  # telemetry with no backlog


def frame_msg_id(data: bytes) -> int:
    """The message id of the MAVLink frame starting ``data`` (v1 or v2), or -1 when it is not one."""
    if len(data) >= 10 and data[0] == 0xFD:
        return data[7] | (data[8] << 8) | (data[9] << 16)
    if len(data) >= 6 and data[0] == 0xFE:
        return data[5]
    return -1


def frame_payload(data: bytes) -> bytes:
    """The payload of the MAVLink frame starting ``data`` (empty when it is not one)."""
    if len(data) >= 10 and data[0] == 0xFD:
        return data[10 : 10 + data[1]]
    if len(data) >= 6 and data[0] == 0xFE:
        return data[6 : 6 + data[1]]
    return b""


def _idempotent_key(msg_id: int, data: bytes) -> bytes:
    """Message id + payload for the idempotent kinds (empty otherwise): equal keys, equal meaning."""
    if msg_id not in IDEMPOTENT_MSG_IDS:
        return b""
    return msg_id.to_bytes(3, "little") + frame_payload(data)


def _urgent(data: bytes) -> bool:
    """A STATUSTEXT frame of severity WARNING or worse (its payload's first byte)."""
    payload = frame_payload(data)
    return len(payload) > 0 and payload[0] <= URGENT_SEVERITY


def msg_name(msg_id: int) -> str:
    """The message's name for the counters (``MSG_<id>`` when the dialect does not know it)."""
    cls = _mod.mavlink_map.get(msg_id)
    return str(cls.msgname) if cls is not None else f"MSG_{msg_id}"


@dataclass(frozen=True)
class SurfaceLinkConfig:
    """The ``surface`` model's parameters (validated on construction; ConfigError naming the field)."""

    bytes_per_s: float = 300.0  # Iridium SBD-ish throughput while up
    burst_bytes: int = 340  # most the budget may save up (one SBD MO message)
    queue_bytes: int = 1 << 20  # outgoing queue bound, per direction
    telemetry_period_s: float = 10.0  # one state snapshot per period while a backlog drains

    def __post_init__(self) -> None:
        src = "surface link"
        if not (math.isfinite(self.bytes_per_s) and self.bytes_per_s > 0.0):
            raise ConfigError(src, "bytes_per_s", f"must be > 0 B/s (got {self.bytes_per_s!r})")
        if self.burst_bytes < MAX_FRAME_BYTES:
            raise ConfigError(src, "burst_bytes", f"must be >= {MAX_FRAME_BYTES} (got {self.burst_bytes!r})")
        if self.queue_bytes < self.burst_bytes:
            raise ConfigError(src, "queue_bytes", f"must be >= burst_bytes (got {self.queue_bytes!r})")
        if not (math.isfinite(self.telemetry_period_s) and self.telemetry_period_s > 0.0):
            raise ConfigError(src, "telemetry_period_s", f"must be > 0 s (got {self.telemetry_period_s!r})")


class LinkCounters:
    """What one direction of a surface link did (datagrams and bytes)."""

    __slots__ = (
        "queued",
        "queued_bytes",
        "sent",
        "sent_bytes",
        "superseded",
        "superseded_bytes",
        "dropped",
        "dropped_bytes",
        "dropped_by_msg",
    )

    def __init__(self) -> None:
        self.queued = 0  # datagrams offered to the queue (a refused one is also counted as dropped)
        self.queued_bytes = 0
        self.sent = 0  # datagrams that crossed the link
        self.sent_bytes = 0
        self.superseded = 0  # telemetry replaced by a newer one of its kind before it could go
        self.superseded_bytes = 0
        self.dropped = 0  # lost to the queue bound (see the module docstring for the order)
        self.dropped_bytes = 0
        self.dropped_by_msg: dict[str, int] = {}

    def as_dict(self) -> dict[str, object]:
        """For summary.json."""
        return {name: getattr(self, name) for name in self.__slots__}


class SurfaceLink:
    """``inner`` behind a bounded queue that drains only while ``is_up()``, at ``cfg.bytes_per_s``.

    Implements :class:`~firmware_py.udp_link.Link`. The queue drains on every :meth:`send`, :meth:`recv` and
    :meth:`pump` call, by what the budget allows at ``clock_s()``. Receiving passes straight through (the
    other end's :class:`SurfaceLink` gates that direction).
    """

    def __init__(
        self,
        inner: Link,
        is_up: Callable[[], bool],
        clock_s: Callable[[], float],
        cfg: SurfaceLinkConfig | None = None,
    ) -> None:
        self.inner = inner
        self.is_up = is_up
        self.clock_s = clock_s
        self.cfg = cfg if cfg is not None else SurfaceLinkConfig()
        self.counters = LinkCounters()
        self._science: deque[tuple[int, bytes]] = deque()
        self._control: deque[tuple[int, bytes]] = deque()
        self._bulk: deque[bytes] = deque()
        self._waiting: set[bytes] = set()  # idempotent frames waiting (msg id + payload): refuse copies
        self._telemetry: dict[int, bytes] = {}  # newest per message id, oldest first
        self._pending_bytes = 0
        self._tokens = 0.0
        self._t_last = math.nan
        self._t_snapshot = -math.inf  # when the last snapshot began (or the telemetry last went out whole)
        self._snapshot: deque[int] = deque()  # the message ids the snapshot under way has still to send
        self.up_s = 0.0  # simulated time the link was up (while pumped)

    # ------------------------------------------------------------------ Link
    def send(self, data: bytes) -> None:
        """Queue ``data`` (one MAVLink frame), making room per the drop order; then drain what may go."""
        self.pump()
        data = bytes(data)
        n = len(data)
        msg_id = frame_msg_id(data)
        c = self.counters
        if msg_id in TELEMETRY_MSG_IDS:
            old = self._telemetry.pop(msg_id, None)
            if old is not None:
                c.superseded += 1
                c.superseded_bytes += len(old)
                self._pending_bytes -= len(old)
        bulk = msg_id in BULK_MSG_IDS
        key = _idempotent_key(msg_id, data)
        if key and key in self._waiting:
            # a resent request, or a chunk re-sent on a re-request, still waiting here: one copy is enough
            c.superseded += 1
            c.superseded_bytes += n
            c.queued += 1
            c.queued_bytes += n
            return
        if not self._make_room(n, msg_id):
            c.queued += 1  # offered, and refused: counted so queued = sent + superseded + dropped + pending
            c.queued_bytes += n
            self._drop(msg_id, n)
            return
        if key:
            self._waiting.add(key)
        if msg_id in TELEMETRY_MSG_IDS:
            self._telemetry[msg_id] = data
        elif msg_id in CONTROL_MSG_IDS or (msg_id == _STATUSTEXT_ID and _urgent(data)):
            self._control.append((msg_id, data))
        elif bulk:
            self._bulk.append(data)
        else:
            self._science.append((msg_id, data))
        self._pending_bytes += n
        c.queued += 1
        c.queued_bytes += n
        self.pump()

    def recv(self) -> bytes | None:
        """The next datagram the inner link received (draining the outgoing queue first)."""
        self.pump()
        return self.inner.recv()

    # ------------------------------------------------------------------ the queue
    @property
    def pending_bytes(self) -> int:
        """Bytes waiting in the outgoing queue."""
        return self._pending_bytes

    @property
    def pending(self) -> int:
        """Datagrams waiting in the outgoing queue."""
        return len(self._science) + len(self._bulk) + len(self._telemetry) + len(self._control)

    def pump(self) -> int:
        """Send what the budget allows now; returns the datagrams sent."""
        t = float(self.clock_s())
        up = bool(self.is_up())
        dt = t - self._t_last if self._t_last == self._t_last else 0.0
        self._t_last = t
        if not up:
            self._tokens = 0.0  # the modem loses the satellite: nothing saved up while submerged
            return 0
        if dt > 0.0:
            self.up_s += dt
            self._tokens = min(float(self.cfg.burst_bytes), self._tokens + self.cfg.bytes_per_s * dt)
        sent = 0
        while True:
            kind = self._select(t)
            if kind == 0:
                return sent
            data = self._peek(kind)
            if len(data) > self._tokens:
                return sent
            self._pop(kind, t)
            self._tokens -= len(data)
            self._pending_bytes -= len(data)
            self.counters.sent += 1
            self.counters.sent_bytes += len(data)
            self.inner.send(data)
            sent += 1

    def _begin_snapshot(self, t: float) -> bool:
        """Begin a snapshot (the ids waiting now) if a backlog drains and a period passed since the last."""
        backlog = bool(self._science) or bool(self._bulk)
        if self._snapshot or not self._telemetry or not backlog:
            return False
        if t - self._t_snapshot < self.cfg.telemetry_period_s:
            return False
        # A period after the last one BEGAN, not ended: one snapshot per period whatever its length, so the
        # operator's state is at most a period (plus the snapshot's own few seconds) old, and telemetry takes
        # at most (snapshot bytes) / (period x bytes_per_s) of a drain: ~0.5 kB of 3 kB at the defaults.
        # Counting from the end would only stretch the cadence by the snapshot's duration.
        self._snapshot.extend(self._telemetry)
        self._t_snapshot = t
        return True

    def _snapshot_head(self) -> int:
        """The next id of the snapshot under way (-1: none), skipping any the queue bound evicted."""
        snap = self._snapshot
        while snap and snap[0] not in self._telemetry:
            snap.popleft()
        return snap[0] if snap else -1

    def _select(self, t: float) -> int:
        """Which queue the next datagram comes from (0 none); the snapshot's state moves only here."""
        if self._control:
            return _CONTROL
        if self._snapshot_head() >= 0 or (self._begin_snapshot(t) and self._snapshot_head() >= 0):
            return _SNAPSHOT
        if self._science:
            return _SCIENCE
        if self._bulk:
            return _BULK
        if self._telemetry:
            return _STREAM  # no backlog: telemetry as it comes, oldest id first, every datagram
        return 0

    def _peek(self, kind: int) -> bytes:
        if kind == _CONTROL:
            return self._control[0][1]
        if kind == _SNAPSHOT:
            return self._telemetry[self._snapshot[0]]
        if kind == _SCIENCE:
            return self._science[0][1]
        if kind == _BULK:
            return self._bulk[0]
        return next(iter(self._telemetry.values()))

    def _pop(self, kind: int, t: float) -> None:
        if kind == _CONTROL:
            self._forget(*self._control.popleft())
        elif kind == _SNAPSHOT:
            del self._telemetry[self._snapshot.popleft()]
        elif kind == _SCIENCE:
            self._forget(*self._science.popleft())
        elif kind == _BULK:
            old = self._bulk.popleft()
            self._forget(frame_msg_id(old), old)
        else:
            del self._telemetry[next(iter(self._telemetry))]
            if not self._telemetry:
                self._t_snapshot = t  # the state went out whole: the next snapshot is due a period later

    def _forget(self, msg_id: int, data: bytes) -> None:
        key = _idempotent_key(msg_id, data)
        if key:
            self._waiting.discard(key)

    def _make_room(self, n: int, msg_id: int) -> bool:
        limit = self.cfg.queue_bytes
        if n > limit:
            return False
        while self._pending_bytes + n > limit:
            if msg_id in BULK_MSG_IDS:
                return False  # refuse new bulk rather than evict anything: the downloader asks again
            if self._bulk:
                old = self._bulk.popleft()
                key = frame_msg_id(old)
            elif self._telemetry:
                key = next(iter(self._telemetry))
                old = self._telemetry.pop(key)
            elif msg_id in TELEMETRY_MSG_IDS:
                # a state snapshot never evicts an event or a sample: the next one supersedes it anyway
                return False
            elif self._science:
                key, old = self._science.popleft()
            elif self._control:
                key, old = self._control.popleft()
            else:
                return False
            self._pending_bytes -= len(old)
            self._forget(key, old)
            self._drop(key, len(old))
        return True

    def _drop(self, msg_id: int, n: int) -> None:
        c = self.counters
        c.dropped += 1
        c.dropped_bytes += n
        name = msg_name(msg_id)
        c.dropped_by_msg[name] = c.dropped_by_msg.get(name, 0) + 1

    def pending_of(self, msg_id: int) -> int:
        """Datagrams of one message id still waiting (e.g. the CTD samples not yet sent)."""
        if msg_id in TELEMETRY_MSG_IDS:
            return int(msg_id in self._telemetry)
        if msg_id in BULK_MSG_IDS:
            return len(self._bulk)
        return sum(1 for m, _ in self._science if m == msg_id) + sum(
            1 for m, _ in self._control if m == msg_id
        )

    def stats(self) -> dict[str, object]:
        """Counters plus what is still queued (for summary.json)."""
        d = self.counters.as_dict()
        d["pending"] = self.pending
        d["pending_bytes"] = self.pending_bytes
        return d


def surface_link_pair(
    vehicle_end: Link,
    ground_end: Link,
    is_up: Callable[[], bool],
    clock_s: Callable[[], float],
    cfg: SurfaceLinkConfig | None = None,
) -> tuple[SurfaceLink, SurfaceLink]:
    """Both directions of a surface link on a connected pair: (vehicle-end downlink, ground-end uplink)."""
    return (
        SurfaceLink(vehicle_end, is_up, clock_s, cfg),
        SurfaceLink(ground_end, is_up, clock_s, cfg),
    )

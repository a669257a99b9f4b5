"""``duv can check``: who is on the bus and how healthy, by the DBC and the receivers' own rules.

Like ``candump`` plus protocol/duv.dbc plus the health rules of :mod:`protocol.can.health`: every frame heard
in a window of N seconds is fed to a :class:`~protocol.can.health.CanReceiver` for every DBC frame (the same
counter, CRC, SEQ freshness and timeout checks the firmware and the safety node apply), attributed to its
sending node by the DBC's ``BO_`` senders, and summed per node. The input is a live bus (listen-only where
the adapter can be told so; this module never transmits) or a candump log (``--log``, e.g. a run's can.log).

Time is the frames' own timestamps: the window starts at the first frame heard and ends N seconds of frame
time later, so a log and a live bus give the same table and a test needs no sleeps. The wall clock (an
injected callable) only bounds how long a silent live bus is waited on.

The rule (a needed node is healthy when all hold; otherwise exit 1 naming it):

- **present**: at least one of its frames was accepted in the window;
- **fresh**: none of its judged frames went stale, i.e. never more than ``TIMEOUT_PERIODS`` (3) DBC cycle
  times without an accepted frame (the CanReceiver's timeout: what the firmware would have flagged);
- **rate**: each judged frame arrived at no less than :data:`MIN_RATE_SHARE` (50 %) of its DBC rate, with one
  frame of slack for the window's edges;
- **rejects**: its dropped frames (bad length, CRC, range, repeated, replayed) are at most
  :data:`MAX_REJECT_SHARE` (1 %) of the frames it sent (every reject is listed either way).

Judged frames are the node's cyclic frames whose DBC cycle time is a period (:data:`NOT_RATED` lists those
whose is not: the lockstep clock's frames, paced by the plant; FW_HEARTBEAT, whose cycle time is its fastest;
the GPS frames, sent only at the surface) and which the firmware subscribes to or the node was heard
sending: a cyclic frame no one sends and no one reads (the DIAG_* frames today) is not held against its node.
The rate is against the DBC cycle time (``1 / GenMsgCycleTime``), not the budget's worst case, which adds the
event rate. Error frames (python-can ``is_error_frame``) fail the check whatever the nodes do: on a bench
they mean wiring, termination or a bit-rate mismatch. Bus load over the DBC budget's limit is a warning.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, Final, TextIO

from protocol.can import BY_ID, CODECS, N_STATUS, CanReceiver, Status, parse_candump_line
from protocol.can.budget import MAX_LOAD_500K, frame_loads, frame_rate_hz, total_bps, worst_case_bits
from protocol.can.health import TIMEOUT_PERIODS
from userinput.errors import ConfigError

#: A rated frame below this share of its DBC rate is too slow.
MIN_RATE_SHARE: Final = 0.5
#: A node whose rejected frames exceed this share of its frames is unhealthy.
MAX_REJECT_SHARE: Final = 0.01
#: Cyclic frames whose DBC cycle time is no period to hold a sender to, and why.
NOT_RATED: Final[dict[str, str]] = {
    "SYNC": "lockstep clock: paced by the plant",
    "STEP_DONE": "lockstep answer: paced by SYNC",
    "FW_HEARTBEAT": "DBC cycle time is its fastest",
    # the antenna sees satellites only at the surface; the node's presence is its NODE_HB_GPS
    "GPS_POS": "only at the surface",
    "GPS_STATUS": "only at the surface",
}
#: The statuses of a dropped frame (what the rejects column counts).
_DROPPED = (
    Status.BAD_LENGTH,
    Status.BAD_CRC,
    Status.OUT_OF_RANGE,
    Status.REPEATED,
    Status.REPLAYED,
)
#: Keyword arguments that put an interface into listen-only (silent) mode in python-can 4.6, and how.
LISTEN_ONLY: Final[dict[str, tuple[dict[str, Any], str]]] = {
    "slcan": ({"listen_only": True}, "Lawicel 'L' (listen-only open)"),
    "vector": ({"listen_only": True}, "XL_OUTPUT_MODE_SILENT"),
    "kvaser": ({"driver_mode": False}, "canDRIVER_SILENT"),
    "cantact": ({"monitor": True}, "monitor mode"),
    "seeedstudio": ({"operation_mode": "silent"}, "silent mode"),
}
#: Interfaces where listen-only is set outside python-can, and how.
LISTEN_ONLY_ELSEWHERE: Final[dict[str, str]] = {
    "socketcan": "not settable from python-can: 'ip link set IFACE type can bitrate N listen-only on'",
    "virtual": "in-process bus: nothing to set (this tool never sends)",
    "lockstep": "in-process bus: nothing to set (this tool never sends)",
}


def firmware_frames() -> tuple[str, ...]:
    """The frames the flight software subscribes to (firmware_py/can_node.py)."""
    # read from the firmware itself, so the check and what the vehicle listens to never drift apart
    from firmware_py.can_node import _RX_FRAMES

    return tuple(_RX_FRAMES)


def needed_nodes() -> tuple[str, ...]:
    """The senders of every frame the flight software subscribes to (what a mission needs on the bus)."""
    nodes: list[str] = []
    for name in firmware_frames():
        for node in CODECS[name].senders:
            if node not in nodes:
                nodes.append(node)
    return tuple(nodes)


def all_nodes() -> tuple[str, ...]:
    """Every node the DBC names as a sender, in DBC frame-id order."""
    nodes: list[str] = []
    for codec in sorted(CODECS.values(), key=lambda c: c.frame_id):
        for node in codec.senders:
            if node not in nodes:
                nodes.append(node)
    return tuple(nodes)


def parse_need(text: str, source: str = "--need") -> tuple[str, ...]:
    """``NODE[,NODE...]`` checked against the DBC's nodes (ConfigError otherwise)."""
    known = all_nodes()
    names = tuple(n.strip().upper() for n in text.split(",") if n.strip())
    if not names:
        raise ConfigError(source, text, f"must name nodes of protocol/duv.dbc: {', '.join(known)}")
    for n in names:
        if n not in known:
            raise ConfigError(source, n, f"must be a node of protocol/duv.dbc: {', '.join(known)}")
    return names


@dataclass
class FrameRow:
    """One DBC frame's line of the table."""

    name: str
    frame_id: int
    node: str
    dbc_hz: float
    rated: bool
    heard: int = 0
    accepted: int = 0
    lost: int = 0
    stale: int = 0
    rejects: dict[str, int] = field(default_factory=dict)
    rate_hz: float = 0.0
    note: str = ""

    @property
    def rejected(self) -> int:
        return sum(self.rejects.values())

    def rate_ok(self, window_s: float) -> bool:
        """At least MIN_RATE_SHARE of the DBC rate, one frame of slack for the window's edges."""
        return not self.rated or self.accepted + 1 >= MIN_RATE_SHARE * self.dbc_hz * window_s


@dataclass
class NodeRow:
    """One node's verdict."""

    name: str
    needed: bool
    frames: list[FrameRow]
    problems: list[str] = field(default_factory=list)

    @property
    def seen(self) -> bool:
        return any(f.accepted for f in self.frames)

    @property
    def healthy(self) -> bool:
        return not self.problems


@dataclass
class CheckResult:
    """What one listening window found."""

    source: str
    window_s: float
    bitrate_bps: int | None
    bitrate_from: str
    listen_only: str
    frames: list[FrameRow]
    nodes: list[NodeRow]
    heard: int = 0
    error_frames: int = 0
    unknown_ids: dict[int, int] = field(default_factory=dict)
    load_bits: int = 0

    @property
    def load_share(self) -> float:
        """Measured worst-case (stuffed) bits per second over the bit rate (500 kbit/s when unknown)."""
        rate = self.bitrate_bps or 500_000
        return self.load_bits / self.window_s / rate if self.window_s > 0 else 0.0

    @property
    def failed(self) -> list[NodeRow]:
        return [n for n in self.nodes if n.needed and not n.healthy]

    @property
    def exit_code(self) -> int:
        return 1 if self.failed or self.error_frames else 0


Frame = tuple[float, int, bytes, bool]
"""(timestamp [s], arbitration id, data, is_error_frame)."""


def analyse(
    frames: Iterable[Frame],
    window_s: float,
    need: Iterable[str],
    *,
    source: str = "",
    bitrate_bps: int | None = None,
    bitrate_from: str = "unknown",
    listen_only: str = "",
) -> CheckResult:
    """Feed the frames of one window (from its first frame for ``window_s`` of frame time) to a CanReceiver of
    every DBC frame and judge each node by the module's rule."""
    rx = CanReceiver()
    need_set = set(need)
    subscribed = set(firmware_frames())
    rows: dict[str, FrameRow] = {}
    for codec in sorted(CODECS.values(), key=lambda c: c.frame_id):
        rated = codec.cycle_time_s is not None and codec.name not in NOT_RATED
        rows[codec.name] = FrameRow(
            codec.name,
            codec.frame_id,
            codec.senders[0] if codec.senders else "?",
            # a cyclic frame is held to its period; an event frame shows its declared worst case
            1.0 / codec.cycle_time_s if codec.cycle_time_s is not None else frame_rate_hz(codec),
            rated,
            note=NOT_RATED.get(codec.name, "" if codec.cycle_time_s is not None else "event frame"),
        )
    result = CheckResult(source, window_s, bitrate_bps, bitrate_from, listen_only, list(rows.values()), [])
    t0: float | None = None
    for t_s, frame_id, data, is_error in frames:
        if t0 is None:
            t0 = t_s
        t = t_s - t0
        if t >= window_s:
            break
        if t < 0.0:  # a timestamp going backwards: keep the order, clamp the time
            t = 0.0
        result.heard += 1
        if is_error:
            result.error_frames += 1
            continue
        result.load_bits += worst_case_bits(min(len(data), 8))
        heard_codec = BY_ID.get(frame_id)
        if heard_codec is None:
            result.unknown_ids[frame_id] = result.unknown_ids.get(frame_id, 0) + 1
            continue
        rx.poll(t)
        rows[heard_codec.name].heard += 1
        rx.feed(frame_id, data, t)
    rx.poll(window_s)
    for name, row in rows.items():
        counts = rx.health[name].counts
        row.accepted = counts[Status.OK]
        row.lost = counts[Status.MISSING]
        row.stale = counts[Status.STALE] if row.rated else 0
        row.rejects = {Status(s).name: counts[s] for s in _DROPPED if counts[s]}
        row.rate_hz = row.accepted / window_s if window_s > 0 else 0.0
        assert len(counts) == N_STATUS
    for node in all_nodes():
        own = [r for r in rows.values() if r.node == node]
        nr = NodeRow(node, node in need_set, own)
        if not nr.seen:
            nr.problems.append(f"no frame in {window_s:g} s")
        else:
            for r in own:
                # judged: what the vehicle listens to, and any cyclic frame the node has started sending
                if not r.rated or not (r.heard or r.name in subscribed):
                    continue
                if r.stale:
                    nr.problems.append(f"{r.name} stale (> {TIMEOUT_PERIODS:g} cycles silent)")
                elif not r.rate_ok(window_s):
                    nr.problems.append(
                        f"{r.name} {r.rate_hz:.2f} Hz < {100 * MIN_RATE_SHARE:.0f} % of {r.dbc_hz:g} Hz"
                    )
            sent = sum(r.heard for r in own)
            bad = sum(r.rejected for r in own)
            if bad > MAX_REJECT_SHARE * sent:
                nr.problems.append(f"{bad} of {sent} frames rejected")
        result.nodes.append(nr)
    return result


def frames_from_bus(
    bus: Any, seconds: float, clock: Callable[[], float] = time.monotonic, grace_s: float = 1.0
) -> Iterator[Frame]:
    """Frames from a python-can bus (receive only) until one is stamped ``seconds`` after the first, or the
    clock says the bus stayed silent past ``seconds + grace_s``."""
    deadline = clock() + seconds + grace_s
    t_first: float | None = None
    while True:
        left = deadline - clock()
        if left <= 0.0:
            return
        msg = bus.recv(min(left, 0.1))
        if msg is None:
            continue
        if t_first is None:
            t_first = msg.timestamp
        yield (msg.timestamp, msg.arbitration_id, bytes(msg.data), bool(msg.is_error_frame))
        if msg.timestamp - t_first >= seconds:
            return


def frames_from_log(lines: Iterable[str], source: str) -> Iterator[Frame]:
    """Frames of a candump log (``candump -L`` or screen format); lines that are no data frame are skipped
    (an error frame, ``candump -e``, has the CAN_ERR_FLAG id 0x20000000 set and counts as one)."""
    for line in lines:
        parsed = parse_candump_line(line)
        if parsed is None:
            continue
        t_s, _channel, frame_id, data = parsed
        if frame_id & 0x20000000:
            yield (t_s, frame_id, data, True)
        else:
            yield (t_s, frame_id, data, False)


def listen_only_kwargs(interface: str) -> tuple[dict[str, Any], str]:
    """The keyword arguments that open ``interface`` listen-only, and what to report about it."""
    if interface in LISTEN_ONLY:
        kwargs, how = LISTEN_ONLY[interface]
        return dict(kwargs), f"on ({how})"
    if interface == "pcan":
        return {}, "on (pcan BusState.PASSIVE, set after opening)"
    if interface in LISTEN_ONLY_ELSEWHERE:
        return {}, LISTEN_ONLY_ELSEWHERE[interface]
    return {}, f"not supported by python-can's {interface} driver: receive only (this tool never sends)"


def format_result(result: CheckResult, out: TextIO) -> None:
    """The table: one line per DBC frame heard or needed, the node verdicts, the bus line."""
    w = out.write
    rate = f"{result.bitrate_bps} bit/s ({result.bitrate_from})" if result.bitrate_bps else "unknown"
    w(f"duv can check: {result.source}, {result.window_s:g} s, {result.heard} frames, bitrate {rate}\n")
    if result.listen_only:
        w(f"listen-only: {result.listen_only}\n")
    w(
        f"{'node':<12} {'frame':<22} {'id':>3} {'dbc_hz':>7} {'seen_hz':>8} {'rate':>5} {'ok':>6} "
        f"{'lost':>4} {'stale':>5}  rejects / note\n"
    )
    needed = {n.name for n in result.nodes if n.needed}
    subscribed = set(firmware_frames())
    for r in result.frames:
        if not r.heard and not (r.node in needed and r.name in subscribed):
            continue
        share = f"{100 * r.rate_hz / r.dbc_hz:.0f}%" if r.dbc_hz > 0 else "-"
        tail = " ".join(f"{k}={v}" for k, v in r.rejects.items())
        if r.note:
            tail = f"{tail} ({r.note})" if tail else f"({r.note})"
        dbc = f"{r.dbc_hz:.2f}" if r.dbc_hz else "-"
        w(
            f"{r.node:<12} {r.name:<22} {r.frame_id:03X} {dbc:>7} {r.rate_hz:>8.2f} {share:>5} "
            f"{r.accepted:>6} {r.lost:>4} {r.stale:>5}  {tail}\n"
        )
    w("nodes:\n")
    for n in result.nodes:
        if not n.needed and not n.seen:
            continue
        verdict = "ok" if n.healthy else ("MISSING" if not n.seen else "UNHEALTHY")
        role = "needed" if n.needed else "seen"
        w(f"  {n.name:<12} {role:<6} {verdict:<9} {'; '.join(n.problems)}\n")
    budget = total_bps(frame_loads()) / (result.bitrate_bps or 500_000)
    warn = " WARN over the budget's limit" if result.load_share > MAX_LOAD_500K else ""
    unknown = ", ".join(f"{i:03X}x{n}" for i, n in sorted(result.unknown_ids.items())) or "none"
    w(
        f"bus: load {100 * result.load_share:.1f} % (DBC budget {100 * budget:.1f} %, limit "
        f"{100 * MAX_LOAD_500K:.0f} %){warn}; error frames {result.error_frames}; unknown ids {unknown}\n"
    )
    if result.exit_code:
        why = [f"{n.name} {'missing' if not n.seen else 'unhealthy'}" for n in result.failed]
        if result.error_frames:
            why.append(f"{result.error_frames} error frames")
        w(f"FAIL: {', '.join(why)}\n")
    else:
        w(f"ok: every needed node present and healthy ({', '.join(sorted(needed))})\n")


def finite_seconds(value: float, source: str = "--seconds") -> float:
    """A listening window in (0, 3600] s."""
    if not (math.isfinite(value) and 0.0 < value <= 3600.0):
        raise ConfigError(source, str(value), "must be in (0, 3600] s")
    return value

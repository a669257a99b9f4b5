"""The ``surface`` link's telemetry snapshot ends: one per period while a backlog drains, not a stream.

Before: ``SurfaceLink`` kept a snapshot going until no telemetry was waiting, and a vehicle refills its
telemetry (the newest of each message id) faster than 300 B/s drains it, so a snapshot seldom ended: in
tests/test_gcs_acks_surface.py's surfacing telemetry took 73 % of the bytes sent while the CTD backlog
drained, and a 41.5 kB backlog took ~8 minutes instead of ~2.5. Now a snapshot sends the ids waiting when it
began, each once (its newest version), and the next begins a period after it began.

GIVEN a surface link at 300 B/s with a science backlog queued while submerged and telemetry refilled every
0.1 s of simulated time, WHEN the hull surfaces, THEN (a) each snapshot sends each telemetry id at most once
and telemetry's share of the bytes sent while the backlog drains stays within what one snapshot per period
allows (computed from the frames), (b) the backlog drains within the time that leaves, and (c) with no
backlog telemetry passes as it did: every datagram when the link has room, else the newest of each id,
using the whole budget. Control frames still go first, and the counters account for every byte.
The bounds come from the frames and the link's parameters, not from a measured figure.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tools.gcs.linkmodel import (
    CONTROL_MSG_IDS,
    MAX_FRAME_BYTES,
    TELEMETRY_MSG_IDS,
    SurfaceLink,
    SurfaceLinkConfig,
    frame_msg_id,
    frame_payload,
    surface_link_pair,
)

DT_S = 0.1
RATE_B_S = 300.0
PERIOD_S = SurfaceLinkConfig().telemetry_period_s
_MOD = pm.mavlink_module()


@dataclass
class _Sink:
    """The far end: every datagram that crossed, with the simulated time it crossed at."""

    clock: list[float]
    got: list[tuple[float, bytes]] = field(default_factory=list)

    def send(self, data: bytes) -> None:
        self.got.append((self.clock[0], bytes(data)))

    def recv(self) -> bytes | None:
        return None


def _telemetry(mav: Any, k: int) -> list[bytes]:
    """One refill of the vehicle's state streams at step ``k`` (contents change: each a newer version)."""
    m = mav  # our dialect's MAVLink object
    ms = k * 100
    msgs = [
        m.heartbeat_encode(12, 0, 0, 1, 4),
        m.attitude_encode(ms, 0.01 * k, 0.0, 1.0, 0.0, 0.0, 0.0),
        m.global_position_int_encode(ms, 182500000, 1095000000, -k, k, 0, 0, 0, 0),
        m.scaled_pressure_encode(ms, 1013.0 + k, 0.0, 1500, 0),
        m.sys_status_encode(0, 0, 0, 500, 12000, -1, 90, 0, 0, 0, 0, 0, 0),
        m.mission_current_encode(k % 7),
    ]
    return [bytes(x.pack(m)) for x in msgs]


def _ctd(mav: Any, seq: int) -> bytes:
    """A DUV_CTD_SAMPLE frame (science) carrying ``seq``."""
    msg = mav.duv_ctd_sample_encode(0, seq, 4.5, 15.0, 10.0, 9.9, 0, 0, 0)
    return bytes(msg.pack(mav))


def _runs(got: list[tuple[float, bytes]]) -> list[list[tuple[float, int, int]]]:
    """The telemetry sent, as runs of consecutive telemetry frames (control frames pass over a run; a
    science or bulk frame ends it): (time, message id, bytes) each. While a backlog drains, a run is one
    snapshot (science goes between two: a snapshot is ~0.4 kB of a period's 3 kB)."""
    runs: list[list[tuple[float, int, int]]] = []
    cur: list[tuple[float, int, int]] = []
    for t, data in got:
        mid = frame_msg_id(data)
        if mid in TELEMETRY_MSG_IDS:
            cur.append((t, mid, len(data)))
        elif mid not in CONTROL_MSG_IDS:
            if cur:
                runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)
    return runs


@dataclass
class _Drain:
    """What crossed from the surfacing until the backlog's last CTD sample went (and nothing after it)."""

    t_up: float
    got: list[tuple[float, bytes]]  # everything that crossed from the surfacing on
    snapshot_bytes: int  # the most one snapshot can carry: every telemetry id, its largest frame
    link: SurfaceLink
    backlog_bytes: int  # science queued at the surfacing
    sent: list[tuple[float, bytes]] = field(init=False)

    def __post_init__(self) -> None:
        ctd = [i for i, (_, d) in enumerate(self.got) if frame_msg_id(d) == pm.MSG_ID_DUV_CTD_SAMPLE]
        self.sent = self.got[: ctd[-1] + 1] if self.drained else self.got

    @property
    def drained(self) -> bool:
        return self.link.pending_of(pm.MSG_ID_DUV_CTD_SAMPLE) == 0

    @property
    def duration_s(self) -> float:
        return self.sent[-1][0] - self.t_up

    @property
    def telemetry_bytes(self) -> int:
        return sum(len(d) for _, d in self.sent if frame_msg_id(d) in TELEMETRY_MSG_IDS)

    @property
    def sent_bytes(self) -> int:
        return sum(len(d) for _, d in self.sent)

    @property
    def other_bytes(self) -> int:
        """What is not telemetry: the backlog, and what joined it while it drained (samples, events)."""
        return self.sent_bytes - self.telemetry_bytes

    def max_snapshots(self) -> int:
        """Snapshots begin at least a period apart, the first at the surfacing."""
        return int(self.duration_s // PERIOD_S) + 1

    def drain_bound_s(self) -> float:
        """The link is busy all the drain (sent >= rate x D - one frame - one step's budget) and carries the
        rest (N) plus at most one snapshot per period begun: rate x D <= N + (D / P + 1) S + F + rate x DT."""
        s, n = self.snapshot_bytes, self.other_bytes
        return (n + s + MAX_FRAME_BYTES + RATE_B_S * DT_S) / (RATE_B_S - s / PERIOD_S)


def _synthetic_drain(n_ctd: int, window_s: float = 600.0) -> _Drain:
    """``n_ctd`` CTD samples and the state streams queued while submerged, then the surfacing; telemetry
    refilled every DT_S all along. Runs until the science backlog is out (or ``window_s``)."""
    clock = [0.0]
    up = [False]
    sink = _Sink(clock)
    link = SurfaceLink(sink, lambda: up[0], lambda: clock[0], SurfaceLinkConfig(bytes_per_s=RATE_B_S))
    mav = pm.new_mavlink(1, 1)
    sizes: dict[int, int] = {}
    k = 0

    def refill() -> None:
        for data in _telemetry(mav, k):
            mid = frame_msg_id(data)
            sizes[mid] = max(sizes.get(mid, 0), len(data))
            link.send(data)

    backlog = 0
    for seq in range(1, n_ctd + 1):  # the dive: a sample every 2 s, the state every 0.1 s
        for _ in range(20):
            k += 1
            clock[0] = round(k * DT_S, 9)
            refill()
        frame = _ctd(mav, seq)
        backlog += len(frame)
        link.send(frame)
    assert not sink.got and link.pending_of(pm.MSG_ID_DUV_CTD_SAMPLE) == n_ctd
    up[0] = True
    t_up = clock[0]
    while clock[0] < t_up + window_s - 1e-9 and link.pending_of(pm.MSG_ID_DUV_CTD_SAMPLE) > 0:
        k += 1
        clock[0] = round(k * DT_S, 9)
        refill()
        link.pump()
    d = _Drain(t_up, sink.got, sum(sizes.values()), link, backlog)
    assert d.other_bytes == backlog or not d.drained  # nothing but the backlog besides telemetry
    return d


def _honest(link: SurfaceLink) -> None:
    c = link.counters
    assert c.queued_bytes == c.sent_bytes + c.superseded_bytes + c.dropped_bytes + link.pending_bytes
    assert c.queued == c.sent + c.superseded + c.dropped + link.pending


def _assert_one_snapshot_per_period(d: _Drain) -> None:
    runs = _runs(d.sent)
    assert runs, "no telemetry while the backlog drained: the operator saw nothing"
    for run in runs:
        ids = [mid for _, mid, _ in run]
        assert len(ids) == len(set(ids)), f"a snapshot sent an id twice: {ids}"
    # snapshots begin a period apart (the first frame of one may wait up to a frame's worth of budget)
    starts = [run[0][0] for run in runs]
    assert all(b - a >= PERIOD_S - MAX_FRAME_BYTES / RATE_B_S for a, b in itertools.pairwise(starts))
    assert len(runs) <= d.max_snapshots()
    tel = sum(n for run in runs for _, _, n in run)
    assert tel == d.telemetry_bytes
    assert tel <= d.max_snapshots() * d.snapshot_bytes
    # the share: near snapshot bytes / (period x rate); exact bound from the frames and the drain's length
    sent = d.sent_bytes
    assert sent >= RATE_B_S * d.duration_s - MAX_FRAME_BYTES - RATE_B_S * DT_S  # the budget was used
    share = tel / sent
    bound = (
        d.max_snapshots() * d.snapshot_bytes / (RATE_B_S * d.duration_s - MAX_FRAME_BYTES - RATE_B_S * DT_S)
    )
    assert share <= bound, f"telemetry {share:.0%} of the drain's bytes, bound {bound:.0%}"


def test_each_snapshot_sends_each_id_once_and_telemetry_takes_one_snapshot_per_period() -> None:
    d = _synthetic_drain(900)  # a 30-minute dive's CTD at 0.5 Hz: ~40 kB
    assert d.backlog_bytes > 10 * PERIOD_S * RATE_B_S  # a drain of many periods, or it shows nothing
    _assert_one_snapshot_per_period(d)
    assert d.link.counters.dropped == 0
    _honest(d.link)


def test_the_backlog_drains_within_the_bound_one_snapshot_per_period_leaves() -> None:
    d = _synthetic_drain(900)
    assert d.drained, f"{d.link.pending_of(pm.MSG_ID_DUV_CTD_SAMPLE)} samples still queued after 600 s"
    assert d.duration_s >= d.other_bytes / RATE_B_S  # no faster than the bandwidth
    assert d.duration_s <= d.drain_bound_s(), (d.duration_s, d.drain_bound_s())
    # the science came out whole and in order
    seqs = [
        int.from_bytes(frame_payload(data)[4:8], "little")  # after time_boot_ms
        for _, data in d.sent
        if frame_msg_id(data) == pm.MSG_ID_DUV_CTD_SAMPLE
    ]
    assert seqs == list(range(1, 901))
    _honest(d.link)


def test_a_control_frame_goes_ahead_of_the_snapshot_under_way() -> None:
    clock = [0.0]
    up = [False]
    sink = _Sink(clock)
    link = SurfaceLink(sink, lambda: up[0], lambda: clock[0], SurfaceLinkConfig(bytes_per_s=RATE_B_S))
    mav = pm.new_mavlink(1, 1)
    for seq in range(1, 101):
        link.send(_ctd(mav, seq))
    tel = _telemetry(mav, 1)
    for data in tel:
        link.send(data)
    up[0] = True
    clock[0] = 0.5  # 150 B of budget: the snapshot begins, a frame or so goes
    link.pump()
    assert sink.got and frame_msg_id(sink.got[0][1]) in TELEMETRY_MSG_IDS
    ack = bytes(mav.command_ack_encode(176, 0, 0, 0, 255, 190).pack(mav))
    link.send(ack)
    clock[0] = 3.0
    link.pump()
    kinds = [frame_msg_id(d) for _, d in sink.got]
    i = kinds.index(frame_msg_id(ack))
    tel_ids = [frame_msg_id(d) for d in tel]
    assert 0 < i < len(tel_ids), kinds  # the snapshot had begun, and the ack went ahead of its rest
    assert kinds[:i] + kinds[i + 1 : len(tel_ids) + 1] == tel_ids, (
        kinds
    )  # then the snapshot went on, each once
    assert kinds[len(tel_ids) + 1] == pm.MSG_ID_DUV_CTD_SAMPLE  # and ended: the backlog again
    _honest(link)


# ------------------------------------------------------------------------------------ (c) no backlog
def test_with_no_backlog_every_telemetry_datagram_crosses_when_the_link_has_room() -> None:
    clock = [0.0]
    sink = _Sink(clock)
    link = SurfaceLink(sink, lambda: True, lambda: clock[0], SurfaceLinkConfig(bytes_per_s=RATE_B_S))
    mav = pm.new_mavlink(1, 1)
    offered: list[bytes] = []
    for k in range(1, 601):  # 60 s: one refill of the state every 1 s, ~250 B/s, under the 300 B/s
        clock[0] = k * DT_S
        if k % 10 == 0:
            for data in _telemetry(mav, k):
                offered.append(data)
                link.send(data)
        link.pump()
    assert sum(len(d) for d in offered) / 60.0 < RATE_B_S  # the set-up: the link has room
    clock[0] += 2.0
    link.pump()
    assert [d for _, d in sink.got] == offered  # every datagram, in the order sent, none superseded
    assert link.counters.superseded == 0 and link.pending == 0
    _honest(link)


def test_with_no_backlog_telemetry_streams_the_newest_of_each_id_using_the_whole_budget() -> None:
    clock = [0.0]
    sink = _Sink(clock)
    link = SurfaceLink(sink, lambda: True, lambda: clock[0], SurfaceLinkConfig(bytes_per_s=RATE_B_S))
    mav = pm.new_mavlink(1, 1)
    newest: dict[int, bytes] = {}
    stale = 0
    for k in range(1, 601):  # 60 s, the state refilled every 0.1 s: far more than 300 B/s
        clock[0] = k * DT_S
        for data in _telemetry(mav, k):
            newest[frame_msg_id(data)] = data
            link.send(data)
        n_before = len(sink.got)
        link.pump()
        stale += sum(1 for _, d in sink.got[n_before:] if newest[frame_msg_id(d)] != d)
    sent = sum(len(d) for _, d in sink.got)
    assert sent >= RATE_B_S * 60.0 - MAX_FRAME_BYTES - RATE_B_S * DT_S  # a stream, not a snapshot per period
    # (which ids: the oldest-refreshed first, so with every id refilled each 0.1 s the first few take it all,
    # as they always did; a vehicle's streams run at their own rates)
    assert stale == 0  # each the newest of its id when it went
    _honest(link)


# ------------------------------------------------------------------------------------ a real vehicle
def test_a_real_vehicles_dive_backlog_drains_with_one_snapshot_per_period() -> None:
    """The paper mission's flight software (tests/test_gcs_acks_surface.py's set-up): a 30-minute dive's CTD
    samples queued, then the surfacing; every stream at its own rate, ticked every 0.1 s."""
    fw = paper_flight_software()
    clock = [0.0]
    depth = [0.3]
    veh, gnd = memory_link_pair(1 << 16)
    down, _ = surface_link_pair(veh, gnd, lambda: depth[0] < 1.0, lambda: clock[0], SurfaceLinkConfig())
    endpoint = MavlinkEndpoint(fw, down)
    got: list[tuple[float, bytes]] = []
    sizes: dict[int, int] = {}
    ctd = pm.MSG_ID_DUV_CTD_SAMPLE
    k = 0

    def step() -> None:
        nonlocal k
        k += 1
        clock[0] = round(k * DT_S, 9)
        feed_sensors(fw, clock[0], depth[0])
        si = fw.inputs
        if k % 20 == 0:  # the CTD at 0.5 Hz
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = (
                4.5,
                15.0,
                si.pressure_dbar,
                clock[0],
            )
        fw.tick(clock[0])
        endpoint.service(clock[0])
        down.pump()
        while (data := gnd.recv()) is not None:
            got.append((clock[0], data))

    while clock[0] < 2.0 - 1e-9:
        step()
    fw.command_arm(clock[0], force=True)
    fw.command_start_mission(clock[0])
    while clock[0] < 10.0 - 1e-9:
        step()
    depth[0] = 100.0
    while clock[0] < 1810.0 - 1e-9:
        step()
    fw.command_set_mode(clock[0], DuvMode.ARGO_ASCENT)
    # what was queued: every telemetry frame the vehicle offered, its largest size per id
    n_before = len(got)
    backlog = down.pending_bytes - sum(len(v) for v in down._telemetry.values())  # science (+ control)
    assert down.pending_of(ctd) >= 899 and backlog > 40_000
    depth[0] = 0.3
    t_up = clock[0]
    while down.pending_of(ctd) > 0 and clock[0] < t_up + 1200.0:
        step()
    sent = got[n_before:]
    for _, data in got:
        mid = frame_msg_id(data)
        if mid in TELEMETRY_MSG_IDS:
            sizes[mid] = max(sizes.get(mid, 0), len(data))
    snapshot = sum(sizes.values())
    assert snapshot < RATE_B_S * PERIOD_S / 2  # the set-up: a snapshot fits in a period with room to spare
    d = _Drain(t_up, sent, snapshot, down, backlog)
    assert d.other_bytes >= backlog
    _assert_one_snapshot_per_period(d)
    assert d.drained, "the dive's backlog did not drain in 20 minutes"
    assert d.duration_s <= d.drain_bound_s(), (d.duration_s, d.drain_bound_s())
    assert down.counters.dropped == 0
    _honest(down)


# ------------------------------------------------------------------------------------ property
_EVENT = st.one_of(
    st.tuples(st.just("tel"), st.integers(0, 5)),
    st.just(("ctd",)),
    st.just(("ack",)),
    st.tuples(st.just("wait"), st.floats(0.1, 15.0)),
    st.tuples(st.just("up"), st.booleans()),
)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(_EVENT, max_size=120))
def test_any_mix_keeps_control_first_science_in_order_and_the_counters_whole(events: list[Any]) -> None:
    clock = [0.0]
    up = [False]
    sink = _Sink(clock)
    link = SurfaceLink(sink, lambda: up[0], lambda: clock[0], SurfaceLinkConfig(bytes_per_s=RATE_B_S))
    mav = pm.new_mavlink(1, 1)
    k = 0
    seq = 0
    acks: list[bytes] = []
    science: list[bytes] = []
    for ev in events:
        if ev[0] == "tel":
            k += 1
            link.send(_telemetry(mav, k)[ev[1]])
        elif ev[0] == "ctd":
            seq += 1
            science.append(_ctd(mav, seq))
            link.send(science[-1])
        elif ev[0] == "ack":
            acks.append(bytes(mav.command_ack_encode(176, len(acks) % 5, 0, 0, 255, 190).pack(mav)))
            link.send(acks[-1])
        elif ev[0] == "wait":
            clock[0] = round(clock[0] + ev[1], 6)
            link.pump()
        else:
            up[0] = ev[1]
            link.pump()
        _honest(link)
    up[0] = True
    for _ in range(2000):
        if not link.pending:
            break
        clock[0] = round(clock[0] + 1.0, 6)
        link.pump()
    assert link.pending == 0
    out = [d for _, d in sink.got]
    assert [d for d in out if d in acks] == acks and [d for d in out if d in science] == science
    assert link.counters.dropped == 0
    _honest(link)

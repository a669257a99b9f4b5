"""The ``surface`` link model: nothing crosses while submerged, the queue drains at the surface within the
bandwidth, the science-log download completes at the surface, and it is deterministic.

GIVEN the vehicle's MAVLink endpoint and a ground station on a surface link (up only when the test says the
hull is at the surface, 300 B/s), all in simulated time, WHEN the vehicle is submerged and then surfaces,
THEN the bytes that cross obey the model and nothing is lost without being counted.
"""

from __future__ import annotations

import pytest

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tests.helpers.onboard_log import onboard_log_bytes
from tools.gcs import GroundStation, LogDownloader
from tools.gcs.linkmodel import SurfaceLink, SurfaceLinkConfig, surface_link_pair
from userinput.errors import ConfigError

DT_S = 0.1
STATUSTEXT = int(pm.mavlink_module().MAVLINK_MSG_ID_STATUSTEXT)
RATE_B_S = 300.0


class SurfaceRig:
    """Endpoint <-> ground station over a surface link; ``up`` is the test's at-surface switch."""

    def __init__(self, cfg: SurfaceLinkConfig | None = None, log: bytes | None = None) -> None:
        self.fw = paper_flight_software()
        self.t = 0.0
        self.up = False
        veh, gnd = memory_link_pair(1 << 16)
        self.veh_mem, self.gnd_mem = veh, gnd
        self.down, self.upl = surface_link_pair(
            veh, gnd, lambda: self.up, lambda: self.t, cfg or SurfaceLinkConfig(bytes_per_s=RATE_B_S)
        )
        self.endpoint = MavlinkEndpoint(
            self.fw, self.down, log_source=(lambda: log) if log is not None else None
        )
        self.station = GroundStation(self.upl)
        self.arrivals: list[tuple[float, int]] = []  # (t, bytes) of every datagram reaching the ground

    def step(self, dl: LogDownloader | None = None) -> bool:
        self.t = round(self.t + DT_S, 9)
        feed_sensors(self.fw, self.t)
        self.fw.tick(self.t)
        self.endpoint.service(self.t)
        self.down.pump()
        while (data := self.gnd_mem.recv()) is not None:  # read the ground end directly to log arrivals
            self.arrivals.append((self.t, len(data)))
            self.station.feed(data)
        if dl is not None:
            return dl.step(self.t)
        if self.t % 1.0 < DT_S / 2:  # the ground's HEARTBEAT, once a second (feeds the link failsafe)
            self.station.send(self.station.mav.heartbeat_encode(6, 8, 0, 0, 4))
        return False

    def run(self, seconds: float, dl: LogDownloader | None = None) -> bool:
        end = self.t + seconds
        while self.t < end - 1e-9:
            if self.step(dl):
                return True
        return False


def test_nothing_crosses_while_submerged() -> None:
    rig = SurfaceRig()
    rig.run(300.0)
    assert rig.arrivals == []  # not one byte reached the ground ...
    assert rig.veh_mem.pending() == 0  # ... and none reached the vehicle either
    assert rig.station.messages == 0
    c = rig.down.counters
    assert c.sent == 0 and c.queued > 300  # it was all queued
    assert c.superseded > 1000  # 300 s of periodic telemetry: only the newest of each kind is kept
    assert rig.down.pending_bytes > 0 and c.dropped == 0
    assert rig.upl.counters.sent == 0 and rig.upl.pending == 1  # the ground's HEARTBEATs: the newest waits


def test_queue_drains_at_the_surface_within_the_bandwidth() -> None:
    rig = SurfaceRig()
    rig.run(600.0)  # submerged: events and replies queue
    backlog = rig.down.pending_bytes
    assert backlog > 300
    rig.up = True
    t_up = rig.t
    rig.run(120.0)
    assert rig.arrivals, "nothing arrived at the surface"
    # within the bandwidth: over any window the bytes never exceed rate * window + the burst allowance
    burst = rig.down.cfg.burst_bytes
    times = [t for t, _ in rig.arrivals]
    sizes = [n for _, n in rig.arrivals]
    for i in range(len(times)):
        total = 0
        for j in range(i, len(times)):
            total += sizes[j]
            window = times[j] - times[i] + DT_S
            assert total <= RATE_B_S * window + burst + 1e-6
    sent_bytes = rig.down.counters.sent_bytes
    assert sent_bytes <= RATE_B_S * (rig.t - t_up) + burst
    assert sent_bytes >= 0.9 * RATE_B_S * (rig.t - t_up) - burst  # ... and the budget is used, not wasted
    # the backlog drained: only the newest telemetry (at most one per kind) is left in the queue
    assert rig.down.pending <= 10
    assert rig.station.state.heartbeats > 0 and rig.station.state.mode >= 0
    c = rig.down.counters
    assert c.dropped == 0
    assert c.queued_bytes == c.sent_bytes + c.superseded_bytes + c.dropped_bytes + rig.down.pending_bytes


def test_full_queue_drops_bulk_and_telemetry_before_science_and_counts_it() -> None:
    cfg = SurfaceLinkConfig(bytes_per_s=RATE_B_S, queue_bytes=400)
    rig = SurfaceRig(cfg)
    rig.run(1200.0)
    c = rig.down.counters
    assert c.dropped > 0  # the small queue overflowed ...
    assert sum(c.dropped_by_msg.values()) == c.dropped  # ... and every loss is named
    assert rig.down.pending_bytes <= 400
    assert c.queued_bytes == c.sent_bytes + c.superseded_bytes + c.dropped_bytes + rig.down.pending_bytes
    # telemetry went first: no event (STATUSTEXT) was dropped while telemetry could make room
    assert "STATUSTEXT" not in c.dropped_by_msg
    assert rig.down._science and all(m == STATUSTEXT for m, _ in rig.down._science)


def test_science_overflow_drops_the_oldest_and_names_it() -> None:
    sent: list[bytes] = []

    class Sink:
        def send(self, data: bytes) -> None:
            sent.append(data)

        def recv(self) -> bytes | None:
            return None

    t = [0.0]
    up = [False]
    link = SurfaceLink(Sink(), lambda: up[0], lambda: t[0], SurfaceLinkConfig(queue_bytes=1000))
    mav = pm.new_mavlink(1, 1)
    frames = [mav.statustext_encode(6, f"event {k:03d}".encode()).pack(mav) for k in range(100)]
    for k, frame in enumerate(frames):
        t[0] = float(k)
        link.send(frame)
    c = link.counters
    per = len(frames[0])
    assert link.pending == 1000 // per and c.dropped == 100 - 1000 // per  # the bound holds ...
    assert c.dropped_by_msg == {"STATUSTEXT": c.dropped}  # ... and every loss is named
    up[0] = True
    for k in range(1, 200):
        t[0] = 100.0 + k
        link.pump()
    assert sent == frames[100 - link.counters.sent :]  # the newest survived, in order
    assert link.counters.sent == 1000 // per and link.pending == 0


def test_a_warning_goes_ahead_of_the_dives_science_backlog_an_info_does_not() -> None:
    """A fault or an unreachable waypoint behind a dive's CTD samples reached the operator a dive late."""
    sent: list[bytes] = []

    class Sink:
        def send(self, data: bytes) -> None:
            sent.append(data)

        def recv(self) -> bytes | None:
            return None

    t = [0.0]
    up = [False]
    link = SurfaceLink(Sink(), lambda: up[0], lambda: t[0], SurfaceLinkConfig(queue_bytes=1 << 20))
    mav = pm.new_mavlink(1, 1)
    backlog = [mav.statustext_encode(6, f"sample {k:04d}".encode()).pack(mav) for k in range(300)]
    info = mav.statustext_encode(6, b"leg 2 started").pack(mav)  # MAV_SEVERITY_INFO: science, FIFO
    warning = mav.statustext_encode(4, b"cannot reach WP").pack(mav)  # MAV_SEVERITY_WARNING
    critical = mav.statustext_encode(2, b"fault ACTUATOR_BUOYANCY").pack(mav)  # MAV_SEVERITY_CRITICAL
    for frame in [*backlog, info, warning, critical]:
        link.send(frame)
    up[0] = True
    for k in range(1, 400):
        t[0] = float(k)
        link.pump()
    assert sent[:2] == [warning, critical]  # first out, in their order
    assert sent.index(info) == len(sent) - 1  # behind the whole backlog, as before
    assert len(sent) == len(backlog) + 3 and link.counters.dropped == 0


def test_science_log_download_completes_at_the_surface() -> None:
    log = onboard_log_bytes(300)  # ~15 kB: 50-60 s of a 300 B/s link
    rig = SurfaceRig(log=log)
    dl = LogDownloader(rig.station)
    assert not rig.run(120.0, dl)  # submerged: the download cannot progress
    assert dl.n_chunks == 0 or dl.missing == dl.n_chunks
    rig.up = True
    t_up = rig.t
    assert rig.run(600.0, dl), f"incomplete: {dl.missing} of {dl.n_chunks} chunks missing"
    assert bytes(dl.data) == log
    took_s = rig.t - t_up
    assert took_s >= len(log) / RATE_B_S  # no faster than the bandwidth allows
    assert rig.down.counters.sent_bytes <= RATE_B_S * took_s + rig.down.cfg.burst_bytes


def test_determinism() -> None:
    def one() -> tuple[list[tuple[float, int]], dict[str, object]]:
        rig = SurfaceRig()
        rig.run(200.0)
        rig.up = True
        rig.run(60.0)
        return rig.arrivals, rig.down.stats()

    a, b = one(), one()
    assert a == b and a[0]


def test_bad_config_is_a_config_error() -> None:
    with pytest.raises(ConfigError):
        SurfaceLinkConfig(bytes_per_s=0.0)
    with pytest.raises(ConfigError):
        SurfaceLinkConfig(burst_bytes=100)
    with pytest.raises(ConfigError):
        SurfaceLinkConfig(queue_bytes=200)

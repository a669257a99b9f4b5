"""Bounded work per request: LOG_* against a large onboard log, and a slow service call is an overrun.

The attack (issue 27, item 4): each LOG_REQUEST_LIST re-read and re-parsed the whole onboard log inside the
control loop; 64 of them against a one-day log silenced the heartbeat for seconds while the scheduler reported
0 overruns (the MAVLink service ran outside every timed section). Now the writer keeps an index
(:class:`firmware_py.core.onboard_log.LogIndex`), the log service answers from it and reads in bounded slices
per service call, LIST requests coalesce, and :meth:`firmware_py.core.scheduler.Scheduler.run_service` times
the
service in the control slot.

Work is counted (bytes handed out by the log's reader, calls of the source, messages sent per service call,
a scripted tick timer), never timed: the wall-clock figures are ``duv bench --only logreq``.
"""

from __future__ import annotations

import argparse
import io
import itertools
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import protocol.mavlink as pm
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import OnboardLog, RecordType, read_records
from firmware_py.main_loop import GroundLink, OnboardLogFile
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from tests.helpers.mavlink_bench import MISSION, feed_sensors
from tools.cli import gcs_cmd
from tools.gcs import Client, GroundStation, LossyLink

DT_S = 0.1
HOURS = 3.0  # ~690 kB: 14,000 records; the executable's one-day log is 5.5 MB (duv bench --only logreq)


def _write_flight(log: OnboardLog, hours: float, t0: float = 0.0) -> None:
    """What the housekeeping (1 Hz PROGRESS) and CTD (0.5 Hz) groups write in ``hours`` of flight."""
    log.boot(t0, 0)
    for k in range(int(hours * 3600.0)):
        t = t0 + k
        if k % 2 == 0:
            log.ctd(t, 4.2 + 1e-6 * k, 28.0 - 1e-5 * k, 0.01 * k, 0.0099 * k)
        log.progress(t, t, k // 3600, k // 600, 6, float(k % 3600), 5)
        if k % 600 == 0:
            log.event(t, int(EventId.INFLECTION), float(k), 800.0)


def _ctd_count(data: bytes) -> int:
    return sum(1 for r in read_records(data)[0] if r.type is RecordType.CTD)


class _CountingReader:
    """Wraps the log file's positional reader: bytes handed out since the last :meth:`take`."""

    def __init__(self, read_at: Callable[[int, int], bytes]) -> None:
        self.read_at_raw = read_at
        self.bytes = 0
        self.calls = 0

    def __call__(self, ofs: int, n: int) -> bytes:
        data = self.read_at_raw(ofs, n)
        self.bytes += len(data)
        self.calls += 1
        return data

    def take(self) -> int:
        n, self.bytes = self.bytes, 0
        return n


class _Vehicle:
    """The flight executable's wiring (main_loop.run): an existing onboard.log, the firmware appending to it,
    the index recovered once at start-up, the endpoint served from a LogView; an in-memory ground link."""

    def __init__(self, log_dir: Path, loss: float = 0.0, seed: int = 1) -> None:
        from firmware_py.core.onboard_log import LogView, recover_index

        first = OnboardLogFile(str(log_dir))  # a previous flight's log, closed before this boot
        _write_flight(OnboardLog(first.fh, EventRing(16)), HOURS)
        first.close()
        self.file = OnboardLogFile(str(log_dir))
        self.fw = build_flight_software(load_mission(MISSION), log_file=self.file.fh, auto_start=False)
        assert self.fw.log is not None
        self.reader = _CountingReader(self.file.read_at)
        self.fw.log.index = recover_index(self.file.read_at, self.file.file_size())  # before the loop
        veh, gnd = memory_link_pair(1 << 16)
        self.veh_link = LossyLink(veh, loss, seed=seed)
        self.gnd_link = LossyLink(gnd, loss, seed=seed + 100)
        self.endpoint = MavlinkEndpoint(
            self.fw, self.veh_link, log_source=LogView(self.fw.log, self.reader, self.file.file_size)
        )
        self.gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        self.t = 0.0

    def on_disk(self) -> bytes:
        return self.file.read()

    def list_request(self) -> bytes:
        return bytes(self.gcs.log_request_list_encode(1, 1, 0, 0xFFFF).pack(self.gcs))

    def step(self) -> None:
        self.t += DT_S
        feed_sensors(self.fw, self.t)
        self.fw.tick(self.t)
        self.endpoint.service(self.t)


def _log_replies(datagrams: list[bytes]) -> list[Any]:
    parser = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    out: list[Any] = []
    for d in datagrams:
        for m in parser.parse_buffer(d) or []:
            if m.get_type() in ("LOG_ENTRY", "DUV_LOG_SUMMARY", "LOG_DATA"):
                out.append(m)
    return out


def test_64_log_request_lists_against_a_large_log_are_served_from_the_index_in_bounded_calls(
    tmp_path: Path,
) -> None:
    """64 LISTs in one service call, then one per call for 64 calls: no call reads more than its budget
    (nothing at all for a LIST: the index answers), one answer per pending batch, and the answers are
    right."""
    from firmware_py.mavlink.log_handler import LOG_MSGS_PER_SERVICE, LOG_READ_BYTES_PER_SERVICE

    v = _Vehicle(tmp_path / "log")
    v.step()  # boot: the firmware has appended its BOOT record behind the old flight
    disk = v.on_disk()
    assert len(disk) > 600_000
    ground = v.gnd_link

    def drain() -> list[bytes]:
        got = []
        d = ground.recv()
        while d is not None:
            got.append(d)
            d = ground.recv()
        return got

    drain()
    v.reader.take()
    for _ in range(64):
        ground.send(v.list_request())
    v.step()
    replies = _log_replies(drain())
    assert v.reader.take() == 0  # the LIST was answered from the index: not one byte of the log read
    entries = [m for m in replies if m.get_type() == "LOG_ENTRY"]
    summaries = [m for m in replies if m.get_type() == "DUV_LOG_SUMMARY"]
    assert len(entries) == 1 and len(summaries) == 1  # 64 requests pending in one call: one answer
    disk = v.on_disk()
    assert entries[0].size == len(disk) and summaries[0].size == len(disk)
    assert summaries[0].crc32 == zlib.crc32(disk)
    assert summaries[0].sample_count == _ctd_count(disk) == int(HOURS * 1800)
    logs = v.endpoint.logs
    assert logs.lists_received == 64 and logs.lists_coalesced == 63 and logs.lists_answered == 1
    for _ in range(64):  # one per service call: each answered, each call bounded
        ground.send(v.list_request())
        v.step()
        got = _log_replies(drain())
        assert len(got) == 2
        assert v.reader.take() <= LOG_READ_BYTES_PER_SERVICE
    assert logs.lists_answered == 65
    assert logs.max_call_msgs <= LOG_MSGS_PER_SERVICE
    assert logs.max_call_bytes <= LOG_READ_BYTES_PER_SERVICE


def test_64_list_requests_with_a_snapshot_source_read_it_once_and_index_it_in_slices() -> None:
    """The ``Callable[[], bytes]`` source (``duv run``, the tests) used to be called, and the whole log
    CRC'd and parsed, once per LIST: 64 in one call were 64 full reads. Now once per pending batch, and the
    indexing is sliced over the following calls."""
    buf = io.BytesIO()
    _write_flight(OnboardLog(buf, EventRing(16)), HOURS)
    data = buf.getvalue()
    calls = [0]

    def source() -> bytes:
        calls[0] += 1
        return data

    fw = build_flight_software(load_mission(MISSION), auto_start=False)
    veh, gnd = memory_link_pair(1 << 16)
    ep = MavlinkEndpoint(fw, veh, log_source=source)
    gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    for _ in range(64):
        gnd.send(bytes(gcs.log_request_list_encode(1, 1, 0, 0xFFFF).pack(gcs)))
    t = DT_S
    feed_sensors(fw, t)
    fw.tick(t)
    ep.service(t)
    assert calls[0] == 1  # one snapshot for the 64 pending requests (was 64)
    from firmware_py.mavlink.log_handler import LOG_SCAN_BYTES_PER_SERVICE

    logs = ep.logs
    sizes = [logs.own_index.size]
    replies: list[Any] = []
    while not replies and t < 60.0:
        replies += [m for m in _log_replies(list(gnd.inbox)) if m.get_type() == "DUV_LOG_SUMMARY"]
        gnd.inbox.clear()
        t += DT_S
        ep.service(t)
        sizes.append(logs.own_index.size)
    assert all(b - a <= LOG_SCAN_BYTES_PER_SERVICE for a, b in itertools.pairwise(sizes))
    assert len(data) // LOG_SCAN_BYTES_PER_SERVICE <= len(sizes)  # it took slices, not one pass
    replies += [m for m in _log_replies(list(gnd.inbox)) if m.get_type() == "DUV_LOG_SUMMARY"]
    assert len(replies) == 1
    s = replies[0]
    assert (s.size, s.crc32, s.sample_count) == (len(data), zlib.crc32(data), _ctd_count(data))
    assert calls[0] == 1 and logs.max_call_bytes <= LOG_SCAN_BYTES_PER_SERVICE + 265 + 900


def _client(v: _Vehicle) -> Client:
    station = GroundStation(v.gnd_link)

    def pump() -> None:
        v.step()

    return Client(station, clock=lambda: v.t, pump=pump)


def test_log_request_data_from_the_index_downloads_byte_identical(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``duv gcs log download`` over a link losing 20 % both ways, served from the index and the file's
    slices: the file arrives byte-identical, every service call within its read budget."""
    from firmware_py.mavlink.log_handler import LOG_READ_BYTES_PER_SERVICE

    v = _Vehicle(tmp_path / "log", loss=0.2, seed=5)
    v.step()
    out = tmp_path / "science.bin"
    # the firmware keeps appending while the ground downloads: what was listed must arrive intact
    assert gcs_cmd.run_log(argparse.Namespace(file=str(out), timeout=30.0), _client(v)) == 0
    got = out.read_bytes()
    disk = v.on_disk()
    assert len(got) > 600_000 and disk[: len(got)] == got
    assert f"CRC-32 ok, {_ctd_count(got)} CTD samples" in capsys.readouterr().out
    assert v.endpoint.logs.max_call_bytes <= LOG_READ_BYTES_PER_SERVICE


def _scripted_timer() -> tuple[Callable[[], int], list[int]]:
    """A tick timer [ns] that the test advances: ``now[0] += ns`` is time spent by whatever runs."""
    now = [0]

    def read() -> int:
        return now[0]

    return read, now


def test_a_slow_service_call_is_counted_as_an_overrun(tmp_path: Path) -> None:
    """The executable's ground link: a service call that spends 150 ms (here: a log source that slow) in a
    100 ms control slot is an overrun of the control group (and a SCHED_OVERRUN event); a fast one is not."""
    timer, now = _scripted_timer()
    fw: FlightSoftware = build_flight_software(load_mission(MISSION), auto_start=False, perf_counter_ns=timer)
    data = io.BytesIO()
    _write_flight(OnboardLog(data, EventRing(16)), 0.1)

    def slow_source() -> bytes:
        now[0] += 150_000_000  # the read and parse of a long log
        return data.getvalue()

    ground = GroundLink(fw, "udp:127.0.0.1:0", log_source=slow_source)
    sender = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    import socket

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        t = 0.0
        for _ in range(30):  # 3 s of quiet ticks and services
            t += DT_S
            feed_sensors(fw, t)
            fw.tick(t)
            ground.service(t)
        assert fw.ctl_group.overruns == 0
        sock.sendto(
            bytes(sender.log_request_list_encode(1, 1, 0, 0xFFFF).pack(sender)), ground.link.local_address
        )
        for _ in range(20):  # the slow call, then 2 s more
            t += DT_S
            feed_sensors(fw, t)
            fw.tick(t)
            ground.service(t)
    finally:
        sock.close()
        ground.close()
    assert fw.ctl_group.overruns == 1
    assert fw.scheduler.service_overruns == 1 and fw.scheduler.service_max_exec_us >= 150_000.0
    assert any(eid == EventId.SCHED_OVERRUN for _, eid, _, _ in fw.events.since(0))


def test_a_service_within_what_the_tick_left_is_not_an_overrun() -> None:
    """The budget is the control period less the tick's own execution (the check above can pass only
    because 150 ms is over it): 30 ms after a 60 ms tick fits, 50 ms does not."""
    from firmware_py.core.scheduler import Scheduler

    timer, now = _scripted_timer()
    sched = Scheduler(timer)

    def tick(_t: float) -> None:
        now[0] += 60_000_000

    def service(ms: int) -> Callable[[float], None]:
        def run(_t: float) -> None:
            now[0] += ms * 1_000_000

        return run

    g = sched.add("control", 0.1, tick)
    sched.run_due(0.0)
    sched.run_service(service(30), 0.0)
    assert g.overruns == 0 and sched.service_overruns == 0
    sched.run_due(0.1)
    sched.run_service(service(50), 0.1)
    assert g.overruns == 1 and sched.service_overruns == 1 and sched.service_last_exec_us == 50_000.0


class _TearingFile(io.BytesIO):
    """A log file whose ``fail_at``-th write puts half the record on disk and then fails (power, flash)."""

    def __init__(self, fail_at: int) -> None:
        super().__init__()
        self.writes = 0
        self.fail_at = fail_at

    def write(self, b: Any) -> int:
        self.writes += 1
        if self.writes == self.fail_at:
            super().write(bytes(b)[: len(b) // 2])
            raise OSError("I/O error")
        return super().write(b)


def test_after_a_failed_write_the_service_reindexes_the_file_in_slices() -> None:
    """A torn write leaves bytes the writer's index never saw: the service notices (``broken``) and answers
    from its own sliced index of the file, which matches a full read."""
    from firmware_py.core.onboard_log import LogView
    from firmware_py.mavlink.log_handler import LOG_READ_BYTES_PER_SERVICE

    f = _TearingFile(fail_at=5000)
    log = OnboardLog(f, EventRing(16))
    _write_flight(log, 1.0)
    assert log.errors == 1 and log.index.broken

    def read_at(ofs: int, n: int) -> bytes:
        return f.getvalue()[ofs : ofs + n]

    fw = build_flight_software(load_mission(MISSION), auto_start=False)
    veh, gnd = memory_link_pair(1 << 16)
    ep = MavlinkEndpoint(fw, veh, log_source=LogView(log, read_at, lambda: len(f.getvalue())))
    gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    gnd.send(bytes(gcs.log_request_list_encode(1, 1, 0, 0xFFFF).pack(gcs)))
    summaries: list[Any] = []
    t = 0.0
    while not summaries and t < 30.0:
        t += DT_S
        ep.service(t)
        summaries = [m for m in _log_replies(list(gnd.inbox)) if m.get_type() == "DUV_LOG_SUMMARY"]
        gnd.inbox.clear()
    data = f.getvalue()
    assert summaries and summaries[0].size == len(data) and summaries[0].crc32 == zlib.crc32(data)
    assert summaries[0].sample_count == _ctd_count(data)
    assert ep.logs.max_call_bytes <= LOG_READ_BYTES_PER_SERVICE


@st.composite
def _logs(draw: st.DrawFn) -> tuple[bytes, list[int]]:
    """A log written record by record, with torn records and garbage between (the writes a crash leaves),
    and the offsets where a restart could have recovered it."""
    buf = io.BytesIO()
    log = OnboardLog(buf, EventRing(8))
    cuts = []
    for kind, x in draw(
        st.lists(st.tuples(st.integers(0, 5), st.floats(0, 1e6, allow_nan=False)), min_size=1, max_size=60)
    ):
        if kind == 0:
            log.ctd(x, 4.2, 15.0, x, x)
        elif kind == 1:
            log.progress(x, x, 1, 2, 6, x, 0)
        elif kind == 2:
            log.event(x, 3, x, x)
        elif kind == 3:  # a torn record: its first bytes only
            one = io.BytesIO()
            OnboardLog(one, EventRing(2)).ctd(x, 1.0, 2.0, 3.0, 4.0)
            buf.write(one.getvalue()[: draw(st.integers(1, 52))])
        elif kind == 4:
            buf.write(draw(st.binary(max_size=40)))
        else:
            buf.write(b"\xd5\x56" + draw(st.binary(max_size=6)))  # a false start
        cuts.append(buf.tell())
    return buf.getvalue(), cuts


@settings(max_examples=200, deadline=None)
@given(_logs(), st.integers(1, 300), st.data())
def test_the_index_counts_what_a_full_read_finds(
    case: tuple[bytes, list[int]], slice_bytes: int, d: Any
) -> None:
    """Whatever the bytes (torn records, garbage, false starts), the index built in slices of any size, or
    recovered at a restart point and then kept by the writer, has the size, CRC-32 and CTD count of a full
    :func:`read_records` of the same bytes."""
    from firmware_py.core.onboard_log import LogIndex, recover_index

    data, cuts = case

    def read_at(ofs: int, n: int) -> bytes:
        return data[ofs : ofs + n]

    idx = LogIndex()
    while idx.size < len(data):
        assert idx.extend(read_at, len(data), slice_bytes) <= slice_bytes + 265
    assert (idx.size, idx.crc32, idx.ctd_total) == (len(data), zlib.crc32(data), _ctd_count(data))
    # a restart at a cut: recover the bytes so far, then the writer appends intact records
    cut = d.draw(st.sampled_from(cuts))
    buf = io.BytesIO(data[:cut])
    buf.seek(0, io.SEEK_END)
    log = OnboardLog(buf, EventRing(8))
    log.index = recover_index(lambda o, n: buf.getvalue()[o : o + n], cut, slice_bytes)
    log.boot(1.0, 2)
    log.ctd(2.0, 4.0, 15.0, 1.0, 1.0)
    whole = buf.getvalue()
    assert (log.index.size, log.index.crc32, log.index.ctd_total) == (
        len(whole),
        zlib.crc32(whole),
        _ctd_count(whole),
    )

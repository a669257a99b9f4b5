"""The onboard log: CRC framing survives a cut at every byte; the firmware resumes its mission from it."""

from __future__ import annotations

import io
import math

import pytest

from firmware_py.core.events import EventId, EventRing
from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import OnboardLog, RecordType, last_progress, read_records
from protocol.enums import DuvMode
from tests.helpers.toy_vehicle import PAPER_MISSION, ToyVehicle, standin_flight_software


def _small_log() -> tuple[bytes, list[int]]:
    """A log of 8 records; returns the bytes and the end offset of each record."""
    buf = io.BytesIO()
    log = OnboardLog(buf, EventRing(8))
    ends = []
    log.boot(0.0, 1)
    ends.append(buf.tell())
    for k in range(3):
        log.ctd(2.0 * k, 4.5 + k, 15.0 - k, 10.0 * k, 9.9 * k)
        ends.append(buf.tell())
    log.event(3.0, EventId.MODE_CHANGED, 1.0, 2.0)
    ends.append(buf.tell())
    log.progress(4.0, 3.5, 1, 0, 6, 0.5, 5)
    ends.append(buf.tell())
    log.event(5.0, EventId.INFLECTION, 1.0, 800.0)
    ends.append(buf.tell())
    log.progress(6.0, 5.5, 1, 1, 7, 2.5, 5)
    ends.append(buf.tell())
    return buf.getvalue(), ends


def test_records_round_trip() -> None:
    data, ends = _small_log()
    recs, skipped = read_records(data)
    assert skipped == 0
    assert [r.type for r in recs] == [
        RecordType.BOOT, RecordType.CTD, RecordType.CTD, RecordType.CTD, RecordType.EVENT,
        RecordType.PROGRESS, RecordType.EVENT, RecordType.PROGRESS,
    ]  # fmt: skip
    assert recs[2].fields == (2.0, 5.5, 14.0, 10.0, 9.9)
    assert recs[4].fields == (3.0, int(EventId.MODE_CHANGED), 1.0, 2.0)
    prog = last_progress(recs)
    assert prog is not None
    assert (prog.leg_index, prog.yo_count, prog.mode, prog.mission_elapsed_s) == (1, 1, 7, 5.5)
    assert [r.offset for r in recs[1:]] == ends[:-1]


def test_cut_at_every_byte_loses_at_most_the_record_being_written() -> None:
    data, ends = _small_log()
    full, _ = read_records(data)
    for cut in range(len(data) + 1):
        recs, _ = read_records(data[:cut])
        complete = sum(1 for e in ends if e <= cut)
        assert len(recs) == complete, cut
        assert [r.fields for r in recs] == [r.fields for r in full[:complete]]


def test_records_appended_after_a_torn_one_are_found() -> None:
    data, ends = _small_log()
    for cut in range(ends[3] + 1, ends[4]):  # tear the EVENT record at every byte, then append after it
        buf = io.BytesIO()
        buf.write(data[:cut])
        log = OnboardLog(buf, EventRing(4))
        log.boot(10.0, 2)
        log.progress(11.0, 1.0, 2, 3, 6, 1.0, 1)
        recs, skipped = read_records(buf.getvalue())
        assert len(recs) == 4 + 2 and skipped == cut - ends[3]
        prog = last_progress(recs)
        assert prog is not None and prog.leg_index == 2 and prog.yo_count == 3


def test_a_flipped_bit_costs_only_its_record() -> None:
    data, ends = _small_log()
    damaged = bytearray(data)
    damaged[ends[1] + 10] ^= 0x10  # inside the second CTD record's payload
    recs, skipped = read_records(bytes(damaged))
    assert len(recs) == len(ends) - 1 and skipped > 0
    assert all(r.fields != (2.0, 5.5, 14.0, 10.0, 9.9) for r in recs)


class _BrokenFile(io.RawIOBase):
    def write(self, b: object) -> int:
        raise OSError(28, "No space left on device")


def test_write_errors_are_counted_not_raised() -> None:
    ring = EventRing(8)
    log = OnboardLog(_BrokenFile(), ring)  # type: ignore[arg-type]
    for k in range(5):
        assert log.ctd(float(k), 1.0, 2.0, 3.0, 4.0) == 0
    assert log.errors == 5 and log.records == 0
    assert [e[1] for e in ring.since(0)] == [EventId.LOG_WRITE_FAILED]


def test_fsync_policy_on_progress_records() -> None:
    syncs: list[int] = []
    log = OnboardLog(io.BytesIO(), EventRing(4), sync=lambda: syncs.append(1), fsync_interval_s=10.0)
    for k in range(60):  # 1 Hz progress for 60 s
        log.progress(float(k), float(k), 0, 0, 2, float(k), 1)
    for k in range(100):
        log.ctd(float(k), 1.0, 2.0, 3.0, 4.0)  # CTD records are flushed, never fsynced
    assert len(syncs) == 6


@pytest.mark.parametrize("cut_back", [0, 7])
def test_resume_from_the_log_after_a_power_cut(cut_back: int) -> None:
    mission = load_mission(PAPER_MISSION)
    buf = io.BytesIO()
    fw = standin_flight_software(mission, log_file=buf)
    toy = ToyVehicle(fw)
    toy.run(2600.0)
    assert fw.mode is DuvMode.GLIDE_DOWN
    before = (fw.sequencer.leg_index, fw.sequencer.yo_count, fw.sequencer.elapsed(toy.t_s))
    data = buf.getvalue()
    data = data[: len(data) - cut_back]  # power lost while writing the last record (or just after)
    recs, _ = read_records(data)
    prog = last_progress(recs)
    assert prog is not None
    assert prog.leg_index == before[0] == 1 and prog.yo_count == before[1]
    assert before[2] - 2.0 <= prog.mission_elapsed_s <= before[2]
    assert any(r.type is RecordType.CTD for r in recs)
    # restart: a new firmware, same vehicle state, resumes from the log
    fw2 = standin_flight_software(mission, log_file=io.BytesIO())
    toy.fw = fw2
    assert fw2.resume(toy.t_s, prog).name == "ACCEPTED"  # before the first tick, in BOOT
    assert fw2.mode is DuvMode.GLIDE_DOWN and fw2.sequencer.leg_index == 1
    # the mission clock kept running through the outage (anchored at the record's time)
    assert fw2.sequencer.elapsed(toy.t_s) == pytest.approx(prog.mission_elapsed_s + (toy.t_s - prog.t_s))
    assert fw2.sequencer.elapsed(toy.t_s) == pytest.approx(before[2])
    modes = toy.run(12000.0)
    names = [DuvMode(m).name for _, m in modes]
    assert names == ["GLIDE_DOWN", "GLIDE_UP", "TO_ARGO", "ARGO_ASCENT", "SURFACE", "SAFE"]
    t_up = modes[1][0]
    # the time schedule survived the restart: GLIDE_UP at mission time 5000 s
    assert fw2.sequencer.t0_s + 5000.0 <= t_up <= fw2.sequencer.t0_s + 5001.0
    assert math.isfinite(fw2.sequencer.t0_s)
    assert any(e[1] == EventId.RESUMED for e in fw2.events.since(0))
    assert fw2.resume(toy.t_s, prog).name == "DENIED"  # only from BOOT


def test_restart_at_depth_without_a_resume_point_comes_up() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION))
    toy = ToyVehicle(fw)
    toy.depth_m = 500.0
    toy.pitch = -0.7
    modes = toy.run(5000.0)
    names = [DuvMode(m).name for _, m in modes]
    assert names[:2] == ["BOOT", "ARGO_ASCENT"]
    assert names[-1] == "SAFE" and toy.depth_m < 1.0

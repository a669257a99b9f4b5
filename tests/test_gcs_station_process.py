"""The ground station in its own process records what the inline one records; a failed one is an error."""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.gcs.rrd_read import recording_content
from tools.gcs.station_process import StationPipe, StationProcessError
from tools.run_mission import STATION_PROCESS_MIN_S, run_mission, use_station_process

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
@pytest.mark.parametrize("link", ["bench", "surface"])
def test_the_station_process_records_the_inline_stations_recording(tmp_path: Path, link: str) -> None:
    mission = str(ROOT / "missions" / "hil_short_argo.toml")
    inline = run_mission(mission, tmp_path / "inline", quiet=True, link=link)
    piped = run_mission(mission, tmp_path / "piped", quiet=True, link=link, station_process=True)
    a = recording_content(tmp_path / "inline" / "telemetry.rrd")
    b = recording_content(tmp_path / "piped" / "telemetry.rrd")
    assert len(a) > 20 and sum(len(rows) for rows in a.values()) > 1_000
    assert b == a
    assert piped["link"] == inline["link"] and piped["events"] == inline["events"]
    assert (piped["station"], inline["station"]) == ("process", "inline")
    assert (tmp_path / "piped" / "can.log").read_bytes() == (tmp_path / "inline" / "can.log").read_bytes()


@pytest.mark.slow
def test_recording_content_tells_two_runs_apart(tmp_path: Path) -> None:
    """The comparison above can fail: another seed records other values."""
    mission = str(ROOT / "missions" / "hil_short_argo.toml")
    run_mission(mission, tmp_path / "s0", quiet=True, station_process=True)
    run_mission(mission, tmp_path / "s1", quiet=True, seed=1, station_process=True)
    assert recording_content(tmp_path / "s0" / "telemetry.rrd") != recording_content(
        tmp_path / "s1" / "telemetry.rrd"
    )


def test_a_station_process_that_cannot_write_fails_the_run(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    pipe = StationPipe(blocker / "telemetry.rrd", name="x", seed=0)
    pipe.feed(b"\xfd" * 10)
    with pytest.raises(StationProcessError, match="failed"):
        pipe.close()


def test_auto_gives_long_runs_on_two_cores_the_station_process() -> None:
    assert use_station_process(12_000.0, cores=2)  # the paper mission's limit
    assert not use_station_process(STATION_PROCESS_MIN_S, cores=2)  # hil_short_argo's: start-up would show
    assert not use_station_process(12_000.0, cores=1)  # no second core to decode on


def test_the_lockstep_does_not_wait_for_a_station_process_that_is_not_reading(tmp_path: Path) -> None:
    """While the process is stopped (as while it starts up), fed batches queue in memory, up to a bound."""
    import os
    import signal
    import threading

    from tools.gcs.station_process import BATCH_BYTES, QUEUE_BATCHES

    pipe = StationPipe(tmp_path / "telemetry.rrd", name="x", seed=0)
    pid = pipe._proc.pid
    os.kill(pid, signal.SIGSTOP)
    batches = QUEUE_BATCHES // 4
    try:
        # far more than the OS pipe holds (64 KB): without the writer thread feed() would block here
        feeder = threading.Thread(target=lambda: [pipe.feed(b"\x00" * BATCH_BYTES) for _ in range(batches)])
        feeder.start()
        feeder.join(timeout=60.0)  # a hang guard, not a timing: a blocked feed never returns while stopped
        assert not feeder.is_alive()
        assert pipe._queue.qsize() >= batches - 4  # they wait in memory, not in the pipe
    finally:
        os.kill(pid, signal.SIGCONT)
    pipe.close()
    assert pipe.bytes_sent == batches * BATCH_BYTES
    assert (tmp_path / "telemetry.rrd").stat().st_size > 0

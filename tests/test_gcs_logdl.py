"""Science-log download over the LOG_* protocol: lossless under 30 % loss both ways, resumes after drops.

GIVEN a vehicle endpoint serving an onboard log (CTD, event and progress records written by the firmware's
own OnboardLog), WHEN the ground station downloads it over a link losing 30 % of datagrams in each direction,
THEN the file is byte-identical to the onboard log and every CTD record decodes. All in simulated time.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pytest

from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tests.helpers.onboard_log import onboard_log_bytes
from tools.cli import gcs_cmd
from tools.gcs import Client, GroundStation, LogDownloader, LossyLink
from tools.gcs.logdl import MERGE_GAP_CHUNKS

DT_S = 0.1


class Rig:
    """A vehicle endpoint and a ground station on a lossy in-memory link, stepped in simulated time."""

    def __init__(self, log: bytes, loss: float, seed: int = 1) -> None:
        self.fw = paper_flight_software()
        veh, gnd = memory_link_pair(1 << 16)
        self.veh_link = LossyLink(veh, loss, seed=seed)
        self.gnd_link = LossyLink(gnd, loss, seed=seed + 100)
        self.log = log
        self.endpoint = MavlinkEndpoint(self.fw, self.veh_link, log_source=lambda: self.log)
        self.station = GroundStation(self.gnd_link)
        self.t = 0.0

    def downloader(self, **kw: object) -> LogDownloader:
        return LogDownloader(self.station, **kw)  # type: ignore[arg-type]

    def step(self, dl: LogDownloader) -> bool:
        self.t += DT_S
        feed_sensors(self.fw, self.t)
        self.fw.tick(self.t)
        self.endpoint.service(self.t)
        self.station.poll()
        return dl.step(self.t)

    def run(self, dl: LogDownloader, max_s: float) -> bool:
        end = self.t + max_s
        while self.t < end:
            if self.step(dl):
                return True
        return False


def test_lossless_download_under_30_percent_loss_both_ways(tmp_path: Path) -> None:
    log = onboard_log_bytes(2000)
    rig = Rig(log, loss=0.30)
    dl = rig.downloader()
    assert rig.run(dl, max_s=900.0), f"incomplete: {dl.missing} of {dl.n_chunks} chunks missing"
    assert rig.veh_link.lost > 100 and rig.gnd_link.lost > 20  # the loss was real, both ways
    out = tmp_path / "science.bin"
    dl.save(out)
    assert out.read_bytes() == log
    got = [r.fields for r in read_records(out.read_bytes())[0] if r.type is RecordType.CTD]
    want = [r.fields for r in read_records(log)[0] if r.type is RecordType.CTD]
    assert len(got) == 2000 and got == want
    assert dl.sample_count == 2000


def test_download_without_loss_needs_one_request_per_range() -> None:
    log = onboard_log_bytes(300)
    rig = Rig(log, loss=0.0)
    dl = rig.downloader()
    assert rig.run(dl, max_s=120.0)
    assert bytes(dl.data) == log
    assert dl.duplicates == 0
    assert dl.requests_sent == math.ceil(dl.n_chunks / 256)


def test_download_resumes_after_a_link_drop() -> None:
    log = onboard_log_bytes(1500)
    rig = Rig(log, loss=0.30, seed=7)
    dl = rig.downloader()
    rig.run(dl, max_s=20.0)
    assert 0 < dl.missing < dl.n_chunks  # part of it arrived
    held_before = dl.n_chunks - dl.missing
    rig.veh_link.down = rig.gnd_link.down = True
    assert not rig.run(dl, max_s=60.0)  # nothing moves while the link is down ...
    assert dl.n_chunks - dl.missing == held_before  # ... and nothing is lost either
    rig.veh_link.down = rig.gnd_link.down = False
    assert rig.run(dl, max_s=900.0)
    assert bytes(dl.data) == log


def test_download_resumes_across_ground_station_restarts(tmp_path: Path) -> None:
    log = onboard_log_bytes(1500)
    out = tmp_path / "science.bin"
    first = Rig(log, loss=0.30, seed=3)
    dl1 = first.downloader()
    first.run(dl1, max_s=25.0)
    held = dl1.n_chunks - dl1.missing
    assert 0 < held < dl1.n_chunks
    # held chunks a resumed request may fetch again: runs of at most MERGE_GAP_CHUNKS between two holes
    runs = "".join("1" if h else "0" for h in dl1.have).strip("1").split("0")
    refetchable = sum(len(r) for r in runs if len(r) <= MERGE_GAP_CHUNKS)
    dl1.save_partial(out)
    # a new ground station process: only the holes are fetched
    second = Rig(log, loss=0.0, seed=4)
    dl2 = second.downloader(resume_from=out)
    assert second.run(dl2, max_s=600.0)
    dl2.save(out)
    assert out.read_bytes() == log
    assert dl2.chunks_received <= dl2.n_chunks - held + refetchable  # the holes, plus the small gaps merged
    assert not (tmp_path / "science.bin.part").exists()


def test_a_log_that_grew_is_extended_not_restarted() -> None:
    log = onboard_log_bytes(400)
    rig = Rig(log, loss=0.0)
    dl = rig.downloader()
    assert rig.run(dl, max_s=120.0)
    old_n = dl.n_chunks
    rig.station.listeners.clear()  # the first download is over
    rig.log = log + onboard_log_bytes(50)[5:]  # append-only: new records after the old ones
    dl2 = rig.downloader()
    dl2.data, dl2.have, dl2.size = bytearray(dl.data), bytearray(dl.have), dl.size  # what we hold
    dl2.missing = 0
    assert rig.run(dl2, max_s=120.0)
    assert bytes(dl2.data) == rig.log
    assert dl2.n_chunks > old_n
    assert dl2.chunks_received <= dl2.n_chunks - old_n + 1  # the new chunks and the old short last one


def test_no_log_source_answers_num_logs_zero() -> None:
    fw = paper_flight_software()
    veh, gnd = memory_link_pair()
    ep = MavlinkEndpoint(fw, veh)
    st = GroundStation(gnd)
    dl = LogDownloader(st)
    for k in range(1, 20):
        t = k * DT_S
        feed_sensors(fw, t)
        fw.tick(t)
        ep.service(t)
        st.poll()
        dl.step(t)
    assert dl.no_log and not dl.complete


def _client(rig: Rig) -> Client:
    def pump() -> None:
        rig.t += DT_S
        feed_sensors(rig.fw, rig.t)
        rig.fw.tick(rig.t)
        rig.endpoint.service(rig.t)

    return Client(rig.station, clock=lambda: rig.t, pump=pump)


def test_cli_download_writes_the_log_and_resumes_a_stalled_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = onboard_log_bytes(800)
    out = tmp_path / "science.bin"
    args = argparse.Namespace(file=str(out), timeout=3.0)
    rig = Rig(log, loss=0.30, seed=11)
    client = _client(rig)
    # the link dies for good after 15 s of simulated time: exit 1, the partial download is kept
    real_pump = client.pump

    def dying_pump() -> None:
        real_pump()
        if rig.t > 15.0:
            rig.veh_link.down = rig.gnd_link.down = True

    client.pump = dying_pump
    assert gcs_cmd.run_log(args, client) == 1
    assert "download stalled" in capsys.readouterr().err
    assert (tmp_path / "science.bin.part").exists() and not out.exists()
    # a new ground station on a good link finishes it
    rig2 = Rig(log, loss=0.30, seed=12)
    assert gcs_cmd.run_log(args, _client(rig2)) == 0
    assert out.read_bytes() == log
    assert "CRC-32 ok, 800 CTD samples" in capsys.readouterr().out

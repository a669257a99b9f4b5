"""Ground tools fail closed (issue 27, item 9): the attacks on the ground side, as tests.

A spoofed LOG_ENTRY of 2^32-1 bytes made ``duv gcs log download`` allocate it at once (MemoryError); ``duv
replay`` of an empty or garbage can.log said "identical", exit 0; a corrupt ``cases/<id>.json`` made a
campaign resume end in a traceback; a STATUSTEXT echoed control characters to the terminal and the recording.
"""

from __future__ import annotations

import argparse
import contextlib
import resource
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import SCIENCE_LOG_ID
from firmware_py.udp_link import memory_link_pair
from tests.helpers.onboard_log import onboard_log_bytes
from tests.test_gcs_logdl import Rig, _client
from tools.cli import gcs_cmd, main
from tools.gcs import GroundStation, LogDownloader
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
SHORT = str(ROOT / "missions" / "hil_short_argo.toml")
HUGE = 2**32 - 1


@contextlib.contextmanager
def _memory_cap(extra_bytes: int = 1 << 30) -> Iterator[None]:
    """Address space capped at what the process maps now plus ``extra_bytes``: a 4 GiB allocation fails
    as MemoryError instead of taking a shared machine's memory."""
    vm_kib = next(
        int(line.split()[1])
        for line in Path("/proc/self/status").read_text().splitlines()
        if line.startswith("VmSize:")
    )
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = vm_kib * 1024 + extra_bytes
    resource.setrlimit(resource.RLIMIT_AS, (cap if hard == resource.RLIM_INFINITY else min(cap, hard), hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _spoofed_log_entry(size: int) -> bytes:
    spoof = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, 1)  # claims to be the vehicle
    return spoof.log_entry_encode(SCIENCE_LOG_ID, 1, SCIENCE_LOG_ID, 0, size).pack(spoof)


# ------------------------------------------------------------------ (a) LOG_ENTRY size, streamed download


def test_a_spoofed_4_gib_log_entry_is_refused_without_allocating() -> None:
    _, gnd = memory_link_pair()
    station = GroundStation(gnd)
    dl = LogDownloader(station)
    with _memory_cap():
        station.feed(_spoofed_log_entry(HUGE))
        assert not dl.step(0.0)
    assert dl.oversize == HUGE and dl.size == -1 and len(dl.data) == 0 and dl.n_chunks == 0


def test_the_cli_refuses_a_spoofed_size_with_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rig = Rig(onboard_log_bytes(200), loss=0.0)
    client = _client(rig)
    real_pump = client.pump

    def spoofing_pump() -> None:  # the spoof arrives before the vehicle's own answer
        rig.station.feed(_spoofed_log_entry(HUGE))
        real_pump()

    client.pump = spoofing_pump
    out = tmp_path / "science.bin"
    with _memory_cap():
        code = gcs_cmd.run_log(argparse.Namespace(file=str(out), timeout=3.0), client)
    assert code == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{HUGE} bytes" in err and "--max-log-bytes" in err
    assert list(tmp_path.iterdir()) == []


def test_a_spoofed_size_after_the_real_one_does_not_disturb_the_download(tmp_path: Path) -> None:
    log = onboard_log_bytes(300)
    rig = Rig(log, loss=0.0)
    out = tmp_path / "science.bin"
    dl = rig.downloader(path=out)
    for _ in range(20):  # the real LOG_ENTRY arrives first
        rig.step(dl)
    assert dl.size == len(log)
    with _memory_cap():
        rig.station.feed(_spoofed_log_entry(HUGE))
    assert rig.run(dl, max_s=120.0)
    dl.save(out)
    assert out.read_bytes() == log and dl.oversize == HUGE


def test_the_download_streams_to_the_part_file_not_memory(tmp_path: Path) -> None:
    log = onboard_log_bytes(1500)
    out = tmp_path / "science.bin"
    rig = Rig(log, loss=0.3, seed=5)
    dl = rig.downloader(path=out)
    rig.run(dl, max_s=20.0)
    assert 0 < dl.missing < dl.n_chunks
    part = tmp_path / "science.bin.part"
    assert part.stat().st_size == len(log) and len(dl.data) == 0  # on disk (sparse), not in memory
    dl.save_partial(out)
    dl.close()
    # a new ground station resumes from the part file and fetches what the in-memory resume fetches
    rig2 = Rig(log, loss=0.0, seed=6)
    dl2 = rig2.downloader(path=out)
    assert rig2.run(dl2, max_s=600.0)
    rig3 = Rig(log, loss=0.0, seed=6)
    mem = rig3.downloader(resume_from=out)  # the same resume, held in memory
    assert rig3.run(mem, max_s=600.0)
    assert dl2.chunks_received == mem.chunks_received < dl2.n_chunks  # only the holes were fetched
    dl2.save(out)
    assert out.read_bytes() == log and not part.exists()


def test_a_log_data_count_that_does_not_fit_its_chunk_is_ignored() -> None:
    log = onboard_log_bytes(300)
    rig = Rig(log, loss=0.0)
    dl = rig.downloader()
    while dl.size < 0:  # the LOG_ENTRY: the size is known, no chunk has been asked for yet
        rig.step(dl)
    i = dl.have.index(0)
    spoof = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, 1)
    frame = spoof.log_data_encode(SCIENCE_LOG_ID, 90 * i, 200, bytes(90)).pack(spoof)  # count 200 > 90
    before = len(dl.data)
    rig.station.feed(frame)
    assert len(dl.data) == before and not dl.have[i]  # a 200-byte slice set to 90 bytes shifted the log
    assert rig.run(dl, max_s=120.0) and bytes(dl.data) == log


def test_max_log_bytes_out_of_range_is_a_config_error(tmp_path: Path) -> None:
    rig = Rig(onboard_log_bytes(10), loss=0.0)
    args = argparse.Namespace(file=str(tmp_path / "x.bin"), timeout=1.0, max_log_bytes=0)
    with pytest.raises(ConfigError, match="--max-log-bytes"):
        gcs_cmd.run_log(args, _client(rig))
    args = argparse.Namespace(file=str(tmp_path), timeout=1.0)  # a directory
    with pytest.raises(ConfigError, match="must be a file"):
        gcs_cmd.run_log(args, _client(rig))


# ------------------------------------------------------------------ (b) duv replay of an empty log


@pytest.mark.parametrize(
    "content",
    [b"", b"\x00\xff garbage \x1b[2J\n" * 50, b"(0.000000) vcan0 7FF#00\n(0.100000) vcan0 7FE#0102\n"],
    ids=["empty", "garbage", "no_firmware_frames"],
)
def test_replay_of_a_log_without_firmware_frames_is_exit_2(
    tmp_path: Path, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "can.log"
    log.write_bytes(content)
    assert main(["replay", str(log), "--mission", SHORT]) == 2
    captured = capsys.readouterr()
    assert "identical" not in captured.out
    assert captured.err.count("\n") == 1
    assert "firmware frames" in captured.err


# ------------------------------------------------------------------ (c) a corrupt campaign case file


def _inline_engine(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Run a campaign's cases in this process (no Dask cluster): returns the case ids as they run."""
    import tools.campaign.runner as runner
    from tools.engine import TaskOutcome

    ran: list[str] = []

    class _Client:
        def scheduler_info(self) -> dict[str, Any]:
            return {"workers": {"inline": {}}}

    @contextlib.contextmanager
    def fake_client(engine: Any, quiet: bool = False) -> Iterator[_Client]:
        yield _Client()

    def fake_run_tasks(client: Any, fn: Any, tasks: Any, *, on_done: Any = None) -> None:
        for key, args in tasks:
            ran.append(key)
            on_done(TaskOutcome(key, fn(*args), None, 0.0))

    monkeypatch.setattr(runner, "dask_client", fake_client)
    monkeypatch.setattr(runner, "run_tasks", fake_run_tasks)
    return ran


def _fake_case(case: Any, run_dir: str, bus: str | None) -> dict[str, Any]:
    return {
        "result": "pass",
        "checks": {"surfaced": {"ok": True, "value": 1.0}},
        "sim_time_s": 1.0,
        "wall_time_s": 0.0,
        "peak_rss_mb": 1.0,
    }


@pytest.mark.parametrize(
    "corrupt",
    ['{"resu', "", "[1, 2]", '{"result": "pass", "checks": {"surfaced": 5}}'],
    ids=["truncated", "empty", "not_an_object", "bad_checks"],
)
def test_a_corrupt_case_file_is_re_run_and_said_so_never_a_traceback(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], corrupt: str
) -> None:
    from tools.campaign.runner import run_campaign
    from tools.campaign.spec import load_campaign
    from tools.engine import EngineSpec

    ran = _inline_engine(monkeypatch)
    camp = load_campaign(str(ROOT / "campaigns" / "ci.toml"))
    out = tmp_path / "camp"
    run_campaign(camp, out, EngineSpec(workers=1), quiet=True, execute=_fake_case)
    assert len(ran) == len(camp.cases)
    victim = camp.cases[1].case
    (out / "cases" / f"{victim}.json").write_text(corrupt)
    ran.clear()
    capsys.readouterr()
    summary = run_campaign(camp, out, EngineSpec(workers=1), quiet=True, execute=_fake_case)
    assert ran == [victim] and summary["pass"] == len(camp.cases)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"case {victim} runs again" in err


def test_a_corrupt_campaign_json_is_a_one_line_config_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tools.campaign.runner import run_campaign
    from tools.campaign.spec import load_campaign
    from tools.engine import EngineSpec

    _inline_engine(monkeypatch)
    camp = load_campaign(str(ROOT / "campaigns" / "ci.toml"))
    out = tmp_path / "camp"
    run_campaign(camp, out, EngineSpec(workers=1), quiet=True, execute=_fake_case)
    (out / "campaign.json").write_text("{not json")
    with pytest.raises(ConfigError, match=r"campaign\.json"):
        run_campaign(camp, out, EngineSpec(workers=1), quiet=True, execute=_fake_case)


# ------------------------------------------------------------------ (d) text from the link


def _vehicle_frame(encode: Any) -> bytes:
    mav = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, 1)
    return encode(mav).pack(mav)


def test_statustext_control_characters_never_reach_the_terminal_or_the_recording() -> None:
    _, gnd = memory_link_pair()
    station = GroundStation(gnd)
    evil = b"bad \x1b[2J\x1b]0;owned\x07\rX\x7f"
    station.feed(_vehicle_frame(lambda m: m.statustext_encode(4, evil)))
    (_, _, text) = station.statustexts[-1]
    assert text.isprintable() and "\\x1b[2J" in text and "\\x0d" in text and "\\x07" in text


def test_param_names_from_the_link_are_made_printable() -> None:
    _, gnd = memory_link_pair()
    station = GroundStation(gnd)
    station.feed(_vehicle_frame(lambda m: m.param_value_encode(b"A\x1b[31mB", 1.0, 9, 2, 0)))
    station.feed(_vehicle_frame(lambda m: m.param_value_encode(b"CTL_KP", 2.0, 9, 2, 1)))
    assert all(name.isprintable() for name in station.params)
    assert "CTL_KP" in station.params  # printable names are untouched


def test_the_recorder_escapes_text_it_is_given() -> None:
    import rerun as rr

    from tools.gcs.recorder import RerunRecorder

    rec = RerunRecorder(rr.RecordingStream("duv-test-text"))
    rec.text(1.0, "mode \x1b[5mBLINK\u202e", "INFO")
    assert rec._text == ["mode \\x1b[5mBLINK\\u202e"]

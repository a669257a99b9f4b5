"""``python -m firmware_py``: the flight executable on its own clock, with its MAVLink endpoint and onboard
log; SIGTERM (systemd's stop) ends it with exit 0 and every onboard-log record intact."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.udp_link import open_udp_link
from tools.gcs.station import GroundStation

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "hil_short_argo.toml")


def _env(tmp_path: Path) -> dict[str, str]:
    env = dict(os.environ, HOME=str(tmp_path))  # no ~/.canrc of the machine
    for var in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG"):
        env.pop(var, None)
    return env


def test_sigterm_closes_the_onboard_log_cleanly(tmp_path: Path) -> None:
    gcs = open_udp_link("udp:127.0.0.1:0")
    station = GroundStation(gcs)
    params = tmp_path / "params.toml"
    params.write_text("[params]\nLOG_FSYNC_S = 0.0\n")
    env = _env(tmp_path)
    env["CAN_INTERFACE"] = "virtual"  # python-can's environment names the bus (no --bus)
    env["CAN_CHANNEL"] = "fsw-alone"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "firmware_py",
            "--mission",
            MISSION,
            "--params",
            str(params),
            "--log-dir",
            str(tmp_path / "log"),
            "--mavlink",
            f"udpout:127.0.0.1:{gcs.local_address[1]}",
        ],
        cwd=ROOT,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60.0
        while station.state.heartbeats < 2 and time.monotonic() < deadline:  # it is up and ticking
            station.poll()
            time.sleep(0.02)  # a real process on the wall clock: waiting for it is the test
        assert station.state.heartbeats >= 2
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=20.0)
    finally:
        if proc.poll() is None:
            proc.kill()
        gcs.close()
    assert proc.returncode == 0, err
    assert "stopped by signal 15" in err and "onboard log closed" in err
    data = (tmp_path / "log" / "onboard.log").read_bytes()
    records, skipped = read_records(data)
    assert skipped == 0  # every byte belongs to an intact, CRC-checked record: nothing torn at the end
    assert records[0].type is RecordType.BOOT
    assert any(r.type is RecordType.EVENT for r in records)  # its 1 Hz housekeeping drained the events


def test_bad_input_is_one_line_exit_2(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "firmware_py", "--mission", MISSION, "--bus", "udp_multicast:239.0.0.1"],
        cwd=ROOT,
        env=_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=60,
    )
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1
    assert "udp_multicast is refused" in lines[0]


@pytest.mark.parametrize("flag", ["--params", "--mission"])
def test_missing_file_names_it(tmp_path: Path, flag: str) -> None:
    args = {"--mission": MISSION, "--params": None}
    args[flag] = str(tmp_path / "nope.toml")
    argv = [sys.executable, "-m", "firmware_py", "--bus", "virtual:x"]
    for k, v in args.items():
        if v is not None:
            argv += [k, v]
    proc = subprocess.run(argv, cwd=ROOT, env=_env(tmp_path), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "nope.toml" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1

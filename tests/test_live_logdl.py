"""``duv gcs log download`` against ``duv run --mavlink udpout:...``: the science log arrives byte-identical.

GIVEN ``duv run missions/hil_short_argo.toml --mavlink udpout:127.0.0.1:PORT --speed 50`` flying, WHEN a
ground station on PORT has seen the vehicle's clock pass 300 s (mid-dive) and then ``duv gcs log download
FILE`` runs there, THEN it exits 0 with a CRC-checked file of more than a kilobyte that is exactly the start
of the run's own onboard.log (the flash the download's snapshot was taken from: append-only, so the log at
the LIST is a prefix of the final one), CTD records included. Before the fix the endpoint of ``duv run
--mavlink`` was given no log source and the download stalled "at 0 of 0 bytes" (the issue's words; checked
by reverting the fix).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
from pathlib import Path

import pytest

from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.udp_link import UdpLink
from tests.helpers.mavproxy import duv_run_argv, free_udp_port, vehicle
from tools.cli import main
from tools.gcs import Client, GroundStation

ROOT = Path(__file__).resolve().parents[1]
WALL_LIMIT_S = 120.0

pytestmark = [
    pytest.mark.slow,  # a paced mission run (~30 s of wall time)
    pytest.mark.skipif(importlib.util.find_spec("rerun") is None, reason="rerun-sdk is not installed"),
]


def test_log_download_from_a_live_duv_run_is_byte_identical(tmp_path: Path) -> None:
    port = free_udp_port()
    out = tmp_path / "run"
    run = duv_run_argv(ROOT / "missions" / "hil_short_argo.toml", out, f"udpout:127.0.0.1:{port}", 50)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    with vehicle(run, stdout=subprocess.PIPE, env=env, text=True) as proc:
        with UdpLink(local=("127.0.0.1", port)) as link:  # watch the vehicle's clock, then hand the port over
            gs = GroundStation(link)
            client = Client(gs)  # the command line's own wait (polls the station, paced by its pump)
            client.wait_for(
                lambda: True if gs.state.t_s > 300.0 else None, WALL_LIMIT_S, "vehicle past 300 s"
            )
        science = tmp_path / "science.bin"
        rc = main(
            ["gcs", "--connect", f"udp:127.0.0.1:{port}", "--timeout", "10", "log", "download", str(science)]
        )
        assert rc == 0
        stdout, _ = proc.communicate(timeout=WALL_LIMIT_S)
    assert proc.returncode == 0, stdout[-2000:]
    got = science.read_bytes()
    flash = (out / "onboard.log").read_bytes()
    assert len(got) > 1000 and len(got) < len(flash)  # a mid-run snapshot of a log still growing
    assert flash[: len(got)] == got
    records = read_records(got)[0]
    assert any(r.type is RecordType.CTD for r in records)

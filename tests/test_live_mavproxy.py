"""``duv run MISSION --mavlink udpout:... --speed N``: a paced run streams live, and MAVProxy commands it.

GIVEN MAVProxy headless (``--daemon --non-interactive``, modules misc and cmdlong) listening on 127.0.0.1:PORT
and repeating ``long DO_SET_MODE 1 4`` (ARGO_ASCENT, the DuvMode number) every second, WHEN ``duv run
missions/hil_short_argo.toml --mavlink udpout:127.0.0.1:PORT --speed 20`` runs, THEN MAVProxy's tlog holds
the vehicle's HEARTBEATs during the dive, an ACCEPTED COMMAND_ACK for DO_SET_MODE and the firmware's own
STATUSTEXT of the mode change; the firmware turns back long before its
planned 150 m (so the mission's max-depth check fails: exit 1) and never parks, and the run was paced: its
achieved speed is not above 20 x real time (lockstep alone runs this mission far faster).
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
from pathlib import Path

import pytest

from protocol.enums import DuvMode
from tests.helpers.mavproxy import duv_run_argv, start_mavproxy, vehicle_messages

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "hil_short_argo.toml")
SPEED = 20.0
MAV_CMD_DO_SET_MODE = 176

pytestmark = [
    pytest.mark.slow,  # a paced mission run beside MAVProxy: 21 s of wall time on a quiet machine
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed"),
]


def test_mavproxy_watches_a_paced_run_and_changes_its_mode(tmp_path: Path) -> None:
    ascent = int(DuvMode.ARGO_ASCENT)
    out = tmp_path / "run"
    repeats = f"--cmd=repeat add 1 long DO_SET_MODE 1 {ascent}"
    with start_mavproxy(tmp_path, "misc,cmdlong", repeats) as gcs:
        run = duv_run_argv(MISSION, out, gcs.url, SPEED)
        proc = subprocess.run(run, cwd=ROOT, capture_output=True, text=True, timeout=300)
    text = gcs.text()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    assert proc.returncode == 1, proc.stderr[
        -2000:
    ]  # the mission's own depth check fails: it was turned back
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mavlink"]["cmds_accepted"] >= 1
    assert summary["checks"]["max_depth"]["ok"] is False and summary["max_depth_m"] < 120.0
    modes = [m["mode"] for m in summary["modes"]]
    assert "ARGO_ASCENT" in modes and "ARGO_PARK" not in modes
    seen = vehicle_messages(gcs.tlog)
    acks = [a for a in seen.get("COMMAND_ACK", []) if a.command == MAV_CMD_DO_SET_MODE]
    assert any(a.result == 0 for a in acks)  # MAV_RESULT_ACCEPTED, as MAVProxy received it
    texts = [t.text for t in seen.get("STATUSTEXT", [])]
    assert "mode ARGO_DESCENT -> ARGO_ASCENT" in texts  # the vehicle told MAVProxy, live, that it turned
    assert any(hb.custom_mode == int(DuvMode.ARGO_DESCENT) for hb in seen["HEARTBEAT"])  # seen mid-dive
    pacing = summary["realtime"]
    assert pacing["speed"] == SPEED
    assert 0.5 * SPEED < pacing["achieved_speed"] <= SPEED * 1.01  # paced, not lockstep-fast

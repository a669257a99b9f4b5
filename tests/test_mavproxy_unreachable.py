"""MAVProxy 1.8.75 (nobody here wrote it) shows the operator a waypoint the glide cannot reach.

GIVEN ``duv run missions/current_crossing.toml`` against an opposing 0.3 m/s current (toward 243.4 deg, the
waypoint's bearing reversed; uniform over the 200 m flown), ``--mavlink udpout:127.0.0.1:PORT --speed 100``,
and MAVProxy headless (module misc) listening on PORT, WHEN the glide leg's first plan finds no glide that
gains ground (the best of the 30-120 m band's polar makes ~0.2 m/s through the water), THEN MAVProxy's
console prints the vehicle's WARNING ``AP: cannot reach WP: best P m/s, current C m/s`` whole (one
STATUSTEXT, at most 50 characters), with P negative and C near 0.3, and its tlog holds that STATUSTEXT at
severity WARNING from system 1. Bounded at 240 s of wall time (~25 s on a quiet machine).
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from protocol.enums import Severity
from tests.helpers.mavproxy import free_udp_port, mavproxy_argv, stop, vehicle_messages

ROOT = Path(__file__).resolve().parents[1]
WALL_LIMIT_S = 240.0
#: The warning's wording (firmware_py/core/events.py, NAV_UNREACHABLE), as MAVProxy prints a STATUSTEXT.
WARNING = re.compile(r"AP: cannot reach WP: best (-?\d+\.\d\d) m/s, current (\d+\.\d\d) m/s\n")

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed"),
]


def test_mavproxy_prints_cannot_reach_wp_against_an_opposing_current(tmp_path: Path) -> None:
    port = free_udp_port()
    tlog = tmp_path / "mavproxy.tlog"
    console = tmp_path / "mavproxy.out"
    argv = mavproxy_argv(port, tlog, tmp_path, "misc")
    run = [
        sys.executable, "-m", "tools", "run", str(ROOT / "missions" / "current_crossing.toml"),
        "--out", str(tmp_path / "run"), "--quiet", "--mavlink", f"udpout:127.0.0.1:{port}", "--speed", "100",
        "--set", "ocean.current.speed_mps=0.3", "--set", "ocean.current.toward_deg=243.4",
    ]  # fmt: skip
    with open(console, "w") as fh:
        gcs = subprocess.Popen(
            argv, cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=fh, stderr=subprocess.STDOUT
        )
        vehicle = subprocess.Popen(run, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + WALL_LIMIT_S
            while time.monotonic() < deadline:
                if WARNING.search(console.read_text()) or vehicle.poll() is not None:
                    break
                time.sleep(0.5)  # waiting on two real processes, not on simulated time
            time.sleep(1.0)  # let MAVProxy flush the tlog
        finally:
            stop(vehicle)
            stop(gcs)
    text = console.read_text()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    found = WARNING.search(text)
    assert found is not None, text[-3000:]
    best, current = float(found.group(1)), float(found.group(2))
    assert best < 0.0 < current  # losing ground whatever the glide ...
    assert 0.25 <= current <= 0.35  # ... against the 0.3 m/s the profiles measured
    assert "AP: current estimate" in text[: found.start()]  # the estimate came first, then the verdict
    seen = vehicle_messages(tlog)
    warned = [m for m in seen.get("STATUSTEXT", []) if m.text.startswith("cannot reach WP")]
    assert warned and all(m.severity == int(Severity.WARNING) for m in warned)
    assert len(warned[0].text) <= 50  # one STATUSTEXT, not chunks

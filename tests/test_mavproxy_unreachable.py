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
from pathlib import Path
from typing import Any

import pytest

from protocol.enums import Severity
from tests.helpers.mavproxy import duv_run_argv, start_mavproxy, vehicle, vehicle_messages, wait_until

ROOT = Path(__file__).resolve().parents[1]
WALL_LIMIT_S = 240.0
#: The warning's wording (firmware_py/core/events.py, NAV_UNREACHABLE), as MAVProxy prints a STATUSTEXT.
WARNING = re.compile(r"AP: cannot reach WP: best (-?\d+\.\d\d) m/s, current (\d+\.\d\d) m/s\n")

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed"),
]


def _warned(tlog: Path) -> list[Any]:
    """The vehicle's "cannot reach WP" STATUSTEXTs in MAVProxy's tlog."""
    seen = vehicle_messages(tlog)
    return [m for m in seen.get("STATUSTEXT", []) if m.text.startswith("cannot reach WP")]


def test_mavproxy_prints_cannot_reach_wp_against_an_opposing_current(tmp_path: Path) -> None:
    with start_mavproxy(tmp_path, "misc") as gcs:
        run = duv_run_argv(
            ROOT / "missions" / "current_crossing.toml", tmp_path / "run", gcs.url, 100,
            "--set", "ocean.current.speed_mps=0.3", "--set", "ocean.current.toward_deg=243.4",
        )  # fmt: skip
        with vehicle(run) as duv:
            wait_until(lambda: WARNING.search(gcs.text()) or duv.poll() is not None, WALL_LIMIT_S)
            wait_until(lambda: _warned(gcs.tlog), 10.0)  # MAVProxy's tlog lags its console
    text = gcs.text()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    found = WARNING.search(text)
    assert found is not None, text[-3000:]
    best, current = float(found.group(1)), float(found.group(2))
    assert best < 0.0 < current  # losing ground whatever the glide ...
    assert 0.25 <= current <= 0.35  # ... against the 0.3 m/s the profiles measured
    assert "AP: current estimate" in text[: found.start()]  # the estimate came first, then the verdict
    warned = _warned(gcs.tlog)
    assert warned and all(m.severity == int(Severity.WARNING) for m in warned)
    assert len(warned[0].text) <= 50  # one STATUSTEXT, not chunks

"""End to end (slow, ~20-60 s): current_crossing against 0.3 m/s opposing its waypoint, with
``on_unreachable = "surface"``: the firmware warns with the numbers once, abandons the waypoint leg before
gliding it out, and finishes at the surface in SAFE; the run's arrival check fails (the physics)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def test_an_unreachable_waypoint_with_the_surface_policy_comes_up_and_waits(tmp_path: Path) -> None:
    text = (ROOT / "missions" / "current_crossing.toml").read_text()
    assert 'on_unreachable = "continue"' in text
    mission = tmp_path / "cc_surface.toml"
    mission.write_text(text.replace('on_unreachable = "continue"', 'on_unreachable = "surface"'))
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "tools", "run", str(mission), "--out", str(out), "--quiet"]
    cmd += ["--set", "ocean.current.speed_mps=0.3", "--set", "ocean.current.toward_deg=243.4"]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 1, res.stderr[-2000:]  # the arrival check fails: no glide gains ground
    summary = json.loads((out / "summary.json").read_text())
    warn = [e for e in summary["events"] if e["text"].startswith("cannot reach WP")]
    assert len(warn) == 1 and warn[0]["severity"] == "warning"
    assert ", current 0.3" in warn[0]["text"]
    modes = [m["mode"] for m in summary["modes"]]
    assert modes[-1] == "SAFE"
    # abandoned: at most the one glide-down it was in when the warning came, never the four yos
    assert modes.count("GLIDE_UP") == 0
    assert summary["checks"]["ends_safe"]["ok"] and not summary["checks"]["arrival"]["ok"]

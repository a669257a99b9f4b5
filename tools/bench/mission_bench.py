"""``mission_rtf``: the paper's dual-mode mission in lockstep on the in-process bus, telemetry recorded.

This is ``duv run`` itself (tools.run_mission): plant, firmware and safety nodes, every frame over
python-can's virtual bus and into can.log, the firmware's MAVLink telemetry through the ground station into
telemetry.rrd, the report. Simulated seconds per wall second for the whole run (into a temporary directory).
``mission_rtf_lockstep`` is the same run on the lockstep bus (hil/lockstep_bus.py: python-can's bus API
without the virtual bus's locks and copies, frame-identical), the bus fleet runs use.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from tools.run_mission import run_mission

ROOT = Path(__file__).resolve().parents[2]


def _one(name: str, bus: str) -> tuple[dict[str, Any], float]:
    with tempfile.TemporaryDirectory(prefix="duv-bench-") as tmp:
        t0 = time.perf_counter()
        summary = run_mission(str(ROOT / "missions" / f"{name}.toml"), Path(tmp) / "run", quiet=True, bus=bus)
        return summary, time.perf_counter() - t0


def run(quick: bool) -> dict[str, float]:
    """Run the paper mission (the short Argo mission with ``quick``) on both in-process buses."""
    name = "hil_short_argo" if quick else "paper_dual_mode"
    summary, wall = _one(name, "virtual")
    fast, wall_fast = _one(name, "lockstep")
    sim = float(summary["sim_time_s"])
    checks: dict[str, dict[str, Any]] = summary["checks"]
    return {
        "mission_rtf": sim / wall,
        "mission_rtf_lockstep": float(fast["sim_time_s"]) / wall_fast,
        "mission_sim_s": sim,
        "mission_wall_s": wall,
        "mission_frames_per_s": float(summary["can_frames_sent"]) / wall,
        "mission_checks_passed": float(sum(bool(c["ok"]) for c in checks.values())),
        "mission_checks": float(len(checks)),
    }

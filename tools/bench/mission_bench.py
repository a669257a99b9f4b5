"""``mission_rtf``: the paper's dual-mode mission in lockstep on the in-process bus, telemetry recorded.

This is ``duv run`` itself (tools.run_mission): plant, firmware and safety nodes, every frame over
python-can's virtual bus and into can.log, the firmware's MAVLink telemetry through the ground station into
telemetry.rrd, the report. Simulated seconds per wall second for the whole run (into a temporary directory).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from tools.run_mission import run_mission

ROOT = Path(__file__).resolve().parents[2]


def run(quick: bool) -> dict[str, float]:
    """Run the paper mission (the short Argo mission with ``quick``) and report its real-time factor."""
    name = "hil_short_argo" if quick else "paper_dual_mode"
    with tempfile.TemporaryDirectory(prefix="duv-bench-") as tmp:
        t0 = time.perf_counter()
        summary = run_mission(str(ROOT / "missions" / f"{name}.toml"), Path(tmp) / "run", quiet=True)
        wall = time.perf_counter() - t0
    sim = float(summary["sim_time_s"])
    return {
        "mission_rtf": sim / wall,
        "mission_sim_s": sim,
        "mission_wall_s": wall,
        "mission_frames_per_s": float(summary["can_frames_sent"]) / wall,
        "mission_checks_passed": float(sum(c["ok"] for c in summary["checks"].values())),
        "mission_checks": float(len(summary["checks"])),
    }

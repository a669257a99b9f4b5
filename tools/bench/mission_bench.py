"""``mission_rtf``: the paper's dual-mode mission in lockstep on the in-process bus, telemetry recorded.

Simulated seconds per wall second for the whole run (plant, firmware and safety nodes, every frame over
python-can's virtual bus and into the CAN log, the trace), plus the recording written afterwards.
"""

from __future__ import annotations

import io
import time
from pathlib import Path

from firmware_py.mission import load_mission
from hil.harness import Harness, RunConfig

ROOT = Path(__file__).resolve().parents[2]


def run(quick: bool) -> dict[str, float]:
    """Run the paper mission (the short Argo mission with ``quick``) and report its real-time factor."""
    name = "hil_short_argo" if quick else "paper_dual_mode"
    mission = load_mission(ROOT / "missions" / f"{name}.toml")
    log = io.StringIO()
    t0 = time.perf_counter()
    h = Harness(RunConfig(mission=mission, seed=0, can_log=log))
    try:
        h.run()
    finally:
        h.close()
    wall = time.perf_counter() - t0
    frames = sum(ep.sent for ep in h.endpoints)
    return {
        "mission_rtf": h.plant.t_s / wall,
        "mission_sim_s": h.plant.t_s,
        "mission_wall_s": wall,
        "mission_frames_per_s": frames / wall,
        "mission_step_us": wall / max(h.step_index + 1, 1) * 1e6,
    }

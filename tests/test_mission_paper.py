"""The paper's dual-mode mission and the glider sea-trial mission: full plant, lockstep (hil.harness).

Every [[check]] of the mission files (the paper's numbers, docs/missions.md) must pass with the mission's own
[controller]. Slow-ish (the paper mission is ~2.5 h of simulated time): ~30-40 s and ~60-90 s.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission
from hil.checks import evaluate_all
from hil.harness import Harness, RunConfig

pytestmark = pytest.mark.slow  # whole missions, hours of simulated time: ~30 and ~50 CPU seconds

ROOT = Path(__file__).resolve().parents[1]


def _run_checks(name: str) -> dict[str, dict[str, object]]:
    mission = load_mission(str(ROOT / "missions" / name))
    h = Harness(RunConfig(mission=mission, seed=0))  # no CAN log: hours of frames in memory
    try:
        h.run()
    finally:
        h.close()
    assert h.end_reason == "mission done, at the surface"
    return evaluate_all(mission, h.trace, h.events, h.modes)


@pytest.mark.parametrize("name", ["paper_dual_mode.toml", "glider_course_keeping.toml"])
def test_every_check_of_the_mission_passes(name: str) -> None:
    results = _run_checks(name)
    assert results, "the mission has checks"
    failed = {k: v for k, v in results.items() if not v["ok"]}
    assert not failed, failed

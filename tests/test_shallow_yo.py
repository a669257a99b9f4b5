"""The shallow yo (-30 / +25 deg in a 250-700 m band, issue 30) on the full plant, lockstep (hil.harness).

Every [[check]] of missions/shallow_yo.toml passes with the glide law and with the PID baseline: the
mode-windowed pitch checks (the slow-actuator oscillation of shallow glides) and the band-edge checks (turns
within +-10 m of 700 m and 250 m, the learnt coast share of the inflection look-ahead). Slow: ~2 x 30 s.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission
from hil.checks import evaluate_all
from hil.harness import Harness, RunConfig

pytestmark = pytest.mark.slow  # two whole missions

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("controller", ["backstepping", "pid"])
def test_every_check_of_the_shallow_yo_passes(controller: str) -> None:
    mission = replace(load_mission(str(ROOT / "missions" / "shallow_yo.toml")), controller=controller)
    h = Harness(RunConfig(mission=mission, seed=0))
    try:
        h.run()
    finally:
        h.close()
    assert h.end_reason == "mission done, at the surface"
    results = evaluate_all(mission, h.trace, h.events, h.modes)
    names = set(results)
    assert any("pitch" in n for n in names) and any("bottom" in n or "top" in n or "edge" in n for n in names)
    failed = {k: v for k, v in results.items() if not v["ok"]}
    assert not failed, failed

"""Every stock fault scenario reaches the outcome it states (its own checks), in lockstep, in process."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools.run_mission import run_mission

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))


def test_there_are_stock_scenarios_for_the_faults_the_issue_lists() -> None:
    names = {p.stem for p in SCENARIOS}
    assert {"kill_firmware", "leak", "pump_jam", "sync_lost", "bus_noise"} <= names


@pytest.mark.slow  # a whole mission per scenario: ~45 CPU seconds together
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_reaches_its_expected_outcome(path: Path, tmp_path: Path) -> None:
    summary = run_mission(str(path), tmp_path / path.stem, seed=0, quiet=True)
    failed = {k: v for k, v in summary["checks"].items() if not v["ok"]}
    assert summary["result"] == "pass", failed
    assert summary["faults_injected"], "the scenario injected nothing"
    on_disk = json.loads((tmp_path / path.stem / "summary.json").read_text())
    assert on_disk["scenario"] == path.stem and on_disk["expect"]


def test_kill_firmware_ends_with_the_safety_node_drop_weight_at_the_surface(tmp_path: Path) -> None:
    summary = run_mission(str(ROOT / "scenarios" / "kill_firmware.toml"), tmp_path / "k", quiet=True)
    texts = [e["text"] for e in summary["events"]]
    assert "safety node: firmware silent" in texts and "drop weight released by the safety node" in texts
    assert summary["final_depth_m"] < 2.0 and summary["end_reason"] == "mission done, at the surface"

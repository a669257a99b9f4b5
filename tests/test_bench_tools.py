"""tools/bench: the trend history (append, load, plot), the peers' skip line, bad --peers/--trend."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools.bench import history, peers
from tools.cli import main


def test_history_appends_records_with_commit_and_machine_and_plots(tmp_path: Path) -> None:
    path = tmp_path / "bench" / "history.jsonl"
    history.append(path, {"mission_rtf": 300.0, "plant_step_us": 50.0})
    history.append(path, {"mission_rtf": 450.0, "firmware_tick_us": 20.0})
    recs = history.load(path)
    assert [r["results"].get("mission_rtf") for r in recs] == [300.0, 450.0]
    rec = recs[0]
    assert rec["commit"] != "" and rec["machine"]["cores"] >= 1 and rec["machine"]["python"]
    assert "node" not in json.dumps(rec["machine"])  # no host name in a committed file
    png = tmp_path / "trend.png"
    history.plot(path, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_absent_peer_is_skipped_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert peers._pvs_step(tmp_path / "PythonVehicleSimulator") is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "PythonVehicleSimulator: skipped (no checkout at" in err[0]


def test_a_broken_peer_is_skipped_not_fatal(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pkg = tmp_path / "PythonVehicleSimulator" / "src" / "python_vehicle_simulator"
    (pkg / "lib").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "lib" / "__init__.py").write_text("raise ImportError('needs something else')\n")
    assert peers._pvs_step(tmp_path / "PythonVehicleSimulator") is None
    assert "import failed: needs something else" in capsys.readouterr().err


def test_bench_rejects_a_missing_peers_dir_and_trend_without_history(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "--only", "can", "--peers", str(tmp_path / "nope")]) == 2
    assert "--peers" in capsys.readouterr().err
    assert main(["bench", "--only", "can", "--trend", str(tmp_path / "t.png")]) == 2
    assert "--history" in capsys.readouterr().err

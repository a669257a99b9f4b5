"""tools/bench: the trend history (append, load, plot), the peers' skip line, bad --peers/--trend."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import duv_native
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
    # the compiled kernel measured, as users run it, and whether the native build ran (and why not)
    assert rec["build"] == {
        "plant_kernel": "native" if duv_native.STATUS.active else "python",
        "native": duv_native.STATUS.active,
        "native_reason": duv_native.STATUS.reason,
    }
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


def test_an_absent_glidersim_is_skipped_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert peers._glidersim_yo(tmp_path, 0.5, 1) is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "glidersim: skipped (no checkout at" in err[0]


def test_a_glidersim_that_cannot_fly_is_skipped_with_its_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pkg = tmp_path / "glidersim" / "glidersim"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("raise ImportError('No module named latlon')\n")
    assert peers._glidersim_yo(tmp_path, 0.5, 1) is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "could not fly the yo: ImportError: No module named latlon" in err[0], err


def test_the_yo_edits_refuse_a_mission_they_do_not_recognise(tmp_path: Path) -> None:
    from tools.bench.glidersim_yo import YO_EDITS, _edit

    ma = tmp_path / "yo10.ma"
    ma.write_text("\n".join(old for old, _new in YO_EDITS))
    _edit(ma, YO_EDITS)
    assert "d_target_depth(m) 1000" in ma.read_text()
    with pytest.raises(SystemExit, match="expected 'd_target_depth"):
        _edit(ma, YO_EDITS)  # already edited: the texts it changes are gone


@pytest.mark.slow
@pytest.mark.skipif(
    "DUV_PEERS" not in os.environ, reason="set DUV_PEERS to the peers' directory (docs/hil.md)"
)
def test_glidersim_flies_the_1000_m_yo() -> None:
    yo = peers._glidersim_yo(Path(os.environ["DUV_PEERS"]), 0.5, 1)
    assert yo is not None and yo["max_depth_m"] > 990.0 and yo["sim_s"] > 10_000.0 and yo["rtf"] > 0.0

"""``duv sim open-loop`` and ``duv demo``: figures out, bad values rejected with one line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools.cli import main

BASE = ["sim", "open-loop", "--mb", "0.6", "--gamma", "0", "--rmrx", "0.03", "--duration", "600", "--uniform"]


def test_open_loop_json_reports_a_glide(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    steady = result["steady"]
    assert steady["vertical_speed_mps"] > 0.05 and steady["horizontal_speed_mps"] > 0.1
    assert -30.0 < steady["pitch_deg"] < -10.0
    assert steady["glide_path_deg"] > 26.0  # never shallower than the polar allows
    assert result["final"]["depth_m"] > 5.0


@pytest.mark.parametrize(
    ("swap", "phrase"),
    [
        (("--mb", "3"), "--mb: field 'mb': must be in [-1.5, 1.5] kg"),
        (("--rmrx", "0.5"), "--rmrx: field 'rmrx'"),
        (("--gamma", "nan"), "--gamma: field 'gamma'"),
        (("--duration", "-1"), "--duration: field 'duration'"),
        (("--params", "nowhere.toml"), "nowhere.toml"),
    ],
)
def test_bad_values_one_line_exit_2(
    swap: tuple[str, str], phrase: str, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = list(BASE)
    if swap[0] in argv:
        argv[argv.index(swap[0]) + 1] = swap[1]
    else:
        argv += list(swap)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and phrase in err


def test_bad_step_and_non_number(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--dt", "0.03"]) == 2
    assert "--dt" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([*BASE[:3], "heavy", *BASE[4:]])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_demo_writes_summary_and_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--out", str(tmp_path), "--depth", "200"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["result"] == "pass" and summary["max_depth_m"] >= 200.0
    assert (tmp_path / "report.png").stat().st_size > 10_000
    assert str(tmp_path / "summary.json") in capsys.readouterr().out
    assert main(["demo", "--out", str(tmp_path / "x"), "--depth", "9000"]) == 2
    assert not (tmp_path / "x").exists()  # nothing half-written

"""``duv sim open-loop``, ``duv sim argo-dive`` and ``duv demo``: figures out, bad values rejected (one line,
exit 2), and ``duv demo`` the same run as ``make demo``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools.cli import build_parser, demo_cmd, main, run_cmd

ROOT = Path(__file__).resolve().parents[1]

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


def test_argo_dive_writes_summary_and_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "argo-dive", "--out", str(tmp_path), "--depth", "200"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["result"] == "pass" and summary["max_depth_m"] >= 200.0
    assert (tmp_path / "report.png").stat().st_size > 10_000
    assert str(tmp_path / "summary.json") in capsys.readouterr().out
    assert main(["sim", "argo-dive", "--out", str(tmp_path / "x"), "--depth", "9000"]) == 2
    assert not (tmp_path / "x").exists()  # nothing half-written


def test_demo_is_duv_run_of_the_paper_mission_like_make_demo(tmp_path: Path) -> None:
    parser = build_parser()
    default = parser.parse_args(["demo"])
    run_args = parser.parse_args(demo_cmd.run_argv(default))
    assert run_args.func is run_cmd.run
    assert Path(run_args.mission) == ROOT / "missions" / "paper_dual_mode.toml"
    assert run_args.out == Path("out/paper_dual_mode") and run_args.seed == 0 and not run_args.quiet
    chosen = parser.parse_args(["demo", "--out", str(tmp_path), "--seed", "3", "--quiet"])
    run_args = parser.parse_args(demo_cmd.run_argv(chosen))
    assert run_args.out == tmp_path and run_args.seed == 3 and run_args.quiet
    makefile = (ROOT / "Makefile").read_text()
    assert "OUT     ?= out/paper_dual_mode" in makefile and "$(BIN)/duv demo --out $(OUT)" in makefile

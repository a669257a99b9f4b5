"""``duv campaign``: seeded cases from factors, on Dask, identical for 1 and 2 workers, resumable."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from tools.campaign.runner import TIMING_COLUMNS
from tools.campaign.spec import load_campaign, run_seed
from tools.cli import main
from userinput.errors import ConfigError

CI = "campaigns/ci.toml"


def _write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_grid_expansion_order_and_derived_seeds():
    camp = load_campaign(CI)
    assert [c.case for c in camp.cases] == ["c00000", "c00001", "c00002", "c00003"]
    assert [c.factors["plant.offset.buoyancy_kg"] for c in camp.cases] == [0.0, 0.0, 0.15, 0.15]
    assert [c.seed for c in camp.cases[:2]] == [run_seed(7, 0), run_seed(7, 1)]
    assert run_seed(7, 0) != run_seed(8, 0) and run_seed(7, 0) != run_seed(7, 1)
    cmd = camp.cases[2].command("out/x", camp.bus)
    assert "--set plant.offset.buoyancy_kg=0.15" in cmd and f"--seed {camp.cases[2].seed}" in cmd


def test_random_sampling_is_seeded(tmp_path: Path):
    text = (
        'name = "r"\nbase = "missions/argo_shallow.toml"\nseed = 3\n[sampling]\nkind = "random"\ncases = 20\n'
        '[factors]\n"ocean.current.speed_mps" = [0.0, 0.1, 0.2, 0.3]\ncontroller = ["pid", "backstepping"]\n'
    )
    a = load_campaign(_write(tmp_path, text))
    b = load_campaign(_write(tmp_path, text, "d.toml"))
    assert [c.factors for c in a.cases] == [c.factors for c in b.cases]
    assert len({c.factors["ocean.current.speed_mps"] for c in a.cases}) > 1


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ('[factors]\n"plant.scale.hydro_lateral" = [0.7, 99.0]\n', "plant.scale.hydro_lateral"),
        ('[factors]\ncontroller = ["lqr"]\n', "factors.controller"),
        ("[factors]\nseeds = [1]\n", "factors.seeds"),
        ("[factors]\nseed = []\n", "factors.seed"),
        ('[factors]\nscenario = ["scenarios/nope.toml"]\n', "factors.scenario"),
        ('[sampling]\nkind = "lhs"\n', "sampling.kind"),
    ],
)
def test_bad_campaign_names_the_field(tmp_path: Path, body: str, field: str):
    path = _write(tmp_path, f'name = "b"\nbase = "missions/argo_shallow.toml"\n{body}')
    with pytest.raises(ConfigError) as err:
        load_campaign(path)
    assert field in str(err.value)


def _comparable(out: Path) -> pd.DataFrame:
    frame = pd.read_parquet(out / "results.parquet")
    frame = frame.drop(columns=list(TIMING_COLUMNS))
    for col in ("run_dir", "command"):
        frame[col] = frame[col].str.replace(str(out.resolve()), "OUT", regex=False)
    return frame


@pytest.mark.slow  # the campaign three times on Dask: ~50 CPU seconds
def test_campaign_identical_for_one_and_two_workers_and_resumes(tmp_path: Path, capsys):
    one, two = tmp_path / "one", tmp_path / "two"
    assert main(["campaign", CI, "--out", str(one), "--workers", "1", "--quiet"]) == 0
    assert main(["campaign", CI, "--out", str(two), "--workers", "2", "--quiet"]) == 0
    a, b = _comparable(one), _comparable(two)
    pd.testing.assert_frame_equal(a, b)
    assert list(a["result"]) == ["pass"] * 4
    assert {"case", "plant.offset.buoyancy_kg", "seed", "result", "run_dir"} <= set(a.columns)
    assert "check.max_depth.value" in a.columns and "check.max_depth.ok" in a.columns
    # the heavier hull dives deeper: the factor reached the plant
    depth = a.groupby("plant.offset.buoyancy_kg")["check.max_depth.value"].mean()
    assert depth[0.15] > depth[0.0]
    for run_dir in a["run_dir"]:
        assert (Path(run_dir.replace("OUT", str(one.resolve()))) / "summary.json").exists()
    summary = json.loads((one / "summary.json").read_text())
    assert summary["pass"] == 4 and summary["by_factor"]["seed"]["0"]["pass_rate"] == 1.0
    assert (one / "report.png").stat().st_size > 10_000

    # an interrupted campaign: one case never finished; the same command runs only that one
    (two / "cases" / "c00002.json").unlink()
    shutil.rmtree(two / "runs" / "c00002")
    capsys.readouterr()
    assert main(["campaign", CI, "--out", str(two), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "3 finished earlier, 1 to run" in err
    pd.testing.assert_frame_equal(_comparable(two), b)


def test_a_case_that_raises_is_an_error_row_and_the_rest_run(tmp_path: Path):
    broken = _write(
        tmp_path, 'name = "x"\nmission = "missions/argo_shallow.toml"\n[[fault]]\nkind = "warp"\n', "s.toml"
    )
    camp = _write(
        tmp_path,
        f'name = "e"\nbase = "missions/argo_shallow.toml"\nbus = "lockstep"\n'
        f'[factors]\nscenario = ["{broken}", "scenarios/../missions/argo_shallow.toml"]\n',
    )
    out = tmp_path / "out"
    assert main(["campaign", str(camp), "--out", str(out), "--workers", "1", "--quiet"]) == 1
    frame = pd.read_parquet(out / "results.parquet")
    assert list(frame["result"]) == ["error", "pass"]
    assert "s.toml: field 'expect'" in (out / "errors" / "c00000.txt").read_text()
    assert "c00000" in (out / "failures.txt").read_text()


def test_resume_into_another_campaigns_directory_is_refused(tmp_path: Path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "campaign.json").write_text(json.dumps({"name": "other", "digest": "0"}))
    assert main(["campaign", CI, "--out", str(out), "--quiet"]) == 2
    assert "holds another campaign" in capsys.readouterr().err

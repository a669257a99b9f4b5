"""The fields benchmark suite (issue 32, item 3): it runs, its ocean variants change the truth, and
``duv fields`` scores a run against the ocean the run was made in (ocean.json), not the default one."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from sim.ocean import Ocean, OceanConfig
from sim.ocean_config import load_run_ocean
from tools.bench import available, fields_suite
from tools.bench.fields_suite import (
    VARIANTS,
    DataSet,
    datasets,
    main,
    markdown_table,
    ocean_of,
    run_suite,
    write_synthetic_run,
)
from tools.fields.pipeline import run_fields

pytestmark = pytest.mark.slow  # two reconstructions (~30 s each on the shared 2 cores)

#: The 18 h window of two vehicles, in the small strong eddy: a short record, so the test is quick.
EDDY_18H = DataSet(
    "eddy_18h",
    "variant",
    "18 h, synthetic, seed 0, small strong eddy",
    "truth",
    seed=0,
    days=1.55,
    window_s=(69_120.0, 133_920.0),
    ocean=VARIANTS["eddy_small_strong"],
)


def test_every_variant_changes_the_truth() -> None:
    x = np.linspace(-15_000.0, 15_000.0, 9)
    xx, yy, zz = np.meshgrid(x, x, np.array([50.0, 150.0, 400.0]), indexing="ij")
    base = Ocean(OceanConfig(), seed=0).truth_fields(xx, yy, zz, 250_000.0)["temperature_c"]
    for name in VARIANTS:
        cfg = ocean_of(DataSet(name, "variant", name, "truth", seed=0, ocean=VARIANTS[name]))
        assert cfg != OceanConfig()
        t = Ocean(cfg, seed=0).truth_fields(xx, yy, zz, 250_000.0)["temperature_c"]
        assert np.sqrt(np.mean((t - base) ** 2)) > 0.05, name  # degC: more than the fields' own errors


def test_fields_truth_is_the_run_ocean_not_the_default(tmp_path: Path) -> None:
    run = tmp_path / "run"
    cfg = write_synthetic_run(EDDY_18H, run)
    assert load_run_ocean(run) == cfg and cfg.eddy_radius_m == 20_000.0
    m = run_fields(run, tmp_path / "fields", shape=(8, 8, 12), cross_validation=False)
    with xr.open_dataset(tmp_path / "fields" / "fields.nc", decode_times=False) as ds:
        est = ds["temperature"].values[0]  # (depth, x, y)
        z, xg, yg, t = ds["depth"].values, ds["x"].values, ds["y"].values, float(ds["time"].values[0])
    zz, xx, yy = np.meshgrid(z, xg, yg, indexing="ij")

    def rmse(ocean: Ocean) -> float:
        return float(np.sqrt(np.mean((est - ocean.truth_fields(xx, yy, zz, t)["temperature_c"]) ** 2)))

    block = m["truth"]["temperature_c"]
    scored = block["default"]["rmse"] if "default" in block else block["kriging"]["rmse"]
    against_variant = rmse(Ocean(cfg, seed=0))
    against_default = rmse(Ocean(seed=0))
    # the old rebuild, Ocean(seed), would have scored against_default
    assert scored == pytest.approx(against_variant, rel=1e-9)
    assert abs(against_default - against_variant) > 0.2 * against_variant


def test_suite_runs_and_writes_its_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = run_suite([EDDY_18H], (6, 6, 8), workers=1)
    assert [r["name"] for r in rows] == ["eddy_18h"]
    for var in ("temperature_c", "salinity_psu"):
        fig = rows[0][var]
        assert all(np.isfinite(fig[k]) and fig[k] > 0.0 for k in ("default", "idw", "nearest"))
        assert 0.0 <= fig["coverage_95"] <= 1.0
    table = markdown_table(rows)
    assert table.count("\n") == 3 and "| 18 h, synthetic, seed 0, small strong eddy | truth grid |" in table
    # the quick suite has one data set per family; the full one every family's sets
    quick = datasets(quick=True)
    assert sorted(d.family for d in quick) == ["real", "trial", "variant"]
    full = datasets(quick=False)
    assert {d.name for d in full} >= {
        "trial_3h",
        "synthetic_week_s21",
        "variant_sargasso_sea",
        "argo_6900388_40",
    }
    # the held-out sets of the last round (added before its changes, run only at the end)
    held = {d.name: d.seed for d in full if d.family == "held_out"}
    assert held == {"heldout_18h_s8": 8, "heldout_week_s5": 5, "heldout_week_s11": 11}
    # and this round's (added before the calibration changes, run only at the end)
    new = {d.name: d.seed for d in full if d.family == "held_out_new"}
    assert new == {"new_heldout_18h_s12": 12, "new_heldout_week_s13": 13, "new_heldout_week_s17": 17}
    # and the third round's (added before the snapshot error model, run only at the end)
    third = {d.name: d.seed for d in full if d.family == "held_out_3c"}
    assert third == {"heldout3c_18h_s16": 16, "heldout3c_week_s19": 19, "heldout3c_week_s23": 23}
    # and the fourth round's (added before the configuration-aware error model, run only at the end)
    fourth = {d.name: d.seed for d in full if d.family == "held_out_3d"}
    assert fourth == {"heldout3d_18h_s20": 20, "heldout3d_week_s27": 27, "heldout3d_week_s31": 31}
    # and the fifth round's (added before its changes, run only at the end)
    fifth = {d.name: d.seed for d in full if d.family == "held_out_3e"}
    assert fifth == {"heldout3e_18h_s24": 24, "heldout3e_week_s35": 35, "heldout3e_week_s39": 39}
    # and the sixth round's (added before its changes, run only at the end)
    sixth = {d.name: d.seed for d in full if d.family == "held_out_3f"}
    assert sixth == {"heldout3f_18h_s28": 28, "heldout3f_week_s43": 43, "heldout3f_week_s47": 47}
    # no ocean seed serves two rounds (a seen seed is not held out)
    seeds = [d.seed for d in full if d.family.startswith("held_out")]
    assert len(seeds) == len(set(seeds)) and not set(seeds) & {0, 3, 21}
    # each round's held-out rows in a table of their own, the newest last
    fams = (
        "trial", "held_out_3f", "held_out_3e", "held_out_3d", "held_out_3c", "held_out_new", "held_out",
    )  # fmt: skip
    mixed = [{**rows[0], "family": f, "what": f"row {f}"} for f in fams]
    tables = markdown_table(mixed)
    assert tables.index("row trial") < tables.index("Held out:") < tables.index("row held_out |")
    assert tables.index("row held_out |") < tables.index("New held out") < tables.index("row held_out_new")
    assert tables.index("row held_out_new") < tables.index("round 3c") < tables.index("row held_out_3c")
    assert tables.index("row held_out_3c") < tables.index("round 3d") < tables.index("row held_out_3d")
    assert tables.index("row held_out_3d") < tables.index("round 3e") < tables.index("row held_out_3e")
    assert tables.index("row held_out_3e") < tables.index("round 3f") < tables.index("row held_out_3f")
    assert "fields_suite" in available()
    # bad input: one line, exit 2
    assert main(["--only", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--only" in err[0] and "synthetic_week_s0" in err[0]
    assert main(["--grid", "2,2"]) == 2


def test_suite_cli_writes_json_and_markdown(tmp_path: Path) -> None:
    out = tmp_path / "out"
    # the real glider set alone: cross-validation only, no truth
    assert main(["--quick", "--only", "glider_dfo_eva035", "--grid", "6,6,8", "--out", str(out)]) == 0
    doc = json.loads((out / "suite.json").read_text())
    row = doc["rows"][0]
    assert row["scoring"] == "leave-one-profile-out CV" and row["casts"] == 22
    assert (out / "suite.md").read_text().startswith("| data set |")
    assert (out / ".duv-output").is_file()  # marked ours: a second run may write there again
    assert main(["--quick", "--only", "glider_dfo_eva035", "--grid", "6,6,8", "--out", str(out)]) == 0


def test_out_and_keep_that_are_not_ours_are_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A suite runs ~12 minutes: a bad --out or --keep is one line and exit 2 at once, nothing replaced."""
    a_file = tmp_path / "notes.txt"
    a_file.write_text("mine\n")
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "chapter1.tex").write_text("mine\n")

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("a data set was scored before the output was checked")

    monkeypatch.setattr(fields_suite, "score_dataset", no_work)
    for option, path in (("--out", a_file), ("--keep", foreign), ("--out", foreign)):
        assert main(["--quick", "--only", "glider_dfo_eva035", option, str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and option in err[0], err
    assert a_file.read_text() == "mine\n" and sorted(p.name for p in foreign.iterdir()) == ["chapter1.tex"]

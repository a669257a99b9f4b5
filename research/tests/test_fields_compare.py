"""The comparison's five-instant grid score (round 6): the grids, their instants and their truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from research.fields.compare import INSTANTS, instant_grids, markdown
from research.fields.compare import main as compare_main
from sim.ocean import Ocean
from tools.fields.profiles import bin_profiles
from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
from tools.fields.synthetic import synthetic_samples


def test_the_instant_grids_span_the_run_and_carry_the_truth_at_their_own_time() -> None:
    b = bin_profiles(synthetic_samples(0, days=2.0, profiles=(4, 4), depths_m=(300.0, 300.0)))
    grids = instant_grids(b, (4, 4, 5), seed=0)
    t0, t1 = float(b.t_s.min()), float(b.t_s.max())
    assert [g.t_s for g, _ in grids] == [t0 + f * (t1 - t0) for f in INSTANTS]
    g, truth = grids[0]
    x, y, z = g.points()
    expect = Ocean(seed=0).truth_fields(x, y, z, g.t_s)["temperature_c"]
    np.testing.assert_array_equal(truth["temperature_c"], expect)
    # the field moves between the instants (the tide and the eddy): the five grids are not one
    assert not np.allclose(grids[0][1]["temperature_c"], grids[-1][1]["temperature_c"])


def test_the_table_shows_the_five_instant_column_for_both_variables() -> None:
    cell = {"grid_rmse": 0.2, "grid5_rmse": 0.15, "cv_rmse": 0.1}
    text = markdown({"rows": {"idw": {"temperature_c": cell, "salinity_psu": cell}}})
    header, _rule, row = text.splitlines()
    assert header.count("5 instants") == 2
    assert row == "| idw | 0.2000 | 0.1500 | 0.1000 | 0.20000 | 0.15000 | 0.10000 |"


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["--grid", "20,x,50"], "--grid"),
        (["--grid", "1,20,50"], "--grid"),
        (["--only", "kriging-deluxe"], "--only"),
    ],
)
def test_bad_arguments_give_one_line_exit_2_and_write_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], field: str
) -> None:
    run = tmp_path / "run"
    run.mkdir()
    s = synthetic_samples(0, profiles=(3, 3))
    write_ctd_csv(run / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
    (run / "fleet.json").write_text(json.dumps({"seed": 0}))
    assert compare_main([str(run), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and field in err
    assert sorted(p.name for p in run.iterdir()) == ["ctd.csv", "fleet.json"]

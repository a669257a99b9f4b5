"""`duv fields` end to end on synthetic casts sampled from the ocean truth; bad input: one line, exit 2."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import gsw
import numpy as np
import pytest
import rerun.chunk as rrc
import xarray as xr

from tools.cli import main
from tools.fields.pipeline import run_fields
from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
from tools.fields.synthetic import synthetic_samples
from tools.gcs.rrd_read import entity_paths, has_blueprint

#: The run's Rerun recording id, as a fleet run writes it into fleet.json.
REC_ID = "51adb126-ae26-5136-8df6-4875d2bb528d"

# The shared run: two days of synthetic casts kriged on a 14 x 14 x 30 grid (~60 CPU seconds).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("synrun")
    s = synthetic_samples(seed=5, days=2.0, profiles=(6, 8), depths_m=(400.0, 300.0), side_m=15_000.0)
    write_ctd_csv(d / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
    vehicles = [{"system_id": 1, "name": "DUV1"}, {"system_id": 2, "name": "DUV2"}]
    (d / "fleet.json").write_text(json.dumps({"seed": 5, "recording_id": REC_ID, "vehicles": vehicles}))
    return d


@pytest.fixture(scope="module")
def metrics(run_dir: Path) -> dict[str, Any]:
    return run_fields(run_dir, shape=(14, 14, 30))


def test_outputs_exist_and_fields_nc_is_cf(run_dir: Path, metrics: dict[str, Any]) -> None:
    out = run_dir / "fields"
    names = ("fields.nc", "profiles.nc", "profiles.csv", "metrics.json", "fields.rrd")
    figures = ("sections.png", "isosurfaces.png", "errors.png", "unconstrained.png")
    for name in names + figures:
        assert (out / name).stat().st_size > 0, name
    with xr.open_dataset(out / "fields.nc") as ds:
        assert ds.attrs["Conventions"].startswith("CF-")
        for v in ("temperature", "salinity", "conductivity"):
            assert ds[v].dims == ("time", "depth", "x", "y")
            assert ds[v].shape == (1, 30, 14, 14)
            assert ds[f"{v}_kriging_variance"].min() >= 0.0
            # the std is a CF ancillary variable of the field: named there, a standard_error of its quantity
            std = ds[f"{v}_kriging_std"]
            assert f"{v}_kriging_std" in ds[v].attrs["ancillary_variables"].split()
            assert std.attrs["standard_name"] == ds[v].attrs["standard_name"] + " standard_error"
            assert std.attrs["units"] == ds[v].attrs["units"]
            np.testing.assert_allclose(std.values**2, ds[f"{v}_kriging_variance"].values, rtol=1e-6)
        assert ds["temperature"].attrs["standard_name"] == "sea_water_temperature"
        assert ds["depth"].attrs["positive"] == "down"
        assert np.isfinite(ds["temperature"]).all()
    assert metrics["casts"] == 28  # 14 Argo dives, a descent and an ascent each


def test_water_column_samples_are_counted_from_ctd_csv(run_dir: Path, metrics: dict[str, Any]) -> None:
    depth = np.genfromtxt(run_dir / "ctd.csv", delimiter=",", names=True)["depth_m"]
    assert metrics["samples_below_50m"] == int((depth > 50.0).sum()) > 0
    assert sum(metrics["samples_below_50m_by_vehicle"].values()) == metrics["samples_below_50m"]


def test_coverage_and_unconstrained_share_are_reported(metrics: dict[str, Any]) -> None:
    for name in ("temperature_c", "salinity_psu"):
        cov = metrics["truth"][name]["coverage_95"]
        assert 0.0 <= cov["all"] <= 1.0
        # no node well sampled (a residual the model decorrelates within minutes): NaN, said so by the count
        assert 0.0 <= cov["well_sampled"] <= 1.0 or (
            math.isnan(cov["well_sampled"]) and cov["n_well_sampled"] == 0
        )
        assert 0.0 <= metrics["lopo_cv"][name]["kriging"]["coverage_95"] <= 1.0
        assert 0.0 <= metrics["unconstrained"][name]["share_of_grid"] <= 1.0
    # 14 dives on two small triangles inside a larger grid: some of the temperature is constrained, some not
    # (the salinity's residual after its tide decorrelates within ~10 min, so none of its grid is)
    assert 0.0 < metrics["unconstrained"]["temperature_c"]["share_of_grid"] < 1.0


def test_fields_rrd_joins_the_runs_recording(run_dir: Path, metrics: dict[str, Any]) -> None:
    path = run_dir / "fields" / "fields.rrd"
    (store,) = rrc.RrdReader(str(path)).recordings()
    assert (store.application_id, store.recording_id) == ("duv", REC_ID)
    entities = entity_paths(path)
    assert "/fields/ctd_bins" in entities
    meshes = {e for e in entities if "/iso_" in e}
    assert len(meshes) == len(metrics["isosurfaces"]) > 0
    for name in ("temperature_c", "salinity_psu"):  # the figures' views and the unconstrained regions
        assert f"/fields/sections/{name}/north_section" in entities
        assert sum(1 for e in entities if e.startswith(f"/fields/sections/{name}/slice_")) == 3
        assert f"/fields/unconstrained/{name}/nodes" in entities
        assert f"/fields/unconstrained/{name}/column_share_map" in entities
    assert has_blueprint(path)


def test_profiles_nc_is_a_consistent_ragged_array(run_dir: Path) -> None:
    with xr.open_dataset(run_dir / "fields" / "profiles.nc") as ds:
        assert ds.attrs["featureType"] == "profile"
        assert int(ds["row_size"].sum()) == ds.sizes["obs"]
        assert ds.sizes["profile"] == 28
        assert set(np.unique(ds["platform_id"].values)) == {1, 2}


def test_reconstruction_is_close_to_the_truth_and_cross_validated(metrics: dict[str, Any]) -> None:
    tr = metrics["truth"]["temperature_c"]
    # the field varies by degrees over the grid (mostly with depth); the kriged error is a small fraction
    assert tr["kriging"]["rmse"] < 0.1 * tr["truth_std"]["rmse"]
    assert abs(tr["kriging"]["bias"]) < 0.5 * tr["kriging"]["rmse"] + 0.01
    # where the kriging variance says the data constrain the field, the error is smaller than overall
    assert tr["kriging_well_sampled"]["rmse"] < tr["kriging"]["rmse"]
    cv = metrics["lopo_cv"]
    for name in ("temperature_c", "salinity_psu"):
        assert set(cv[name]) == {"kriging", "idw", "nearest_profile"}
        assert cv[name]["kriging"]["n"] == metrics["bins"]
    assert metrics["isosurfaces"], "no isosurface at the default levels"


def test_metrics_name_each_variables_method_and_its_blocked_cv_scores(metrics: dict[str, Any]) -> None:
    for name in ("temperature_c", "salinity_psu"):
        cv = metrics["cv"][name]
        combined = {k: v["grid_like_rmse"] for k, v in cv["blocked"]["combined"].items()}
        assert set(combined) == {"kriging", "idw", "nearest_profile"}
        for kind in ("space", "time"):
            assert set(cv["blocked"][kind]) == set(combined)
        # the shipped field is never behind IDW by its own score (unless continuity forced a baseline)
        assert combined[cv["chosen"]] <= combined["idw"] or "continuity" in cv["choice_note"]
        assert metrics["estimator"]["chosen"][name] == cv["chosen"] == metrics["truth"][name]["chosen"]
        # the continuity rule: a kriging field that fails the measure ships only if no baseline passes it
        cont = metrics["continuity"][name]
        if cv["chosen"] == "kriging" and not cont["default"]["holds"]:
            assert not any(cont[m]["holds"] for m in ("idw", "nearest_profile"))
        assert set(cont) == {"default", "kriging", "idw", "nearest_profile"}
        assert metrics["variogram"][name]["variance_factor"] > 0.0


def test_variance_is_small_at_the_data_and_large_far_away(run_dir: Path) -> None:
    with xr.open_dataset(run_dir / "fields" / "fields.nc") as ds:
        v = ds["temperature_kriging_variance"].values[0]
    assert v.min() < 0.2 * v.max()


def _cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    err = capsys.readouterr().err.strip()
    return code, err


def test_bad_input_gives_one_line_and_exit_2(
    tmp_path: Path, run_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    code, err = _cli(["fields", str(empty)], capsys)
    assert code == 2 and "ctd.csv" in err and len(err.splitlines()) == 1
    header_only = tmp_path / "header_only"
    header_only.mkdir()
    (header_only / "ctd.csv").write_text(",".join(CTD_COLUMNS) + "\n")
    code, err = _cli(["fields", str(header_only)], capsys)
    assert code == 2 and "no CTD samples" in err and len(err.splitlines()) == 1
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "ctd.csv").write_text(",".join(CTD_COLUMNS) + "\n1,0,0,0,18,116,10,99,4,10,0,0\n")
    code, err = _cli(["fields", str(bad)], capsys)
    assert code == 2 and "temperature_c" in err
    code, err = _cli(["fields", str(run_dir), "--time", "1e9", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--time" in err and not (tmp_path / "x").exists()
    code, err = _cli(["fields", str(run_dir), "--depth", "0,5000", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--depth" in err
    code, err = _cli(["fields", str(run_dir), "--grid", "10,10"], capsys)
    assert code == 2 and "--grid" in err
    code, err = _cli(["fields", str(run_dir), "--grid", "1,10,10"], capsys)
    assert code == 2 and "NX" in err
    code, err = _cli(["fields", str(run_dir), "--estimator", "kriging", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--estimator" in err and "sk-blocked-cv" in err and not (tmp_path / "x").exists()
    code, err = _cli(["fields", str(run_dir), "--workers", "0", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--workers" in err and len(err.splitlines()) == 1


def test_true_positions_need_the_truth_track(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = run_dir.parent / "no_truth"
    code, err = _cli(["fields", str(run_dir), "--positions", "true", "--out", str(out)], capsys)
    assert code == 2 and "trace_1.csv" in err and len(err.splitlines()) == 1
    code, err = _cli(["fields", str(run_dir), "--positions", "gps", "--out", str(out)], capsys)
    assert code == 2 and "reported, true" in err
    assert not out.exists()


def test_conductivity_is_derived_from_the_kriged_temperature_and_salinity(
    run_dir: Path, metrics: dict[str, Any]
) -> None:
    with xr.open_dataset(run_dir / "fields" / "fields.nc") as ds:
        t, sp, c = (ds[v].values[0] for v in ("temperature", "salinity", "conductivity"))
        depth = ds["depth"].values
        assert "TEOS-10" in ds["conductivity"].attrs["comment"]
    lat = float(np.mean(np.genfromtxt(run_dir / "ctd.csv", delimiter=",", names=True)["lat_deg"]))
    p = np.broadcast_to(gsw.p_from_z(-depth, lat)[:, None, None], t.shape)
    np.testing.assert_allclose(c, gsw.C_from_SP(sp, t, p) / 10.0, rtol=1e-12)
    # not kriged: no variogram of its own; as unconstrained as the less constrained of T and S
    assert set(metrics["variogram"]) == {"temperature_c", "salinity_psu"}
    shares = [metrics["unconstrained"][n]["share_of_grid"] for n in ("temperature_c", "salinity_psu")]
    assert metrics["unconstrained"]["conductivity_s_per_m"]["share_of_grid"] >= max(shares)

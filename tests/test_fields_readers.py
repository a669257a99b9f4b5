"""Readers for real data (tools.fields.readers): IOOS Glider DAC, OG1, Argo *_prof.nc, ctd.csv.

The real files in tests/data/fields (README.md there: sources and licences) are read as published; the
synthetic ones are written here to pin one rule each (a QC flag, a unit, a data mode). A bad file is one
line on stderr naming the file and what is missing, exit 2, nothing written.
"""

from __future__ import annotations

import json
from pathlib import Path

import gsw
import numpy as np
import pytest
import xarray as xr

from tools.cli import main
from tools.fields.pipeline import run_fields
from tools.fields.readers import EPOCH, MIN_PRESSURE_DBAR, load_files, read_file
from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
from tools.fields.synthetic import synthetic_samples
from userinput.errors import ConfigError

DATA = Path(__file__).parent / "data" / "fields"
GLIDER = DATA / "dfo-eva035-20190718-ctd.nc"
NGDAC_PROFILE = DATA / "ru29-20140101T0942.nc"
ARGO = DATA / "6900388_prof-ctd.nc"


def _og1(path: Path, *, cndc_units: str = "mS cm-1", depth_only: bool = False, n: int = 400) -> dict:
    """A small OG1 file: one glider yo (down to 200 m and up), conductivity in ``cndc_units``."""
    t = 1.6e9 + 2.0 * np.arange(n)
    z = 200.0 * (1.0 - np.abs(np.linspace(-1.0, 1.0, n)))  # 0 -> 200 -> 0 m
    lat = np.full(n, 40.0)
    p = np.asarray(gsw.p_from_z(-z, lat))
    temp = 20.0 - 0.05 * z
    sp = np.full(n, 35.0)
    c = np.asarray(gsw.C_from_SP(sp, temp, p))  # mS/cm
    factor = {"mS cm-1": 1.0, "S m-1": 0.1}[cndc_units]
    qc = np.ones(n, dtype=np.int8)
    qc[100] = 4  # one bad temperature
    v: dict = {
        "TIME": (
            "N_MEASUREMENTS",
            t,
            {"units": "seconds since 1970-01-01T00:00:00Z", "calendar": "gregorian"},
        ),
        "LATITUDE": ("N_MEASUREMENTS", lat, {"units": "degrees_north"}),
        "LONGITUDE": ("N_MEASUREMENTS", np.full(n, -70.0), {"units": "degrees_east"}),
        "TEMP": ("N_MEASUREMENTS", temp, {"units": "Celsius"}),
        "TEMP_QC": ("N_MEASUREMENTS", qc, {"flag_values": np.arange(10, dtype=np.int8)}),
        "CNDC": ("N_MEASUREMENTS", c * factor, {"units": cndc_units}),
    }
    if depth_only:
        v["DEPTH"] = ("N_MEASUREMENTS", z, {"units": "m", "positive": "down"})
    else:
        v["PRES"] = ("N_MEASUREMENTS", p, {"units": "dbar"})
    xr.Dataset(v, attrs={"Conventions": "CF-1.10, OG-1.0", "platform_id": "og-glider"}).to_netcdf(path)
    return {"t": t, "p": p, "sp": sp, "temp": temp, "qc": qc}


def _argo(path: Path) -> None:
    """A 3-profile Argo file: profile 0 in D mode (adjusted values differ), 1 in R mode, 2 with a bad JULD_QC;
    one PSAL level of profile 0 flagged 4 and one of profile 1 with a bad POSITION_QC... (see the asserts)."""
    n_prof, n_lev = 3, 5
    pres = np.tile(np.array([5.0, 50.0, 100.0, 150.0, 200.0]), (n_prof, 1))
    temp = np.tile(np.array([20.0, 18.0, 15.0, 12.0, 10.0]), (n_prof, 1))
    psal = np.full((n_prof, n_lev), 35.0)
    psal_adj = psal + 0.1
    qc = np.full((n_prof, n_lev), b"1", dtype="S1")
    psal_adj_qc = qc.copy()
    psal_adj_qc[0, 2] = b"4"
    xr.Dataset(
        {
            "PLATFORM_NUMBER": ("N_PROF", np.array([b"1234567 "] * n_prof, dtype="S8")),
            "DATA_MODE": ("N_PROF", np.array([b"D", b"R", b"R"], dtype="S1")),
            "JULD": (
                "N_PROF",
                np.array([25000.0, 25010.0, 25020.0]),
                {"units": "days since 1950-01-01 00:00:00 UTC"},
            ),
            "JULD_QC": ("N_PROF", np.array([b"1", b"1", b"4"], dtype="S1")),
            "LATITUDE": ("N_PROF", np.array([10.0, 10.1, 10.2]), {"units": "degree_north"}),
            "LONGITUDE": ("N_PROF", np.array([150.0, 150.1, 150.2]), {"units": "degree_east"}),
            "POSITION_QC": ("N_PROF", np.array([b"1", b"2", b"1"], dtype="S1")),
            "PRES": (("N_PROF", "N_LEVELS"), pres, {"units": "decibar"}),
            "PRES_QC": (("N_PROF", "N_LEVELS"), qc),
            "PRES_ADJUSTED": (("N_PROF", "N_LEVELS"), pres, {"units": "decibar"}),
            "PRES_ADJUSTED_QC": (("N_PROF", "N_LEVELS"), qc),
            "TEMP": (("N_PROF", "N_LEVELS"), temp, {"units": "degree_Celsius"}),
            "TEMP_QC": (("N_PROF", "N_LEVELS"), qc),
            "TEMP_ADJUSTED": (("N_PROF", "N_LEVELS"), temp, {"units": "degree_Celsius"}),
            "TEMP_ADJUSTED_QC": (("N_PROF", "N_LEVELS"), qc),
            "PSAL": (("N_PROF", "N_LEVELS"), psal, {"units": "psu"}),
            "PSAL_QC": (("N_PROF", "N_LEVELS"), qc),
            "PSAL_ADJUSTED": (("N_PROF", "N_LEVELS"), psal_adj, {"units": "psu"}),
            "PSAL_ADJUSTED_QC": (("N_PROF", "N_LEVELS"), psal_adj_qc),
        }
    ).to_netcdf(path)


def test_real_glider_trajectory_file_gives_its_22_profiles_without_surface_samples() -> None:
    d = load_files([GLIDER])
    s = d.samples
    assert d.files[0]["format"] == "ngdac" and d.files[0]["platform"] == "dfo-eva035"
    assert (
        int(d.cast.max()) + 1 == 22
    )  # the published deployment: 22 profiles (no profile_id: turning points)
    assert s.pressure_dbar.min() >= MIN_PRESSURE_DBAR
    assert d.files[0]["dropped"]["out of the water (pressure < 0.5 dbar)"] > 0
    with xr.open_dataset(GLIDER) as ds:
        sal = ds.salinity.values
        kept = np.isfinite(sal) & (ds.pressure.values >= MIN_PRESSURE_DBAR)
        # salinity (units "1e-3") is the file's, not recomputed; conductivity already S/m
        assert np.allclose(np.sort(s.salinity_psu), np.sort(sal[kept]))
        assert np.isclose(
            s.t_s.min() + EPOCH.timestamp(), float(ds.time.values[kept].min().astype("int64")) / 1e9
        )


def test_real_ngdac_profile_file_is_one_cast_and_unset_qc_flags_count_as_no_qc() -> None:
    (d,) = read_file(NGDAC_PROFILE)
    with xr.open_dataset(NGDAC_PROFILE, decode_times=False) as ds:
        assert np.isnan(ds.temperature_qc.values).all()  # every flag is the fill value in this file
        p = ds.pressure.values
        n_valid = int((np.isfinite(p) & (p >= MIN_PRESSURE_DBAR) & np.isfinite(ds.temperature.values)).sum())
    assert d.fmt == "ngdac" and d.profile is not None and np.unique(d.profile).size == 1
    assert 0 < d.unix_s.size <= n_valid


def test_argo_uses_adjusted_values_in_delayed_mode_and_honours_qc(tmp_path: Path) -> None:
    path = tmp_path / "1234567_prof.nc"
    _argo(path)
    (d,) = read_file(path)
    prof0 = d.profile == 0
    assert np.allclose(d.salinity_psu[prof0], 35.1)  # D mode: PSAL_ADJUSTED
    assert np.allclose(d.salinity_psu[d.profile == 1], 35.0)  # R mode: PSAL
    assert prof0.sum() == 4  # the level flagged 4 in PSAL_ADJUSTED_QC is gone
    assert not (d.profile == 2).any()  # JULD_QC 4: the whole profile
    assert d.platform == "1234567"
    assert np.isclose(d.unix_s[prof0][0], (25000.0 - 7305.0) * 86400.0)  # days since 1950 -> unix


def test_real_argo_file_reads_every_good_profile() -> None:
    d = load_files([ARGO])
    with xr.open_dataset(ARGO) as ds:
        n_prof = ds.sizes["N_PROF"]
        modes = ds.DATA_MODE.values.astype("U1")
    assert (modes == "D").any() and (modes == "R").any()
    assert d.meta.vehicles == {1: "6900388"}
    assert 0.9 * n_prof <= int(d.cast.max()) + 1 <= n_prof
    assert np.isfinite(d.samples.conductivity_s_per_m).all()  # derived from PSAL (Argo has none)


def test_og1_conductivity_units_are_converted(tmp_path: Path) -> None:
    ms = _og1(tmp_path / "a.nc", cndc_units="mS cm-1")
    _og1(tmp_path / "b.nc", cndc_units="S m-1")
    (a,) = read_file(tmp_path / "a.nc")
    (b,) = read_file(tmp_path / "b.nc")
    assert a.fmt == "og1" and a.platform == "og-glider"
    assert np.allclose(a.conductivity_s_per_m, b.conductivity_s_per_m)
    assert 3.0 < float(np.median(a.conductivity_s_per_m)) < 7.0  # S/m, not mS/cm
    assert a.unix_s.size == int(((ms["p"] >= MIN_PRESSURE_DBAR) & (ms["qc"] == 1)).sum())  # TEMP_QC 4 dropped
    d = load_files([tmp_path / "a.nc"])
    assert np.allclose(d.samples.salinity_psu, 35.0, atol=1e-6)  # SP from C, T, p (TEOS-10)


def test_og1_depth_without_pressure_becomes_pressure(tmp_path: Path) -> None:
    ref = _og1(tmp_path / "p.nc")
    _og1(tmp_path / "z.nc", depth_only=True)
    (p,) = read_file(tmp_path / "p.nc")
    (z,) = read_file(tmp_path / "z.nc")
    assert np.allclose(p.pressure_dbar, z.pressure_dbar, atol=1e-6)
    assert p.pressure_dbar.max() == pytest.approx(float(ref["p"].max()))


def test_platforms_are_merged_in_name_order_whatever_the_file_order(tmp_path: Path) -> None:
    _og1(tmp_path / "og.nc")
    a = load_files([GLIDER, tmp_path / "og.nc"])
    b = load_files([tmp_path / "og.nc", GLIDER])
    assert a.meta.vehicles == b.meta.vehicles == {1: "dfo-eva035", 2: "og-glider"}
    assert np.array_equal(a.samples.t_s, b.samples.t_s) and np.array_equal(a.cast, b.cast)
    assert int(a.cast.max()) + 1 == 22 + 2  # the OG1 yo is one descent and one ascent


def test_ctd_csv_is_read_as_data_with_one_platform_per_vehicle(tmp_path: Path) -> None:
    s = synthetic_samples(seed=3, days=0.5, profiles=(3, 3), depths_m=(200.0, 150.0), side_m=5_000.0)
    write_ctd_csv(tmp_path / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
    d = load_files([tmp_path / "ctd.csv"])
    assert sorted(d.meta.vehicles) == [1, 2] and d.meta.seed is None
    assert d.samples.n == int((s.pressure_dbar >= MIN_PRESSURE_DBAR).sum())


@pytest.mark.parametrize(
    ("make", "expect"),
    [
        (lambda p: p.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(200)), "cannot be read as NetCDF"),
        (lambda p: p.write_text("not,a,ctd,file\n1,2,3,4\n"), "header"),
        (
            lambda p: xr.Dataset(
                {
                    "time": ("time", [0.0], {"units": "seconds since 1970-01-01"}),
                    "lat": ("time", [1.0]),
                    "lon": ("time", [1.0]),
                    "temperature": ("time", [10.0]),
                }
            ).to_netcdf(p),
            "missing: needs one of pressure, depth",
        ),
        (
            lambda p: xr.Dataset({"x": ("n", [1.0])}).to_netcdf(p),
            "not recognised",
        ),
    ],
    ids=["unreadable", "bad-csv", "no-pressure", "unknown-layout"],
)
def test_bad_file_is_one_line_exit_2_and_nothing_written(
    tmp_path: Path, make, expect: str, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / ("bad.csv" if "csv" in expect or expect == "header" else "bad.nc")
    make(bad)
    out = tmp_path / "out"
    code = main(["fields", str(GLIDER), str(bad), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and str(bad) in err and expect in err, err
    assert not out.exists()


def test_all_samples_flagged_bad_is_no_valid_sample(tmp_path: Path) -> None:
    path = tmp_path / "flagged.nc"
    _og1(path)
    with xr.open_dataset(path) as ds:
        ds2 = ds.load()
    ds2["TEMP_QC"][:] = 4
    ds2.to_netcdf(tmp_path / "all_bad.nc")
    with pytest.raises(ConfigError, match=r"all_bad\.nc.*no valid sample left \(TEMP_QC not good: 400"):
        load_files([tmp_path / "all_bad.nc"])


def test_data_files_need_out_and_reported_positions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["fields", str(GLIDER)]) == 2
    assert "--out" in capsys.readouterr().err
    assert main(["fields", str(GLIDER), "--positions", "true", "--out", str(tmp_path / "o")]) == 2
    assert "needs a run directory" in capsys.readouterr().err
    assert main(["fields", str(GLIDER), str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "not a directory among files" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_external_data_skip_the_truth_and_report_cross_validation(tmp_path: Path) -> None:
    """The pipeline end to end on 12 real Argo profiles: no truth grid, LOPO CV for all three methods."""
    with xr.open_dataset(ARGO, decode_times=False) as ds:
        ds.isel(N_PROF=slice(0, 12)).load().to_netcdf(tmp_path / "argo12.nc")
    m = run_fields([tmp_path / "argo12.nc"], tmp_path / "out", shape=(6, 6, 12))
    assert "truth" not in m and m["seed"] is None
    assert "cross-validation only" in m["truth_scoring"] or "CV only" in m["truth_scoring"]
    for name in ("temperature_c", "salinity_psu"):
        assert set(m["lopo_cv"][name]) >= {"kriging", "idw", "nearest_profile"}
        assert all(np.isfinite(m["lopo_cv"][name][k]["rmse"]) for k in ("kriging", "idw", "nearest_profile"))
    assert m["inputs"][0]["format"] == "argo" and m["casts"] == 12
    written = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert written["inputs"] == m["inputs"] and not (tmp_path / "out" / "ngdac").exists()

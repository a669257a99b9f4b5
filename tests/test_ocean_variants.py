"""The ocean generator's parameters as user input (issue 32, item 3): [ocean] tables of missions and fleets,
a second stratification, the eddy's centre, ocean.json in a run directory, and the default left unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hil.fleet import load_fleet, vehicle_harness
from sim.ocean import Ocean, OceanConfig, OceanSample
from sim.ocean_config import OCEAN_JSON, load_run_ocean, write_ocean_json
from sim.variation import Variation, validate_ocean
from tools.cli import main
from userinput.errors import ConfigError

REPO = Path(__file__).resolve().parents[1]

#: Ocean(seed=3).sample at three points, computed with the code before the generator's parameters were
#: exposed (commit c1b243d): (x, y, z, t) -> (temperature, salinity, density, vertical current).
GOLDEN = (
    ((0.0, 0.0, 150.0, 3600.0),
     (19.00468450076408, 34.530026427844696, 1025.3263442793268, -0.0013949256841442306)),
    ((12000.0, -5000.0, 420.0, 200000.0),
     (10.345985737666334, 34.38184250352726, 1028.3210160966785, -0.0005860296841239329)),
    ((-30000.0, 8000.0, 35.0, 86400.0),
     (28.446014985631255, 33.59698341225095, 1021.346360364138, 0.0012441386715336205)),
)  # fmt: skip


def test_default_ocean_is_the_one_before_the_new_parameters() -> None:
    o = Ocean(seed=3)
    s = OceanSample()
    for point, want in GOLDEN:
        o.sample(*point, s)
        got = (s.temperature_c, s.salinity_psu, s.density_kg_m3, s.current_d_mps)
        # rel 1e-12: the native build may differ in the last bits, nothing more
        assert got == pytest.approx(want, rel=1e-12, abs=1e-15)
    assert o.eddy_center_m(0.0) == pytest.approx((1453.528615126608, 17499.264449743478), rel=1e-12)
    # a variation that sets nothing is the default ocean, field for field
    assert Variation.none().ocean_config() == OceanConfig()


def test_given_eddy_centre_moves_the_eddy_and_keeps_the_seeded_waves() -> None:
    cfg = OceanConfig(eddy_north_m=5_000.0, eddy_east_m=-3_000.0)
    o = Ocean(cfg, seed=3)
    assert o.eddy_center_m(0.0) == (5_000.0, -3_000.0)
    # the placement draws still happen, so the waves (drawn after them) are the default's
    x = np.linspace(-20_000.0, 20_000.0, 7)
    still = Ocean(OceanConfig(eddy_displacement_m=0.0, eddy_surface_temperature_anomaly_c=0.0), seed=3)
    moved = Ocean(
        OceanConfig(
            eddy_displacement_m=0.0,
            eddy_surface_temperature_anomaly_c=0.0,
            eddy_north_m=40_000.0,
            eddy_east_m=0.0,
        ),
        seed=3,
    )
    a = still.displacement_m(x, x, np.full(x.size, 150.0), 5_000.0)["eta_m"]
    b = moved.displacement_m(x, x, np.full(x.size, 150.0), 5_000.0)["eta_m"]
    assert np.array_equal(a, b) and np.ptp(a) > 1.0
    with pytest.raises(ConfigError, match="eddy_east_m"):
        OceanConfig(eddy_north_m=1.0)


def test_sargasso_stratification_has_the_climatology_shape() -> None:
    o = Ocean(OceanConfig(profile="sargasso_sea", perturbations=False), seed=0)
    t = {z: o.background(z)[0] for z in (0.0, 300.0, 1000.0, 3000.0)}
    s = {z: o.background(z)[1] for z in (0.0, 300.0, 1000.0, 3000.0)}
    assert t[300.0] == pytest.approx(18.0, abs=0.3)  # Eighteen Degree Water
    assert s[300.0] == pytest.approx(36.5, abs=0.05)
    assert t[1000.0] == pytest.approx(7.0, abs=0.3) and s[1000.0] == pytest.approx(35.12, abs=0.05)
    assert t[0.0] > t[300.0] > t[1000.0] > t[3000.0] > 2.0
    # a different ocean from the default's, and the fast path still agrees with TEOS-10 there
    scs = Ocean(OceanConfig(perturbations=False), seed=0)
    assert abs(scs.background(300.0)[1] - s[300.0]) > 1.5
    pert = Ocean(OceanConfig(profile="sargasso_sea"), seed=0)
    out = OceanSample()
    for z in (10.0, 250.0, 800.0):
        pert.sample(1_000.0, 2_000.0, z, 7_200.0, out)
        tr = pert.truth_fields(np.array(1_000.0), np.array(2_000.0), np.array(z), 7_200.0)
        assert out.temperature_c == pytest.approx(float(tr["temperature_c"]), abs=1e-9)
        assert out.density_kg_m3 == pytest.approx(float(tr["density_kg_m3"]), abs=2e-3)


def test_ocean_tables_set_the_generator() -> None:
    tables = {
        "eddy": {"radius_m": 20_000.0, "displacement_m": 50.0, "north_m": 1.0, "east_m": 2.0},
        "tide": {"amplitude_m": 0.0, "period_s": 50_000.0, "wavelength_m": 60_000.0},
        "wave": {"period_s": 21_600.0, "wavelength_m": 25_000.0, "amplitude_m": 6.0},
        "stratification": {"profile": "sargasso_sea"},
    }
    cfg = Variation(plant={}, ocean=validate_ocean(tables, "m.toml", "ocean.")).ocean_config()
    assert (cfg.eddy_radius_m, cfg.eddy_displacement_m, cfg.eddy_north_m, cfg.eddy_east_m) == (
        20_000.0, 50.0, 1.0, 2.0,
    )  # fmt: skip
    assert (cfg.internal_wave_amplitude_m, cfg.internal_wave_period_s, cfg.internal_wave_wavelength_m) == (
        0.0, 50_000.0, 60_000.0,
    )  # fmt: skip
    assert (cfg.internal_wave2_period_s, cfg.internal_wave2_wavelength_m) == (21_600.0, 25_000.0)
    assert cfg.profile == "sargasso_sea"


def _fleet(tmp_path: Path, ocean: str, mission_ocean: str = "") -> Path:
    src = (REPO / "missions" / "duv1_short.toml").read_text()
    (tmp_path / "m.toml").write_text(src + mission_ocean)
    fleet = tmp_path / "fleet.toml"
    fleet.write_text(
        'name = "t"\nseed = 3\n' + ocean + '\n[[vehicle]]\nsystem_id = 1\nname = "DUV1"\nmission = "m.toml"\n'
        "lat_deg = 18.0\nlon_deg = 116.0\n"
    )
    return fleet


@pytest.mark.parametrize(
    ("table", "field", "allowed"),
    [
        ("[ocean.tide]\nperiod_s = 1.0", "ocean.tide.period_s", "[600, 1e+06] s"),
        ("[ocean.eddy]\nradius_m = 10.0", "ocean.eddy.radius_m", "[1000, 500000] m"),
        ('[ocean.stratification]\nprofile = "arctic"', "ocean.stratification.profile", "south_china_sea"),
        ("[ocean.eddy]\nnorth_m = 1.0", "ocean.eddy.north_m", "eddy.east_m"),
        ("[ocean.wave]\nheight_m = 1.0", "ocean.wave.height_m", "amplitude_m"),
    ],
)
def test_bad_fleet_ocean_is_one_line_exit_2_and_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], table: str, field: str, allowed: str
) -> None:
    fleet = _fleet(tmp_path, table)
    out = tmp_path / "run"
    assert main(["fleet", str(fleet), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(fleet) in err[0] and field in err[0] and allowed in err[0], err
    assert not out.exists()


def test_fleet_vehicles_fly_the_fleet_ocean_and_a_mission_ocean_is_refused(tmp_path: Path) -> None:
    fleet = _fleet(tmp_path, "[ocean.eddy]\nradius_m = 20000.0\n[ocean.tide]\namplitude_m = 0.0")
    cfg = load_fleet(str(fleet))
    h = vehicle_harness(cfg, cfg.vehicles[0], quiet=True)
    assert h.ocean.config == cfg.ocean_config()
    assert h.ocean.config.eddy_radius_m == 20_000.0 and h.ocean.config.internal_wave_amplitude_m == 0.0
    # without [ocean] the fleet flies the default ocean (what every run before this one flew)
    (tmp_path / "plain").mkdir()
    plain = load_fleet(str(_fleet(tmp_path / "plain", "")))
    assert plain.ocean_config() == OceanConfig()
    with pytest.raises(ConfigError, match="share one ocean"):
        load_fleet(str(_fleet(tmp_path, "", "\n[ocean.current]\nspeed_mps = 0.1\n")))


def test_run_ocean_json_round_trip_and_default(tmp_path: Path) -> None:
    assert load_run_ocean(tmp_path) == OceanConfig()  # a run made before ocean.json existed
    cfg = OceanConfig(
        profile="sargasso_sea", eddy_north_m=1.0, eddy_east_m=-2.0, internal_wave_amplitude_m=0.0
    )
    write_ocean_json(tmp_path / OCEAN_JSON, cfg, seed=21)
    assert load_run_ocean(tmp_path) == cfg
    assert load_run_ocean([tmp_path]) == cfg
    assert json.loads((tmp_path / OCEAN_JSON).read_text())["seed"] == 21
    (tmp_path / OCEAN_JSON).write_text('{"config": {"eddy_radius_m": 1.0}}')
    with pytest.raises(ConfigError, match="eddy_radius_m"):
        load_run_ocean(tmp_path)

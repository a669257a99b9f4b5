"""Plant, ocean and sensor variation as data: validated files, applied to the plant only, recorded per run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from sim.ocean import Ocean, OceanSample
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater
from sim.sensors import SensorConfig
from sim.variation import (
    RHO_REF,
    Variation,
    from_mission_tables,
    from_overrides,
    load_variation,
    validate_ocean,
    validate_plant,
)
from tools.cli import main
from userinput.errors import ConfigError


def test_hydrodynamic_groups_scale_only_their_coefficients():
    base = load_params("consistent")
    v = from_overrides({"plant.scale.hydro_lateral": 0.7, "plant.scale.added_mass": 1.3}, "t")
    p = v.vehicle(base)
    assert p.hydro.K_r == pytest.approx(0.7 * base.hydro.K_r)
    assert p.hydro.K_beta == pytest.approx(0.7 * base.hydro.K_beta)
    assert p.hydro.K_D0 == base.hydro.K_D0 and p.hydro.K_M == base.hydro.K_M  # longitudinal untouched
    assert p.added_mass.M_f[1] == pytest.approx(1.3 * base.added_mass.M_f[1])
    assert p.mass == base.mass
    lon = from_overrides({"plant.scale.hydro_longitudinal": 0.7}, "t").vehicle(base)
    drag, pitch_damping = lon.hydro.K_D, lon.hydro.K_q
    assert drag == pytest.approx(0.7 * base.hydro.K_D)
    assert pitch_damping == pytest.approx(0.7 * base.hydro.K_q)
    assert lon.hydro.K_r == base.hydro.K_r
    assert Variation.none().vehicle(base) is base  # nothing set: the nominal plant, bit for bit


def test_buoyancy_offset_makes_a_neutral_hull_sink():
    """In still 1025 kg/m^3 water the consistent hull is neutral at m_b = 0; +0.5 kg makes it sink."""
    base = load_params("consistent")
    heavy = from_overrides({"plant.offset.buoyancy_kg": 0.5}, "t").vehicle(base)
    assert heavy.hull.volume_ref == pytest.approx(base.hull.volume_ref - 0.5 / RHO_REF)

    def depth_after(params, seconds: float = 120.0) -> float:
        ic = InitialCondition(depth_m=50.0, m_b_kg=0.0)
        plant = Plant(params, UniformWater(), None, dt_s=0.1, initial=ic)
        for _ in range(round(seconds / 0.1)):
            plant.step()
        return plant.truth.z_m

    assert depth_after(heavy) > depth_after(base) + 5.0


def test_sensor_noise_scale_and_biases():
    v = from_overrides(
        {
            "plant.scale.sensor_noise": 2.0,
            "plant.offset.heading_bias_deg": 5.0,
            "plant.offset.depth_bias_m": 1.5,
        },
        "t",
    )
    base = SensorConfig()
    cfg = v.sensor_config()
    assert cfg.gps_noise_m == pytest.approx(2.0 * base.gps_noise_m)
    assert cfg.ahrs_heading_noise_rad == pytest.approx(2.0 * base.ahrs_heading_noise_rad)
    assert cfg.ahrs_heading_bias_rad == pytest.approx(math.radians(5.0))
    assert cfg.pressure_bias_dbar == pytest.approx(1.5)
    assert Variation.none().sensor_config() == base


def test_uniform_and_profiled_currents():
    uniform = from_overrides({"ocean.current.speed_mps": 0.3, "ocean.current.toward_deg": 90.0}, "t")
    ocean = Ocean(config=uniform.ocean_config(), seed=0)
    out = OceanSample()
    for z in (5.0, 500.0, 1500.0):
        ocean.sample(0.0, 0.0, z, 0.0, out)
        assert out.current_e_mps == pytest.approx(0.3, abs=1e-9)
        assert out.current_n_mps == pytest.approx(0.0, abs=1e-9)
    still = Ocean(config=from_overrides({"ocean.current.speed_mps": 0.0}, "t").ocean_config(), seed=0)
    still.sample(0.0, 0.0, 10.0, 0.0, out)
    assert out.current_n_mps == 0.0 and out.current_e_mps == 0.0
    eddy = from_overrides(
        {"ocean.eddy.currents": True, "ocean.eddy.current_max_mps": 0.2}, "t"
    ).ocean_config()
    assert eddy.eddy_currents and eddy.eddy_current_max_mps == 0.2


def test_layers_override_key_by_key():
    mission = from_mission_tables({"plant": {"scale": {"hydro_lateral": 0.7, "added_mass": 1.2}}}, "m.toml")
    cli = Variation(plant={"scale": {"hydro_lateral": 1.3}}, ocean={})
    both = Variation.combine(mission, cli)
    assert both.plant_value("scale", "hydro_lateral") == 1.3
    assert both.plant_value("scale", "added_mass") == 1.2
    assert both.resolved()["plant"]["offset"]["buoyancy_kg"] == 0.0


@pytest.mark.parametrize(
    ("doc", "field", "text"),
    [
        ({"scale": {"hydro_lateral": 0.0}}, "scale.hydro_lateral", "[0.1, 10]"),
        ({"scale": {"hydro_lateral": "big"}}, "scale.hydro_lateral", "must be a number"),
        ({"scale": {"hydro_lateral": float("nan")}}, "scale.hydro_lateral", "must be a number"),
        ({"scale": {"hydro_lateral": True}}, "scale.hydro_lateral", "must be a number"),
        ({"scale": {"lateral": 1.0}}, "scale.lateral", "unknown key"),
        ({"offsets": {}}, "offsets", "unknown table"),
        ({"offset": {"buoyancy_kg": 3.0}}, "offset.buoyancy_kg", "[-2, 2] kg"),
    ],
)
def test_bad_plant_values_name_the_field(doc, field, text):
    with pytest.raises(ConfigError) as err:
        validate_plant(doc, "p.toml")
    assert f"field '{field}'" in str(err.value) and text in str(err.value)


def test_bad_ocean_values_name_the_field():
    with pytest.raises(ConfigError, match=r"current.speed_mps.*\[0, 3\] m/s"):
        validate_ocean({"current": {"speed_mps": 5.0}}, "o.toml")
    with pytest.raises(ConfigError, match="not both"):
        validate_ocean({"current": {"speed_mps": 0.1, "surface_mps": 0.2}}, "o.toml")
    with pytest.raises(ConfigError, match="true or false"):
        validate_ocean({"eddy": {"currents": 1}}, "o.toml")
    with pytest.raises(ConfigError, match=r"plant\.<table>\.<key>"):
        from_overrides({"plant.hydro_lateral": 0.7}, "campaign")


def test_cli_bad_variation_file_is_one_line_exit_2_nothing_written(tmp_path: Path, capsys):
    bad = tmp_path / "plant.toml"
    bad.write_text("[scale]\nhydro_lateral = 99.0\n")
    out = tmp_path / "run"
    code = main(["run", "missions/hil_short_argo.toml", "--plant", str(bad), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "plant.toml" in err and "scale.hydro_lateral" in err
    assert not out.exists()
    missing = main(
        ["run", "missions/hil_short_argo.toml", "--ocean", str(tmp_path / "no.toml"), "--out", str(out)]
    )
    assert missing == 2 and not out.exists()
    assert load_variation(None, None) == Variation.none()


def test_summary_records_the_variation_flown(tmp_path: Path):
    mission = tmp_path / "m.toml"
    text = Path("missions/hil_short_argo.toml").read_text()
    mission.write_text(text + "\n[plant.offset]\nbuoyancy_kg = 0.2\n")
    ocean = tmp_path / "ocean.toml"
    ocean.write_text("[current]\nspeed_mps = 0.1\ntoward_deg = 180.0\n")
    out = tmp_path / "run"
    main(["run", str(mission), "--ocean", str(ocean), "--out", str(out), "--quiet", "--bus", "lockstep"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["variation"]["plant"]["offset"]["buoyancy_kg"] == 0.2
    assert summary["variation"]["plant"]["scale"]["hydro_lateral"] == 1.0
    assert summary["variation"]["ocean"] == {"current": {"speed_mps": 0.1, "toward_deg": 180.0}}
    assert (out / "trace.npz").exists()


def test_a_mission_whose_ocean_table_is_not_finite_is_refused(tmp_path: Path, capsys):
    """Found by `duv fuzz files`: the firmware's schema ignores [ocean]; duv's own mission reader must not."""
    mission = tmp_path / "m.toml"
    text = Path("missions/argo_shallow.toml").read_text()
    mission.write_text(text + "\n[ocean.current]\nspeed_mps = 0.1\ntoward_deg = inf\n")
    assert main(["mission", "check", str(mission)]) == 2
    err = capsys.readouterr().err
    assert "ocean.current.toward_deg" in err and len(err.strip().splitlines()) == 1
    out = tmp_path / "run"
    assert main(["run", str(mission), "--out", str(out), "--quiet"]) == 2 and not out.exists()

"""The ocean: South China Sea background, TEOS-10 fast path vs gsw, perturbation, determinism, currents."""

from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import gsw
import numpy as np
import pytest

from duv_native.slots import slot_names
from sim import ocean_sample
from sim.ocean import SAMPLE_FIELDS, Ocean, OceanConfig, OceanSample
from sim.ocean_profiles import background_temperature_c
from sim.parameters import load_params
from sim.plant import Plant, UniformWater
from userinput.errors import ConfigError


@pytest.fixture(scope="module")
def ocean() -> Ocean:
    return Ocean(seed=3)


@pytest.fixture(scope="module")
def calm() -> Ocean:
    return Ocean(OceanConfig(perturbations=False), seed=3)


def _sample(o: Ocean, x: float, y: float, z: float, t: float) -> OceanSample:
    s = OceanSample()
    o.sample(x, y, z, t, s)
    return s


def test_surface_and_thermocline_temperatures(calm: Ocean) -> None:
    assert _sample(calm, 0.0, 0.0, 0.0, 0.0).temperature_c == pytest.approx(28.0, abs=1.5)
    assert _sample(calm, 0.0, 0.0, 300.0, 0.0).temperature_c == pytest.approx(12.0, abs=1.5)
    deep = _sample(calm, 0.0, 0.0, 3500.0, 0.0).temperature_c
    assert 1.5 <= deep <= 3.0
    # slow change below: every 250 m layer under 1000 m has < 1/10 of the upper-300 m mean gradient
    t = background_temperature_c(np.array([0.0, 300.0]))
    upper = (t[0] - t[1]) / 300.0
    deep_gradient = np.abs(np.diff(background_temperature_c(np.arange(1000.0, 6001.0, 250.0)))) / 250.0
    assert np.all(deep_gradient < upper / 10)


def test_salinity_range(calm: Ocean) -> None:
    sal = calm.tables.salinity_np
    assert sal.min() >= 33.4 and sal.max() <= 34.7


def test_conductivity_in_paper_range_upper_300_m(ocean: Ocean) -> None:
    z = np.linspace(0.0, 300.0, 61)
    x = np.linspace(-8e4, 8e4, 9)[:, None, None]
    t = np.linspace(0.0, 5 * 86400.0, 5)[None, :, None]
    c = ocean.truth_fields(x, np.zeros_like(x), z[None, None, :], t)["conductivity_s_per_m"]
    assert c.min() >= 3.4 and c.max() <= 5.6


def test_background_density_increases_with_depth(calm: Ocean) -> None:
    rho = np.array([calm.density(0.0, 0.0, z, 0.0) for z in np.arange(0.0, 6000.0, 0.5)])
    assert np.all(np.diff(rho) > 0.0)
    assert calm.tables.z_np[-1] == pytest.approx(6000.0)


def test_fast_path_matches_gsw_on_same_t_s_p(ocean: Ocean) -> None:
    rng = np.random.default_rng(11)
    n = 3000
    pts = np.column_stack(
        [
            rng.uniform(-1.2e5, 1.2e5, n),
            rng.uniform(-1.2e5, 1.2e5, n),
            np.concatenate([rng.uniform(0.0, 400.0, n // 2), rng.uniform(0.0, 6000.0, n - n // 2)]),
            rng.uniform(0.0, 7 * 86400.0, n),
        ]
    )
    s = OceanSample()
    got = np.empty((n, 5))
    for k, (x, y, z, t) in enumerate(pts.tolist()):
        ocean.sample(x, y, z, t, s)
        got[k] = (s.temperature_c, s.salinity_psu, s.pressure_dbar, s.density_kg_m3, s.conductivity_s_per_m)
        assert ocean.density(x, y, z, t) == s.density_kg_m3
    temp, sal, p = got[:, 0], got[:, 1], got[:, 2]
    # gsw directly on the fast path's own (T, S, p)
    sa = gsw.SA_from_SP(sal, p, 116.0, 18.0)
    rho = gsw.rho(sa, gsw.CT_from_t(sa, temp, p), p)
    cond = gsw.C_from_SP(sal, temp, p) / 10.0
    assert np.max(np.abs(got[:, 3] - rho)) < 0.005
    assert np.max(np.abs(got[:, 4] - cond)) < 0.0005
    assert np.max(np.abs(p - gsw.p_from_z(-pts[:, 2], 18.0))) < 0.01
    # and truth_fields is that same gsw ground truth
    tf = ocean.truth_fields(pts[:, 0], pts[:, 1], pts[:, 2], pts[:, 3])
    np.testing.assert_allclose(tf["temperature_c"], temp, atol=1e-9)
    np.testing.assert_allclose(tf["density_kg_m3"], rho, atol=1e-9)


def test_warm_eddy_anomaly_in_thermocline_decays_with_depth() -> None:
    o = Ocean(OceanConfig(internal_wave_amplitude_m=0.0, internal_wave2_amplitude_m=0.0), seed=3)
    cx, cy = o.eddy_center_m(0.0)

    def anomaly(z: float) -> float:
        return _sample(o, cx, cy, z, 0.0).temperature_c - _sample(o, cx + 4e5, cy, z, 0.0).temperature_c

    assert 1.0 < max(anomaly(z) for z in (75.0, 100.0, 125.0, 150.0)) < 2.0  # isotherms pushed down
    assert anomaly(500.0) < 0.5 * anomaly(150.0)
    assert abs(anomaly(2000.0)) < 0.05


def test_perturbation_varies_in_space_and_time(ocean: Ocean) -> None:
    cx, cy = ocean.eddy_center_m(0.0)
    at_centre = _sample(ocean, cx, cy, 120.0, 0.0).temperature_c
    later = _sample(ocean, cx, cy, 120.0, 3 * 3600.0).temperature_c
    assert abs(later - at_centre) > 0.05  # internal waves move the isotherms within hours
    z = 120.0
    vals = [_sample(ocean, x, 0.0, z, 0.0).temperature_c for x in np.linspace(-5e4, 5e4, 11)]
    assert np.ptp(vals) > 0.3
    # the eddy drifts: its centre moves 0.07 m/s * 1 day ~ 6 km
    x1, y1 = ocean.eddy_center_m(86400.0)
    assert np.hypot(x1 - cx, y1 - cy) == pytest.approx(0.07 * 86400.0, rel=1e-9)


def test_cold_eddy_is_cold() -> None:
    o = Ocean(
        OceanConfig(eddy_polarity="cold", internal_wave_amplitude_m=0.0, internal_wave2_amplitude_m=0.0)
    )
    cx, cy = o.eddy_center_m(0.0)
    anomaly = (
        _sample(o, cx, cy, 120.0, 0.0).temperature_c - _sample(o, cx + 4e5, cy, 120.0, 0.0).temperature_c
    )
    assert -2.5 < anomaly < -0.8


def test_no_perturbations_is_horizontally_uniform_and_steady(calm: Ocean) -> None:
    a = _sample(calm, 0.0, 0.0, 150.0, 0.0)
    b = _sample(calm, 5e4, -3e4, 150.0, 9e4)
    assert (a.temperature_c, a.density_kg_m3) == (b.temperature_c, b.density_kg_m3)


def test_determinism_and_seed_dependence() -> None:
    a, b, c = Ocean(seed=5), Ocean(seed=5), Ocean(seed=6)
    assert a.eddy_center_m(1000.0) == b.eddy_center_m(1000.0)
    assert a.eddy_center_m(0.0) != c.eddy_center_m(0.0)
    sa, sb = _sample(a, 1e4, 2e4, 80.0, 500.0), _sample(b, 1e4, 2e4, 80.0, 500.0)
    assert [getattr(sa, k) for k in SAMPLE_FIELDS] == [getattr(sb, k) for k in SAMPLE_FIELDS]
    sc = _sample(c, 1e4, 2e4, 80.0, 500.0)
    assert sc.temperature_c != sa.temperature_c


def test_currents_profile_and_off() -> None:
    o = Ocean(OceanConfig(perturbations=False))
    top, deep = _sample(o, 0.0, 0.0, 0.0, 0.0), _sample(o, 0.0, 0.0, 3000.0, 0.0)
    assert np.hypot(top.current_n_mps, top.current_e_mps) == pytest.approx(0.15)
    assert np.hypot(deep.current_n_mps, deep.current_e_mps) == pytest.approx(0.02, abs=1e-4)
    assert top.current_n_mps == pytest.approx(top.current_e_mps)  # toward 45 deg
    off = Ocean(OceanConfig(currents=False, eddy_currents=True))
    for z in (0.0, 100.0, 1000.0):
        s = _sample(off, 3e4, 1e4, z, 7200.0)
        assert (s.current_n_mps, s.current_e_mps, s.current_d_mps) == (0.0, 0.0, 0.0)
    # the internal waves give a vertical velocity of order a * omega
    s = _sample(Ocean(), 0.0, 0.0, 150.0, 1000.0)
    assert 0.0 < abs(s.current_d_mps) < 8.0 * 2 * np.pi / 44712.0 + 4.0 * 2 * np.pi / 10800.0


def test_eddy_currents_swirl_clockwise_for_warm_eddy() -> None:
    cfg = OceanConfig(current_surface_mps=0.0, current_deep_mps=0.0, eddy_currents=True)
    o = Ocean(cfg, seed=2)
    cx, cy = o.eddy_center_m(0.0)
    r = cfg.eddy_radius_m
    north_of = _sample(o, cx + r, cy, 100.0, 0.0)
    ev = float(np.interp(100.0, o.tables.z_np, o._eddy_vs_np))
    assert north_of.current_e_mps == pytest.approx(0.3 * ev, rel=1e-6)  # clockwise: eastward north of centre
    assert north_of.current_n_mps == pytest.approx(0.0, abs=1e-9)
    v = o.current_fields(np.array([cx + r]), np.array([cy]), np.array([100.0]), 0.0)
    assert v["current_e_mps"][0] == pytest.approx(north_of.current_e_mps)


def test_sample_and_density_allocate_nothing(ocean: Ocean) -> None:
    s = OceanSample()
    pts = [(1.0 * k, 2.0, 150.0 + 0.01 * k, 3.0 * k) for k in range(10_000)]
    # gc.collect() empties the float free list; warm up after it so refilling it is not counted
    gc.collect()
    gc.disable()
    try:
        for x, y, z, t in pts[:100]:
            ocean.sample(x, y, z, t, s)
            ocean.density(x, y, z, t)
        before = sys.getallocatedblocks()
        for x, y, z, t in pts:
            ocean.sample(x, y, z, t, s)
            ocean.density(x, y, z, t)
        after = sys.getallocatedblocks()
    finally:
        gc.enable()
    assert abs(after - before) <= 2


def test_depths_outside_table_are_clamped(ocean: Ocean) -> None:
    assert _sample(ocean, 0.0, 0.0, -1.0, 0.0).pressure_dbar == 0.0
    assert np.isfinite(_sample(ocean, 0.0, 0.0, 7000.0, 0.0).density_kg_m3)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"eddy_radius_m": -1.0}, "eddy_radius_m"),
        ({"eddy_polarity": "lukewarm"}, "eddy_polarity"),
        ({"currents": "yes"}, "currents"),
        ({"latitude_deg": 95.0}, "latitude_deg"),
        ({"eddy_surface_temperature_anomaly_c": 3.0}, "eddy_surface_temperature_anomaly_c"),
    ],
)
def test_bad_config_raises_config_error(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        OceanConfig(**kwargs)  # type: ignore[arg-type]
    assert err.value.field == field


def test_from_mapping_rejects_unknown_key() -> None:
    assert OceanConfig.from_mapping({"currents": False}).currents is False
    with pytest.raises(ConfigError) as err:
        OceanConfig.from_mapping({"curents": False}, source="m.toml")
    assert err.value.source == "m.toml" and err.value.field == "curents"


def test_the_plant_and_the_ocean_share_one_sample_class() -> None:
    """One sample class serves both: sim.ocean's OceanSample is sim.ocean_sample's, SAMPLE_FIELDS is its slot
    order, and the plant's buffer is that class whichever water it moves through (no twin with the same
    eight fields in the plant, as sim.plant.WaterSample was)."""
    assert OceanSample is ocean_sample.OceanSample
    assert SAMPLE_FIELDS is ocean_sample.SAMPLE_FIELDS
    assert slot_names(OceanSample) == SAMPLE_FIELDS
    params = load_params("consistent")
    for water in (UniformWater(), Ocean(seed=3)):
        plant = Plant(params, water)
        assert type(plant.env) is OceanSample
        plant.step()
        assert plant.env.pressure_dbar > 0.0  # the ocean filled the plant's buffer


def test_the_plant_in_uniform_water_does_not_import_the_ocean() -> None:
    """Why the sample class has a module of its own: a plant in still uniform water needs the class but not
    sim.ocean (numpy and the gsw tables), which it imports only to make its default ocean."""
    probe = (
        "import sys; from sim.parameters import load_params; from sim.plant import Plant, UniformWater; "
        "Plant(load_params('consistent'), UniformWater()).run(1.0); "
        "print(sorted(m for m in ('sim.ocean', 'numpy', 'gsw') if m in sys.modules))"
    )
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run(
        [sys.executable, "-c", probe],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"

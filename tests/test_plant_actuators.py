"""Actuators, battery and plant command/fault hooks: rate and range limits, pressure, energy, faults."""

from __future__ import annotations

import math

import pytest

from sim.actuators import Battery, BuoyancyEngine, MassRotator, MassShifter
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater
from userinput.errors import ConfigError

P = load_params("consistent")


def _engine() -> BuoyancyEngine:
    return BuoyancyEngine(P.buoyancy_engine, P.mass.m_b_min, P.mass.m_b_max, P.hull.rho_oil_conversion, 0.0)


def _pump_for(seconds: float, pressure_dbar: float) -> tuple[float, float]:
    """(kg lightened, J drawn) pumping towards m_b_min for ``seconds``."""
    e = _engine()
    e.set_target(-10.0)  # clipped to the range
    energy = 0.0
    for _ in range(round(seconds / 0.1)):
        e.advance(0.1, pressure_dbar)
        energy += e.power_w * 0.1
    return -e.m_b_kg, energy


def test_pump_slows_and_costs_more_with_depth_bleed_is_faster() -> None:
    kg_surface, j_surface = _pump_for(60.0, 0.0)
    kg_deep, j_deep = _pump_for(60.0, 3500.0)
    assert 0.0 < kg_deep < kg_surface
    assert j_deep / kg_deep > 5.0 * j_surface / kg_surface  # energy per litre grows with pressure
    assert _pump_for(60.0, 5000.0)[0] == 0.0  # stalled above the rated pressure
    e = _engine()
    e.set_target(10.0)
    e.advance(10.0, 3500.0)
    assert e.m_b_kg == pytest.approx(min(P.mass.m_b_max, 10.0 * P.buoyancy_engine.bleed_rate * 1025.0))
    assert e.m_b_kg > kg_surface / 6.0  # 10 s of bleeding beats 10 s of pumping


def test_engine_range_and_jam() -> None:
    e = _engine()
    e.set_target(-99.0)
    for _ in range(5000):
        e.advance(0.1, 0.0)
    assert e.m_b_kg == pytest.approx(P.mass.m_b_min, abs=1e-9)
    assert e.oil_volume_m3 == pytest.approx((P.mass.m_b_max - P.mass.m_b_min) / 1025.0)
    e.jam()
    e.set_target(1.0)
    e.advance(10.0, 0.0)
    assert e.m_b_kg == pytest.approx(P.mass.m_b_min, abs=1e-9) and e.power_w == 0.0


def test_shifter_speed_and_travel_limits() -> None:
    s = MassShifter(P.shifter, P.mass.r_mrx_min, P.mass.r_mrx_max, 0.0)
    s.set_target(1.0)
    for _ in range(100):
        s.advance(0.1)
    assert s.r_mrx_m == pytest.approx(10.0 * P.shifter.speed_max)  # 10 s at the speed limit
    for _ in range(2000):
        s.advance(0.1)
    assert s.r_mrx_m == pytest.approx(P.mass.r_mrx_max, abs=1e-9)
    s.jam()
    s.set_target(0.0)
    s.advance(1.0)
    assert s.r_mrx_m == pytest.approx(P.mass.r_mrx_max, abs=1e-9)


def test_rotator_goes_the_short_way_across_pi() -> None:
    r = MassRotator(P.rotator, math.radians(170.0))
    r.set_target(math.radians(-170.0))  # 20 deg through 180, not 340 deg back
    for _ in range(30):
        r.advance(0.1)
    assert math.degrees(r.gamma_rad) < -170.0 + 3.0  # through 180 within 3 s (the long way takes ~60 s)
    for _ in range(100):
        r.advance(0.1)
    assert abs(math.degrees(r.gamma_rad) + 170.0) < 0.01
    assert -math.pi < r.gamma_rad <= math.pi


def test_battery_drains_and_sags() -> None:
    b = Battery(P.battery)
    v0 = b.voltage_v
    b.advance(3600.0, 98.0)  # 100 W with the 2 W hotel load, one hour
    assert b.energy_wh == pytest.approx(P.battery.capacity - 100.0)
    assert b.voltage_v < v0 - P.battery.r_internal * 3.0  # resistive sag at ~4 A plus lower SoC
    b.sag_factor = 0.8
    b.advance(0.1, 0.0)
    assert b.voltage_v < 0.85 * v0


def test_drop_weight_makes_the_vehicle_lighter_for_good() -> None:
    ic = InitialCondition(depth_m=300.0, m_b_kg=1.5)
    plant = Plant(P, UniformWater(), initial=ic)
    plant.set_targets(1.5, P.mass.r_mrx_max, math.pi)
    plant.run(60.0)
    assert plant.truth.vz_mps > 0.3  # sinking
    m0 = plant.truth.net_mass_kg
    plant.release_drop_weight()
    plant.run(120.0)
    assert plant.truth.drop_weight_released
    assert plant.truth.net_mass_kg == pytest.approx(m0 - P.drop_weight.mass, abs=0.05)
    assert plant.truth.vz_mps < -0.2  # rising
    assert abs(math.degrees(plant.truth.pitch_rad)) > 80.0  # still vertical


def test_default_start_floats_vertical_with_the_tail_out() -> None:
    plant = Plant(P, UniformWater())
    plant.run(60.0)
    t = plant.truth
    assert t.at_surface and 0.99 < t.submerged_fraction < 1.0
    assert math.degrees(t.pitch_rad) < -85.0  # nose down
    assert abs(t.vz_mps) < 1e-3  # floating, not flying out or sinking
    assert t.z_m - 0.5 * P.hull.length < 0.0  # the tail is above the waterline


def test_plant_step_must_divide_the_lockstep_period() -> None:
    with pytest.raises(ConfigError, match="divide"):
        Plant(P, UniformWater(), dt_s=0.03)
    assert Plant(P, UniformWater(), dt_s=0.05).dt_s == 0.05

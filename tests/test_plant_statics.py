"""Static balance and steady flight of the consistent set: Argo hang, 15-45 deg glides both ways, turns.

GIVEN still uniform water (the figures are the vehicle's, not the ocean's) WHEN the actuators are held THEN:
"""

from __future__ import annotations

import math

import pytest

from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater

P = load_params("consistent")


def _plant(m_b: float, r_mrx: float, gamma: float, params=P, depth: float = 500.0) -> Plant:
    ic = InitialCondition(
        depth_m=depth, m_b_kg=m_b, r_mrx_m=r_mrx, gamma_rad=gamma, pitch_rad=0.0, roll_rad=0.0
    )
    return Plant(params, UniformWater(), initial=ic)


@pytest.mark.parametrize("r_mrx", [P.mass.r_mrx_max, P.mass.r_mrx_min])
def test_gamma_180_hangs_vertical(r_mrx: float) -> None:
    plant = _plant(0.3, r_mrx, math.pi)
    _, pitch_static = plant.static_attitude()
    assert abs(math.degrees(pitch_static)) >= 85.0
    plant.run(600.0)  # sinking or rising at terminal speed, attitude settled
    assert abs(math.degrees(plant.truth.pitch_rad)) >= 85.0
    assert math.copysign(1.0, plant.truth.pitch_rad) == -math.copysign(1.0, r_mrx)  # mass forward: nose down


def test_paper_table_as_printed_cannot_glide_shallow() -> None:
    paper = load_params("paper")
    for r_mrx in (paper.mass.r_mrx_min, 0.0, paper.mass.r_mrx_max):
        _, pitch = _plant(0.0, r_mrx, 0.0, params=paper).static_attitude()
        assert abs(math.degrees(pitch)) > 60.0  # every attitude is steep: the travel is in mm, not cm


@pytest.mark.parametrize(
    ("m_b", "r_mrx", "lo", "hi"),
    [
        (0.6, 0.02, -20.0, -15.0),
        (0.6, 0.078, -45.0, -40.0),
        (-0.6, -0.022, 15.0, 20.0),
        (-0.6, -0.08, 40.0, 45.0),
    ],
)
def test_gamma_0_steady_glides_15_to_45_deg(m_b: float, r_mrx: float, lo: float, hi: float) -> None:
    assert P.mass.m_b_min <= m_b <= P.mass.m_b_max and P.mass.r_mrx_min <= r_mrx <= P.mass.r_mrx_max
    plant = _plant(m_b, r_mrx, 0.0)
    plant.run(900.0)
    t = plant.truth
    pitch_deg = math.degrees(t.pitch_rad)
    assert lo <= pitch_deg <= hi
    assert abs(t.q_rps) < 1e-4  # steady, not oscillating through the band
    assert (t.vz_mps > 0.05) == (m_b > 0)  # heavy glides down, light glides up
    assert math.hypot(t.vx_mps, t.vy_mps) > 0.1  # it flies, it does not just sink


def _turn(m_b: float, r_mrx: float, gamma: float) -> tuple[float, float, float]:
    plant = _plant(m_b, r_mrx, gamma)
    plant.run(600.0)
    h0 = plant.truth.heading_rad
    plant.run(100.0)
    dh = math.remainder(plant.truth.heading_rad - h0, 2.0 * math.pi)
    return plant.truth.roll_rad, plant.truth.r_rps, dh / 100.0


@pytest.mark.parametrize(("m_b", "r_mrx"), [(0.6, 0.03), (-0.6, -0.03)])
def test_lateral_mass_rotation_turns_the_vehicle(m_b: float, r_mrx: float) -> None:
    roll_p, r_p, rate_p = _turn(m_b, r_mrx, 0.5)
    roll_m, _, rate_m = _turn(m_b, r_mrx, -0.5)
    # gamma > 0 moves the mass to port (-y): the hull rolls to port.
    assert math.degrees(roll_p) < -3.0 and math.degrees(roll_m) > 3.0
    # It turns: a steady heading rate of at least 0.3 deg/s, mirror-symmetric in gamma.
    assert abs(math.degrees(rate_p)) > 0.3
    assert math.isclose(rate_p, -rate_m, rel_tol=1e-6)
    # The body yaw rate and the heading change agree in sign (the heading rate is consistent).
    assert math.copysign(1.0, r_p) == math.copysign(1.0, rate_p)
    # Observed with Table A1's coefficients: rolling to port turns to starboard, diving and climbing alike
    # (a property of the model and its coefficients, recorded in docs/model.md; this pins it).
    assert rate_p > 0.0

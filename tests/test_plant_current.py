"""Currents: the added mass moves with the water (docs/model.md: forces use the velocity through the water).

A hull drifting with a uniform current has no flow over it, so it feels no Munk moment and keeps its heading;
it also drifts with the water. Before the fix (added mass on the ground velocity) such a hull swung round to
a heading set by the current, and the glide controller could not turn it.
"""

from __future__ import annotations

import math

import pytest

from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater

P = load_params("consistent")


@pytest.mark.parametrize("heading_deg", [0.0, 45.0, 120.0])
def test_a_hull_drifting_with_the_current_keeps_its_heading(heading_deg: float) -> None:
    water = UniformWater(current_n_mps=0.15, current_e_mps=0.05)
    probe = Plant(
        P, UniformWater(), initial=InitialCondition(depth_m=300.0, m_b_kg=0.0, r_mrx_m=0.0, gamma_rad=0.0)
    )
    neutral_kg = -probe.truth.net_mass_kg  # ballast that makes the hull neutrally buoyant at 300 m
    ic = InitialCondition(
        depth_m=300.0,
        m_b_kg=neutral_kg,
        r_mrx_m=0.0,
        gamma_rad=0.0,
        pitch_rad=None,
        roll_rad=0.0,
        heading_rad=math.radians(heading_deg),
        at_rest_in_water=True,
    )
    plant = Plant(P, water, initial=ic)
    plant.run(300.0)
    t = plant.truth
    drift = math.remainder(t.heading_rad - math.radians(heading_deg), 2.0 * math.pi)
    assert abs(math.degrees(drift)) < 0.5
    assert t.vx_mps == pytest.approx(0.15, abs=0.01) and t.vy_mps == pytest.approx(0.05, abs=0.01)


def test_the_current_does_not_change_a_glide_through_the_water() -> None:
    """Galilean check: the same glide in still water and in a uniform current, seen through the water."""

    def glide(current_n: float) -> Plant:
        ic = InitialCondition(depth_m=500.0, m_b_kg=0.5, r_mrx_m=0.06, gamma_rad=0.3, at_rest_in_water=True)
        plant = Plant(P, UniformWater(current_n_mps=current_n), initial=ic)
        plant.run(600.0)
        return plant

    still, moving = glide(0.0), glide(0.2)
    a, b = still.truth, moving.truth
    assert b.pitch_rad == pytest.approx(a.pitch_rad, abs=math.radians(0.2))
    assert b.speed_through_water_mps == pytest.approx(a.speed_through_water_mps, rel=0.01)
    turn = math.remainder(b.heading_rad - a.heading_rad, 2.0 * math.pi)
    assert abs(math.degrees(turn)) < 1.0

"""An open-loop Argo dive in the real ocean speeds up, then slows with depth (paper Sec. 5.1.2)."""

from __future__ import annotations

import math

from sim.dynamics import G_MPS2
from sim.ocean import Ocean
from sim.parameters import load_params
from sim.plant import Plant

P = load_params("consistent")


def test_argo_dive_to_3500_m_speeds_up_then_slows() -> None:
    plant = Plant(P, Ocean(seed=3))  # default: floating vertical at the surface
    plant.set_targets(P.mass.m_b_max, P.mass.r_mrx_max, math.pi)  # constant ballast (full heavy), vertical
    vz_max = 0.0
    depth_at_max = 0.0
    while plant.truth.z_m < 3500.0 and plant.t_s < 12000.0:
        plant.step()
        if plant.truth.vz_mps > vz_max:
            vz_max, depth_at_max = plant.truth.vz_mps, plant.truth.z_m
    t = plant.truth
    assert t.z_m >= 3500.0  # it got there
    assert (
        abs(math.degrees(t.pitch_rad)) > 80.0
    )  # vertical (85.5 deg static; the sheared current tilts it ~1 deg)
    assert depth_at_max < 500.0  # peak speed early: accelerating from rest, then ...
    assert t.vz_mps < 0.8 * vz_max  # ... slower at depth, where the denser water carries more of the weight
    assert 0.0 < t.net_mass_kg < P.mass.m_b_max  # net mass fell with depth (hull stiffer than seawater)
    # Still a drag balance at depth, with m_0 at that depth.
    assert (
        abs(P.hydro.K_D0 * t.speed_through_water_mps**2 - t.net_mass_kg * G_MPS2)
        < 0.02 * t.net_mass_kg * G_MPS2
    )

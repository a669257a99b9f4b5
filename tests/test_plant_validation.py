"""The plant against analytic results: drag balance, glide polar, energy, step-size convergence."""

from __future__ import annotations

import dataclasses
import itertools
import math

from sim.dynamics import G_MPS2
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater

P = load_params("consistent")
H = P.hydro


def _plant(m_b: float, r_mrx: float, gamma: float, params=P, **kw) -> Plant:
    ic = InitialCondition(
        depth_m=500.0, m_b_kg=m_b, r_mrx_m=r_mrx, gamma_rad=gamma, pitch_rad=0.0, roll_rad=0.0
    )
    return Plant(params, UniformWater(), initial=ic, **kw)


def test_vertical_descent_matches_drag_balance() -> None:
    plant = _plant(0.8, P.mass.r_mrx_max, math.pi)
    plant.run(400.0)
    t = plant.truth
    drag = H.K_D0 * t.speed_through_water_mps**2
    weight = t.net_mass_kg * G_MPS2  # m_0 at this depth (hull compressed)
    assert t.net_mass_kg > 0.5
    assert abs(drag - weight) / weight < 0.02


def test_vertical_ascent_matches_drag_balance() -> None:
    plant = _plant(-1.0, P.mass.r_mrx_min, math.pi)
    plant.run(300.0)
    t = plant.truth
    assert t.vz_mps < -0.3 and t.pitch_rad > math.radians(85.0)  # nose up, rising
    assert (
        abs(H.K_D0 * t.speed_through_water_mps**2 - abs(t.net_mass_kg) * G_MPS2) / abs(t.net_mass_kg * G_MPS2)
        < 0.02
    )


def test_steady_glide_matches_the_glide_polar() -> None:
    for m_b, r_mrx in ((0.6, 0.03), (-0.6, -0.05)):
        plant = _plant(m_b, r_mrx, 0.0)
        plant.run(900.0)
        t = plant.truth
        a = abs(t.alpha_rad)
        xi = math.atan2(abs(t.vz_mps), math.hypot(t.vx_mps, t.vy_mps))
        # Leonard & Graver glide equilibrium: tan(xi) = (K_D0 + K_D a^2) / (K_L a) ...
        tan_xi = (H.K_D0 + H.K_D * a * a) / (H.K_L * a)
        assert abs(math.tan(xi) - tan_xi) / tan_xi < 0.02
        # ... and |m_0| g = V^2 sqrt((K_D0 + K_D a^2)^2 + (K_L a)^2).
        force = t.speed_through_water_mps**2 * math.hypot(H.K_D0 + H.K_D * a * a, H.K_L * a)
        assert abs(force - abs(t.net_mass_kg) * G_MPS2) / (abs(t.net_mass_kg) * G_MPS2) < 0.02
        # The shallowest path the polar allows is 26.9 deg: a real glide cannot beat it.
        assert math.degrees(xi) >= math.degrees(math.atan(2.0 * math.sqrt(H.K_D0 * H.K_D) / H.K_L)) - 0.05


def test_linear_damping_does_not_change_the_glide() -> None:
    undamped = dataclasses.replace(
        P, damping=dataclasses.replace(P.damping, linear=(0.0, 0.0, 0.0), angular=(0.0, 0.0, 0.0))
    )
    a = _plant(0.6, 0.03, 0.0)
    b = _plant(0.6, 0.03, 0.0, params=undamped)
    a.run(900.0)
    b.run(900.0)
    assert P.damping.angular != undamped.damping.angular
    assert abs(a.truth.pitch_rad - b.truth.pitch_rad) < math.radians(0.01)
    assert abs(a.truth.speed_through_water_mps / b.truth.speed_through_water_mps - 1.0) < 1e-3


def _energy_drift(dt_s: float) -> tuple[float, float]:
    """(|E(120 s) - E(0)|, final kinetic energy) of a free tumbling, sinking hull without water forces."""
    ic = InitialCondition(
        depth_m=500.0,
        m_b_kg=0.3,
        r_mrx_m=0.05,
        gamma_rad=0.7,
        pitch_rad=0.3,
        roll_rad=-0.2,
        u_mps=0.4,
        v_mps=0.05,
        w_mps=-0.02,
        p_rps=0.05,
        q_rps=-0.02,
        r_rps=0.03,
    )
    rigid_hull = dataclasses.replace(P, hull=dataclasses.replace(P.hull, compressibility=0.0))  # m_d constant
    plant = Plant(rigid_hull, UniformWater(), initial=ic, hydrodynamics=False, dt_s=dt_s)
    plant.step()  # mass properties and environment set
    body = plant.body
    e0 = body.kinetic_energy(plant.x) + body.potential_energy(plant.x)
    plant.run(120.0)
    kinetic = body.kinetic_energy(plant.x)
    return abs(kinetic + body.potential_energy(plant.x) - e0), kinetic


def test_energy_is_conserved_without_hydrodynamics() -> None:
    drift, kinetic = _energy_drift(0.1)
    drift_fine, _ = _energy_drift(0.05)
    assert kinetic > 100.0  # ~200 J moved from potential to kinetic energy
    assert drift < 1e-4 * kinetic
    assert drift_fine < drift / 10.0  # the residual is integration error (RK4: ~1/16 per halving)


def _mission(dt_s: float) -> list[tuple[float, float, float]]:
    plant = Plant(P, UniformWater(), dt_s=dt_s)  # default start: floating vertical at the surface
    track = []
    steps_per_10s = round(10.0 / dt_s)
    for k in range(360):  # one hour
        t = 10.0 * k
        if t == 0.0:
            plant.set_targets(0.8, P.mass.r_mrx_max, math.pi)  # Argo descent
        elif t == 600.0:
            plant.set_targets(0.8, 0.04, 0.4)  # to glide: rotate under, shift aft, turn
        elif t == 2400.0:
            plant.set_targets(-0.8, -0.05, 0.0)  # glide up
        for _ in range(steps_per_10s):
            plant.step()
        track.append((plant.truth.x_m, plant.truth.y_m, plant.truth.z_m))
    return track


def test_halving_the_step_changes_a_one_hour_trajectory_by_less_than_half_a_percent() -> None:
    coarse = _mission(0.1)
    fine = _mission(0.05)
    path = sum(math.dist(a, b) for a, b in itertools.pairwise(fine))
    worst = max(math.dist(a, b) for a, b in zip(coarse, fine, strict=True))
    assert path > 500.0  # it went somewhere
    assert worst / path < 0.005

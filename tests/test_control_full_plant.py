"""The glide controllers against the full 6-DOF plant (sim.Plant), with perfect navigation from the truth.

Still, uniform water (no current, see docs/control.md for why): the plant's own physics, not the controller's
simplified model, decides. Cheap: ~10^4 plant steps per test.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from firmware_py.control import make_controller
from firmware_py.control.interface import AttitudeController
from firmware_py.control.saturation import wrap_pi
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore
from sim.open_loop import run_open_loop
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater
from tests.helpers.truth_nav import nav_from_truth

DT_S = 0.1


class _Loop:
    """Controller -> rate integration into targets (as the flight software does) -> plant."""

    def __init__(self, ctl: AttitudeController, m_b: float, r_mrx: float, depth_m: float) -> None:
        ic = InitialCondition(
            depth_m=depth_m,
            roll_rad=0.0,
            pitch_rad=0.0,
            m_b_kg=m_b,
            r_mrx_m=r_mrx,
            gamma_rad=0.0,
            at_rest_in_water=True,
        )
        self.plant = Plant(load_params("consistent"), UniformWater(), dt_s=DT_S, initial=ic)
        self.ctl = ctl
        self.nav = NavState()
        self.sp = Setpoint()
        self.rates = ActuatorRates()
        self.tg = [m_b, r_mrx, 0.0]
        self.plant.run(300.0)  # settle into the open-loop glide first
        nav_from_truth(self.plant, self.nav)
        ctl.reset(self.nav, self.rates)

    def run(self, duration_s: float, sample: list[tuple[float, float, float, float]]) -> None:
        for _ in range(round(duration_s / DT_S)):
            nav_from_truth(self.plant, self.nav)
            self.ctl.step(self.nav, self.sp, DT_S, self.rates)
            tg = self.tg
            tg[0] += self.rates.m_b_dot * DT_S
            tg[1] += self.rates.r_mrx_dot * DT_S
            tg[2] += self.rates.gamma_dot * DT_S
            self.plant.set_targets(tg[0], tg[1], tg[2])
            self.plant.step()
            t = self.plant.truth
            sample.append((self.plant.t_s, t.pitch_rad, t.heading_rad, t.speed_through_water_mps))


def _pid() -> AttitudeController:
    act = ParamStore().section(ActParams)
    lim = control_limits(act)
    lim = replace(lim, gamma_min_rad=-act.ACT_GAM_GLIDE, gamma_max_rad=act.ACT_GAM_GLIDE)
    return make_controller("pid", limits=lim)


@pytest.mark.parametrize(("m_b", "r_mrx"), [(0.46, 0.06), (-0.46, -0.06)])
def test_the_plant_turns_to_starboard_for_positive_gamma_diving_and_climbing(
    m_b: float, r_mrx: float
) -> None:
    """The sign the PID heading loop relies on (no sign flip between dive and climb)."""
    p = load_params("consistent")
    for gamma_deg, sign in ((20.0, 1.0), (-20.0, -1.0)):
        res = run_open_loop(
            p,
            m_b_kg=m_b,
            gamma_deg=gamma_deg,
            r_mrx_m=r_mrx,
            duration_s=900.0,
            ocean=UniformWater(),
            start_depth_m=600.0,
        )
        assert res.steady_reached
        assert sign * res.steady.heading_rate_deg_s > 0.1


def test_pid_tracks_pitch_heading_and_speed_on_the_plant() -> None:
    loop = _Loop(_pid(), 0.46, 0.03, 400.0)  # settles at ~-22 deg
    psi0 = loop.plant.truth.heading_rad
    loop.sp.theta_d = math.radians(-45.0)
    loop.sp.psi_d = wrap_pi(psi0 + 0.8)
    loop.sp.u_d = 0.4
    s: list[tuple[float, float, float, float]] = []
    loop.run(1200.0, s)
    last = [row for row in s if row[0] >= s[-1][0] - 300.0]
    assert max(abs(math.degrees(r[1]) + 45.0) for r in last) < 1.0
    assert max(abs(wrap_pi(r[2] - loop.sp.psi_d)) for r in last) < 0.05
    assert max(abs(r[3] - 0.4) for r in last) < 0.03


def test_pid_changes_leg_from_dive_to_climb_on_the_plant() -> None:
    loop = _Loop(_pid(), 0.46, 0.08, 800.0)  # settles at ~-45 deg
    loop.sp.theta_d = math.radians(45.0)
    loop.sp.psi_d = loop.plant.truth.heading_rad
    loop.sp.u_d = 0.4
    s: list[tuple[float, float, float, float]] = []
    loop.run(1500.0, s)
    last = [row for row in s if row[0] >= s[-1][0] - 400.0]
    assert max(abs(math.degrees(r[1]) - 45.0) for r in last) < 1.5
    assert min(r[3] for r in last) > 0.3
    assert loop.plant.truth.vz_mps < -0.2  # climbing

"""The Argo law's first descent in a hull off its nominal buoyancy (issue 30, item 3).

A light hull must take ballast on before it sinks at all. At the pump's rate (1.5 g/s, the only rate the
law used before) a 0.3 kg offset alone cost 200 s, and the first descent of the paper mission was at 31 m
after 300 s instead of 93. The law now takes ballast on at the valve's rate while the hull is still short of
the target depth rate (ACT_MB_BLEED) and lightens at the pump's shallow rate (ACT_MB_PUMP0): these tests fly
the law against the plant from the floating hull and compare the depth after 300 s with the nominal hull's.
"""

from __future__ import annotations

import math
from dataclasses import replace

from firmware_py.control import make_controller
from firmware_py.control.model import ActuatorLimits
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater
from tests.helpers.truth_nav import nav_from_truth

DT_S = 0.1
LIMITS = control_limits(ParamStore().section(ActParams))


def _depth_after(offset_kg: float, limits: ActuatorLimits, duration_s: float = 300.0) -> float:
    """Depth after ``duration_s`` of an Argo descent at 0.4 m/s from the surface, ``offset_kg`` heavy."""
    base = load_params("consistent")
    params = replace(base, hull=replace(base.hull, volume_ref=base.hull.volume_ref - offset_kg / 1025.0))
    plant = Plant(params, UniformWater(), dt_s=DT_S, initial=InitialCondition(depth_m=1.5, m_b_kg=0.05))
    ctl = make_controller("vertical", limits=limits)
    nav, sp, rates = NavState(), Setpoint(), ActuatorRates()
    sp.theta_d, sp.u_d = -0.5 * math.pi, 0.4
    nav_from_truth(plant, nav)
    ctl.reset(nav, rates)
    tg = [plant.truth.m_b_kg, plant.truth.r_mrx_m, plant.truth.gamma_rad]
    for _ in range(round(duration_s / DT_S)):
        nav_from_truth(plant, nav)
        ctl.step(nav, sp, DT_S, rates)
        tg[0] += rates.m_b_dot * DT_S
        tg[1] += rates.r_mrx_dot * DT_S
        tg[2] += rates.gamma_dot * DT_S
        plant.set_targets(tg[0], tg[1], tg[2])
        plant.step()
    return float(plant.truth.z_m)


def test_a_light_hulls_first_descent_keeps_near_the_nominal_profile() -> None:
    nominal = _depth_after(0.0, LIMITS)
    light = _depth_after(-0.3, LIMITS)
    heavy = _depth_after(0.3, LIMITS)
    assert 90.0 < nominal < 121.0
    assert light > 0.8 * nominal, (light, nominal)
    assert heavy < 1.2 * nominal, (heavy, nominal)


def test_at_the_pump_rate_alone_the_light_hull_lags_by_the_offsets_pumping_time() -> None:
    """The constructed failure: the old symmetric rate limit (valve and shallow pump not used)."""
    old = replace(LIMITS, m_b_bleed_rate_max_kgps=0.0, m_b_pump0_rate_kgps=0.0)
    nominal = _depth_after(0.0, LIMITS)
    light = _depth_after(-0.3, old)
    assert light < 0.8 * nominal, (light, nominal)

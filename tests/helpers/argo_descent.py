"""The Argo (vertical) law flying a 1-D descent against the full plant, fed the plant's true state.

What the vertical-law tests share (tests/test_control_vertical_offset.py, test_control_argo_handover.py):
a hull ``offset_kg`` heavier than nominal, the law commanding a straight-down descent at ``rate_mps``, the
actuators driven to the targets the law's rates integrate to, navigation from truth (:func:`nav_from_truth`).
The options are where those tests differ: where the descent starts, its rate, a brake to a lower rate part
way, a stuck depth sensor, other actuator limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from firmware_py.control import make_controller
from firmware_py.control.model import ActuatorLimits
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.control.vertical import VerticalController
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore
from sim.parameters import load_params
from sim.plant import InitialCondition, Plant, UniformWater
from tests.helpers.truth_nav import nav_from_truth

#: The control step [s] of every descent flown here.
DT_S = 0.1
#: Sea water's density [kg/m^3] for turning a mass offset into the hull volume that makes it.
_RHO_KG_M3 = 1025.0


@dataclass
class Descent:
    """What :func:`argo_descent` leaves: the law and the plant at the end, and the profile flown."""

    ctl: VerticalController
    plant: Plant
    #: true depth [m] after each tick
    depths: list[float]
    #: the largest depth rate [m/s] the law was given (at the start of a tick)
    max_rate_mps: float
    #: the largest catch-up [m/s] the law added to its command (after a tick)
    max_catch_up_mps: float


def argo_descent(
    offset_kg: float,
    duration_s: float,
    *,
    rate_mps: float = 0.4,
    start_depth_m: float = 1.5,
    ballast_kg: float = 0.05,
    limits: ActuatorLimits | None = None,
    brake_at_s: float = math.inf,
    brake_rate_mps: float = 0.2,
    stuck_depth_m: float = math.nan,
) -> Descent:
    """Fly ``duration_s`` of a descent at ``rate_mps`` in a hull ``offset_kg`` heavier than nominal.

    The defaults are the first descent from the surface: the floating hull at 1.5 m with 0.05 kg of ballast.
    ``limits``: the actuators' (default: those of the default parameters). From ``brake_at_s`` the command is
    ``brake_rate_mps`` (the sequencer's brake ahead of a park depth). A finite ``stuck_depth_m`` replaces the
    depth the law is given (a stuck sensor; the depth rate stays true).
    """
    base = load_params("consistent")
    hull = replace(base.hull, volume_ref=base.hull.volume_ref - offset_kg / _RHO_KG_M3)
    initial = InitialCondition(depth_m=start_depth_m, m_b_kg=ballast_kg)
    plant = Plant(replace(base, hull=hull), UniformWater(), dt_s=DT_S, initial=initial)
    if limits is None:
        limits = control_limits(ParamStore().section(ActParams))
    ctl = make_controller("vertical", limits=limits)
    assert isinstance(ctl, VerticalController)
    nav, sp, rates = NavState(), Setpoint(), ActuatorRates()
    sp.theta_d, sp.u_d = -0.5 * math.pi, rate_mps
    nav_from_truth(plant, nav)
    ctl.reset(nav, rates)
    tg = [plant.truth.m_b_kg, plant.truth.r_mrx_m, plant.truth.gamma_rad]
    out = Descent(ctl, plant, [], 0.0, -math.inf)
    for i in range(round(duration_s / DT_S)):
        if i * DT_S >= brake_at_s:
            sp.u_d = brake_rate_mps
        nav_from_truth(plant, nav)
        if not math.isnan(stuck_depth_m):
            nav.depth_m = stuck_depth_m
        ctl.step(nav, sp, DT_S, rates)
        out.max_rate_mps = max(out.max_rate_mps, nav.depth_rate_mps)
        out.max_catch_up_mps = max(out.max_catch_up_mps, ctl.catch_up_mps)
        tg[0] += rates.m_b_dot * DT_S
        tg[1] += rates.r_mrx_dot * DT_S
        tg[2] += rates.gamma_dot * DT_S
        plant.set_targets(tg[0], tg[1], tg[2])
        plant.step()
        out.depths.append(float(plant.truth.z_m))
    return out

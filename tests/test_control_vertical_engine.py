"""The vertical law against an engine slower than its parameters say (issue 30; the mixed bench's finding).

The flight software integrates the law's ballast rates into the target it sends the engine. An engine four
times slower than ACT_MB_* let that target run far ahead of the feedback: the 30 m argo_shallow descent kept
bleeding for 90 s after the ascent began and sank to 103 m. The law now bounds the target's lead over the
feedback by what a healthy engine trails (rate x (ACT_MB_TAU_S + GAP_MARGIN_S)), so it commands the rate the
feedback achieves. These tests fly the law's ballast channel against a synthetic rate-limited engine.
"""

from __future__ import annotations

import math
from dataclasses import replace

from firmware_py.control import make_controller
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.control.vertical import GAP_MARGIN_S
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore

DT_S = 0.1
LIMITS = control_limits(ParamStore().section(ActParams))


def _max_lead(slow: float, tau_s: float, duration_s: float = 120.0) -> tuple[float, float]:
    """(max target - feedback, the law's achieved-rate estimate) with an engine at ``slow`` x the rates.

    The hull is held at 10 m, still (a light hull the law keeps asking to be heavier): the ballast runs
    at its rate limit the whole time, the worst case for the target's lead.
    """
    lim = replace(LIMITS, m_b_tau_s=tau_s)
    ctl = make_controller("vertical", limits=lim)
    nav, sp, rates = NavState(), Setpoint(), ActuatorRates()
    sp.theta_d, sp.u_d = -0.5 * math.pi, 0.4
    nav.depth_m, nav.depth_rate_mps, nav.m_b_kg = 10.0, 0.0, -1.0
    nav.gamma_rad = math.pi
    ctl.reset(nav, rates)
    target, engine = nav.m_b_kg, nav.m_b_kg
    lead = 0.0
    for _ in range(round(duration_s / DT_S)):
        ctl.step(nav, sp, DT_S, rates)
        target = min(lim.m_b_max_kg, max(lim.m_b_min_kg, target + rates.m_b_dot * DT_S))
        step = slow * lim.m_b_rate_max_kgps * DT_S  # the slow engine: a quarter of the rated rate
        engine += max(-step, min(step, target - engine))
        nav.m_b_kg = engine
        lead = max(lead, target - engine)
    return lead, float(getattr(ctl, "achieved_rate_kgps", math.nan))


def test_a_slow_engines_target_leads_its_feedback_by_no_more_than_a_healthy_engine_trails() -> None:
    lead, achieved = _max_lead(0.25, LIMITS.m_b_tau_s)
    bound = LIMITS.m_b_bleed_rate_max_kgps * (LIMITS.m_b_tau_s + GAP_MARGIN_S)
    assert lead <= bound + 1e-6, (lead, bound)
    # the law measures what the engine achieves: a quarter of the rated rate, not the parameter's
    assert abs(achieved - 0.25 * LIMITS.m_b_rate_max_kgps) < 0.05 * LIMITS.m_b_rate_max_kgps, achieved


def test_without_the_bound_the_target_runs_away_from_a_slow_engine() -> None:
    """The constructed failure: a lag parameter of 100 s makes the bound ~1 kg, i.e. no bound at all."""
    lead, _ = _max_lead(0.25, 100.0)
    assert lead > 0.2, lead

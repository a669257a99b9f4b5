"""The glide law's leg change (dive <-> climb) step by step: the pump's full rate and the pitch-over lead.

At a leg change the ballast must swap sign (~1 kg at 1.5 g/s: ~800 s, the longest part of the turn). The law
holds the pitch on the old side while the estimated net buoyancy m_b - b_hat has the old leg's sign, and
releases it early by the ballast the pump still moves during half the pitch-over (the pitch reference turns
at ``ref_rate_max_rad_s``), so that the hull passes level as it reaches neutral. During the swap the pump
runs at its full rate, not at the command filters' margin.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from firmware_py.control import (
    ActuatorRates,
    ControlModel,
    GlideBacksteppingController,
    GlideBacksteppingGains,
    NavState,
    Setpoint,
)
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore

ACT = ParamStore().section(ActParams)
LIMITS = replace(control_limits(ACT), gamma_min_rad=-ACT.ACT_GAM_GLIDE, gamma_max_rad=ACT.ACT_GAM_GLIDE)
GAINS = GlideBacksteppingGains()
DT_S = 0.1


def _diving(m_net_kg: float, b_hat: float = 0.4) -> tuple[GlideBacksteppingController, NavState]:
    """The law in a steady -45 deg dive with net buoyancy ``m_net_kg`` (heavy > 0) by its estimate."""
    ctl = GlideBacksteppingController(ControlModel(), GAINS, LIMITS)
    nav = NavState()
    nav.theta = math.radians(-45.0)
    nav.u = 0.4
    nav.w = 0.01
    nav.m_b_kg = b_hat + m_net_kg
    ctl.reset(nav, ActuatorRates())
    ctl.b_hat = b_hat
    return ctl, nav


def _climb_command() -> Setpoint:
    sp = Setpoint()
    sp.theta_d = math.radians(45.0)
    sp.u_d = 0.4
    return sp


def _lead_kg() -> float:
    """The ballast the pump moves at its full rate in half the 90 deg pitch-over."""
    return LIMITS.m_b_rate_max_kgps * 0.5 * math.radians(90.0) / GAINS.ref_rate_max_rad_s


def test_the_swap_runs_the_pump_at_its_full_rate() -> None:
    ctl, nav = _diving(0.6)
    out = ActuatorRates()
    ctl.step(nav, _climb_command(), DT_S, out)
    assert ctl.governor_active and ctl.ballast_drive
    # the full rate, not the command filters' rate_margin (0.9) of it
    assert out.m_b_dot == pytest.approx(-LIMITS.m_b_rate_max_kgps, rel=1e-9)
    assert out.m_b_dot < -GAINS.rate_margin * LIMITS.m_b_rate_max_kgps


@pytest.mark.parametrize(("fraction", "held"), [(1.3, True), (0.7, False)])
def test_the_pitch_hold_is_released_by_the_pitch_over_lead(fraction: float, held: bool) -> None:
    lead = _lead_kg()
    assert 0.03 < lead < 0.1  # ~0.06 kg: ~40 s of pumping
    ctl, nav = _diving(fraction * lead)
    out = ActuatorRates()
    ctl.step(nav, _climb_command(), DT_S, out)
    assert ctl.governor_active is held
    assert ctl.ballast_drive  # the ballast still swaps either way (the pitch is on the old side)


def test_a_heavy_hull_is_never_pitched_up_early() -> None:
    """Released early, the hull must still reach neutral before the pitch passes level: step it through."""
    ctl, nav = _diving(0.3)
    sp = _climb_command()
    out = ActuatorRates()
    level_net = math.nan
    for _ in range(round(600.0 / DT_S)):
        ctl.b_hat = 0.4  # the estimate is the truth here (this stand-in has no surge dynamics to learn from)
        ctl.step(nav, sp, DT_S, out)
        nav.m_b_kg += out.m_b_dot * DT_S
        # the pitch follows the law's own reference (the chain's lag is the plant's, not tested here)
        nav.theta = ctl.theta_reference_rad
        if nav.theta >= 0.0 and math.isnan(level_net):
            level_net = nav.m_b_kg - 0.4
    assert not math.isnan(level_net)
    # at level the hull is neutral to within a few seconds of pumping, never still heavy by the lead
    assert abs(level_net) < 0.3 * _lead_kg()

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
from typing import Any

from firmware_py.control import vertical
from firmware_py.control.model import ActuatorLimits
from firmware_py.control.vertical import VerticalController
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore
from tests.helpers.argo_descent import DT_S, argo_descent

LIMITS = control_limits(ParamStore().section(ActParams))


def _fly(offset_kg: float, limits: ActuatorLimits, duration_s: float = 300.0) -> tuple[float, float, float]:
    """(depth, max depth rate, observed offset) after ``duration_s`` of an Argo descent at 0.4 m/s from the
    surface, ``offset_kg`` heavy."""
    d = argo_descent(offset_kg, duration_s, limits=limits)
    return d.depths[-1], d.max_rate_mps, d.ctl.observed_offset_kg


def _depth_after(offset_kg: float, limits: ActuatorLimits, duration_s: float = 300.0) -> float:
    return _fly(offset_kg, limits, duration_s)[0]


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


def test_the_observer_finds_the_hulls_offset_and_the_profiles_stay_within_a_tighter_band() -> None:
    """Wave 4: the integral is the observed offset b = m_b - (M1 a + K_D0 w|w|) / g while the hull moves.

    The law sees only its NavState (depth, depth rate, ballast feedback); the plant's offset is its truth.
    Before (integral preset from the floating hull, ballast held to the rated rate once moving): the heavy
    hull overshot to 0.48 m/s and was 17 % ahead, the light one 14 % behind; no offset was observed.
    """
    nominal, _, b_nom = _fly(0.0, LIMITS)
    light, _, b_light = _fly(-0.3, LIMITS)
    heavy, w_heavy, b_heavy = _fly(0.3, LIMITS)
    assert abs((b_light - b_nom) - 0.3) < 0.03, (b_light, b_nom)  # 0.3 kg more ballast to be neutral
    assert abs((b_heavy - b_nom) + 0.3) < 0.03, (b_heavy, b_nom)
    assert w_heavy < 0.43, w_heavy  # no overshoot past the 0.4 m/s target
    assert heavy < 1.1 * nominal, (heavy, nominal)
    assert light > 0.88 * nominal, (light, nominal)


def _profile(
    offset_kg: float,
    duration_s: float = 450.0,
    brake_at_s: float = math.inf,
    stuck_depth_m: float = math.nan,
) -> tuple[list[float], VerticalController]:
    """Depth every tick of an Argo descent at 0.4 m/s from the surface (0.2 m/s from ``brake_at_s``, as the
    sequencer's brake asks; the depth reading stuck at ``stuck_depth_m`` if given), and the controller."""
    d = argo_descent(offset_kg, duration_s, brake_at_s=brake_at_s, stuck_depth_m=stuck_depth_m)
    assert d.max_catch_up_mps <= vertical.CATCH_MAX_MPS  # the commanded extra stayed bounded on every tick
    return d.depths, d.ctl


def _time_to(depths: list[float], depth_m: float) -> float:
    """First time [s] the profile is at ``depth_m`` or deeper."""
    for i, z in enumerate(depths):
        if z >= depth_m:
            return (i + 1) * DT_S
    return math.inf


def test_a_light_hulls_first_descent_is_within_ten_percent_of_the_nominals_timing() -> None:
    """Wave 5: the first descent catches up on its depth schedule (at most CATCH_MAX_MPS over the command).

    Timing: the time each hull takes to the depth the nominal hull reaches at 300 s. Before (the law tracking
    the commanded rate) the light hull took 329.9 s (+10.0 %) here and 332 s on the paper mission: it floats
    while the valve takes its 0.3 kg on and keeps that lag at the commanded rate.
    """
    nominal, ctl_nom = _profile(0.0)
    light, ctl_light = _profile(-0.3)
    heavy, _ = _profile(0.3)
    d300 = nominal[round(300.0 / DT_S) - 1]
    assert 90.0 < d300 < 121.0
    # within 10 % (the target), and within 5 %, which the old law (+10.0 %) fails: the next test
    assert abs(_time_to(light, d300) / 300.0 - 1.0) < 0.05, _time_to(light, d300)
    assert abs(_time_to(heavy, d300) / 300.0 - 1.0) < 0.10, _time_to(heavy, d300)
    # the catch-up ran and ended (lag closed, ~410 s); the commanded extra stayed bounded (asserted per tick)
    assert not ctl_light.catching_up
    w_max = max(b - a for a, b in zip(light, light[10:], strict=False))  # over 1 s
    assert w_max < 0.4 + vertical.CATCH_MAX_MPS + 0.01, w_max
    # a hull neutral at the start lags no more than start_lag_m: the nominal's profile is not pushed on
    assert not ctl_nom.catching_up


def test_without_the_catch_up_the_light_hull_is_more_than_ten_percent_late(monkeypatch: Any) -> None:
    """The constructed failure: the same law with the catch-up's bound at 0 (the law before this wave)."""
    nominal, _ = _profile(0.0)
    d300 = nominal[round(300.0 / DT_S) - 1]
    monkeypatch.setattr(vertical, "CATCH_MAX_MPS", 0.0)
    light, _ = _profile(-0.3)
    assert _time_to(light, d300) / 300.0 - 1.0 >= 0.05, _time_to(light, d300)  # 329.9 s: +10.0 %


def test_the_catch_up_ends_for_good_when_the_commanded_rate_falls() -> None:
    """The sequencer's brake ahead of a park depth must get the rate it asks for: once the command falls the
    catch-up stops and does not come back, though the light hull still lags its schedule."""
    _, ctl = _profile(-0.3, duration_s=200.0, brake_at_s=100.0)
    assert not ctl.catching_up and ctl.catch_up_mps == 0.0


def test_a_stuck_depth_reading_does_not_hold_the_catch_up_on() -> None:
    """The lag is the depth-rate error integrated, not the schedule minus the depth: a depth sensor stuck at
    the floating hull's 1.5 m (never "off the surface"; the offset observer off too, so the hull lags ~18 m)
    still ends the catch-up once the lag is closed at the commanded rate (~400 s), as the schedule minus the
    stuck depth never would."""
    _, ctl = _profile(0.0, duration_s=450.0, stuck_depth_m=1.5)
    assert not ctl.catching_up and ctl.catch_up_mps == 0.0

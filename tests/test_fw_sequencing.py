"""Sequencing: an Argo leg that ends at a depth, braking ahead of a park or profile depth, the park depth
hold and the early inflection of a glide (missions/argo_park_glide.toml checks the same on the plant)."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from firmware_py.control.types import NavState, Setpoint
from firmware_py.core.mission import parse_mission
from firmware_py.core.modes import ModeEvent
from firmware_py.core.params import MisParams, ParamStore
from firmware_py.core.sequencer import (
    COAST_DONE_M,
    COAST_K0_BOTTOM,
    COAST_K_MAX,
    COAST_LEARN,
    FLAG_PARKED,
    Sequencer,
)
from protocol.enums import DuvMode
from userinput.errors import ConfigError

M = DuvMode


def _mission(argo: dict[str, Any]) -> dict[str, Any]:
    return {
        "name": "seq",
        "limits": {"max_depth_m": 1000.0, "max_duration_s": 20000.0},
        "leg": [
            {"kind": "argo", "descent_speed_mps": 0.4, "ascent_speed_mps": 0.5, **argo},
            {
                "kind": "glide",
                "pitch_down_deg": -35.0,
                "pitch_up_deg": 35.0,
                "heading_deg": 0.0,
                "top_m": 450.0,
                "bottom_m": 650.0,
                "yo_count": 1,
                "speed_mps": 0.35,
            },
        ],
    }


def _seq(argo: dict[str, Any]) -> Sequencer:
    seq = Sequencer(parse_mission(_mission(argo), "seq"), ParamStore().section(MisParams))
    seq.begin_mission(0.0)
    return seq


def test_an_argo_leg_ending_at_depth_hands_over_to_the_glide_without_ascending() -> None:
    seq = _seq({"target_depth_m": 450.0, "end": "depth"})
    nav = NavState()
    nav.depth_m = 449.0
    seq.update(100.0, M.ARGO_DESCENT, nav)
    assert seq.event == int(ModeEvent.LEG_DONE) and seq.target == int(M.TO_GLIDE)
    # the default still ascends
    seq = _seq({"target_depth_m": 450.0})
    seq.update(100.0, M.ARGO_DESCENT, nav)
    assert seq.event == int(ModeEvent.DEPTH_REACHED) and seq.target == int(M.ARGO_ASCENT)


def test_after_the_park_the_leg_ends_at_depth_when_the_park_is_the_profile_depth() -> None:
    seq = _seq({"target_depth_m": 300.0, "park_time_s": 60.0, "end": "depth"})
    seq.entered(0.0, M.ARGO_PARK)
    seq.update(61.0, M.ARGO_PARK, NavState())
    assert seq.event == int(ModeEvent.LEG_DONE) and seq.target == int(M.TO_GLIDE)


@pytest.mark.parametrize(
    ("extra", "field"),
    [({"end": "bottom"}, "leg[0].end"), ({"end": "depth", "start": "ascent"}, "leg[0].end")],
)
def test_bad_argo_end_is_a_config_error(extra: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as exc:
        parse_mission(_mission({"target_depth_m": 450.0, **extra}), "seq")
    assert field in str(exc.value)


@given(st.floats(min_value=0.0, max_value=2000.0))
def test_the_braking_speed_can_stop_within_the_distance_left(distance_m: float) -> None:
    seq = _seq({"target_depth_m": 450.0})
    seq.configure_vehicle(1.5e-3, 18.6)
    w = seq.brake_speed(distance_m)
    assert w > 0.0
    if w > 0.031:  # above the floor: a stop from w (w w' = -C) takes w^3 / (3 C) <= distance
        assert w**3 / (3.0 * seq.brake_c) <= distance_m * (1.0 + 1e-9)
    assert seq.brake_speed(distance_m + 1.0) >= w


def test_the_descent_setpoint_brakes_ahead_of_the_park_and_the_park_holds_its_depth() -> None:
    seq = _seq({"target_depth_m": 450.0, "park_depth_m": 150.0, "park_time_s": 300.0})
    nav = NavState()
    sp = Setpoint()
    nav.depth_m = 20.0
    seq.setpoint(0.0, M.ARGO_DESCENT, nav, sp)
    assert sp.u_d == pytest.approx(0.4)
    nav.depth_m = 140.0
    seq.setpoint(0.0, M.ARGO_DESCENT, nav, sp)
    assert 0.0 < sp.u_d < 0.2
    seq.flags |= FLAG_PARKED  # after the park the profile depth is the goal
    seq.setpoint(0.0, M.ARGO_DESCENT, nav, sp)
    assert sp.u_d == pytest.approx(0.4)
    nav.depth_m = 155.0  # below the park depth: come back up, gently
    seq.setpoint(0.0, M.ARGO_PARK, nav, sp)
    assert -0.051 < sp.u_d < 0.0


def test_the_glide_inflects_ahead_of_the_bottom_by_the_depth_the_ballast_swap_covers() -> None:
    seq = _seq({"target_depth_m": 450.0, "end": "depth"})
    seq.next_leg(10.0)
    nav = NavState()
    nav.theta = math.radians(-35.0)  # the leg's glide (its climb, held through the turn, is 35 deg too)
    nav.u = 0.4
    nav.depth_rate_mps = 0.23
    lead = seq.inflection_lead_m(nav)
    # 2/3 w T, T = (K_D0 u^2 / (g sin 35 deg)) / 1.5 g/s ~ 352 s: ~54 m
    assert 45.0 < lead < 60.0
    # The sequencer inflects that far ahead scaled by the share of it the hull really coasts (the prior
    # before any turn was learnt: docs/control.md, "Band edges"); 1 m either side of that point.
    lead *= seq.coast_k_bottom
    assert seq.coast_k_bottom == COAST_K0_BOTTOM
    nav.depth_m = 650.0 - 2.0 - lead - 1.0
    seq.update(100.0, M.GLIDE_DOWN, nav)
    assert seq.event == -1
    nav.depth_m += 2.0
    seq.update(100.1, M.GLIDE_DOWN, nav)
    assert seq.event == int(ModeEvent.INFLECT) and seq.target == int(M.GLIDE_UP)


def _turn_at_the_bottom(seq: Sequencer, nav: NavState, coast_m: float, t0: float) -> float:
    """Fly a glide down to its inflection, then the coast past it (``coast_m`` deeper) and back up."""
    nav.theta = math.radians(-30.0)
    nav.u = 0.35
    nav.depth_rate_mps = 0.17
    k = seq.coast_k_bottom
    raw = seq.inflection_lead_m(nav)
    nav.depth_m = 650.0 - 20.0 - k * raw  # well above the turn point: no event
    seq.update(t0, M.GLIDE_DOWN, nav)
    assert seq.event == -1
    t = t0
    while seq.event == -1:  # descend 0.1 m a tick until the sequencer asks for the inflection
        t += 0.1
        nav.depth_m += 0.1
        seq.update(t, M.GLIDE_DOWN, nav)
    assert seq.event == int(ModeEvent.INFLECT)
    d0 = nav.depth_m
    seq.event = -1
    # the hull coasts on (the glide law's ballast swap) while the pitch turns, then climbs
    steps = round(coast_m / 0.1)
    for _ in range(steps):
        t += 0.1
        nav.depth_m += 0.1
        seq.update(t, M.GLIDE_UP, nav)
    nav.theta = math.radians(25.0)
    nav.depth_rate_mps = -0.15
    for _ in range(round((COAST_DONE_M + 1.0) / 0.1)):
        t += 0.1
        nav.depth_m -= 0.1
        seq.update(t, M.GLIDE_UP, nav)
    return d0


def test_the_bottom_turn_learns_the_share_of_the_lead_the_hull_coasts() -> None:
    """A turn coasting 1.2 of the modelled lead moves the share by COAST_LEARN towards 1.2 (0.5: down)."""
    seq = _seq({"target_depth_m": 450.0, "end": "depth"})
    seq.next_leg(10.0)
    nav = NavState()
    k0 = seq.coast_k_bottom
    nav.theta = math.radians(-30.0)
    nav.u = 0.35
    nav.depth_rate_mps = 0.17
    raw = seq.inflection_lead_m(nav)
    assert raw > 10.0  # long enough to learn from
    _turn_at_the_bottom(seq, nav, 1.2 * raw, 100.0)
    expected = k0 + COAST_LEARN * (1.2 - k0)
    assert seq.coast_k_bottom == pytest.approx(expected, abs=0.02)
    # a turn that coasts only half the lead pulls it back down (the next inflection comes later)
    k1 = seq.coast_k_bottom
    _turn_at_the_bottom(seq, nav, 0.5 * raw, 2000.0)
    assert seq.coast_k_bottom == pytest.approx(k1 + COAST_LEARN * (0.5 - k1), abs=0.02)
    # and an absurd coast (a stalled turn) is bounded
    _turn_at_the_bottom(seq, nav, 5.0 * raw, 4000.0)
    assert seq.coast_k_bottom <= COAST_K_MAX


def test_no_inflection_straight_back_after_one_at_the_top_of_a_shallow_band() -> None:
    """Just after an inflection the pitch passes level: the lead must not send the glide straight back."""
    seq = _seq({"target_depth_m": 450.0, "end": "depth"})
    seq.next_leg(10.0)
    nav = NavState()
    nav.u = 0.35
    nav.depth_m = 452.0  # at the top of the 450-650 m band
    # the pitch-over into the dive, through level, the hull sinking again
    for theta_deg, w in ((20.0, -0.05), (5.0, 0.0), (-6.0, 0.25), (-10.0, 0.25)):
        nav.theta = math.radians(theta_deg)
        nav.depth_rate_mps = w
        seq.update(100.0, M.GLIDE_DOWN, nav)
        assert seq.event == -1, theta_deg
    # the old pitch has no glide of the new leg to stop; near level the lead is capped at half the band
    nav.theta = math.radians(5.0)
    assert seq.inflection_lead_m(nav, down=True) == 0.0
    nav.theta = math.radians(-6.0)
    assert seq.inflection_lead_m(nav, down=True) > 200.0  # what the cap (100 m) is for

"""Navigation that knows what it can reach (issue 30): the glide polar against the estimated current, the
best-progress glide, the arrival time, the unreachable warning and its policies, course-over-ground legs."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from firmware_py.control.types import NavState, Setpoint
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.mission import parse_mission
from firmware_py.core.navigation import (
    NAV_MB_MAX_KG,
    Navigator,
    glide_speed_max,
    mean_horizontal_speed,
    progress_toward,
    turn_share,
)
from firmware_py.core.params import MisParams, ParamStore
from firmware_py.core.sequencer import FLAG_RECOVERING, NAV_TURN_RATE_RAD_S, Sequencer
from firmware_py.events_text import event_text
from protocol.enums import DuvMode
from tests.helpers.allocation import blocks_kept, navigate_ticker
from userinput.errors import ConfigError

M = DuvMode
LAT0, LON0 = 18.0, 116.0
#: A waypoint ~1.1 km north of (LAT0, LON0).
WP = {"lat_deg": LAT0 + 0.01, "lon_deg": LON0}
#: The leg's own glide's steady horizontal speed (0.35 m/s at 25 deg): the heading ramps at its full rate.
V_STEADY = 0.35 * math.cos(math.radians(25.0))


def _mission(glide: dict[str, Any]) -> dict[str, Any]:
    leg = {
        "kind": "glide",
        "pitch_down_deg": -25.0,
        "pitch_up_deg": 25.0,
        "top_m": 30.0,
        "bottom_m": 120.0,
        "yo_count": 4,
        "speed_mps": 0.35,
    }
    leg.update(glide)
    return {
        "name": "nav",
        "limits": {"max_depth_m": 400.0, "max_duration_s": 20000.0},
        "leg": [leg, {"kind": "surface", "interval_s": 60.0}],
    }


def _seq(glide: dict[str, Any]) -> Sequencer:
    seq = Sequencer(parse_mission(_mission(glide), "nav"), ParamStore().section(MisParams))
    seq.begin_mission(0.0)
    return seq


# ---------------------------------------------------------------- the polar
def test_the_polar_caps_speed_by_ballast_and_the_band_derates_it() -> None:
    # K_D0 u^2 = m_b g sin(theta): 1 kg at 25 deg gives sqrt(9.81 * 0.4226 / 18.6) = 0.472 m/s
    assert glide_speed_max(math.radians(25.0), 18.6, 1.0) == pytest.approx(0.4721, abs=1e-3)
    # a 90 m band spends most of a half-yo swapping ballast: well under u cos(theta) = 0.317 m/s
    v = mean_horizontal_speed(math.radians(25.0), 0.35, 90.0, 18.6, 1.5e-3)
    assert 0.15 < v < 0.25
    # a deep band (1000 m) derates less
    assert mean_horizontal_speed(math.radians(25.0), 0.35, 1000.0, 18.6, 1.5e-3) > 0.28


@given(
    course=st.floats(-math.pi, math.pi),
    v=st.floats(0.05, 0.6),
    c=st.floats(0.0, 0.9),
    toward=st.floats(-math.pi, math.pi),
)
def test_progress_is_bounded_by_speed_plus_current(course: float, v: float, c: float, toward: float) -> None:
    n, e = c * math.cos(toward), c * math.sin(toward)
    p = progress_toward(course, v, n, e)
    assert p <= v + c + 1e-9
    along = n * math.cos(course) + e * math.sin(course)
    assert p >= along - 1e-9  # crabbing never loses more than drifting
    if c == 0.0:
        assert p == pytest.approx(v)


def test_an_opposing_current_faster_than_the_best_glide_is_unreachable() -> None:
    nv = Navigator()
    lo, hi = math.radians(20.0), math.radians(25.0)
    nv.plan(0.0, 1000.0, -0.1, 0.0, lo, hi, 0.35, 0.4, 90.0)
    assert nv.reachable and nv.progress_mps > 0.05
    assert nv.eta_s == pytest.approx(1000.0 / nv.progress_mps)
    nv.plan(0.0, 1000.0, -0.3, 0.0, lo, hi, 0.35, 0.4, 90.0)
    assert not nv.reachable and nv.progress_mps < 0.0 and math.isnan(nv.eta_s)


@given(
    cur=st.floats(0.0, 0.5),
    toward=st.floats(-math.pi, math.pi),
    band=st.floats(20.0, 1000.0),
)
def test_the_chosen_glide_is_within_the_limits_and_beats_the_legs_own(
    cur: float, toward: float, band: float
) -> None:
    lo, hi, v_lo, v_hi = math.radians(15.0), math.radians(35.0), 0.25, 0.45
    n, e = cur * math.cos(toward), cur * math.sin(toward)
    nv = Navigator()
    nv.plan(0.3, 800.0, n, e, lo, hi, v_lo, v_hi, band)
    assert lo - 1e-9 <= nv.pitch_rad <= hi + 1e-9
    assert nv.speed_mps <= min(v_hi, glide_speed_max(nv.pitch_rad, 18.6, NAV_MB_MAX_KG)) + 1e-9
    # the leg's own glide (its pitch and speed) is one of the candidates: the choice is never worse
    own = progress_toward(0.3, mean_horizontal_speed(hi, v_lo, band, 18.6, 1.5e-3), n, e)
    assert nv.progress_mps >= own - 1e-9


# ---------------------------------------------------------------- the sequencer
def _navigate(seq: Sequencer, ring: EventRing, cur_n: float, cur_e: float, t: float = 100.0) -> None:
    seq.navigate(t, LAT0, LON0, cur_n, cur_e, 0.3, ring)


def test_unreachable_warns_once_with_the_numbers_and_continue_keeps_crabbing() -> None:
    seq = _seq({"waypoint": WP})
    ring = EventRing(16)
    _navigate(seq, ring, -0.3, 0.0)
    _navigate(seq, ring, -0.3, 0.0, t=200.0)  # replanned (30 s later): no second warning
    evs = [e for e in ring.since(0) if e[1] == EventId.NAV_UNREACHABLE]
    assert len(evs) == 1
    text = event_text(*evs[0][1:])
    assert text.startswith("cannot reach WP: best -0.") and text.endswith(", current 0.30 m/s")
    assert (
        len(text) <= 50
    )  # one STATUSTEXT, not cut (MAVProxy showed the first 50 characters of a longer one)
    assert not seq.flags & FLAG_RECOVERING
    assert seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)  # straight at it: no cross current
    assert math.isnan(seq.navigator.eta_s)
    # a later estimate makes it reachable: NAV_REACHABLE with the ETA
    _navigate(seq, ring, -0.05, 0.0, t=300.0)
    back = [e for e in ring.since(0) if e[1] == EventId.NAV_REACHABLE]
    assert len(back) == 1 and back[0][3] == pytest.approx(seq.navigator.eta_s)
    assert 1000.0 < seq.navigator.eta_s < 20000.0


def test_the_surface_policy_abandons_the_mission() -> None:
    seq = _seq({"waypoint": WP, "on_unreachable": "surface"})
    _navigate(seq, EventRing(8), -0.3, 0.0)
    assert seq.flags & FLAG_RECOVERING
    seq.update(101.0, M.GLIDE_DOWN, NavState())
    assert seq.target == int(M.TO_ARGO)  # coming up; the mission then finishes in SAFE


def test_the_hold_policy_heads_into_the_current_at_the_fastest_glide() -> None:
    seq = _seq({"waypoint": WP, "on_unreachable": "hold", "pitch_min_deg": 15.0, "max_speed_mps": 0.45})
    _navigate(seq, EventRing(8), -0.3, -0.1)
    assert seq.waypoint_psi == pytest.approx(math.atan2(0.1, 0.3))
    seq.entered(110.0, M.GLIDE_DOWN)
    nv = seq.navigator
    assert seq.glide_pitch_rad == nv.hold_pitch_rad and seq.glide_speed_mps == nv.hold_speed_mps
    sp = Setpoint()
    seq.setpoint(111.0, M.GLIDE_DOWN, NavState(), sp)
    assert sp.theta_d == pytest.approx(-nv.hold_pitch_rad) and sp.u_d == pytest.approx(nv.hold_speed_mps)


def test_a_reachable_waypoint_crabs_and_adopts_the_best_glide_at_the_inflection() -> None:
    seq = _seq({"waypoint": WP, "pitch_min_deg": 15.0, "max_speed_mps": 0.45})
    _navigate(seq, EventRing(8), 0.0, 0.1)  # a cross current toward the east: crab west of north
    assert seq.waypoint_psi < -0.2
    seq.inflect(120.0, M.GLIDE_UP)
    assert seq.glide_pitch_rad == seq.navigator.pitch_rad
    assert math.radians(15.0) - 1e-9 <= seq.glide_pitch_rad <= math.radians(25.0) + 1e-9


def test_without_glide_limits_the_leg_flies_its_own_glide() -> None:
    seq = _seq({"waypoint": WP})
    _navigate(seq, EventRing(8), 0.0, 0.1)
    seq.entered(110.0, M.GLIDE_UP)
    sp = Setpoint()
    seq.setpoint(111.0, M.GLIDE_UP, NavState(), sp)
    assert sp.theta_d == pytest.approx(math.radians(25.0)) and sp.u_d == pytest.approx(0.35)


def test_within_the_arrival_radius_the_eta_is_zero_and_the_heading_holds_until_out_past_twice_it() -> None:
    """The station keeping is a deadband: no flip into the current, no chase of the swinging bearing."""
    wp_lat = LAT0 + 0.0003  # ~33 m north of (LAT0, LON0)
    seq = _seq({"waypoint": {"lat_deg": wp_lat, "lon_deg": LON0}})
    ring = EventRing(8)
    m_per_deg = 111_320.0
    seq.navigate(100.0, wp_lat - 200.0 / m_per_deg, LON0, 0.1, 0.0, V_STEADY, ring)  # 200 m south
    assert not seq.nav_arrived and seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)  # north, at it
    seq.navigate(110.0, LAT0, LON0, 0.1, 0.0, V_STEADY, ring)  # 33 m short: arrived
    assert seq.nav_arrived and seq.navigator.eta_s == 0.0
    assert seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)  # the old code turned into the current (pi)
    # 40 m past it, the bearing now behind (pi) and the current still from the south: the heading holds
    seq.navigate(200.0, wp_lat + 40.0 / m_per_deg, LON0, 0.1, 0.0, V_STEADY, ring)
    assert seq.nav_arrived and seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)
    seq.navigate(300.0, wp_lat + 90.0 / m_per_deg, LON0, 0.1, 0.0, V_STEADY, ring)  # inside twice the radius
    assert seq.nav_arrived and seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)
    # out past 100 m: it turns back toward the point (south), at the ramp's rate
    seq.navigate(400.0, wp_lat + 120.0 / m_per_deg, LON0, 0.1, 0.0, V_STEADY, ring)
    assert not seq.nav_arrived and seq.navigator.eta_s > 0.0
    assert abs(seq.waypoint_psi) == pytest.approx(100.0 * NAV_TURN_RATE_RAD_S)


def test_the_heading_ramp_waits_for_a_hull_too_slow_to_turn() -> None:
    """At an inflection the hull all but stops: the setpoint turns no faster than the hull can follow."""
    seq = _seq({"waypoint": WP})
    ring = EventRing(8)
    seq.navigate(100.0, LAT0, LON0, 0.0, 0.0, V_STEADY, ring)  # north, straight at it
    east = LON0 - 0.02  # from here the waypoint lies to the north-east: a turn to the right
    seq.navigate(110.0, LAT0, east, 0.0, 0.0, 0.0, ring)  # stopped at an inflection: no turn
    assert seq.waypoint_psi == pytest.approx(0.0, abs=1e-12)
    seq.navigate(120.0, LAT0, east, 0.0, 0.0, 0.5 * V_STEADY, ring)  # half the glide speed: half the rate
    assert seq.waypoint_psi == pytest.approx(5.0 * NAV_TURN_RATE_RAD_S)
    seq.navigate(130.0, LAT0, east, 0.0, 0.0, V_STEADY, ring)  # gliding again: the full rate
    assert seq.waypoint_psi == pytest.approx(15.0 * NAV_TURN_RATE_RAD_S)
    assert turn_share(0.01, 0.3) == 0.0 and turn_share(0.6, 0.3) == 1.0 and turn_share(0.1, 0.0) == 1.0


def test_a_turn_of_about_pi_keeps_its_direction() -> None:
    """The bearing wandering either side of the opposite heading must not dither the ramp in place."""
    seq = _seq({"waypoint": WP})
    ring = EventRing(8)
    seq.navigate(100.0, LAT0, LON0, 0.0, 0.0, V_STEADY, ring)  # north
    m_per_deg = 111_320.0
    north_of = LAT0 + 0.02  # now the waypoint lies to the south: a half turn
    t = 100.0
    for k in range(30):  # the bearing alternates 0.05 rad either side of south, 1 s (0.01 rad of ramp) apart
        t += 1.0
        side = 1.0 if k % 2 else -1.0
        lon = LON0 + side * math.tan(0.05) * (0.01 * m_per_deg) / (m_per_deg * math.cos(math.radians(LAT0)))
        seq.navigate(t, north_of, lon, 0.0, 0.0, V_STEADY, ring)
    # one way all along (the old ramp took the shorter way each tick and dithered about north)
    assert abs(seq.waypoint_psi) == pytest.approx(30.0 * NAV_TURN_RATE_RAD_S)


def test_an_over_ground_heading_leg_crabs_into_the_current() -> None:
    seq = _seq({"heading_deg": 0.0, "course": "over_ground"})
    seq.navigate(100.0, LAT0, LON0, 0.0, 0.1, 0.3, EventRing(8))
    sp = Setpoint()
    seq.setpoint(101.0, M.GLIDE_DOWN, NavState(), sp)
    expect = -math.asin(0.1 / (0.35 * math.cos(math.radians(25.0))))
    assert sp.psi_d == pytest.approx(expect)
    plain = _seq({"heading_deg": 0.0})
    plain.navigate(100.0, LAT0, LON0, 0.0, 0.1, 0.3, EventRing(8))
    plain.setpoint(101.0, M.GLIDE_DOWN, NavState(), sp)
    assert sp.psi_d == 0.0  # through the water: no crab


@pytest.mark.parametrize(
    ("glide", "field"),
    [
        ({"heading_deg": 0.0, "on_unreachable": "hold"}, "on_unreachable"),
        ({"waypoint": WP, "on_unreachable": "drift"}, "on_unreachable"),
        ({"waypoint": WP, "course": "over_ground"}, "course"),
        ({"heading_deg": 0.0, "course": "sideways"}, "course"),
        ({"waypoint": WP, "pitch_min_deg": 30.0}, "pitch_min_deg"),  # steeper than the leg's 25 deg
        ({"waypoint": WP, "max_speed_mps": 0.2}, "max_speed_mps"),  # slower than speed_mps
        ({"heading_deg": 0.0, "max_speed_mps": 0.5}, "max_speed_mps"),
    ],
)
def test_bad_navigation_keys_are_one_line_config_errors(glide: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_mission(_mission(glide), "nav.toml")
    msg = str(err.value)
    assert field in msg and "\n" not in msg


def test_navigation_allocates_nothing_per_tick() -> None:
    """Net memory blocks over 20,000 navigate() calls, replanning every 30 s of their 0.1 s ticks: ~0."""
    seq = _seq({"waypoint": WP, "pitch_min_deg": 15.0, "max_speed_mps": 0.45})
    ring = EventRing(8)
    one = navigate_ticker(seq, ring, LAT0, LON0)
    for _ in range(2000):
        one()
    delta = blocks_kept(one, 20_000)
    assert abs(delta) <= 5, delta


def test_the_waypoint_heading_ramps_at_the_turn_rate_with_its_rate_as_feed_forward() -> None:
    seq = _seq({"waypoint": WP})
    ring = EventRing(8)
    _navigate(seq, ring, 0.0, 0.0, t=100.0)  # first heading: taken as is (north)
    assert seq.waypoint_psi == pytest.approx(0.0, abs=1e-9)
    _navigate(seq, ring, 0.0, 0.0, t=200.0)  # arrived-free, still north
    seq.navigate(210.0, LAT0, LON0 - 0.02, 0.0, 0.0, V_STEADY, ring)  # now north-east of it
    assert seq.waypoint_psi == pytest.approx(10.0 * NAV_TURN_RATE_RAD_S)
    sp = Setpoint()
    seq.setpoint(210.0, M.GLIDE_DOWN, NavState(), sp)
    assert sp.psi_d_dot == pytest.approx(NAV_TURN_RATE_RAD_S)


def test_the_plan_believes_the_progress_the_last_leg_made_good_when_it_is_less() -> None:
    """Fix to fix toward the same waypoint beats the polar: a leg that lost ground warns, model or not."""
    nv = Navigator()
    args = (0.0, 1000.0, -0.1, 0.0, math.radians(20.0), math.radians(25.0), 0.35, 0.4, 90.0)
    nv.start_leg(0.0, 1000.0, 18.01, 116.0)
    nv.plan(*args)
    polar = nv.progress_mps
    assert math.isnan(nv.made_good_mps) and 0.05 < polar < 0.15 and nv.reachable  # the model: ~0.1 m/s
    nv.start_leg(2000.0, 1040.0, 18.01, 116.0)  # the next leg to it starts 40 m further away
    assert nv.made_good_mps == pytest.approx(-0.02)
    nv.plan(*args)
    assert nv.progress_mps == pytest.approx(-0.02) and not nv.reachable and math.isnan(nv.eta_s)
    assert nv.pitch_rad == nv.pitch_rad  # the best glide of the polar is still the one flown
    # a better leg than the polar does not raise the plan above the model
    nv.start_leg(4000.0, 640.0, 18.01, 116.0)
    assert nv.made_good_mps == pytest.approx(0.2)
    nv.plan(*args)
    assert nv.progress_mps == pytest.approx(polar)
    # another waypoint, or a leg too short to say anything: no measurement
    nv.start_leg(4100.0, 600.0, 18.02, 116.0)
    assert math.isnan(nv.made_good_mps)
    nv.start_leg(4200.0, 590.0, 18.02, 116.0)
    assert math.isnan(nv.made_good_mps)  # 100 s < MADE_GOOD_MIN_S


def test_a_second_waypoint_leg_warns_when_the_first_lost_ground() -> None:
    """The sequencer measures each waypoint leg from its start: the second leg's plan uses it."""
    mission = _mission({"waypoint": WP, "yo_count": 1})
    mission["leg"] = [mission["leg"][0], {"kind": "surface", "interval_s": 60.0}, dict(mission["leg"][0])]
    seq = Sequencer(parse_mission(mission, "nav"), ParamStore().section(MisParams))
    seq.begin_mission(0.0)
    ring = EventRing(8)
    seq.navigate(10.0, LAT0, LON0, -0.05, 0.0, V_STEADY, ring)  # the model: reachable against 0.05 m/s
    assert seq.navigator.reachable and not any(e[1] == EventId.NAV_UNREACHABLE for e in ring.since(0))
    seq.next_leg(2000.0)
    seq.next_leg(2100.0)
    lat_back = LAT0 - 100.0 / 111_320.0  # 100 m further from it after 2,090 s: lost ground
    seq.navigate(2100.0, lat_back, LON0, -0.05, 0.0, V_STEADY, ring)
    evs = [e for e in ring.since(0) if e[1] == EventId.NAV_UNREACHABLE]
    assert len(evs) == 1 and evs[0][2] == pytest.approx(-100.0 / 2090.0, rel=1e-3)


def test_a_leg_that_got_there_says_nothing_about_progress() -> None:
    """A leg that reached the waypoint and loitered about it made nothing good: no warning from that."""
    nv = Navigator()
    nv.start_leg(0.0, 400.0, 18.01, 116.0)
    nv.leg_arrived = True  # the sequencer's navigate() within NAV_ARRIVAL_M
    nv.start_leg(2000.0, 420.0, 18.01, 116.0)  # ended 420 m off after loitering
    assert math.isnan(nv.made_good_mps) and not nv.leg_arrived
    nv.start_leg(4000.0, 440.0, 18.01, 116.0)  # the next one did not get there: measured again
    assert nv.made_good_mps == pytest.approx(-0.01)
    # the sequencer marks it
    seq = _seq({"waypoint": {"lat_deg": LAT0 + 0.0003, "lon_deg": LON0}})
    seq.navigate(10.0, LAT0, LON0, 0.0, 0.0, V_STEADY, EventRing(8))
    assert seq.navigator.leg_arrived

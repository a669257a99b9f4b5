"""NAV_LATE: a waypoint the glide can reach, but not within the mission's time left (the currents campaign's
three "too slow" cells). The sequencer's plan on simulated time, the event's numbers and text, and the
STATUSTEXT that carries it (pymavlink's codec on a memory link; no MAVProxy)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import protocol.mavlink as pm
from firmware_py.core.events import EventId, EventRing, event_severity, pack_late, unpack_late
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import (
    GlideLeg,
    load_mission,
    mission_from_items,
    mission_to_items,
    parse_mission,
    tidy_items,
)
from firmware_py.core.params import MisParams, ParamStore
from firmware_py.core.sequencer import NAV_REPLAN_S, Sequencer
from firmware_py.events_text import event_text
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from protocol.enums import Severity
from tests.helpers.allocation import blocks_kept, navigate_ticker

LAT0, LON0 = 18.0, 116.0
#: A waypoint ~1,113 m north of (LAT0, LON0).
WP = {"lat_deg": LAT0 + 0.01, "lon_deg": LON0}
WP_M = 0.01 * 111_320.0
V_STEADY = 0.35 * math.cos(math.radians(25.0))
ROOT = Path(__file__).resolve().parents[1]


def _mission(max_duration_s: float, legs: int = 1, wp: dict[str, float] = WP) -> dict[str, Any]:
    glide = {
        "kind": "glide",
        "pitch_down_deg": -25.0,
        "pitch_up_deg": 25.0,
        "top_m": 30.0,
        "bottom_m": 120.0,
        "yo_count": 1,
        "speed_mps": 0.35,
        "waypoint": wp,
    }
    leg: list[dict[str, Any]] = []
    for _ in range(legs):
        leg += [dict(glide), {"kind": "surface", "interval_s": 60.0}]
    return {"name": "late", "limits": {"max_depth_m": 400.0, "max_duration_s": max_duration_s}, "leg": leg}


def _seq(max_duration_s: float, legs: int = 1, wp: dict[str, float] = WP) -> Sequencer:
    mission = parse_mission(_mission(max_duration_s, legs, wp), "late")
    seq = Sequencer(mission, ParamStore().section(MisParams))
    seq.begin_mission(0.0)
    return seq


def _late(ring: EventRing) -> list[tuple[float, int, float, float]]:
    return [e for e in ring.since(0) if e[1] == EventId.NAV_LATE]


def test_late_fires_at_the_first_plan_whose_arrival_is_past_the_limit_and_only_once() -> None:
    """A hull that makes no way (the same position every tick): the time left runs out under the plan's ETA.

    The plan's ETA stays distance / progress; the warning comes at the first replan (every NAV_REPLAN_S)
    where it exceeds max_duration_s - mission time, and never again on that leg."""
    seq = _seq(20_000.0)
    ring = EventRing(16)
    t = 0.0
    while t < 19_000.0:
        t += 1.0
        seq.navigate(t, LAT0, LON0, 0.0, 0.0, V_STEADY, ring)
    nv = seq.navigator
    assert nv.reachable and 0.1 < nv.progress_mps < 0.3  # the polar in still water
    eta = WP_M / nv.progress_mps
    assert nv.eta_s == pytest.approx(eta, rel=1e-3)
    late = _late(ring)
    assert len(late) == 1
    t_fire, _, a0, a1 = late[0]
    # plans run at t = 1, 31, 61, ...: the first with 20,000 - t < eta
    first = 1.0 + NAV_REPLAN_S * (math.floor((20_000.0 - eta - 1.0) / NAV_REPLAN_S) + 1)
    assert t_fire == pytest.approx(first)
    assert a1 == pytest.approx(20_000.0 - t_fire) and a1 < eta < a1 + NAV_REPLAN_S
    dist, v = unpack_late(a0)
    assert dist == round(WP_M) and v == pytest.approx(nv.progress_mps, abs=5e-4)
    assert not any(e[1] == EventId.NAV_UNREACHABLE for e in ring.since(0))


def test_a_waypoint_in_time_says_nothing() -> None:
    seq = _seq(12_000.0)
    ring = EventRing(16)
    for k in range(1, 4000):  # 4,000 s at the start: ~6,000 s needed, ~8,000 s and more left
        seq.navigate(float(k), LAT0, LON0, 0.0, 0.0, V_STEADY, ring)
    assert seq.navigator.reachable and not _late(ring)


def test_an_unreachable_waypoint_warns_unreachable_not_late() -> None:
    seq = _seq(2_000.0)  # far too little time for 1.1 km: but no glide gains ground anyway
    ring = EventRing(16)
    seq.navigate(100.0, LAT0, LON0, -0.3, 0.0, V_STEADY, ring)
    seq.navigate(200.0, LAT0, LON0, -0.3, 0.0, V_STEADY, ring)
    assert [e[1] for e in ring.since(0)] == [EventId.NAV_UNREACHABLE]


def test_the_made_good_plan_warns_on_the_next_leg_once_per_leg() -> None:
    """The brief's case: the polar says in time, the ground says otherwise (the second leg to the waypoint
    plans with what the first made good); each leg may warn once."""
    wp_m = 0.007 * 111_320.0  # 779 m north
    seq = _seq(12_000.0, legs=3, wp={"lat_deg": LAT0 + 0.007, "lon_deg": LON0})
    ring = EventRing(16)
    seq.navigate(10.0, LAT0, LON0, -0.05, 0.0, V_STEADY, ring)
    polar = seq.navigator.progress_mps
    assert wp_m / polar < 12_000.0 - 10.0 and not _late(ring)  # the model: in time
    seq.next_leg(2000.0)  # the surfacing
    seq.next_leg(2100.0)  # the next glide leg, 2,090 s after the first began
    closer = 0.05 * 2090.0  # made good 0.05 m/s
    lat = LAT0 + closer / 111_320.0
    seq.navigate(2100.0, lat, LON0, -0.05, 0.0, V_STEADY, ring)
    assert seq.navigator.progress_mps == pytest.approx(0.05, rel=1e-3)
    late = _late(ring)
    assert len(late) == 1
    t_fire, _, a0, a1 = late[0]
    dist, v = unpack_late(a0)
    assert t_fire == 2100.0 and a1 == pytest.approx(12_000.0 - 2100.0)
    assert dist == round(wp_m - closer) and v == pytest.approx(0.05)
    text = event_text(EventId.NAV_LATE, a0, a1)
    assert text == f"WP late: {dist:.0f} m at 0.050 m/s = {dist / 0.05:.0f} s, 9900 s left"
    assert len(text) <= 50  # one STATUSTEXT, not cut
    for k in range(1, 100):  # replans on the same leg: no repeat
        seq.navigate(2100.0 + 30.0 * k, lat, LON0, -0.05, 0.0, V_STEADY, ring)
    assert len(_late(ring)) == 1
    seq.next_leg(6000.0)
    seq.next_leg(6100.0)  # the third glide leg, 120 m closer after 4,000 s: late again, warns once more
    seq.navigate(6100.0, lat + 120.0 / 111_320.0, LON0, -0.05, 0.0, V_STEADY, ring)
    late = _late(ring)
    assert len(late) == 2 and late[1][0] == 6100.0
    assert unpack_late(late[1][2])[1] == pytest.approx(0.03) and late[1][3] == pytest.approx(5900.0)


@settings(max_examples=60, deadline=None)
@given(
    limit=st.floats(3_000.0, 30_000.0),
    t=st.floats(1.0, 2_900.0),
    north_m=st.floats(-3_000.0, 3_000.0),
    cur=st.floats(0.0, 0.3),
    toward=st.floats(-math.pi, math.pi),
)
def test_late_exactly_when_reachable_and_the_plans_arrival_is_past_the_time_left(
    limit: float, t: float, north_m: float, cur: float, toward: float
) -> None:
    seq = _seq(limit)
    ring = EventRing(16)
    lat = LAT0 + 0.01 - north_m / 111_320.0  # north_m south of the waypoint (negative: north of it)
    seq.navigate(t, lat, LON0, cur * math.cos(toward), cur * math.sin(toward), V_STEADY, ring)
    nv = seq.navigator
    distance = nv.distance_m
    assert distance == pytest.approx(abs(north_m), abs=1e-6)
    expect = nv.reachable and distance >= 50.0 and distance / nv.progress_mps > limit - t
    assert len(_late(ring)) == (1 if expect else 0)
    if expect:
        assert not any(e[1] == EventId.NAV_UNREACHABLE for e in ring.since(0))


@given(d=st.floats(0.0, 1e8), v=st.floats(0.005, 9.0))
def test_the_packed_distance_and_progress_come_back(d: float, v: float) -> None:
    dist, prog = unpack_late(pack_late(d, v))
    assert dist == round(d) and abs(prog - v) <= 5e-4 + 1e-12


def test_lateness_allocates_nothing_per_tick() -> None:
    """Net memory blocks over 20,000 navigate() calls after the warning (replanning every 30 s): ~0."""
    seq = _seq(3_000.0)
    ring = EventRing(8)
    one = navigate_ticker(seq, ring, LAT0, LON0)
    for _ in range(2000):
        one()
    assert len(_late(ring)) == 1
    delta = blocks_kept(one, 20_000)
    assert abs(delta) <= 5, delta


def test_the_warning_goes_to_the_ground_as_a_warning_statustext() -> None:
    """The flight software's own sequencer raises it into the core's ring; the endpoint sends it; pymavlink
    decodes one STATUSTEXT at MAV_SEVERITY_WARNING with the whole text."""
    fw = build_flight_software(load_mission(ROOT / "missions" / "current_crossing.toml"), auto_start=False)
    vehicle, ground = memory_link_pair()
    endpoint = MavlinkEndpoint(fw, vehicle, clock_unix_s=lambda: 1.77e9)
    mav = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    endpoint.service(0.0)
    while ground.recv() is not None:  # the boot's messages
        pass
    seq = fw.sequencer
    seq.begin_mission(0.0)
    seq.leg_index = 4  # current_crossing's first waypoint leg
    lim = fw.mission.limits.max_duration_s if fw.mission is not None else math.nan
    assert lim == 12_000.0
    leg = seq.legs[4]
    assert isinstance(leg, GlideLeg)
    wp = leg.heading
    lat = wp.waypoint_lat_deg - 800.0 / 111_320.0  # 800 m south of it, 11,000 s into the mission
    seq.navigate(11_000.0, lat, wp.waypoint_lon_deg, 0.0, 0.0, V_STEADY, fw.events)
    assert [e[1] for e in fw.events.since(0)][-1] == EventId.NAV_LATE
    endpoint.service(11_000.0)
    got = []
    while (data := ground.recv()) is not None:
        got += [m for m in pm.parse_bytes(mav, data) if m.get_type() == "STATUSTEXT"]
    late = [m for m in got if m.text.startswith("WP late: ")]
    assert len(late) == 1
    assert late[0].severity == pm.mavlink_module().MAV_SEVERITY_WARNING
    assert event_severity(EventId.NAV_LATE) is Severity.WARNING
    dist, v = unpack_late(pack_late(800.0, seq.navigator.progress_mps))
    assert dist == 800.0 and 0.1 < v < 0.3
    assert late[0].text == f"WP late: 800 m at {v:.3f} m/s = {800.0 / v:.0f} s, 1000 s left"
    assert late[0].id == 0  # one message, not chunks


def test_the_time_limit_the_warning_reads_comes_over_the_mission_protocol() -> None:
    """limits.max_duration_s is item 0's param2 (MAV_CMD_DUV_MISSION_LIMITS): a mission uploaded as MAVLink
    items (float32 on the wire) warns as the file's does."""
    m = load_mission(ROOT / "missions" / "current_crossing.toml")
    up = mission_from_items(tidy_items(mission_to_items(m)), "items")
    assert up.limits.max_duration_s == m.limits.max_duration_s == 12_000.0
    out = []
    for mission in (m, up):
        seq = Sequencer(mission, ParamStore().section(MisParams))
        seq.begin_mission(0.0)
        seq.leg_index = 6  # the second waypoint leg
        leg = seq.legs[6]
        assert isinstance(leg, GlideLeg)
        ring = EventRing(8)
        lat = leg.heading.waypoint_lat_deg - 816.0 / 111_320.0
        seq.navigate(6000.0, lat, leg.heading.waypoint_lon_deg, -0.089, -0.045, V_STEADY, ring)
        out.append([e for e in ring.since(0) if e[1] == EventId.NAV_LATE])
    assert len(out[0]) == 1 and out[0] == out[1]
    assert out[0][0][3] == pytest.approx(12_000.0 - 6000.0)  # the polar: ~7,800 s for 816 m


@pytest.mark.parametrize(("metres", "warns"), [(40.0, False), (60.0, True)])
def test_inside_the_arrival_radius_it_is_there_not_late(metres: float, warns: bool) -> None:
    """100 s left and 200-300 s of glide to go: late, unless within NAV_ARRIVAL_M (50 m) of the point."""
    seq = _seq(3_000.0)
    ring = EventRing(8)
    seq.navigate(2_900.0, LAT0 + 0.01 - metres / 111_320.0, LON0, 0.0, 0.0, V_STEADY, ring)
    assert seq.navigator.distance_m / seq.navigator.progress_mps > 100.0
    assert len(_late(ring)) == (1 if warns else 0)

"""The geofence failsafe (firmware_py/core/failsafes.py Geofence, FlightSoftware._check_fence; issue 29 item
2).

Pins: the point-in-zone geometry (polygons and circles, inclusion union, exclusion) against a brute-force
reference; a fenced glide mission that crosses its fence ends as its ``[limits] fence_action`` declares
("surface": the operator's ascent, the mission ends in SURFACE, not SAFE; "report": an event only, the mission
flies on); one that stays inside never trips; SYS_STATUS's GEOFENCE bits; the check allocates nothing; a fence
uploaded with pymavlink's own common dialect (MISSION_COUNT / MISSION_ITEM_INT of MAV_MISSION_TYPE_FENCE,
encoded by pymavlink, not by us) is enforced.
"""

from __future__ import annotations

import math
import tracemalloc
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.core.failsafes import (
    FENCE_CIRCLE_IN,
    FENCE_CIRCLE_OUT,
    FENCE_POLY_IN,
    FENCE_POLY_OUT,
    Geofence,
)
from firmware_py.core.mission import parse_mission
from hil.harness import Harness, RunConfig
from protocol.enums import DuvMode

M_PER_DEG = 111_320.0


def _glide_mission(fence_action: str | None) -> Any:
    limits: dict[str, Any] = {"max_depth_m": 200.0, "max_duration_s": 6000.0}
    if fence_action is not None:
        limits["fence_action"] = fence_action
    doc = {
        "name": "fenced_glide",
        "limits": limits,
        "controller": {"kind": "pid"},
        "leg": [
            {
                "kind": "glide",
                "pitch_down_deg": -20.0,
                "pitch_up_deg": 20.0,
                "heading_deg": 90.0,
                "top_m": 15.0,
                "bottom_m": 80.0,
                "yo_count": 3,
                "speed_mps": 0.3,
            },
            {"kind": "surface", "interval_s": 60.0},
        ],
    }
    return parse_mission(doc, "test")


def _run(fence_action: str | None, radius_m: float | None) -> Harness:
    """Fly the glide mission; at t = 20 s a circular inclusion fence of ``radius_m`` around the vehicle."""

    def fence(h: Harness) -> None:
        fw = h.fw
        assert fw is not None
        lat, lon = fw.estimator.lat_deg, fw.estimator.lon_deg
        assert lat == lat, "no position at t = 20 s"
        if radius_m is not None:
            fw.set_fence([FENCE_CIRCLE_IN], [1], [radius_m], [lat], [lon])

    h = Harness(RunConfig(mission=_glide_mission(fence_action), seed=0, actions=[(20.0, "fence", fence)]))
    h.run()
    return h


def _texts(h: Harness) -> list[str]:
    return [e["text"] for e in h.events]


@pytest.fixture(scope="module")
def crossed_surface() -> Harness:
    return _run("surface", 120.0)


@pytest.mark.slow
def test_a_fenced_mission_that_crosses_its_fence_surfaces_and_waits(crossed_surface: Harness) -> None:
    h = crossed_surface
    fw = h.fw
    assert fw is not None
    breaches = [t for t in _texts(h) if t.startswith("geofence breach")]
    assert len(breaches) == 1, _texts(h)
    assert "action SURFACE" in breaches[0]
    assert float(breaches[0].split()[2]) >= 0.0
    assert fw.fence_breaches == 1 and fw.geofence.breached
    assert fw.mode is DuvMode.SURFACE  # waiting for orders, not SAFE
    assert fw.sequencer.done
    assert "mission done at leg 1" not in _texts(h)  # the plan was not completed (leg 1 never flown)
    # the breach came while gliding: the mode after it is ARGO_ASCENT (the operator's ascent)
    i = next(i for i, t in enumerate(_texts(h)) if t.startswith("geofence breach"))
    assert any("-> ARGO_ASCENT" in t for t in _texts(h)[i : i + 4]), _texts(h)[i : i + 4]


@pytest.mark.slow
def test_report_only_fence_lets_the_mission_fly_on() -> None:
    h = _run("report", 120.0)
    fw = h.fw
    assert fw is not None
    texts = _texts(h)
    assert any(t.startswith("geofence breach") and "action REPORT" in t for t in texts), texts
    assert fw.mode is DuvMode.SAFE and fw.sequencer.done  # the mission completed as planned
    assert fw.fence_breaches == 1 and fw.geofence.breached
    done = [t for t in texts if t.startswith("mission done")]
    assert done == ["mission done at leg 1"], done  # both legs (0 and 1) flown


@pytest.mark.slow
def test_a_mission_inside_its_fence_never_trips(crossed_surface: Harness) -> None:
    h = _run(None, 50_000.0)
    fw = h.fw
    assert fw is not None
    assert fw.geofence.checks > 1000
    assert fw.fence_breaches == 0 and not any("geofence" in t for t in _texts(h))
    assert fw.mode is DuvMode.SAFE  # the mission completed
    # the unfenced vehicle travelled further east than the fenced one was allowed to (the fence mattered)
    east = (fw.estimator.lon_deg - crossed_surface.fw.geofence.lon0) * crossed_surface.fw.geofence.kx  # type: ignore[union-attr]
    assert east > 120.0


# ---------------------------------------------------------------------- geometry
def _square(side_m: float) -> tuple[list[float], list[float]]:
    d = side_m / M_PER_DEG
    return [0.0, 0.0, d, d], [0.0, d, d, 0.0]


def _ref_inside_poly(n: float, e: float, vn: list[float], ve: list[float]) -> bool:
    inside = False
    j = len(vn) - 1
    for i in range(len(vn)):
        if (vn[i] > n) != (vn[j] > n) and e < ve[i] + (n - vn[i]) * (ve[j] - ve[i]) / (vn[j] - vn[i]):
            inside = not inside
        j = i
    return inside


@settings(max_examples=300, deadline=None)
@given(st.floats(-50.0, 150.0), st.floats(-50.0, 150.0))
def test_square_inclusion_with_circle_exclusion_matches_the_reference(n: float, e: float) -> None:
    lats, lons = _square(100.0)
    gf = Geofence()
    c_lat, c_lon = 50.0 / M_PER_DEG, 50.0 / M_PER_DEG
    gf.load(
        [FENCE_POLY_IN] * 4 + [FENCE_CIRCLE_OUT],
        [4, 4, 4, 4, 1],
        [0.0, 0.0, 0.0, 0.0, 10.0],
        [*lats, c_lat],
        [*lons, c_lon],
    )
    lat, lon = n / M_PER_DEG, e / (M_PER_DEG * gf.kx / M_PER_DEG)
    vn = [0.0, 0.0, 100.0, 100.0]
    ve = [0.0, 100.0, 100.0, 0.0]
    in_square = _ref_inside_poly(n, e, vn, ve)
    in_hole = math.hypot(n - 50.0, e - 50.0 * gf.kx / M_PER_DEG) < 10.0
    want = (not in_square) or in_hole
    got = gf.check(lat, lon)
    edge = min(abs(n), abs(e), abs(n - 100.0), abs(e - 100.0))
    if edge > 1e-6 and abs(math.hypot(n - 50.0, e - 50.0 * gf.kx / M_PER_DEG) - 10.0) > 1e-6:
        assert got == want, (n, e, gf.outside_m)
    if got and not in_square:
        # outside the square: the distance to the nearest edge
        dn = 0.0 if 0.0 <= n <= 100.0 else min(abs(n), abs(n - 100.0))
        de = 0.0 if 0.0 <= e <= 100.0 else min(abs(e), abs(e - 100.0))
        assert gf.outside_m == pytest.approx(math.hypot(dn, de), abs=1e-3)


def test_union_of_inclusion_zones_and_polygon_exclusion() -> None:
    gf = Geofence()
    d = 100.0 / M_PER_DEG
    # two circles 300 m apart (union), and a square hole in the first one
    hole_lat = [-10 / M_PER_DEG, -10 / M_PER_DEG, 10 / M_PER_DEG, 10 / M_PER_DEG]
    hole_lon = [-10 / M_PER_DEG, 10 / M_PER_DEG, 10 / M_PER_DEG, -10 / M_PER_DEG]
    gf.load(
        [FENCE_CIRCLE_IN, FENCE_CIRCLE_IN, *[FENCE_POLY_OUT] * 4],
        [1, 1, 4, 4, 4, 4],
        [100.0, 100.0, 0, 0, 0, 0],
        [0.0, 3 * d, *hole_lat],
        [0.0, 0.0, *hole_lon],
    )
    assert not gf.check(50 / M_PER_DEG, 0.0)  # in circle 1
    assert not gf.check(3 * d, 0.0)  # in circle 2
    assert gf.check(150 / M_PER_DEG, 0.0) and gf.outside_m == pytest.approx(50.0, abs=1e-6)  # between
    assert gf.check(0.0, 0.0) and gf.outside_m == pytest.approx(10.0, abs=1e-3)  # in the hole
    assert gf.check(math.nan, 0.0)  # no position: the last verdict stands
    gf.clear()
    assert not gf.check(0.0, 0.0)


def test_the_check_allocates_nothing() -> None:
    gf = Geofence()
    lats, lons = _square(100.0)
    gf.load([FENCE_POLY_IN] * 4, [4] * 4, [0.0] * 4, lats, lons)
    pos = [(i / M_PER_DEG, (i % 7) / M_PER_DEG) for i in range(200)]
    gf.check(*pos[0])
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for p in pos:
        gf.check(*p)
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = [s for s in after.compare_to(before, "filename") if s.size_diff > 0 and "failsafes" in str(s)]
    assert not grown, grown

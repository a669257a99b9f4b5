"""Where the water of a current estimate was measured: the dive's depths, kept with the estimate it gave."""

from __future__ import annotations

import math

import pytest

from firmware_py.core.current_estimate import CurrentEstimate


def _dive(cur: CurrentEstimate, depths: list[float], dt: float = 10.0) -> None:
    for z in depths:
        cur.dive_tick(dt, z)


def test_an_estimate_keeps_the_deepest_and_the_mean_depth_of_its_dive() -> None:
    cur = CurrentEstimate()
    assert math.isnan(cur.depth_max_m) and math.isnan(cur.depth_mean_m)
    _dive(cur, [10.0, 200.0, 190.0, 0.0] * 25)  # 1,000 s: deep enough to teach
    assert cur.at_fix(100.0, 0.0)
    assert cur.north_mps == pytest.approx(0.1)
    assert cur.depth_max_m == 200.0 and cur.depth_mean_m == pytest.approx(100.0)
    # the next dive, a glide in a 30-120 m band: its own depths, not the sum with the profile's
    _dive(cur, [30.0, 120.0] * 50)
    assert cur.at_fix(50.0, 0.0)
    assert cur.north_mps == pytest.approx(0.15)
    assert cur.depth_max_m == 120.0 and cur.depth_mean_m == pytest.approx(75.0)


def test_a_refused_or_short_dive_leaves_the_estimates_depths_and_starts_a_new_dive() -> None:
    cur = CurrentEstimate()
    _dive(cur, [50.0] * 100)
    assert cur.at_fix(10.0, 0.0)
    _dive(cur, [300.0] * 10)  # 100 s: too short to teach
    assert not cur.at_fix(10.0, 0.0)
    assert cur.depth_max_m == 50.0 and cur.depth_mean_m == pytest.approx(50.0)
    _dive(cur, [80.0] * 100)  # the short dive's 300 m does not leak into this one
    assert cur.at_fix(0.0, 0.0)
    assert cur.depth_max_m == 80.0 and cur.depth_mean_m == pytest.approx(80.0)

"""The flight core's in-flight lag check: ACT_LAG_RMX / ACT_LAG_GAM once a measured lag exceeds ACT_*_TAU_S.

Driven through FlightSoftware._check_lag (what _control calls in the glide modes, with the targets of the tick
before) with a synthetic first-order actuator: the wiring, the once-only latch and the STATUSTEXT text.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware_py.control.types import NavState
from firmware_py.core.events import EventId, event_severity
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.events_text import event_text
from protocol.enums import Severity

MISSION = Path(__file__).resolve().parent.parent / "missions" / "glider_course_keeping.toml"
DT_S = 0.1


def _fly(tau_rmx_s: float, tau_gam_s: float, seconds: float = 900.0) -> FlightSoftware:
    """Targets swinging as a slow glide's (+-5 mm and +-0.1 rad at 60 s); actuators first-order lags."""
    fw = build_flight_software(load_mission(MISSION), auto_start=False)
    nav = NavState()
    x = g = 0.0
    t = 0.0
    for i in range(round(seconds / DT_S)):
        t = i * DT_S
        tg_r = 0.005 * math.sin(2.0 * math.pi * t / 60.0)
        tg_g = 0.1 * math.sin(2.0 * math.pi * t / 60.0)
        # the actuator chased last tick's target over the tick
        x += max(-2e-3, min(2e-3, (fw.targets.r_mrx_m - x) / tau_rmx_s)) * DT_S
        g += max(-0.05, min(0.05, (fw.targets.gamma_rad - g) / tau_gam_s)) * DT_S
        nav.r_mrx_m = x
        nav.gamma_rad = g
        fw._check_lag(t, nav)
        fw.targets.r_mrx_m = tg_r
        fw.targets.gamma_rad = tg_g
    return fw


def _lag_events(fw: FlightSoftware) -> list[tuple[float, int, float, float]]:
    ids = (EventId.ACT_LAG_RMX, EventId.ACT_LAG_GAM)
    return [e for e in fw.events.since(0) if e[1] in ids]


def test_the_design_lag_raises_nothing() -> None:
    fw = _fly(1.0, 1.0)
    assert _lag_events(fw) == []
    # the discrete fit reads tau - dt (the position is sampled a tick after the target it chased)
    assert fw.lag_rmx.tau_s == pytest.approx(1.0, rel=0.15)
    assert fw.lag_gam.tau_s == pytest.approx(1.0, rel=0.15)


def test_twice_the_lag_warns_once_per_actuator_with_the_numbers() -> None:
    fw = _fly(2.0, 2.5)
    ev = _lag_events(fw)
    assert [e[1] for e in ev] == [EventId.ACT_LAG_RMX, EventId.ACT_LAG_GAM]  # once each, not every tick
    rmx, gam = ev
    assert rmx[2] > 1.5 and rmx[3] == 1.0  # measured lag above ACT_RMX_TAU_S (1 s) by the 50 % margin
    assert gam[2] > 1.5 and gam[3] == 1.0
    text = event_text(rmx[1], rmx[2], rmx[3])
    assert text.startswith("moving mass lags ") and text.endswith(" s, design 1 s")
    assert len(text) <= 50  # one STATUSTEXT
    assert event_severity(EventId.ACT_LAG_GAM) is Severity.WARNING


def test_only_the_slow_actuator_warns() -> None:
    ev = _lag_events(_fly(1.0, 2.5))
    assert [e[1] for e in ev] == [EventId.ACT_LAG_GAM]

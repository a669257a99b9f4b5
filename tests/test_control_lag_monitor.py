"""The in-flight actuator-lag estimate (ActuatorLagMonitor): a first-order lag from target vs position."""

from __future__ import annotations

import math

import pytest

from firmware_py.control.command_filter import ActuatorLagMonitor

DT_S = 0.1
RATE_MAX = 3e-3  # the shifter, m/s


def _fly(tau_plant_s: float, seconds: float = 600.0) -> ActuatorLagMonitor:
    """A shifter target swinging +-2 cm with a 60 s period, the actuator a first-order lag, rate-limited."""
    mon = ActuatorLagMonitor(tau_design_s=1.0, rate_max=RATE_MAX, floor=2e-5)
    x = 0.0
    for i in range(round(seconds / DT_S)):
        target = 0.02 * math.sin(2.0 * math.pi * i * DT_S / 60.0)
        v = (target - x) / tau_plant_s
        v = max(-RATE_MAX, min(RATE_MAX, v))
        x += v * DT_S
        mon.step(target, x, DT_S)
    return mon


@pytest.mark.parametrize("tau", [1.0, 1.5, 2.0])
def test_the_estimate_finds_the_plants_lag(tau: float) -> None:
    mon = _fly(tau)
    assert mon.tau_s == pytest.approx(tau, rel=0.1)


def test_the_design_lag_raises_nothing_and_twice_it_is_flagged() -> None:
    assert not _fly(1.0).exceeded
    assert not _fly(1.4).exceeded
    assert _fly(2.0).exceeded


def test_no_motion_no_estimate() -> None:
    mon = ActuatorLagMonitor(tau_design_s=1.0, rate_max=RATE_MAX, floor=2e-5)
    for _ in range(1000):
        mon.step(0.01, 0.01, DT_S)
    assert math.isnan(mon.tau_s) and not mon.exceeded

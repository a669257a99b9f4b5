"""The glide law's actuator lead (issue 30): it undoes the actuator's first-order lag."""

from __future__ import annotations

import math

import pytest

from firmware_py.control.command_filter import ActuatorLead


def _track_error(lead_tau: float, plant_tau: float, omega: float = 0.446) -> float:
    """Rms of (position rate - asked rate) for a sinusoidal rate through lead -> target integrator -> lag."""
    dt = 0.02
    lead = ActuatorLead(lead_tau, 0.25)
    target = pos = 0.0
    err2 = 0.0
    n = 0
    for k in range(int(200.0 / dt)):
        t = k * dt
        asked = math.sin(omega * t)
        target += lead.step(asked, dt) * dt
        rate = (target - pos) / plant_tau
        pos += rate * dt
        if t > 100.0:
            err2 += (rate - asked) ** 2
            n += 1
    return math.sqrt(err2 / n)


def test_lead_inverts_the_lag_at_the_pitch_loops_frequency() -> None:
    # without the lead the position's rate is off by |1 - 1/(1 + j w tau)| ~ 0.67 of the asked rate at 2 s
    assert _track_error(0.0, 2.0) > 0.4  # rms of a unit sine: 0.71
    # the lead for the true lag: within 0.2 (its own pole); the nominal 1 s on a 2 s plant: better than none
    assert _track_error(2.0, 2.0) < 0.2
    assert _track_error(1.0, 2.0) < 0.7 * _track_error(0.0, 2.0)


def test_lead_is_a_pass_through_without_a_lag() -> None:
    lead = ActuatorLead(0.0, 0.25)
    assert lead.step(0.3, 0.02) == pytest.approx(0.3)

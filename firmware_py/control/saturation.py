"""Scalar helpers shared by the controllers: clamping, angle wrapping, rate and range saturation.

Plain floats in, plain floats out: safe on the 10 Hz hot path (no allocation beyond float results).
"""

from __future__ import annotations

import math

_TWO_PI = 2.0 * math.pi


def clamp(value: float, lo: float, hi: float) -> float:
    """``value`` limited to [lo, hi] (NaN becomes ``lo``: a corrupt input must never reach an actuator)."""
    if value >= hi:
        return hi
    if value >= lo:
        return value
    return lo


def wrap_pi(angle_rad: float) -> float:
    """``angle_rad`` wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % _TWO_PI - math.pi


def limit_rate(rate: float, position: float, lo: float, hi: float, rate_max: float, dt_s: float) -> float:
    """Saturate an actuator rate command by its rate limit and so that one step cannot leave [lo, hi].

    This is the anti-windup of the actuator range: at a stop, a rate pushing further is cut to zero (or to
    what brings the actuator back inside), never accumulated.
    """
    up = (hi - position) / dt_s
    down = (lo - position) / dt_s
    r = clamp(rate, -rate_max, rate_max)
    if r > up:
        r = up if up > 0.0 else 0.0
    elif r < down:
        r = down if down < 0.0 else 0.0
    return r

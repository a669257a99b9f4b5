"""Signals a check can measure: every trace column, plus tracking errors and rates derived from them.

Each derived signal is one array over the trace rows (1 Hz), NaN where it is undefined (no setpoint in that
mode, no horizontal motion for a course). Checks ignore NaN rows and fail when a window holds none.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from hil.trace import COLUMNS, Trace

#: Below this horizontal speed the course over ground is noise (Argo profiles, the surface).
COURSE_MIN_SPEED_MPS = 0.02
#: Lockstep step [s]: the trace's saturation counters count steps of this length.
STEP_S = 0.1


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _saturated_share(column: str) -> Callable[[Trace], np.ndarray]:
    """Per row: the share of the plant steps since the previous row spent at the actuator's rate limit."""

    def share(trace: Trace) -> np.ndarray:
        steps = trace.col(column)
        t = trace.col("t_s")
        out = np.full(len(t), math.nan)
        if len(t) > 1:
            dn = np.diff(steps)
            dk = np.round(np.diff(t) / STEP_S)
            with np.errstate(invalid="ignore", divide="ignore"):
                out[1:] = np.where(dk > 0, dn / dk, math.nan)
        return np.asarray(np.clip(out, 0.0, 1.0), dtype=float)

    return share


def _course_error(trace: Trace) -> np.ndarray:
    """Course over ground (from the track, x north / y east) minus the heading setpoint, wrapped."""
    t, x, y = trace.col("t_s"), trace.col("x_m"), trace.col("y_m")
    out = np.full(len(t), math.nan)
    if len(t) < 3:
        return out
    dt = t[2:] - t[:-2]
    vn = (x[2:] - x[:-2]) / dt
    ve = (y[2:] - y[:-2]) / dt
    course = np.arctan2(ve, vn)
    moving = np.hypot(vn, ve) >= COURSE_MIN_SPEED_MPS
    out[1:-1] = np.where(moving, wrap(course - trace.col("psi_d_rad")[1:-1]), math.nan)
    return out


#: Derived signal -> (function of the trace, unit, what it is).
DERIVED: dict[str, tuple[Callable[[Trace], np.ndarray], str, str]] = {
    "pitch_error_deg": (
        lambda tr: np.degrees(tr.col("pitch_rad") - tr.col("theta_d_rad")),
        "deg",
        "pitch - pitch setpoint",
    ),
    "heading_error_rad": (
        lambda tr: wrap(tr.col("heading_rad") - tr.col("psi_d_rad")),
        "rad",
        "heading - heading setpoint, wrapped",
    ),
    "speed_error_mps": (
        lambda tr: tr.col("u_r_mps") - tr.col("u_d_mps"),
        "m/s",
        "surge through the water - speed setpoint (a current moves u over ground, not this)",
    ),
    "pitch_deg": (lambda tr: np.degrees(tr.col("pitch_rad")), "deg", "pitch"),
    "roll_deg": (lambda tr: np.degrees(tr.col("roll_rad")), "deg", "roll"),
    "depth_rate_mps": (lambda tr: tr.col("vz_mps"), "m/s", "vertical speed, positive down"),
    "course_error_rad": (
        _course_error,
        "rad",
        "course over ground - heading setpoint, wrapped (NaN below 0.02 m/s horizontal)",
    ),
    "r_mrx_rate_saturated": (
        _saturated_share("r_mrx_sat_steps"),
        "share",
        "share of steps with the mass shifter at its rate limit (mean: the saturated fraction)",
    ),
    "gamma_rate_saturated": (
        _saturated_share("gamma_sat_steps"),
        "share",
        "share of steps with the mass rotator at its rate limit (mean: the saturated fraction)",
    ),
    "m_b_rate_saturated": (
        _saturated_share("m_b_sat_steps"),
        "share",
        "share of steps with the buoyancy engine at its rate limit (mean: the saturated fraction)",
    ),
}

#: Every name a check's ``signal`` may take.
SIGNALS: tuple[str, ...] = (*DERIVED, *COLUMNS)


def signal(trace: Trace, name: str) -> np.ndarray:
    """The values of signal ``name`` over the trace rows (a new array)."""
    if name in DERIVED:
        return np.asarray(DERIVED[name][0](trace), dtype=float)
    return trace.col(name).astype(float)

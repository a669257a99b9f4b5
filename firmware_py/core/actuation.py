"""The actuator law: from the active controller's rates to the range-limited targets that go on the bus.

Once per control tick, after the setpoint (:meth:`FlightSoftware._control
<firmware_py.core.flight.FlightSoftware._control>`): the controller of the mode steps and writes rates;
the transitions own the eccentric mass (rotated at its rate limit through +pi/2); SURFACE, SAFE and ABORT
have no controller and go vertical, most buoyant; ABORT forces full buoyancy whatever the rest. The rates are
then clamped to the actuators' limits (ACT_*), integrated over the tick into the targets, the targets
clamped to their ranges, and the eccentric mass kept from going over the top while gliding (envelope
protection). Disarmed or in BOOT the targets hold where the actuators are.

Pure functions over the core's preallocated objects (no allocation): :class:`FlightSoftware
<firmware_py.core.flight.FlightSoftware>` keeps the wiring and calls :func:`actuate`.
"""

from __future__ import annotations

import math

from firmware_py.control.interface import AttitudeController
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.inputs import ActuatorTargets, SensorInputs
from firmware_py.core.params import ActParams
from protocol.enums import DuvMode

M = DuvMode


def clamp(x: float, lo: float, hi: float) -> float:
    """``x`` limited to ``[lo, hi]``."""
    return lo if x < lo else (hi if x > hi else x)


def toward(x: float, goal: float, max_rate: float) -> float:
    """A rate that moves ``x`` to ``goal`` at most at ``max_rate`` (proportional, 1 s, near it)."""
    return clamp(goal - x, -max_rate, max_rate)


def publish_rates(tg: ActuatorTargets, r: ActuatorRates) -> None:
    """Copy the rates applied this tick into the targets (telemetry, the bus's rate fields)."""
    tg.m_b_dot = r.m_b_dot
    tg.r_mrx_dot = r.r_mrx_dot
    tg.gamma_dot = r.gamma_dot


def actuate(
    tg: ActuatorTargets,
    r: ActuatorRates,
    act: ActParams,
    dt: float,
    si: SensorInputs,
    nav: NavState,
    sp: Setpoint,
    ctl: AttitudeController | None,
    mode: DuvMode,
    armed: bool,
    targets_init: bool,
) -> bool:
    """One tick of the actuator law (the module docstring); returns whether the targets are initialised
    (they start from the actuators' feedback the first time it is known)."""
    if not targets_init or mode is M.BOOT or not armed:
        if si.m_b_kg == si.m_b_kg:  # hold the feedback (nav: gamma already unwrapped)
            tg.m_b_kg = nav.m_b_kg
            tg.r_mrx_m = nav.r_mrx_m
            tg.gamma_rad = nav.gamma_rad
            targets_init = True
        r.m_b_dot = r.r_mrx_dot = r.gamma_dot = 0.0
        if mode is M.BOOT or not armed:  # disarmed: hold where the actuators are
            publish_rates(tg, r)
            return targets_init
    if ctl is not None:
        ctl.step(nav, sp, dt, r)
        # the transitions own the eccentric mass: rotate it under (glide) or over (vertical) at the rate
        # limit through +pi/2, whatever the controller would do with gamma near its singular attitude
        if mode is M.TO_GLIDE:
            r.gamma_dot = toward(nav.gamma_rad, 0.0, act.ACT_GAM_RATE)
        elif mode is M.TO_ARGO:
            r.gamma_dot = toward(nav.gamma_rad, math.pi, act.ACT_GAM_RATE)
    else:  # SURFACE, SAFE, ABORT: vertical, most buoyant
        r.m_b_dot = toward(tg.m_b_kg, act.ACT_MB_MIN_KG, act.ACT_MB_RATE)
        r.r_mrx_dot = toward(tg.r_mrx_m, 0.0, act.ACT_RMX_RATE)
        r.gamma_dot = toward(
            tg.gamma_rad, clamp(math.pi, act.ACT_GAM_MIN_RAD, act.ACT_GAM_MAX_RAD), act.ACT_GAM_RATE
        )
    if mode is M.ABORT:  # the controller is not trusted: full buoyancy, vertical
        r.m_b_dot = -act.ACT_MB_RATE
    # rate limits, then integrate into range-limited targets (targets go on the bus)
    # the vertical law may ask for the valve's rate (heavier) and the pump's shallow rate (lighter)
    up = act.ACT_MB_BLEED if act.ACT_MB_BLEED > act.ACT_MB_RATE else act.ACT_MB_RATE
    down = act.ACT_MB_PUMP0 if act.ACT_MB_PUMP0 > act.ACT_MB_RATE else act.ACT_MB_RATE
    r.m_b_dot = clamp(r.m_b_dot, -down, up)
    r.r_mrx_dot = clamp(r.r_mrx_dot, -act.ACT_RMX_RATE, act.ACT_RMX_RATE)
    r.gamma_dot = clamp(r.gamma_dot, -act.ACT_GAM_RATE, act.ACT_GAM_RATE)
    tg.m_b_kg = clamp(tg.m_b_kg + r.m_b_dot * dt, act.ACT_MB_MIN_KG, act.ACT_MB_MAX_KG)
    tg.r_mrx_m = clamp(tg.r_mrx_m + r.r_mrx_dot * dt, act.ACT_RMX_MIN_M, act.ACT_RMX_MAX_M)
    if mode is M.GLIDE_DOWN or mode is M.GLIDE_UP:
        # envelope protection: while gliding the eccentric mass may roll the hull, never go over the top
        # (that is the vertical configuration: the hull would flip)
        lo, hi = -act.ACT_GAM_GLIDE, act.ACT_GAM_GLIDE
    else:
        lo, hi = act.ACT_GAM_MIN_RAD, act.ACT_GAM_MAX_RAD
    free = tg.gamma_rad + r.gamma_dot * dt
    g = clamp(free, lo, hi)
    if g != free:
        r.gamma_dot = (g - tg.gamma_rad) / dt  # the rate actually applied (telemetry, bumpless hand-over)
    tg.gamma_rad = g
    publish_rates(tg, r)
    return targets_init

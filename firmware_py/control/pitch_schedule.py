"""The pitch loop's gain schedule by glide pitch and speed, shared by the PID and the backstepping glide laws.

Linearised about a steady glide at roll-mass angle 0, the design model's pitch obeys

    J2 th'' + D th' + K th = b r,  D = |K_q| u^2,  K = g c_z / cos(theta) + |K_M| u^2,  b = g m_mr cos(theta)

(``c_z = m_rb z_rb + m_mr R_mr``: bottom-heaviness; ``|K_M| u^2``: the hydrodynamic moment; ``J2`` the pitch
inertia with added inertia). It is a lightly damped resonance at ``w_n = sqrt(K / J2)`` whose damping falls
with u^2: a slow shallow glide is a livelier plant than the paper's 45 deg at 0.4 m/s, where both laws' gains
were tuned. Each law's loop gain at that resonance is computed here from the same linearisation
(:func:`mass_peak_gain` for the PID, which sees the plant's response to the mass; :func:`chain_peak_gain`
for the backstepping chain, which inverts the lever ``b`` and replaces the hull's impedance by its design's),
and :func:`gain_schedule` scales the law's gain by the design glide's peak over this glide's, so every glide
keeps the design point's margin (docs/control.md, "The pitch loop's margin" and "The glide law's pitch
schedule and margin"). Plain floats: nothing is allocated per call.
"""

from __future__ import annotations

import math

from .model import ControlModel
from .saturation import clamp


def pitch_lever(theta: float) -> float:
    """``|cos(theta)|`` floored at 0.2 (near vertical the linearisation is meaningless)."""
    return max(abs(math.cos(theta)), 0.2)


def pitch_speed_sq(u: float) -> float:
    """``u^2`` with u floored at 0.1 m/s (the damping and stiffness's speed term) [m^2/s^2]."""
    return max(u, 0.1) ** 2


def pitch_stiffness(model: ControlModel, theta: float, u: float) -> float:
    """``K = g c_z / cos(theta) + |K_M| u^2`` [N m/rad]: gravity's restoring moment and the hydrodynamic."""
    m = model
    c_z = m.m_rb * m.z_rb + m.m_mr * m.R_mr
    return m.g * c_z / pitch_lever(theta) + abs(m.K_M) * pitch_speed_sq(u)


def pitch_damping(model: ControlModel, u: float) -> float:
    """``D = |K_q| u^2`` [N m s/rad]: the hull's pitch damping at speed ``u``."""
    return abs(model.K_q) * pitch_speed_sq(u)


def mass_peak_gain(model: ControlModel, theta: float, u: float) -> float:
    """The pitch's response to the moving mass at its resonance, ``b / (D w_n)`` [rad/m] (the PID's loop).

    The PID's phase crossover sits at the lightly damped resonance ``w_n``, where ``|P| = g m_mr cos(theta) /
    (|K_q| u^2 w_n)``: its gain margin is set by this peak, ~3x higher at 20 deg / 0.3 m/s than at 45 deg /
    0.4 m/s.
    """
    m = model
    c = pitch_lever(theta)
    k = pitch_stiffness(m, theta, u)
    return m.g * m.m_mr * c / (pitch_damping(m, u) * math.sqrt(k / m.J2))


def chain_peak_gain(model: ControlModel, theta: float, u: float, c_sum: float, k0: float) -> float:
    """The backstepping pitch chain's loop gain at the hull's resonance [-].

    The chain commands the mass that gives the moment of the design's impedance ``Zd = J2 (s^2 + c_sum s +
    k0)`` (``c_sum = c_theta + c_q``, ``k0 = c_theta c_q + 1 / rho_q``): linearised, the lever ``b`` cancels
    and the loop (ideal actuator) is ``(Zd - Z) / Z`` with the hull's ``Z = J2 s^2 + D s + K``. At ``w_n``,
    ``Z = j D w_n`` and the gain is ``|J2 (k0 - w_n^2) + j (J2 c_sum - D) w_n| / (D w_n)``.
    """
    m = model
    j2 = m.J2
    d = pitch_damping(m, u)
    wn = math.sqrt(pitch_stiffness(m, theta, u) / j2)
    re = j2 * (k0 - wn * wn)
    im = (j2 * c_sum - d) * wn
    return math.sqrt(re * re + im * im) / (d * wn)


def gain_schedule(peak_ref: float, peak: float, floor: float) -> float:
    """The gain scale ``peak_ref / peak`` within ``[floor, 1]``: it only lowers the tuned gains."""
    return clamp(peak_ref / peak, floor, 1.0)

"""Conventional glider baseline: PID pitch on the moving mass, PID heading through roll, ballast per leg.

* Pitch: mass position command = static-balance feed-forward for theta_d - PID(theta_d - theta); an inner
  proportional loop turns it into r_mrx_dot (mass forward = nose down, hence the minus).
* Heading: eccentric-mass angle command = s * PID(wrap(psi_d - psi)), limited to +-gamma_max; s = -sign(sin
  theta) because the turn that a rolled mass produces reverses between dive and climb. Inner P loop to
  gamma_dot.
* Speed: ballast command = the steady-glide ballast for (theta_d, u_d) (set per leg) + s * PI(u_d - u).
Anti-windup by conditional integration; bumpless transfer by presetting the integrators in :meth:`reset`.
"""

from __future__ import annotations

import math

from .gains import PidGains
from .model import ActuatorLimits, ControlModel
from .pid_term import PidTerm
from .saturation import clamp, limit_rate, wrap_pi
from .types import ActuatorRates, NavState, Setpoint

_TAN_MAX = math.tan(math.radians(80.0))  # the static-balance feed-forward is meaningless near vertical


class PidController:
    """The baseline controller (same interface as the backstepping one)."""

    def __init__(self, model: ControlModel, gains: PidGains, limits: ActuatorLimits | None = None) -> None:
        self.model = model
        self.gains = gains
        self.limits = limits if limits is not None else ActuatorLimits()
        g = gains
        self.pitch = PidTerm(g.pitch_kp_m_per_rad, g.pitch_ki_m_per_rad_s, g.pitch_kd_m_s_per_rad)
        self.heading = PidTerm(g.heading_kp, g.heading_ki_1_s, g.heading_kd_s)
        self.speed = PidTerm(g.speed_kp_kg_s_per_m, g.speed_ki_kg_per_m, 0.0)
        #: True while a leg change holds the pitch target (ballast sign still wrong).
        self.governor_active = False

    def mass_feedforward_m(self, theta_d: float, m_b: float) -> float:
        """r_mrx that zeroes the gravity pitch moment at pitch ``theta_d`` (gamma = 0, wings level)."""
        m = self.model
        t = clamp(math.tan(theta_d), -_TAN_MAX, _TAN_MAX)
        moment = m.m_rb * (m.z_rb * t + m.x_rb) + m.m_mr * (m.x_mr0 + m.R_mr * t) + m_b * (m.z_b * t + m.x_b)
        return -moment / m.m_mr

    def ballast_feedforward_kg(self, theta_d: float, u_d: float) -> float:
        """Steady-glide ballast for (theta_d, u_d) from the surge balance (capped near level)."""
        m = self.model
        s = math.sin(theta_d)
        s_min = self.gains.sin_theta_min
        if abs(s) < s_min:
            s = math.copysign(s_min, s) if s != 0.0 else -s_min
        lim = self.limits
        return clamp(-m.K_D0 * u_d * abs(u_d) / (m.g * s), lim.m_b_min_kg, lim.m_b_max_kg)

    def _turn_sign(self, theta: float) -> float:
        s = math.sin(theta)
        return -s / max(abs(s), self.gains.sin_theta_min)

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless: preset the integrators so that every command equals the present actuator position."""
        ff = self.mass_feedforward_m(nav.theta, nav.m_b_kg)
        self.pitch.preset(ff - nav.r_mrx_m)
        sgn = self._turn_sign(nav.theta)
        self.heading.preset(nav.gamma_rad * sgn if sgn != 0.0 else 0.0)
        self.speed.integral = 0.0

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write saturated (r_mrx_dot, gamma_dot, m_b_dot) into ``out``."""
        g = self.gains
        lim = self.limits
        sphi = math.sin(nav.phi)
        cphi = math.cos(nav.phi)
        # Leg change (dive <-> climb): as a glider does at the inflection, first bring the ballast to the new
        # leg's value, and hold the pitch on the present side while the ballast has the wrong sign (pitching
        # over heavy, or light, stalls the hull).
        s_d = math.sin(sp.theta_d)
        self.governor_active = abs(s_d) >= g.sin_theta_min and nav.m_b_kg * s_d > 0.0
        theta_t = -math.copysign(abs(sp.theta_d), nav.m_b_kg) if self.governor_active else sp.theta_d
        theta_t_dot = 0.0 if self.governor_active else sp.theta_d_dot
        on_leg = math.sin(nav.theta) * s_d >= g.sin_theta_min * abs(s_d)
        # Pitch -> moving mass.
        e = theta_t - nav.theta
        e_rate = theta_t_dot - (nav.q * cphi - nav.r * sphi)
        ff = self.mass_feedforward_m(theta_t, nav.m_b_kg)
        r_cmd = ff - self.pitch.output(e, e_rate)
        r_cmd_sat = clamp(r_cmd, lim.r_mrx_min_m, lim.r_mrx_max_m)
        u1 = limit_rate(
            g.mass_pos_k_1_s * (r_cmd_sat - nav.r_mrx_m),
            nav.r_mrx_m,
            lim.r_mrx_min_m,
            lim.r_mrx_max_m,
            lim.r_mrx_rate_max_mps,
            dt_s,
        )
        # The PID output enters with a minus: "high" PID output = low mass command.
        self.pitch.integrate(e, dt_s, r_cmd <= lim.r_mrx_min_m, r_cmd >= lim.r_mrx_max_m)

        # Heading -> roll-mass angle.
        c = math.cos(nav.theta)
        psi_dot = (nav.q * sphi + nav.r * cphi) / c if abs(c) > 1e-3 else 0.0
        e_psi = wrap_pi(sp.psi_d - nav.psi)
        sgn = self._turn_sign(nav.theta)
        pid_h = self.heading.output(e_psi, sp.psi_d_dot - psi_dot)
        gamma_cmd = sgn * pid_h
        gamma_cmd_sat = clamp(gamma_cmd, -g.gamma_max_rad, g.gamma_max_rad)
        u2 = limit_rate(
            g.gamma_k_1_s * (gamma_cmd_sat - nav.gamma_rad),
            nav.gamma_rad,
            lim.gamma_min_rad,
            lim.gamma_max_rad,
            lim.gamma_rate_max_rad_s,
            dt_s,
        )
        clipped = gamma_cmd != gamma_cmd_sat
        self.heading.integrate(e_psi, dt_s, clipped and pid_h > 0.0, clipped and pid_h < 0.0)

        # Speed -> ballast (the leg's steady value plus a slow PI trim).
        e_u = sp.u_d - nav.u
        m_ff = self.ballast_feedforward_kg(sp.theta_d, sp.u_d)
        pid_u = self.speed.output(e_u, 0.0) if on_leg else 0.0
        m_cmd = m_ff + sgn * pid_u
        m_cmd_sat = clamp(m_cmd, lim.m_b_min_kg, lim.m_b_max_kg)
        u3 = limit_rate(
            g.ballast_k_1_s * (m_cmd_sat - nav.m_b_kg),
            nav.m_b_kg,
            lim.m_b_min_kg,
            lim.m_b_max_kg,
            lim.m_b_rate_max_kgps,
            dt_s,
        )
        clipped = m_cmd != m_cmd_sat
        if on_leg:
            self.speed.integrate(e_u, dt_s, clipped and sgn * pid_u > 0.0, clipped and sgn * pid_u < 0.0)
        else:
            self.speed.integral = 0.0

        if not (math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            u1 = u2 = u3 = 0.0
        out.r_mrx_dot = u1
        out.gamma_dot = u2
        out.m_b_dot = u3

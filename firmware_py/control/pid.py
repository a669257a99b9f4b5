"""Conventional glider baseline: PID pitch on the moving mass, PI heading through roll, ballast per leg.

* Pitch: mass position command = static-balance feed-forward for theta_d (with the present roll-mass angle
  and roll, which change the bottom-heaviness) - PID(theta_d - theta); an inner proportional loop turns it
  into r_mrx_dot (mass forward = nose down, hence the minus).
* Heading: eccentric-mass angle command = PID(wrap(psi_d - psi)), limited to +-gamma_max. The sign does NOT
  flip between dive and climb: on the plant (open-loop runs, docs/control.md) gamma > 0 (mass to port)
  turns the vehicle to starboard (heading increases) both diving and climbing, because the dominant yaw
  moment is gravity on the laterally offset mass, not the banked lift.
* Speed: ballast command = the steady-glide ballast for (theta_d, u_d) + a learnt buoyancy offset b +
  s kp (u_d - u), s = +1 diving / -1 climbing (heavier = faster down, lighter = faster up). b integrates
  s ki (u_d - u): it is the vehicle's buoyancy error (hull compression, water density), a physical offset
  that keeps its sign over the inflection, so it carries over from the dive to the climb.
Anti-windup by conditional integration; bumpless transfer by presetting the integrators in :meth:`reset`.
"""

from __future__ import annotations

import math

from .command_filter import ActuatorLead
from .gains import PidGains
from .model import ActuatorLimits, ControlModel
from .pid_term import PidTerm
from .pitch_schedule import gain_schedule, mass_peak_gain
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
        # The same actuator leads as the backstepping law (docs/control.md, "Actuator dynamics"): the inner
        # loops ask for a rate, the actuator delivers it through its first-order lag tau; the lead undoes
        # that lag up to 1 / (lead_ratio tau), so the pitch loop keeps its phase margin when tau grows.
        lim = self.limits
        self._lead_rmx = ActuatorLead(lim.r_mrx_tau_s, g.lead_ratio)
        self._lead_gam = ActuatorLead(lim.gamma_tau_s, g.lead_ratio)
        self._lead_mb = ActuatorLead(lim.m_b_tau_s, g.lead_ratio)
        #: The pitch loop's gain schedule of the last step (1 at the design glide; docs/control.md).
        self.pitch_schedule = 1.0
        self._peak_ref = self.pitch_peak_gain(g.sched_ref_pitch_rad, g.sched_ref_speed_mps)

    def mass_feedforward_m(self, theta_d: float, m_b: float, gamma: float = 0.0, phi: float = 0.0) -> float:
        """r_mrx that zeroes the gravity pitch moment at pitch ``theta_d``.

        Static balance about body y: c_z sin(theta) + c_x cos(phi) cos(theta) = 0 with the centre-of-gravity
        moments c_x = m_rb x_rb + m_mr (x_mr0 + r_mrx) + m_b x_b and c_z = m_rb z_rb + m_mr R_mr cos(gamma) +
        m_b z_b: rolling the eccentric mass out (gamma != 0) makes the hull less bottom-heavy, so the same
        mass position pitches it further.
        """
        m = self.model
        t = clamp(math.tan(theta_d), -_TAN_MAX, _TAN_MAX)
        c_z = m.m_rb * m.z_rb + m.m_mr * m.R_mr * math.cos(gamma) + m_b * m.z_b
        cphi = max(math.cos(phi), 0.5)
        c_x = -c_z * t / cphi
        return (c_x - m.m_rb * m.x_rb - m.m_mr * m.x_mr0 - m_b * m.x_b) / m.m_mr

    def pitch_peak_gain(self, theta: float, u: float) -> float:
        """The design model's pitch response to the moving mass at its resonance [rad/m], glide (theta, u).

        The PID's phase crossover sits at the pitch's lightly damped resonance, where the loop's gain margin
        is set by this peak (~3x higher in a slow shallow glide than in the paper's 45 deg at 0.4 m/s): the
        shared linearisation's :func:`~firmware_py.control.pitch_schedule.mass_peak_gain`.
        """
        return mass_peak_gain(self.model, theta, u)

    def ballast_feedforward_kg(self, theta_d: float, u_d: float) -> float:
        """Steady-glide ballast for (theta_d, u_d) from the surge balance (capped near level)."""
        m = self.model
        s = math.sin(theta_d)
        s_min = self.gains.sin_theta_min
        if abs(s) < s_min:
            s = math.copysign(s_min, s) if s != 0.0 else -s_min
        lim = self.limits
        return clamp(-m.K_D0 * u_d * abs(u_d) / (m.g * s), lim.m_b_min_kg, lim.m_b_max_kg)

    @property
    def buoyancy_offset_kg(self) -> float:
        """The learnt ballast offset b [kg]: the vehicle's net mass is about m_b - b (telemetry, tests)."""
        return self.speed.ki * self.speed.integral

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless: preset the pitch and heading integrators so the commands equal the present positions.

        Near vertical (entering TO_GLIDE from an Argo mode) the static-balance feed-forward is meaningless, so
        the pitch integral starts at zero. The learnt buoyancy offset is kept: it is a property of the vehicle
        and the water, not of the leg.
        """
        g = self.gains
        if abs(math.cos(nav.theta)) > 0.5:
            ff = self.mass_feedforward_m(nav.theta, nav.m_b_kg, nav.gamma_rad, nav.phi)
            self.pitch.preset(clamp(ff - nav.r_mrx_m, -g.pitch_i_max_m, g.pitch_i_max_m))
        else:
            self.pitch.integral = 0.0
        gmax = min(g.gamma_max_rad, self.limits.gamma_max_rad)
        self.heading.preset(clamp(nav.gamma_rad, -gmax, gmax))
        if rates is not None:
            self._lead_rmx.reset(rates.r_mrx_dot)
            self._lead_gam.reset(rates.gamma_dot)
            self._lead_mb.reset(rates.m_b_dot)
        else:
            self._lead_rmx.reset()
            self._lead_gam.reset()
            self._lead_mb.reset()

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write saturated (r_mrx_dot, gamma_dot, m_b_dot) into ``out``."""
        g = self.gains
        lim = self.limits
        sphi = math.sin(nav.phi)
        cphi = math.cos(nav.phi)
        # Leg change (dive <-> climb): as a glider does at the inflection, first bring the ballast to the new
        # leg's value, and hold the pitch on the present side while the estimated net buoyancy (m_b - b) has
        # the wrong sign (pitching over heavy, or light, stalls the hull).
        s_d = math.sin(sp.theta_d)
        b = self.buoyancy_offset_kg
        m_net = nav.m_b_kg - b
        self.governor_active = abs(s_d) >= g.sin_theta_min and m_net * s_d > 0.0
        theta_t = -math.copysign(abs(sp.theta_d), m_net) if self.governor_active else sp.theta_d
        theta_t_dot = 0.0 if self.governor_active else sp.theta_d_dot
        on_leg = not self.governor_active and abs(nav.theta - sp.theta_d) < g.on_leg_rad
        # Pitch -> moving mass.
        e = theta_t - nav.theta
        e_rate = theta_t_dot - (nav.q * cphi - nav.r * sphi)
        ff = self.mass_feedforward_m(theta_t, nav.m_b_kg, nav.gamma_rad, nav.phi)
        # Gain schedule (docs/control.md, "The pitch loop's margin"): the proportional and derivative gains
        # scale by the design glide's resonant peak over this glide's, so the gain margin stays the design
        # point's; never above the tuned gains (steep fast glides keep them), never below sched_min.
        pt = self.pitch
        sc = gain_schedule(self._peak_ref, self.pitch_peak_gain(theta_t, sp.u_d), g.sched_min)
        self.pitch_schedule = sc
        r_cmd = ff - (sc * (pt.kp * e + pt.kd * e_rate) + pt.ki * pt.integral)
        r_cmd_sat = clamp(r_cmd, lim.r_mrx_min_m, lim.r_mrx_max_m)
        u1 = limit_rate(
            self._lead_rmx.step(g.mass_pos_k_1_s * (r_cmd_sat - nav.r_mrx_m), dt_s),
            nav.r_mrx_m,
            lim.r_mrx_min_m,
            lim.r_mrx_max_m,
            lim.r_mrx_rate_max_mps,
            dt_s,
        )
        # The PID output enters with a minus: "high" PID output = low mass command. The integral is also
        # bounded (it only trims the feed-forward's model error) and frozen off the leg.
        i_max = g.pitch_i_max_m
        pi_now = self.pitch.ki * self.pitch.integral
        if on_leg:
            self.pitch.integrate(
                e,
                dt_s,
                r_cmd <= lim.r_mrx_min_m or pi_now >= i_max,
                r_cmd >= lim.r_mrx_max_m or pi_now <= -i_max,
            )

        # Heading -> roll-mass angle; gamma > 0 turns to starboard whether diving or climbing (module doc).
        c = math.cos(nav.theta)
        psi_dot = (nav.q * sphi + nav.r * cphi) / c if abs(c) > 1e-3 else 0.0
        e_psi = wrap_pi(sp.psi_d - nav.psi)
        gmax = min(g.gamma_max_rad, lim.gamma_max_rad, -lim.gamma_min_rad)
        gamma_cmd = self.heading.output(e_psi, sp.psi_d_dot - psi_dot)
        gamma_cmd_sat = clamp(gamma_cmd, -gmax, gmax)
        u2 = limit_rate(
            self._lead_gam.step(g.gamma_k_1_s * (gamma_cmd_sat - nav.gamma_rad), dt_s),
            nav.gamma_rad,
            lim.gamma_min_rad,
            lim.gamma_max_rad,
            lim.gamma_rate_max_rad_s,
            dt_s,
        )
        if on_leg:
            self.heading.integrate(e_psi, dt_s, gamma_cmd >= gmax, gamma_cmd <= -gmax)

        # Speed -> ballast: the leg's steady value, plus the learnt offset b, plus s kp (u_d - u).
        s = 1.0 if s_d < 0.0 else -1.0  # +1 diving: heavier is faster; -1 climbing: lighter is faster
        e_u = sp.u_d - nav.u
        m_ff = self.ballast_feedforward_kg(sp.theta_d, sp.u_d)
        p_u = s * self.speed.kp * e_u if on_leg else 0.0
        m_cmd = m_ff + b + p_u
        m_cmd_sat = clamp(m_cmd, lim.m_b_min_kg, lim.m_b_max_kg)
        u3 = limit_rate(
            self._lead_mb.step(g.ballast_k_1_s * (m_cmd_sat - nav.m_b_kg), dt_s),
            nav.m_b_kg,
            lim.m_b_min_kg,
            lim.m_b_max_kg,
            lim.m_b_rate_max_kgps,
            dt_s,
        )
        if on_leg:  # b integrates s e_u: freeze it while the command is saturated in that direction
            self.speed.integrate(s * e_u, dt_s, m_cmd >= lim.m_b_max_kg, m_cmd <= lim.m_b_min_kg)

        if not (math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            u1 = u2 = u3 = 0.0
        out.r_mrx_dot = u1
        out.gamma_dot = u2
        out.m_b_dot = u3

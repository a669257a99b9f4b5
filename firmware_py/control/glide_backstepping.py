"""Command-filtered adaptive backstepping for the glide: pitch, heading (through roll) and speed.

Three chains of the glider's own physics (derivation and Lyapunov argument in docs/control.md):

* pitch:   theta -> pitch rate w_th -> moving mass r_mrx -> u1 = r_mrx_dot. The gravity moment of the mass
  offset is affine in r_mrx; a pitch-moment offset d (unmodelled trim, hydrodynamics) is estimated.
* heading: psi -> turn rate w_psi -> eccentric-mass angle gamma -> u2 = gamma_dot. The hull turns through
  the roll the eccentric mass gives it (banked lift plus the mass's gravity yaw moment); the turn gain k_t
  (theta) is positive diving and climbing, so gamma is a minimum-phase virtual control in both. A turn-rate
  bias is estimated.
* speed:   u -> ballast m_b -> u3 = m_b_dot. The net buoyancy is m_b - b with b the hull's buoyancy offset
  (compressibility, water density, temperature), which is estimated; the leg-change governor and the
  ballast drive use the estimate, so the hull changes leg when it really is neutral.

Every virtual control goes through a :class:`CommandFilter` whose rate limit is a fraction of the actuator's,
so the rate limits hold by construction. Estimates adapt by Lyapunov gradient laws with projection onto
bounds, and stop while their chain's command is infeasible (filter saturated) or the chain is off.
Allocation-free floats; all state is created in ``__init__``.
"""

from __future__ import annotations

import math

from .command_filter import ActuatorLead, CommandFilter
from .gains import GlideBacksteppingGains
from .model import ActuatorLimits, ControlModel
from .pitch_schedule import chain_peak_gain, gain_schedule
from .reference import SecondOrderReference, ThirdOrderReference
from .saturation import clamp, limit_rate, wrap_pi
from .types import ActuatorRates, NavState, Setpoint


class GlideBacksteppingController:
    """Tracks y_d = (theta, psi, u) with (r_mrx_dot, gamma_dot, m_b_dot); see the module docstring."""

    def __init__(
        self, model: ControlModel, gains: GlideBacksteppingGains, limits: ActuatorLimits | None = None
    ) -> None:
        self.model = model
        self.gains = gains
        self.limits = lim = limits if limits is not None else ActuatorLimits()
        g = gains
        self._theta_ref = ThirdOrderReference(g.ref_omega_rad_s, g.ref_rate_max_rad_s)
        self._psi_ref = ThirdOrderReference(g.ref_omega_rad_s, g.ref_rate_max_rad_s, angle=True)
        self._u_ref = SecondOrderReference(g.ref_omega_u_rad_s)
        k = g.rate_margin
        self._f_rmx = CommandFilter(
            g.filter_omega_rad_s, lim.r_mrx_min_m, lim.r_mrx_max_m, k * lim.r_mrx_rate_max_mps
        )
        self._f_gam = CommandFilter(
            g.filter_omega_rad_s, lim.gamma_min_rad, lim.gamma_max_rad, k * lim.gamma_rate_max_rad_s
        )
        self._f_mb = CommandFilter(
            g.filter_omega_mb_rad_s, lim.m_b_min_kg, lim.m_b_max_kg, k * lim.m_b_rate_max_kgps
        )
        # leads that undo the actuators' first-order lag (their rate limits stay the filters' and the clamp's)
        self._lead_rmx = ActuatorLead(lim.r_mrx_tau_s, g.lead_ratio)
        self._lead_gam = ActuatorLead(lim.gamma_tau_s, g.lead_ratio)
        self._lead_mb = ActuatorLead(lim.m_b_tau_s, g.lead_ratio)
        m = model
        self._J2 = m.J2
        self._M1 = m.M1
        self._munk = m.M3 - m.M1
        # static moments of the fixed parts about the CB [kg m]: x (without the moving mass's travel) and z
        self._cx0 = m.m_rb * m.x_rb + m.m_mr * m.x_mr0
        self._cz0 = m.m_rb * m.z_rb
        # The pitch chain's gain schedule (docs/control.md, "The glide law's pitch schedule and margin"): the
        # design impedance's coefficients and the chain's loop gain at the design glide's pitch resonance.
        self._c_sum = g.c_theta + g.c_q
        self._k0 = g.c_theta * g.c_q + 1.0 / g.rho_q
        self._peak_ref = chain_peak_gain(
            m, g.sched_ref_pitch_rad, g.sched_ref_speed_mps, self._c_sum, self._k0
        )
        #: The pitch-rate gain's schedule of the last step (1 at the design glide).
        self.pitch_schedule = 1.0
        #: Estimate of the buoyancy offset b [kg]: net mass = m_b - b (kept across legs: it is the hull's).
        self.b_hat = 0.0
        #: Estimate of the pitch-moment offset [N m].
        self.d_hat = 0.0
        #: Estimate of the turn-rate bias [rad/s].
        self.turn_bias_hat = 0.0
        #: True while the leg-change governor holds the pitch on the present side.
        self.governor_active = False
        #: True while the ballast is driven to the next leg's value instead of the speed chain.
        self.ballast_drive = False
        #: The chains' errors of the last step: theta, pitch rate, r_mrx, psi, turn rate, gamma, u, m_b.
        self.z = [0.0] * 8
        #: The surge predictor's speed [m/s] and the turn-rate predictor's rate [rad/s].
        self.u_hat = 0.0
        self.w_hat = 0.0

    # ------------------------------------------------------------------ helpers
    @property
    def theta_reference_rad(self) -> float:
        """The pitch the law asks for now [rad]: the reference filter's output (held at a leg change)."""
        return self._theta_ref.y

    def turn_gain(self, theta: float) -> float:
        """Scheduled turn rate per rad of gamma [1/s] (> 0 diving and climbing; diving turns faster)."""
        g = self.gains
        k = g.turn_gain_level - g.turn_gain_slope * math.sin(theta)
        return k if k > g.turn_gain_min else g.turn_gain_min

    def pitch_schedule_at(self, theta: float, u: float) -> float:
        """The pitch-rate gain's scale at the glide (``theta``, ``u``): 1 at the design glide, else lower.

        The design glide's chain peak gain over this glide's (:func:`~.pitch_schedule.chain_peak_gain`),
        within ``[sched_min, 1]`` (docs/control.md, "The glide law's pitch schedule and margin").
        """
        peak = chain_peak_gain(self.model, theta, u, self._c_sum, self._k0)
        return gain_schedule(self._peak_ref, peak, self.gains.sched_min)

    def steady_ballast_kg(self, theta: float, u: float) -> float:
        """Ballast of the steady glide at pitch ``theta`` and speed ``u`` with the present offset estimate."""
        s = math.sin(theta)
        s_min = self.gains.sin_theta_min
        if abs(s) < s_min:
            s = math.copysign(s_min, s) if s != 0.0 else -s_min
        m = self.model
        return self.b_hat - m.K_D0 * u * abs(u) / (m.g * s)

    def _surge_force(self, u: float, alpha: float) -> float:
        """Body-x hydrodynamic force at speed ``u`` and angle of attack ``alpha``: drag and lift [N]."""
        m = self.model
        ca = math.cos(alpha)
        v2 = u * u / (ca * ca)
        drag = (m.K_D0 + m.K_D * alpha * alpha) * v2
        lift = (m.K_L0 + m.K_L * alpha) * v2
        return -drag * ca + lift * math.sin(alpha)

    def lyapunov(self) -> float:
        """V of the last step without the estimate terms (weighted as in docs/control.md)."""
        z = self.z
        g = self.gains
        return 0.5 * (
            z[0] * z[0]
            + z[1] * z[1]
            + g.rho_rmx * z[2] * z[2]
            + z[3] * z[3]
            + g.rho_turn * z[4] * z[4]
            + g.rho_gamma * z[5] * z[5]
            + z[6] * z[6]
            + g.rho_mb * z[7] * z[7]
        )

    @property
    def buoyancy_offset_kg(self) -> float:
        """The learnt buoyancy offset b_hat [kg] (net mass ~ m_b - b_hat)."""
        return self.b_hat

    def adopt_buoyancy_offset(self, b_kg: float) -> None:
        """Start the estimate from another law's (the Argo law's at a mode change), within the projection."""
        if math.isfinite(b_kg):
            bound = self.gains.buoy_max_kg
            self.b_hat = clamp(b_kg, -bound, bound)

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless: references at the present attitude and speed, filters at the present actuator states."""
        th = nav.theta
        phi = nav.phi
        w_th = nav.q * math.cos(phi) - nav.r * math.sin(phi)
        c = math.cos(th)
        w_psi = (nav.q * math.sin(phi) + nav.r * math.cos(phi)) / c if abs(c) > 1e-3 else 0.0
        self._theta_ref.reset(th, w_th)
        self._psi_ref.reset(nav.psi, w_psi)
        self._u_ref.reset(nav.u)
        self.u_hat = nav.u
        self.w_hat = w_psi
        r1 = rates.r_mrx_dot if rates is not None else 0.0
        r2 = rates.gamma_dot if rates is not None else 0.0
        r3 = rates.m_b_dot if rates is not None else 0.0
        self._f_rmx.reset(nav.r_mrx_m, r1)
        self._f_gam.reset(nav.gamma_rad, r2)
        self._f_mb.reset(nav.m_b_kg, r3)
        self._lead_rmx.reset(r1)
        self._lead_gam.reset(r2)
        self._lead_mb.reset(r3)

    # ------------------------------------------------------------------ the law
    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write (r_mrx_dot, gamma_dot, m_b_dot) into ``out``."""
        g = self.gains
        m = self.model
        lim = self.limits
        theta = nav.theta
        phi = nav.phi
        sth = math.sin(theta)
        cth = math.cos(theta)
        sphi = math.sin(phi)
        cphi = math.cos(phi)
        u = nav.u
        m_b = nav.m_b_kg

        # Leg change (dive <-> climb): hold the pitch on the present side while the estimated net buoyancy
        # m_b - b_hat still has the old leg's sign; until the hull is on the new side, drive the ballast to
        # the new leg's steady value instead of running the speed chain.
        s_d = math.sin(sp.theta_d)
        glide = abs(s_d) >= g.sin_theta_min
        m_net = m_b - self.b_hat
        # The pitch-over takes |theta - theta_d| / ref_rate_max; release the hold when the pump, at its full
        # rate, brings the hull to neutral by the time the pitch is half-way over (level), not after: the
        # hull is neutral as it passes level, and no time is lost waiting at the old pitch.
        lead_kg = lim.m_b_rate_max_kgps * 0.5 * abs(theta - sp.theta_d) / g.ref_rate_max_rad_s
        self.governor_active = glide and m_net * s_d > 0.0 and abs(m_net) > lead_kg
        self.ballast_drive = glide and (self.governor_active or sth * s_d < g.sin_theta_min * abs(s_d))
        theta_t = sp.theta_d
        if self.governor_active:
            theta_t = -math.copysign(abs(sp.theta_d), m_net)
            self._theta_ref.step(theta_t, 0.0, dt_s)
        else:
            self._theta_ref.step(sp.theta_d, sp.theta_d_dot, dt_s)
        if self.ballast_drive:
            self._u_ref.reset(u)
        else:
            self._u_ref.step(sp.u_d, sp.u_d_dot, dt_s)
        self._psi_ref.step(sp.psi_d, sp.psi_d_dot, dt_s)
        tr = self._theta_ref
        pr = self._psi_ref
        ur = self._u_ref
        z = self.z

        # ---------------- pitch: theta -> w_th -> r_mrx
        w_th = nav.q * cphi - nav.r * sphi
        z1 = theta - tr.y
        wc = tr.d1 - g.c_theta * z1
        z2 = w_th - wc
        wc_dot = tr.d2 - g.c_theta * (w_th - tr.d1)
        v2 = u * u + nav.w * nav.w
        alpha = math.atan2(nav.w, u) if u > 0.05 else 0.0
        # hydrodynamic pitch moment: Munk moment of the added masses, lift moment, damping [N m]
        m_hydro = self._munk * u * nav.w + (m.K_M0 + m.K_M * alpha) * v2 + m.K_q * v2 * w_th
        c_z = self._cz0 + m.m_mr * m.R_mr * math.cos(nav.gamma_rad) + m_b * m.z_b
        c_x_fixed = self._cx0 + m_b * m.x_b
        lever_c = cth if abs(cth) > g.cos_theta_min else math.copysign(g.cos_theta_min, cth if cth else 1.0)
        beta = -m.g * m.m_mr * cphi * lever_c  # d(moment)/d(r_mrx) [N m / m]
        cp = cphi if cphi > 0.5 else 0.5
        # Gain schedule by the glide flown (the held target during a leg change, as the PID's): the chain's
        # loop gain at the hull's pitch resonance rises in slow shallow glides (less hull damping); scaling
        # the pitch-rate gain c_q by the design glide's peak over this glide's keeps the design point's margin
        # with the actuators' lag. Any c_q > 0 keeps V decreasing (docs/control.md, "Lyapunov argument").
        sc = self.pitch_schedule_at(theta_t, sp.u_d)
        self.pitch_schedule = sc
        m_des = self._J2 / cp * (wc_dot - sc * g.c_q * z2 - z1 / g.rho_q) - m_hydro - self.d_hat
        # -g (c_z sin th + (c_x_fixed + m_mr r) cos phi cos th) = m_des, solved for r (lever guarded)
        r_c = (-m_des / m.g - c_z * sth - c_x_fixed * cphi * lever_c) / (m.m_mr * cphi * lever_c)
        f = self._f_rmx
        f.step(r_c if math.isfinite(r_c) else f.y, dt_s)
        z3 = nav.r_mrx_m - f.y
        u1 = f.d1 - g.c_rmx * z3 - g.rho_q * cp * beta / (self._J2 * g.rho_rmx) * z2
        if not (self.governor_active or f.saturated or abs(cth) < g.cos_theta_min):
            self.d_hat = clamp(
                self.d_hat + g.ad_moment * g.rho_q * cp * z2 / self._J2 * dt_s,
                -g.moment_max_nm,
                g.moment_max_nm,
            )
        z[0] = z1
        z[1] = z2
        z[2] = z3

        # ---------------- heading: psi -> w_psi -> gamma (the roll path)
        c_safe = cth if abs(cth) > g.cos_theta_min else math.copysign(g.cos_theta_min, cth if cth else 1.0)
        w_psi = (nav.q * sphi + nav.r * cphi) / c_safe
        zp = wrap_pi(nav.psi - pr.y)
        oc = pr.d1 - g.c_psi * zp
        zo = w_psi - oc
        oc_dot = pr.d2 - g.c_psi * (w_psi - pr.d1)
        kt = self.turn_gain(theta)
        tau = g.turn_tau_s
        gamma_c = (tau * (oc_dot - g.c_turn * zo - zp / g.rho_turn) + w_psi - self.turn_bias_hat) / kt
        fg = self._f_gam
        fg.step(gamma_c if math.isfinite(gamma_c) else fg.y, dt_s)
        zg = nav.gamma_rad - fg.y
        u2 = fg.d1 - g.c_gamma * zg - g.rho_turn * kt / (tau * g.rho_gamma) * zo
        # turn-rate predictor (composite adaptation of the bias, as for the buoyancy offset)
        heading_on = abs(cth) >= g.cos_theta_min and abs(sth) >= g.sin_theta_min and abs(zg) < 0.2
        e_turn = w_psi - self.w_hat
        if heading_on:
            self.w_hat += (
                (-w_psi + kt * nav.gamma_rad + self.turn_bias_hat) / tau + g.obs_gain_1_s * e_turn
            ) * dt_s
            track = 0.0 if (self.governor_active or fg.saturated) else zo
            self.turn_bias_hat = clamp(
                self.turn_bias_hat + g.ad_turn * (track + g.obs_weight * e_turn) / tau * dt_s,
                -g.turn_bias_max_rad_s,
                g.turn_bias_max_rad_s,
            )
        else:
            self.w_hat = w_psi
        z[3] = zp
        z[4] = zo
        z[5] = zg

        # ---------------- speed: u -> m_b, net buoyancy m_b - b
        # The surge model M1 u' = F_x(u, alpha) + a M1 (m_b - b), a = -g sin(theta) / M1; a predictor u_hat of
        # it gives the prediction error e = u - u_hat, which (with the tracking error) drives the composite
        # adaptation of b_hat. The predictor runs in the ballast drive too: b keeps changing with depth.
        fm = self._f_mb
        speed_on = abs(sth) >= g.sin_theta_min and u > 0.05
        a = -m.g * sth / self._M1  # du/dt per kg of net mass
        a_safe = a if abs(sth) >= g.sin_theta_min else math.copysign(m.g * g.sin_theta_min / self._M1, a)
        f_x = self._surge_force(u, alpha)
        e_pred = u - self.u_hat
        if speed_on:
            self.u_hat += (f_x / self._M1 + a * (m_b - self.b_hat) + g.obs_gain_1_s * e_pred) * dt_s
        else:
            self.u_hat = u
            e_pred = 0.0
        if self.ballast_drive:
            # a move to the new leg's steady ballast, not tracking: the pump runs at its full rate (the rate
            # margin is for the tracking chain's corrections); the filter follows the ballast (bumpless)
            zu = 0.0
            zm = m_b - self.steady_ballast_kg(sp.theta_d, sp.u_d)
            u3 = clamp(-g.c_mb * zm, -lim.m_b_rate_max_kgps, lim.m_b_rate_max_kgps)
            fm.reset(m_b, u3)
        else:
            zu = u - ur.y
            # cancel the drag at the reference speed only: the drag's own damping of z_u is kept
            f_ref = self._surge_force(ur.y, alpha)
            m_c = self.b_hat + (ur.d1 - g.c_u * zu - f_ref / self._M1) / a_safe
            fm.step(m_c if math.isfinite(m_c) else fm.y, dt_s)
            zm = m_b - fm.y
            u3 = fm.d1 - g.c_mb * zm - a_safe / g.rho_mb * zu
        if speed_on:
            track = 0.0 if (self.ballast_drive or fm.saturated) else zu
            self.b_hat = clamp(
                self.b_hat - g.ad_buoy * a * (track + g.obs_weight * e_pred) * dt_s,
                -g.buoy_max_kg,
                g.buoy_max_kg,
            )
        z[6] = zu
        z[7] = zm

        if not (math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            u1 = u2 = u3 = 0.0  # corrupt navigation input must not reach the actuators: hold still
        u1 = self._lead_rmx.step(u1, dt_s)
        u2 = self._lead_gam.step(u2, dt_s)
        u3 = self._lead_mb.step(u3, dt_s)
        out.r_mrx_dot = limit_rate(
            u1, nav.r_mrx_m, lim.r_mrx_min_m, lim.r_mrx_max_m, lim.r_mrx_rate_max_mps, dt_s
        )
        out.gamma_dot = limit_rate(
            u2, nav.gamma_rad, lim.gamma_min_rad, lim.gamma_max_rad, lim.gamma_rate_max_rad_s, dt_s
        )
        out.m_b_dot = limit_rate(u3, m_b, lim.m_b_min_kg, lim.m_b_max_kg, lim.m_b_rate_max_kgps, dt_s)

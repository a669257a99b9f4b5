"""MIMO backstepping attitude/speed controller (paper Sec. 3), around the sympy-generated law.

The generated :func:`backstepping_terms` returns the error variables z and the coefficients of the three
closed-loop equations (see tools/codegen/backstepping_derivation.py). This module adds what a flight
controller needs around the law: reference shaping, the guarded solves near singular attitudes, rate and
range saturation, and bumpless transfer. Every buffer is allocated in ``__init__``.
"""

from __future__ import annotations

import math
from typing import Final

from ._backstepping_gen import LAW_OUTPUTS, REF_NAMES, STATE_NAMES, backstepping_terms
from .gains import BacksteppingGains
from .model import ActuatorLimits, ControlModel
from .reference import SecondOrderReference, ThirdOrderReference
from .saturation import limit_rate, wrap_pi
from .types import ActuatorRates, NavState, Setpoint

# Indices into the generated output (LAW_OUTPUTS order).
_Z2, _Z3, _Z4, _Z8, _Z9, _Z10, _Z11, _Z12 = range(8)
_A11, _A12, _A13, _B1, _A21, _A22, _A23, _B2, _A33, _B3 = range(8, 18)


class SolveMode:
    """Which solve the last step used (telemetry; plain ints, no Enum lookups on the hot path)."""

    REGULAR: Final = 0  # exact 2x2 solve: the Lyapunov argument holds
    DAMPED: Final = 1  # |det A| small: damped least squares on the 2x2 system
    PITCH_ONLY: Final = 2  # near vertical: heading row dropped, minimum-norm solve of the pitch row


class BacksteppingController:
    """Tracks y_d = (theta, psi, u) with inputs (r_mrx_dot, gamma_dot, m_b_dot); see docs/control.md."""

    def __init__(
        self, model: ControlModel, gains: BacksteppingGains, limits: ActuatorLimits | None = None
    ) -> None:
        self.model = model
        self.gains = gains
        self.limits = limits if limits is not None else ActuatorLimits()
        self._k = model.gen_params()
        self._c = gains.chain()
        self._x = [0.0] * len(STATE_NAMES)
        self._ref = [0.0] * len(REF_NAMES)
        self._out = [0.0] * len(LAW_OUTPUTS)
        g = gains
        self._theta_ref = ThirdOrderReference(g.ref_omega_rad_s, g.ref_rate_max_rad_s)
        self._psi_ref = ThirdOrderReference(g.ref_omega_rad_s, g.ref_rate_max_rad_s, angle=True)
        self._u_ref = SecondOrderReference(g.ref_omega_u_rad_s)
        self._theta_max = math.acos(g.cos_theta_min)
        self._a33_scale = model.g / model.M1
        #: Solve used by the last step (:class:`SolveMode`).
        self.solve_mode = SolveMode.REGULAR
        #: True while the ballast governor holds the pitch target (wrong ballast sign for the glide).
        self.governor_active = False
        #: True while the ballast is driven to the target glide's steady value (hull not yet on that side).
        self.ballast_drive = False
        #: Unsaturated law output of the last step (telemetry, tests).
        self.u_raw = [0.0, 0.0, 0.0]

    @property
    def z(self) -> list[float]:
        """The last step's error variables z2, z3, z4, z8, z9, z10, z11, z12 (a view of the output buffer)."""
        return self._out

    def lyapunov(self) -> float:
        """V = sum z_i^2 / 2 over the eight error variables (paper Eq. 61) at the last step."""
        o = self._out
        v = 0.0
        for i in range(8):
            v += o[i] * o[i]
        return 0.5 * v

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless transfer: start the references at the vehicle's present attitude, rates and speed."""
        th = float(nav.theta)
        phi = float(nav.phi)
        q = float(nav.q)
        r = float(nav.r)
        theta_dot = q * math.cos(phi) - r * math.sin(phi)
        c = math.cos(th)
        psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / c if abs(c) > 1e-3 else 0.0
        self._theta_ref.reset(th, theta_dot)
        self._psi_ref.reset(float(nav.psi), psi_dot)
        self._u_ref.reset(float(nav.u))

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write saturated (r_mrx_dot, gamma_dot, m_b_dot) into ``out``."""
        g = self.gains
        lim = self.limits
        # Ballast governor: a glide in the other vertical direction needs the ballast's sign flipped first
        # (heavy to dive, light to climb). Pitching over with the wrong ballast stalls the hull (u -> 0 and
        # below, where the model and the law are meaningless), so: (1) while the ballast has the wrong sign,
        # hold the pitch target on the present side; (2) until the hull is on the commanded side, drive the
        # ballast (at its rate limit) to the target glide's steady value instead of running the speed law.
        m_b = nav.m_b_kg
        s_d = math.sin(sp.theta_d)
        glide = abs(s_d) >= g.sin_theta_min
        self.governor_active = glide and m_b * s_d > 0.0
        s_now = math.sin(nav.theta)
        self.ballast_drive = glide and (self.governor_active or s_now * s_d < g.sin_theta_min * abs(s_d))
        if self.governor_active:
            self._theta_ref.step(-math.copysign(abs(sp.theta_d), m_b), 0.0, dt_s)
        else:
            self._theta_ref.step(sp.theta_d, sp.theta_d_dot, dt_s)
        if self.ballast_drive:
            self._u_ref.reset(nav.u)
        else:
            self._u_ref.step(sp.u_d, sp.u_d_dot, dt_s)
        self._psi_ref.step(sp.psi_d, sp.psi_d_dot, dt_s)

        x = self._x
        theta = nav.theta
        pitch_only = math.cos(theta) < g.cos_theta_min
        if pitch_only:  # the Euler model is singular at |theta| = 90 deg: evaluate it at the boundary
            theta = self._theta_max if theta > 0.0 else -self._theta_max
        x[0] = nav.phi
        x[1] = theta
        x[2] = nav.psi
        x[3] = nav.u
        x[4] = nav.v
        x[5] = nav.w
        x[6] = nav.p
        x[7] = nav.q
        x[8] = nav.r
        x[9] = nav.r_mrx_m
        x[10] = nav.gamma_rad
        x[11] = nav.m_b_kg
        ref = self._ref
        tr = self._theta_ref
        pr = self._psi_ref
        ur = self._u_ref
        ref[0] = tr.y
        ref[1] = tr.d1
        ref[2] = tr.d2
        ref[3] = tr.d3
        ref[4] = wrap_pi(nav.psi - pr.y)
        ref[5] = pr.d1
        ref[6] = pr.d2
        ref[7] = pr.d3
        ref[8] = ur.y
        ref[9] = ur.d1
        ref[10] = ur.d2
        o = self._out
        try:
            backstepping_terms(x, ref, self._c, self._k, o)
        except (OverflowError, ZeroDivisionError):  # corrupt navigation input: hold still (below)
            o[_B1] = o[_B2] = o[_B3] = math.nan

        # Speed: a33 u3 + b3 = 0, a33 = -g sin(theta) / M1 vanishes at level attitude. Damp it there,
        # blending continuously from no damping at |sin theta| = sin_theta_min to full damping at 0.
        a33 = o[_A33]
        s = abs(math.sin(theta))
        lam = 0.0
        if s < g.sin_theta_min:
            lam = self._a33_scale * (g.sin_theta_min - s)
        u3 = -o[_B3] * a33 / (a33 * a33 + lam * lam)
        if self.ballast_drive:
            m_target = -self.model.K_D0 * sp.u_d * sp.u_d / (self.model.g * s_d)
            u3 = (m_target - m_b) / dt_s

        # Attitude: A [u1, u2] = rhs.
        r1 = -(o[_B1] + o[_A13] * u3)
        a11 = o[_A11]
        a12 = o[_A12]
        if pitch_only:
            n2 = a11 * a11 + a12 * a12
            lam2 = g.damping * g.damping * n2 + 1e-12
            u1 = a11 * r1 / (n2 + lam2)
            u2 = a12 * r1 / (n2 + lam2)
            self.solve_mode = SolveMode.PITCH_ONLY
        else:
            r2 = -(o[_B2] + o[_A23] * u3)
            a21 = o[_A21]
            a22 = o[_A22]
            det = a11 * a22 - a12 * a21
            fro2 = a11 * a11 + a12 * a12 + a21 * a21 + a22 * a22
            if abs(det) >= g.det_min * fro2:
                u1 = (a22 * r1 - a12 * r2) / det
                u2 = (a11 * r2 - a21 * r1) / det
                self.solve_mode = SolveMode.REGULAR
            else:  # (A^T A + lam^2 I) u = A^T rhs
                lam2 = g.det_min * fro2 + 1e-12
                m11 = a11 * a11 + a21 * a21 + lam2
                m12 = a11 * a12 + a21 * a22
                m22 = a12 * a12 + a22 * a22 + lam2
                v1 = a11 * r1 + a21 * r2
                v2 = a12 * r1 + a22 * r2
                dm = m11 * m22 - m12 * m12
                u1 = (m22 * v1 - m12 * v2) / dm
                u2 = (m11 * v2 - m12 * v1) / dm
                self.solve_mode = SolveMode.DAMPED
        raw = self.u_raw
        raw[0] = u1
        raw[1] = u2
        raw[2] = u3
        # A non-finite law output (corrupt input) must not reach the actuators: hold still instead.
        if not (math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            u1 = u2 = u3 = 0.0
        out.r_mrx_dot = limit_rate(u1, x[9], lim.r_mrx_min_m, lim.r_mrx_max_m, lim.r_mrx_rate_max_mps, dt_s)
        out.gamma_dot = limit_rate(
            u2, x[10], lim.gamma_min_rad, lim.gamma_max_rad, lim.gamma_rate_max_rad_s, dt_s
        )
        out.m_b_dot = limit_rate(u3, x[11], lim.m_b_min_kg, lim.m_b_max_kg, lim.m_b_rate_max_kgps, dt_s)

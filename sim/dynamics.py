"""6-DOF rigid-body dynamics of the DUV with internal moving masses and quasi-steady hydrodynamics.

The physics core: plain floats in, plain floats out; the RK4 arithmetic is in :mod:`sim.rigid_body_math`.
Notation as in docs/model.md (paper Eqs. 4-25): inertial frame x north, y east, z down; body frame x bow,
y starboard, z keel, origin at the centre of buoyancy (CB). State (13 floats, one list): position
b = (x, y, z) [m], attitude quaternion body->inertial (q0, q1, q2, q3), body velocity V = (u, v, w) [m/s],
body rate Omega = (p, q, r) [rad/s].

Equations (Kirchhoff form, internal masses frozen within a step):

    P  = (m I + M_f) V + Omega x c            c = sum m_i r_i  (first mass moment)
    Pi = c x V + J Omega                      J = I_rb + I_mr(gamma) + point-mass terms + I_f
    d/dt [P; Pi] = [P x Omega + F;  Pi x Omega + P x V + T]
    F = (m - f m_d) g R^T e3 + F_hydro,  T = g c x R^T e3 + T_hydro

The 6x6 generalised mass matrix is factored once per step (Schur complement of the diagonal translational
block; see :meth:`RigidBody.set_mass_properties`), not per Runge-Kutta stage. ``f`` is the submerged
fraction of the hull (free surface). The hot path works on local floats and short-lived tuples (a
derivative returns its 13 rates as one); nothing outlives a step.
"""

from __future__ import annotations

from math import asin, atan2, cos, sin, sqrt

from sim import rigid_body_math
from sim.rigid_body_math import G_MPS2, State

N_STATE = 13


def _state(x: list[float]) -> State:
    """The state list as the kernel's fixed 13-tuple (compiled: a C struct, nothing boxed)."""
    return (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12])


# Indices into the state list.
IX, IY, IZ, IQ0, IQ1, IQ2, IQ3, IU, IV, IW, IP, IQ, IR = range(N_STATE)


class MassModel:
    """Mass properties (paper Eqs. 4-10) from the internal actuator states.

    Moving/rotating mass at r_mr = (r_mrx, -R_mr sin gamma, R_mr cos gamma) (absolute body x), inertia
    R_x(gamma) I_mr0 R_x(gamma)^T about its own centre plus the point-mass term -m S(r)^2; ballast m_b at r_b
    with -m_b S(r_b)^2 (paper); optional extra point masses (released drop weight as a negative mass, leaked
    water) with their point-mass terms. I_rb is taken as already about the CB.
    """

    def __init__(
        self,
        *,
        m_rb: float,
        r_rb: tuple[float, float, float],
        I_rb: tuple[float, float, float],
        m_mr: float,
        R_mr: float,
        I_mr0: tuple[float, float, float],
        r_b: tuple[float, float, float],
        M_f: tuple[float, float, float],
        I_f: tuple[float, float, float],
    ) -> None:
        self.m_rb = m_rb
        self.r_rb = r_rb
        self.I_rb = I_rb
        self.m_mr = m_mr
        self.R_mr = R_mr
        self.I_mr0 = I_mr0
        self.r_b = r_b
        self.M_f = M_f
        self.I_f = I_f

    def apply(
        self,
        body: RigidBody,
        r_mrx_abs_m: float,
        gamma_rad: float,
        m_b_kg: float,
        extra_m_kg: float = 0.0,
        extra_r: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Compute m, c, J for these actuator states and hand them to ``body`` (which factors the matrix)."""
        cg = cos(gamma_rad)
        sg = sin(gamma_rad)
        m_mr = self.m_mr
        xm = r_mrx_abs_m
        ym = -self.R_mr * sg
        zm = self.R_mr * cg
        rb = self.r_b
        rr = self.r_rb
        ex, ey, ez = extra_r
        m = self.m_rb + m_mr + m_b_kg + extra_m_kg
        c1 = self.m_rb * rr[0] + m_mr * xm + m_b_kg * rb[0] + extra_m_kg * ex
        c2 = self.m_rb * rr[1] + m_mr * ym + m_b_kg * rb[1] + extra_m_kg * ey
        c3 = self.m_rb * rr[2] + m_mr * zm + m_b_kg * rb[2] + extra_m_kg * ez
        i1, i2, i3 = self.I_mr0
        # Rotating mass's own inertia turned by gamma about body x.
        j11 = self.I_rb[0] + self.I_f[0] + i1
        j22 = self.I_rb[1] + self.I_f[1] + i2 * cg * cg + i3 * sg * sg
        j33 = self.I_rb[2] + self.I_f[2] + i2 * sg * sg + i3 * cg * cg
        j23 = (i2 - i3) * cg * sg
        j12 = 0.0
        j13 = 0.0
        # Point-mass terms m (|r|^2 I - r r^T) for the moving mass, the ballast and the extra mass.
        for mi, x, y, z in ((m_mr, xm, ym, zm), (m_b_kg, rb[0], rb[1], rb[2]), (extra_m_kg, ex, ey, ez)):
            j11 += mi * (y * y + z * z)
            j22 += mi * (x * x + z * z)
            j33 += mi * (x * x + y * y)
            j12 -= mi * x * y
            j13 -= mi * x * z
            j23 -= mi * y * z
        body.set_mass_properties(m, c1, c2, c3, j11, j22, j33, j12, j13, j23)


class RigidBody:
    """The 6-DOF equations of motion and their fixed-step RK4 integration.

    Set the slowly varying inputs once per step (:meth:`set_mass_properties`, :meth:`set_environment`), then
    :meth:`step`. ``hydrodynamics=False`` switches off every hydrodynamic and damping force (and the free
    surface) so that kinetic plus potential energy is conserved: the integrator's check.
    """

    def __init__(
        self,
        *,
        M_f: tuple[float, float, float],
        K_D0: float,
        K_D: float,
        K_L0: float,
        K_L: float,
        K_beta: float,
        K_MR: float,
        K_p: float,
        K_M0: float,
        K_M: float,
        K_q: float,
        K_MY: float,
        K_r: float,
        damping_linear: tuple[float, float, float] = (0.0, 0.0, 0.0),
        damping_angular: tuple[float, float, float] = (0.0, 0.0, 0.0),
        surface_heave_damping: float = 0.0,
        hull_length_m: float = 2.95,
        hull_diameter_m: float = 0.301,
        hydrodynamics: bool = True,
    ) -> None:
        self.M_f = M_f
        self.K_D0, self.K_D, self.K_L0, self.K_L = K_D0, K_D, K_L0, K_L
        self.K_beta, self.K_MR, self.K_p = K_beta, K_MR, K_p
        self.K_M0, self.K_M, self.K_q = K_M0, K_M, K_q
        self.K_MY, self.K_r = K_MY, K_r
        self.d_lin = damping_linear
        self.d_ang = damping_angular
        self.c_heave = surface_heave_damping
        self.half_length_m = 0.5 * hull_length_m
        self.half_diameter_m = 0.5 * hull_diameter_m
        self.hydrodynamics = hydrodynamics
        self.free_surface = hydrodynamics
        # Mass properties (set per step): total mass, first moment c, translational diagonal a = m + M_f,
        # inverse Schur complement (symmetric 3x3, six entries).
        self.m = 0.0
        self.c1 = self.c2 = self.c3 = 0.0
        self.a1 = self.a2 = self.a3 = 1.0
        self.j11 = self.j22 = self.j33 = 1.0
        self.j12 = self.j13 = self.j23 = 0.0
        self.s11 = self.s22 = self.s33 = 1.0
        self.s12 = self.s13 = self.s23 = 0.0
        # Environment (set per step): displaced mass with the hull fully submerged, current (inertial, NED).
        self.m_d = 0.0
        self.cur_n = self.cur_e = self.cur_d = 0.0
        # Diagnostics of the last derivative evaluation (plain floats).
        self.alpha_rad = 0.0
        self.beta_rad = 0.0
        self.submerged_fraction = 1.0
        self.speed_through_water_mps = 0.0
        self.surge_through_water_mps = 0.0  # u_r: what a glider's speed loop controls (a current changes u)
        # The per-step inputs again as two tuples the derivative unpacks into locals in one go (rebuilt by
        # set_mass_properties and set_environment, the only writers of these fields).
        self._inputs: tuple[float, ...] = ()
        self._solve: tuple[float, ...] = ()
        self._pack()
        # The coefficients as one tuple of floats for the kernel (they are fixed at construction).
        self._coef = tuple(float(c) for c in self.kernel_coefficients())
        # The RK4 arithmetic is sim.rigid_body_math, called directly: compiled to compiled under the native
        # build (the state passes unboxed), interpreted otherwise (docs/architecture.md, "Accelerator").

    def _pack(self) -> None:
        self._inputs = (
            self.c1,
            self.c2,
            self.c3,
            self.m,
            self.m_d,
            self.cur_n,
            self.cur_e,
            self.cur_d,
            self.a1,
            self.a2,
            self.a3,
        )
        self._solve = (
            self.j11,
            self.j22,
            self.j33,
            self.j12,
            self.j13,
            self.j23,
            self.s11,
            self.s22,
            self.s33,
            self.s12,
            self.s13,
            self.s23,
        )

    # ------------------------------------------------------------------ per-step inputs
    def set_mass_properties(
        self,
        m: float,
        c1: float,
        c2: float,
        c3: float,
        j11: float,
        j22: float,
        j33: float,
        j12: float,
        j13: float,
        j23: float,
    ) -> None:
        """Store m, c, J and factor the mass matrix [[diag(a), -S(c)], [S(c), J]] (a = m + M_f).

        Solving it later needs only Sinv = (J + S(c) diag(1/a) S(c))^-1, the inverse Schur complement.
        """
        self.m = m
        self.c1, self.c2, self.c3 = c1, c2, c3
        self.j11, self.j22, self.j33, self.j12, self.j13, self.j23 = j11, j22, j33, j12, j13, j23
        a1 = m + self.M_f[0]
        a2 = m + self.M_f[1]
        a3 = m + self.M_f[2]
        self.a1, self.a2, self.a3 = a1, a2, a3
        d1 = 1.0 / a1
        d2 = 1.0 / a2
        d3 = 1.0 / a3
        # S(c) diag(d) S(c), expanded.
        b11 = j11 - (d2 * c3 * c3 + d3 * c2 * c2)
        b22 = j22 - (d1 * c3 * c3 + d3 * c1 * c1)
        b33 = j33 - (d1 * c2 * c2 + d2 * c1 * c1)
        b12 = j12 + d3 * c1 * c2
        b13 = j13 + d2 * c1 * c3
        b23 = j23 + d1 * c2 * c3
        # Symmetric 3x3 inverse by cofactors.
        k11 = b22 * b33 - b23 * b23
        k12 = b13 * b23 - b12 * b33
        k13 = b12 * b23 - b13 * b22
        det = b11 * k11 + b12 * k12 + b13 * k13
        inv = 1.0 / det
        self.s11 = k11 * inv
        self.s12 = k12 * inv
        self.s13 = k13 * inv
        self.s22 = (b11 * b33 - b13 * b13) * inv
        self.s23 = (b12 * b13 - b11 * b23) * inv
        self.s33 = (b11 * b22 - b12 * b12) * inv
        self._pack()

    def set_environment(self, m_d_kg: float, cur_n_mps: float, cur_e_mps: float, cur_d_mps: float) -> None:
        """Displaced mass of the submerged hull [kg] and the water velocity (NED) [m/s] for this step."""
        self.m_d = m_d_kg
        self.cur_n, self.cur_e, self.cur_d = cur_n_mps, cur_e_mps, cur_d_mps
        self._pack()

    # ------------------------------------------------------------------ equations of motion
    def derivative(self, x: list[float], out: list[float]) -> None:
        """Write dx/dt of state ``x`` into ``out`` (both lists of 13 floats)."""
        out[:] = rigid_body_math.rates(
            _state(x), self._inputs, self._solve, self._coef, self.free_surface, self.hydrodynamics
        )

    def step(self, x: list[float], dt_s: float) -> None:
        """Advance state ``x`` in place by ``dt_s`` with classical RK4; renormalise the quaternion.

        The arithmetic is :mod:`sim.rigid_body_math` (compiled under the native build; the same bits).
        """
        x[:] = rigid_body_math.rk4(
            _state(x), dt_s, self._inputs, self._solve, self._coef, self.free_surface, self.hydrodynamics
        )
        self.update_diagnostics(x)

    def kernel_coefficients(self) -> tuple[float, ...]:
        """The constant coefficients in the order :func:`sim.rigid_body_math.rates` unpacks them."""
        return (
            self.K_D0,
            self.K_D,
            self.K_L0,
            self.K_L,
            self.K_beta,
            self.K_MR,
            self.K_p,
            self.K_M0,
            self.K_M,
            self.K_q,
            self.K_MY,
            self.K_r,
            *self.d_lin,
            *self.d_ang,
            self.c_heave,
            self.half_length_m,
            self.half_diameter_m,
            *self.M_f,
        )

    def update_diagnostics(self, x: list[float]) -> None:
        """Refresh alpha, beta, submerged fraction and speed through water for state ``x`` (cheap)."""
        e0, e1, e2, e3 = x[IQ0], x[IQ1], x[IQ2], x[IQ3]
        u, v, w = x[IU], x[IV], x[IW]
        R11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
        R12 = 2.0 * (e1 * e2 - e0 * e3)
        R13 = 2.0 * (e1 * e3 + e0 * e2)
        R21 = 2.0 * (e1 * e2 + e0 * e3)
        R22 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
        R23 = 2.0 * (e2 * e3 - e0 * e1)
        R31 = 2.0 * (e1 * e3 - e0 * e2)
        R32 = 2.0 * (e2 * e3 + e0 * e1)
        R33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
        ur = u - (R11 * self.cur_n + R21 * self.cur_e + R31 * self.cur_d)
        vr = v - (R12 * self.cur_n + R22 * self.cur_e + R32 * self.cur_d)
        wr = w - (R13 * self.cur_n + R23 * self.cur_e + R33 * self.cur_d)
        vr2 = ur * ur + vr * vr + wr * wr
        speed = sqrt(vr2)
        self.speed_through_water_mps = speed
        self.surge_through_water_mps = ur
        if vr2 > 1e-12:
            self.alpha_rad = atan2(wr, abs(ur))
            sb_arg = vr / speed
            self.beta_rad = asin(1.0 if sb_arg > 1.0 else (-1.0 if sb_arg < -1.0 else sb_arg))
        else:
            self.alpha_rad = 0.0
            self.beta_rad = 0.0
        f = 1.0
        if self.free_surface:
            h = self.half_length_m * abs(R31) + self.half_diameter_m * sqrt(max(0.0, 1.0 - R31 * R31))
            f = min(1.0, max(0.0, (x[IZ] + h) / (2.0 * h)))
        self.submerged_fraction = f

    # ------------------------------------------------------------------ energy (tests, docs)
    def kinetic_energy(self, x: list[float]) -> float:
        """T = 1/2 nu^T M nu [J] with the current mass matrix (ground-relative velocities)."""
        u, v, w, p, q, r = x[IU], x[IV], x[IW], x[IP], x[IQ], x[IR]
        c1, c2, c3 = self.c1, self.c2, self.c3
        P1 = self.a1 * u + (q * c3 - r * c2)
        P2 = self.a2 * v + (r * c1 - p * c3)
        P3 = self.a3 * w + (p * c2 - q * c1)
        H1 = (c2 * w - c3 * v) + self.j11 * p + self.j12 * q + self.j13 * r
        H2 = (c3 * u - c1 * w) + self.j12 * p + self.j22 * q + self.j23 * r
        H3 = (c1 * v - c2 * u) + self.j13 * p + self.j23 * q + self.j33 * r
        return 0.5 * (P1 * u + P2 * v + P3 * w + H1 * p + H2 * q + H3 * r)

    def potential_energy(self, x: list[float]) -> float:
        """U = -(m - m_d) g z - g (R c)_z [J] (fully submerged hull; z down)."""
        e0, e1, e2, e3 = x[IQ0], x[IQ1], x[IQ2], x[IQ3]
        R31 = 2.0 * (e1 * e3 - e0 * e2)
        R32 = 2.0 * (e2 * e3 + e0 * e1)
        R33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
        zc = R31 * self.c1 + R32 * self.c2 + R33 * self.c3
        return -(self.m - self.m_d) * G_MPS2 * x[IZ] - G_MPS2 * zc


def quaternion_from_euler(
    roll_rad: float, pitch_rad: float, heading_rad: float
) -> tuple[float, float, float, float]:
    """Unit quaternion body->inertial (w, x, y, z) for ZYX Euler angles (heading, pitch, roll)."""
    cr, sr = cos(0.5 * roll_rad), sin(0.5 * roll_rad)
    cp, sp = cos(0.5 * pitch_rad), sin(0.5 * pitch_rad)
    cy, sy = cos(0.5 * heading_rad), sin(0.5 * heading_rad)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def euler_from_quaternion(q0: float, q1: float, q2: float, q3: float) -> tuple[float, float, float]:
    """(roll, pitch, heading) [rad] from a body->inertial quaternion; heading in (-pi, pi]."""
    roll = atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    s = 2.0 * (q0 * q2 - q3 * q1)
    pitch = asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    heading = atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
    return roll, pitch, heading

"""The rigid body's derivative and RK4 step as plain float arithmetic: one source, compiled or interpreted.

:func:`rates` is the derivative of :class:`~sim.dynamics.RigidBody` (docs/model.md) and :func:`rk4` one
classical Runge-Kutta step of it with the quaternion renormalised. Under the native build this module is
compiled to C with the rest of the per-step path (the state passes between the plant and the step as a C
struct of 13 doubles, nothing boxed); otherwise it is interpreted (:mod:`sim.rigid_body_kernel` says which).
The arithmetic is the same and so are the bits: no fast-math anywhere, ``sqrt`` is the correctly rounded
instruction, ``sin``/``cos``/``atan2``/``asin`` are the C library's as in CPython
(tests/test_plant_kernel.py).
"""

from __future__ import annotations

from math import asin, atan2, cos, sin, sqrt
from typing import Final

G_MPS2: Final = 9.81  # gravitational acceleration [m/s^2] (the paper's sanity numbers use 9.81)

#: The 13 state floats (state order, docs/model.md), as a fixed-size tuple: compiled, a C struct.
State = tuple[float, float, float, float, float, float, float, float, float, float, float, float, float]


def rates(
    x: State,
    inputs: tuple[float, ...],
    solve: tuple[float, ...],
    coef: tuple[float, ...],
    free_surface: bool,
    hydrodynamics: bool,
) -> State:
    """dx/dt of state ``x`` (13 floats, state order) for the step's ``inputs`` and ``solve`` tuples.

    ``coef``: K_D0, K_D, K_L0, K_L, K_beta, K_MR, K_p, K_M0, K_M, K_q, K_MY, K_r, the linear and angular
    damping (3 + 3), the surface heave damping, the hull's half length and half diameter, M_f (3): see
    :meth:`sim.dynamics.RigidBody.kernel_coefficients`.
    """
    (
        K_D0,
        K_D,
        K_L0,
        K_L,
        K_beta,
        K_MR,
        K_p,
        K_M0,
        K_M,
        K_q,
        K_MY,
        K_r,
        dl0,
        dl1,
        dl2,
        da0,
        da1,
        da2,
        c_heave,
        half_length_m,
        half_diameter_m,
        Mf1,
        Mf2,
        Mf3,
    ) = coef
    _bx, _by, bz, e0, e1, e2, e3, u, v, w, p, q, r = x
    (c1, c2, c3, m, m_d, cur_n, cur_e, cur_d, a1, a2, a3) = inputs
    (j11, j22, j33, j12, j13, j23, s11, s22, s33, s12, s13, s23) = solve
    # Rotation body -> inertial from the quaternion.
    R11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    R12 = 2.0 * (e1 * e2 - e0 * e3)
    R13 = 2.0 * (e1 * e3 + e0 * e2)
    R21 = 2.0 * (e1 * e2 + e0 * e3)
    R22 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    R23 = 2.0 * (e2 * e3 - e0 * e1)
    R31 = 2.0 * (e1 * e3 - e0 * e2)
    R32 = 2.0 * (e2 * e3 + e0 * e1)
    R33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    g = G_MPS2

    # Free surface: the hull's vertical half-extent about the CB; buoyancy scales with the submerged part.
    f = 1.0
    if free_surface:
        h = half_length_m * abs(R31) + half_diameter_m * sqrt(max(0.0, 1.0 - R31 * R31))
        f = (bz + h) / (2.0 * h)
        if f > 1.0:
            f = 1.0
        elif f < 0.0:
            f = 0.0
    wm = (m - f * m_d) * g  # net weight [N], + down
    Fx = wm * R31
    Fy = wm * R32
    Fz = wm * R33
    Tx = g * (c2 * R33 - c3 * R32)
    Ty = g * (c3 * R31 - c1 * R33)
    Tz = g * (c1 * R32 - c2 * R31)

    # Velocity relative to the water (current rotated into the body frame).
    ur = u - (R11 * cur_n + R21 * cur_e + R31 * cur_d)
    vr = v - (R12 * cur_n + R22 * cur_e + R32 * cur_d)
    wr = w - (R13 * cur_n + R23 * cur_e + R33 * cur_d)
    vr2 = ur * ur + vr * vr + wr * wr
    if hydrodynamics:
        if vr2 > 1e-12:
            # Tail-first flow: forces are the mirror image (x -> -x) of bow-first flow, so alpha stays in
            # [-90, 90] deg; the moments are NOT mirrored, which makes tail-first flight statically
            # unstable (the fins are upstream) so that the hull swings round, as a finned body does.
            s = 1.0 if ur >= 0.0 else -1.0
            Vr = sqrt(vr2)
            alpha = atan2(wr, ur * s)
            sb_arg = vr / Vr
            beta = asin(1.0 if sb_arg > 1.0 else (-1.0 if sb_arg < -1.0 else sb_arg))
            D = (K_D0 + K_D * alpha * alpha) * vr2
            SF = K_beta * beta * vr2
            L = (K_L0 + K_L * alpha) * vr2
            T1 = (K_MR * beta + K_p * p) * vr2
            T2 = (K_M0 + K_M * alpha + K_q * q) * vr2
            T3 = (K_MY * beta + K_r * r) * vr2
            ca = cos(alpha)
            sa = sin(alpha)
            cb = cos(beta)
            sbt = sin(beta)
            # Flow frame -> body: drag along -e_v, side force along e_s, lift along e_l (normal to flow).
            Fx += s * (-D * ca * cb - SF * ca * sbt + L * sa)
            Fy += -D * sbt + SF * cb
            Fz += -D * sa * cb - SF * sa * sbt - L * ca
            Tx += T1 * ca * cb - T2 * ca * sbt - T3 * sa
            Ty += T1 * sbt + T2 * cb
            Tz += T1 * sa * cb - T2 * sa * sbt + T3 * ca
        Fx -= dl0 * ur
        Fy -= dl1 * vr
        Fz -= dl2 * wr
        Tx -= da0 * p
        Ty -= da1 * q
        Tz -= da2 * r
        if 0.0 < f < 1.0:  # waterline on the hull: radiation/wave damping of heave
            fh = -c_heave * (R31 * ur + R32 * vr + R33 * wr)
            Fx += fh * R31
            Fy += fh * R32
            Fz += fh * R33

    # Momenta. The added (fluid) part moves with the water: P = m V + M_f V_r + Omega x c, with
    # V_r = V - cb (cb: the current in body axes); Pi = c x V + J Omega (a uniform current does not change
    # the fluid's angular momentum). Without a current this is P = a V + Omega x c (a = m + M_f).
    cb1 = u - ur
    cb2 = v - vr
    cb3 = w - wr
    PA1 = Mf1 * ur
    PA2 = Mf2 * vr
    PA3 = Mf3 * wr
    P1 = a1 * u - Mf1 * cb1 + (q * c3 - r * c2)
    P2 = a2 * v - Mf2 * cb2 + (r * c1 - p * c3)
    P3 = a3 * w - Mf3 * cb3 + (p * c2 - q * c1)
    H1 = (c2 * w - c3 * v) + j11 * p + j12 * q + j13 * r
    H2 = (c3 * u - c1 * w) + j12 * p + j22 * q + j23 * r
    H3 = (c1 * v - c2 * u) + j13 * p + j23 * q + j33 * r
    # Right-hand sides: P x Omega + F - M_f (Omega x cb), and Pi x Omega + P x V - P_A x cb + T.
    # The M_f (Omega x cb) term is d/dt of the current seen from the turning body (d(R^T v_c)/dt =
    # -Omega x cb); P_A x cb turns P x V into P_rb x V + P_A x V_r: the Munk moment acts on the flow
    # through the water, so a hull drifting with the current feels none (it did, before: a heading lock).
    f1 = P2 * r - P3 * q + Fx - Mf1 * (q * cb3 - r * cb2)
    f2 = P3 * p - P1 * r + Fy - Mf2 * (r * cb1 - p * cb3)
    f3 = P1 * q - P2 * p + Fz - Mf3 * (p * cb2 - q * cb1)
    t1 = H2 * r - H3 * q + P2 * w - P3 * v - (PA2 * cb3 - PA3 * cb2) + Tx
    t2 = H3 * p - H1 * r + P3 * u - P1 * w - (PA3 * cb1 - PA1 * cb3) + Ty
    t3 = H1 * q - H2 * p + P1 * v - P2 * u - (PA1 * cb2 - PA2 * cb1) + Tz
    # Solve the mass matrix by its Schur complement.
    y1 = f1 / a1
    y2 = f2 / a2
    y3 = f3 / a3
    t1 -= c2 * y3 - c3 * y2
    t2 -= c3 * y1 - c1 * y3
    t3 -= c1 * y2 - c2 * y1
    pd = s11 * t1 + s12 * t2 + s13 * t3
    qd = s12 * t1 + s22 * t2 + s23 * t3
    rd = s13 * t1 + s23 * t2 + s33 * t3
    # Kinematics: b_dot = R V, q_dot = q (x) (0, Omega) / 2.
    return (
        R11 * u + R12 * v + R13 * w,
        R21 * u + R22 * v + R23 * w,
        R31 * u + R32 * v + R33 * w,
        0.5 * (-e1 * p - e2 * q - e3 * r),
        0.5 * (e0 * p + e2 * r - e3 * q),
        0.5 * (e0 * q - e1 * r + e3 * p),
        0.5 * (e0 * r + e1 * q - e2 * p),
        (f1 + c2 * rd - c3 * qd) / a1,
        (f2 + c3 * pd - c1 * rd) / a2,
        (f3 + c1 * qd - c2 * pd) / a3,
        pd,
        qd,
        rd,
    )


def rk4(
    x: State,
    dt_s: float,
    inputs: tuple[float, ...],
    solve: tuple[float, ...],
    coef: tuple[float, ...],
    free_surface: bool,
    hydrodynamics: bool,
) -> State:
    """State ``x`` advanced by ``dt_s`` with classical RK4, quaternion renormalised (13 floats back)."""
    h2 = 0.5 * dt_s
    (x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12) = x
    (a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12) = rates(
        x, inputs, solve, coef, free_surface, hydrodynamics
    )
    (b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12) = rates(
        (
            x0 + h2 * a0,
            x1 + h2 * a1,
            x2 + h2 * a2,
            x3 + h2 * a3,
            x4 + h2 * a4,
            x5 + h2 * a5,
            x6 + h2 * a6,
            x7 + h2 * a7,
            x8 + h2 * a8,
            x9 + h2 * a9,
            x10 + h2 * a10,
            x11 + h2 * a11,
            x12 + h2 * a12,
        ),
        inputs,
        solve,
        coef,
        free_surface,
        hydrodynamics,
    )
    (c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12) = rates(
        (
            x0 + h2 * b0,
            x1 + h2 * b1,
            x2 + h2 * b2,
            x3 + h2 * b3,
            x4 + h2 * b4,
            x5 + h2 * b5,
            x6 + h2 * b6,
            x7 + h2 * b7,
            x8 + h2 * b8,
            x9 + h2 * b9,
            x10 + h2 * b10,
            x11 + h2 * b11,
            x12 + h2 * b12,
        ),
        inputs,
        solve,
        coef,
        free_surface,
        hydrodynamics,
    )
    (d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12) = rates(
        (
            x0 + dt_s * c0,
            x1 + dt_s * c1,
            x2 + dt_s * c2,
            x3 + dt_s * c3,
            x4 + dt_s * c4,
            x5 + dt_s * c5,
            x6 + dt_s * c6,
            x7 + dt_s * c7,
            x8 + dt_s * c8,
            x9 + dt_s * c9,
            x10 + dt_s * c10,
            x11 + dt_s * c11,
            x12 + dt_s * c12,
        ),
        inputs,
        solve,
        coef,
        free_surface,
        hydrodynamics,
    )
    h6 = dt_s / 6.0
    q0 = x3 + h6 * (a3 + 2.0 * (b3 + c3) + d3)
    q1 = x4 + h6 * (a4 + 2.0 * (b4 + c4) + d4)
    q2 = x5 + h6 * (a5 + 2.0 * (b5 + c5) + d5)
    q3 = x6 + h6 * (a6 + 2.0 * (b6 + c6) + d6)
    n = 1.0 / sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return (
        x0 + h6 * (a0 + 2.0 * (b0 + c0) + d0),
        x1 + h6 * (a1 + 2.0 * (b1 + c1) + d1),
        x2 + h6 * (a2 + 2.0 * (b2 + c2) + d2),
        q0 * n,
        q1 * n,
        q2 * n,
        q3 * n,
        x7 + h6 * (a7 + 2.0 * (b7 + c7) + d7),
        x8 + h6 * (a8 + 2.0 * (b8 + c8) + d8),
        x9 + h6 * (a9 + 2.0 * (b9 + c9) + d9),
        x10 + h6 * (a10 + 2.0 * (b10 + c10) + d10),
        x11 + h6 * (a11 + 2.0 * (b11 + c11) + d11),
        x12 + h6 * (a12 + 2.0 * (b12 + c12) + d12),
    )

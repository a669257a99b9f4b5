"""The controllers' design model (the simplified 12-state model's generated RHS) with a controller in loop.

For tests and the figures in docs/control.md; not flight code. The plant is integrated with RK4 at
``dt_sim_s``;
the controller runs every ``dt_ctrl_s`` with its output held in between (zero-order hold) and the actuator
positions are clamped to their range, as the real actuators are.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from firmware_py.control.model import ActuatorLimits, ControlModel
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from tools.codegen._simplified_rhs_gen import simplified_rhs

# State indices (STATE_NAMES order).
PHI, THETA, PSI, U, V, W, P, Q, R, RMX, GAM, MB = range(12)


def trim(model: ControlModel, theta_rad: float, u_mps: float) -> list[float]:
    """A steady, wings-level glide at pitch ``theta_rad`` and speed ``u_mps`` (gamma = 0): the full state.

    Closed form: the surge equation gives m_b, the heave equation w, and the pitch moment (linear in r_mrx)
    the mass position; the result is checked against the generated model (all rates ~ 0).
    """
    if abs(math.sin(theta_rad)) < 1e-3 or u_mps <= 0.0:
        raise ValueError("a steady glide needs a non-zero pitch and a positive speed")
    k = model.gen_params()
    out = [0.0] * 12
    m_b = -model.K_D0 * u_mps**2 / (model.g * math.sin(theta_rad))
    w = (m_b * model.g * math.cos(theta_rad) - model.K_L0 * u_mps**2) / ((model.K_L + model.K_D0) * u_mps)
    x = [0.0, theta_rad, 0.0, u_mps, 0.0, w, 0.0, 0.0, 0.0, 0.0, 0.0, m_b]
    simplified_rhs(x, (0.0, 0.0, 0.0), k, out)
    q0 = out[Q]
    x[RMX] = 1.0
    simplified_rhs(x, (0.0, 0.0, 0.0), k, out)
    x[RMX] = -q0 / (out[Q] - q0)
    simplified_rhs(x, (0.0, 0.0, 0.0), k, out)
    assert max(abs(v) for v in out) < 1e-9, out
    return x


@dataclass
class ClosedLoopHistory:
    """Sampled closed-loop history (one row per controller step)."""

    t_s: list[float] = field(default_factory=list)
    x: list[list[float]] = field(default_factory=list)
    u: list[tuple[float, float, float]] = field(default_factory=list)
    lyapunov: list[float] = field(default_factory=list)

    def column(self, i: int) -> np.ndarray:
        """State column ``i`` as an array."""
        return np.array([row[i] for row in self.x])


class SimplifiedSim:
    """Plant = the simplified model; state ``x`` in STATE_NAMES order (a list of 12 floats)."""

    def __init__(
        self, model: ControlModel, limits: ActuatorLimits, x0: list[float], dt_sim_s: float = 0.05
    ) -> None:
        self.model = model
        self.limits = limits
        self.k = model.gen_params()
        self.x = list(x0)
        self.t_s = 0.0
        self.dt_sim_s = dt_sim_s
        self.nav = NavState()
        self._k1 = [0.0] * 12
        self._k2 = [0.0] * 12
        self._k3 = [0.0] * 12
        self._k4 = [0.0] * 12
        self._tmp = [0.0] * 12

    def fill_nav(self) -> NavState:
        """The perfect-knowledge navigation state from the plant state."""
        x, n = self.x, self.nav
        n.t_s = self.t_s
        n.phi, n.theta, n.psi = x[PHI], x[THETA], x[PSI]
        n.u, n.v, n.w = x[U], x[V], x[W]
        n.p, n.q, n.r = x[P], x[Q], x[R]
        n.r_mrx_m, n.gamma_rad, n.m_b_kg = x[RMX], x[GAM], x[MB]
        n.depth_rate_mps = -math.sin(x[THETA]) * x[U] + math.cos(x[THETA]) * x[W]
        return n

    def advance(self, uc: tuple[float, float, float], duration_s: float) -> None:
        """Integrate for ``duration_s`` with the inputs held (RK4), clamping actuator positions to range."""
        n = max(1, round(duration_s / self.dt_sim_s))
        h = duration_s / n
        x, t = self.x, self._tmp
        k1, k2, k3, k4 = self._k1, self._k2, self._k3, self._k4
        lim = self.limits
        for _ in range(n):
            simplified_rhs(x, uc, self.k, k1)
            for i in range(12):
                t[i] = x[i] + 0.5 * h * k1[i]
            simplified_rhs(t, uc, self.k, k2)
            for i in range(12):
                t[i] = x[i] + 0.5 * h * k2[i]
            simplified_rhs(t, uc, self.k, k3)
            for i in range(12):
                t[i] = x[i] + h * k3[i]
            simplified_rhs(t, uc, self.k, k4)
            for i in range(12):
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            x[RMX] = min(max(x[RMX], lim.r_mrx_min_m), lim.r_mrx_max_m)
            x[GAM] = min(max(x[GAM], lim.gamma_min_rad), lim.gamma_max_rad)
            x[MB] = min(max(x[MB], lim.m_b_min_kg), lim.m_b_max_kg)
            self.t_s += h


def run_closed_loop(
    sim: SimplifiedSim,
    controller: object,
    setpoint: Callable[[float, Setpoint], None],
    duration_s: float,
    dt_ctrl_s: float = 0.1,
    lyapunov: Callable[[], float] | None = None,
) -> ClosedLoopHistory:
    """Run ``controller`` (reset at the start: bumpless) against the simplified plant; return the trace."""
    sp = Setpoint()
    rates = ActuatorRates()
    trace = ClosedLoopHistory()
    controller.reset(sim.fill_nav())  # type: ignore[attr-defined]
    steps = round(duration_s / dt_ctrl_s)
    for _ in range(steps):
        nav = sim.fill_nav()
        setpoint(sim.t_s, sp)
        controller.step(nav, sp, dt_ctrl_s, rates)  # type: ignore[attr-defined]
        trace.t_s.append(sim.t_s)
        trace.x.append(list(sim.x))
        trace.u.append((rates.r_mrx_dot, rates.gamma_dot, rates.m_b_dot))
        if lyapunov is not None:
            trace.lyapunov.append(lyapunov())
        sim.advance((rates.r_mrx_dot, rates.gamma_dot, rates.m_b_dot), dt_ctrl_s)
    return trace


def settling_time_s(t_s: list[float], y: np.ndarray, target: float, band: float) -> float:
    """First time after which ``y`` stays within ``target +- band`` (inf if it never settles)."""
    outside = np.nonzero(np.abs(y - target) > band)[0]
    if outside.size == 0:
        return t_s[0]
    last = int(outside[-1])
    return t_s[last + 1] if last + 1 < len(t_s) else math.inf

"""The glide backstepping law on its own design model, with unknown offsets: V decreases, estimates converge.

The design model (docs/control.md, "The glide law") with the three unknowns the law estimates:
    theta' = q,                J2 q' = -g (c_z sin theta + c_x cos theta) + K_q u^2 q + K_M0 u^2 + d
    r_mrx' = u1,               c_x = m_rb x_rb + m_mr (x_mr0 + r_mrx) + m_b x_b
    psi' = w,                  tau w' = -w + k_t(theta) gamma + d_psi,   gamma' = u2
    M1 u' = -K_D0 u^2 - g sin(theta) (m_b - b),                          m_b' = u3
(wings level, no heave: alpha = 0). The Lyapunov function with the estimates,
    V + (b_hat - b)^2 / (2 ad_buoy) + kappa e^2 / 2 + (d_hat - d)^2 / (2 ad_moment)
      + rho_turn (bias_hat - d_psi)^2 / (2 ad_turn),
must not increase along closed-loop trajectories (the command filters are made fast so that they are
nearly transparent: their lag and the discrete time may raise V by a hair in one 0.02 s step, never over
20 s), and the estimates must converge to the true offsets.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from firmware_py.control import (
    ActuatorLimits,
    ActuatorRates,
    ControlModel,
    GlideBacksteppingController,
    GlideBacksteppingGains,
    NavState,
    Setpoint,
)

MODEL = ControlModel()
WIDE = ActuatorLimits(r_mrx_rate_max_mps=1.0, gamma_rate_max_rad_s=10.0, m_b_rate_max_kgps=1.0)
#: Fast command filters and no reference filter: the law's own error dynamics are what is tested. The
#: adaptation is ten times faster than in flight to keep the test short (V decreases for any gain > 0).
GAINS = replace(
    GlideBacksteppingGains(),
    filter_omega_rad_s=5.0,
    filter_omega_mb_rad_s=5.0,
    ref_omega_rad_s=0.0,
    ref_omega_u_rad_s=0.0,
    ad_buoy=5.0,
    ad_moment=200.0,
    ad_turn=2.0e-3,
)
DT_S = 0.02


class DesignModel:
    """The law's design model (module docstring), explicit Euler at DT_S / 10."""

    def __init__(self, theta: float, psi: float, u: float, b: float, d: float, d_psi: float) -> None:
        self.theta, self.q, self.psi, self.w, self.u = theta, 0.0, psi, 0.0, u
        self.b, self.d, self.d_psi = b, d, d_psi
        m = MODEL
        self.m_b = b + m.K_D0 * u * u / (m.g * abs(math.sin(theta)))
        self.r_mrx = 0.0
        self.gamma = 0.0

    def fill(self, nav: NavState) -> None:
        nav.phi, nav.theta, nav.psi = 0.0, self.theta, self.psi
        nav.p, nav.q, nav.r = 0.0, self.q, self.w * math.cos(self.theta)
        nav.u, nav.v, nav.w = self.u, 0.0, 0.0
        nav.r_mrx_m, nav.gamma_rad, nav.m_b_kg = self.r_mrx, self.gamma, self.m_b

    def step(self, ctl: GlideBacksteppingController, rates: ActuatorRates) -> None:
        m = MODEL
        g = ctl.gains
        h = DT_S / 10.0
        for _ in range(10):
            c_z = m.m_rb * m.z_rb + m.m_mr * m.R_mr * math.cos(self.gamma) + self.m_b * m.z_b
            c_x = m.m_rb * m.x_rb + m.m_mr * (m.x_mr0 + self.r_mrx) + self.m_b * m.x_b
            u2 = self.u * self.u
            moment = -m.g * (c_z * math.sin(self.theta) + c_x * math.cos(self.theta))
            moment += m.K_q * u2 * self.q + m.K_M0 * u2 + self.d
            q_dot = moment / m.J2
            w_dot = (-self.w + ctl.turn_gain(self.theta) * self.gamma + self.d_psi) / g.turn_tau_s
            u_dot = (-m.K_D0 * u2 - m.g * math.sin(self.theta) * (self.m_b - self.b)) / m.M1
            self.theta += self.q * h
            self.q += q_dot * h
            self.psi += self.w * h
            self.w += w_dot * h
            self.u += u_dot * h
            self.r_mrx += rates.r_mrx_dot * h
            self.gamma += rates.gamma_dot * h
            self.m_b += rates.m_b_dot * h


def _v_total(ctl: GlideBacksteppingController, plant: DesignModel) -> float:
    g = ctl.gains
    e = plant.u - ctl.u_hat
    return (
        ctl.lyapunov()
        + (ctl.b_hat - plant.b) ** 2 / (2.0 * g.ad_buoy)
        + g.obs_weight * e * e / 2.0
        + (ctl.d_hat - plant.d) ** 2 / (2.0 * g.ad_moment)
        + g.rho_turn * (ctl.turn_bias_hat - plant.d_psi) ** 2 / (2.0 * g.ad_turn)
        + g.rho_turn * g.obs_weight * (plant.w - ctl.w_hat) ** 2 / 2.0
    )


@pytest.mark.parametrize(
    ("theta_d_deg", "b", "d", "d_psi"),
    [(-45.0, 0.3, 0.5, 0.002), (45.0, -0.4, -0.8, -0.001), (-30.0, -0.2, 0.3, 0.0015)],
)
def test_v_with_the_estimates_decreases_and_the_estimates_converge(
    theta_d_deg: float, b: float, d: float, d_psi: float
) -> None:
    theta_d = math.radians(theta_d_deg)
    plant = DesignModel(theta_d - math.copysign(0.05, theta_d), 0.1, 0.36, b, d, d_psi)
    ctl = GlideBacksteppingController(MODEL, GAINS, WIDE)
    nav, sp, rates = NavState(), Setpoint(), ActuatorRates()
    sp.theta_d, sp.psi_d, sp.u_d = theta_d, 0.0, 0.4
    plant.fill(nav)
    ctl.reset(nav, rates)
    v_prev = math.inf
    v_first = 0.0
    worst = 0.0  # largest one-step rise of V, relative to V
    block = round(20.0 / DT_S)
    v_block = math.inf
    block_rises = 0
    for k in range(round(1500.0 / DT_S)):
        plant.fill(nav)
        ctl.step(nav, sp, DT_S, rates)
        v = _v_total(ctl, plant)
        if k == 10:
            v_first = v
        if k > 10 and v > v_prev:
            worst = max(worst, (v - v_prev) / v_prev)
        if k % block == 10:
            block_rises += v >= v_block
            v_block = v
        v_prev = v
        plant.step(ctl, rates)
    assert not ctl.governor_active and not ctl.ballast_drive
    # discrete time and the command filters' lag: V may rise by a hair in one step, never over 20 s
    assert worst < 2e-4
    assert block_rises == 0
    assert v_prev < 1e-3 * v_first
    assert abs(ctl.b_hat - b) < 0.01 * abs(b)
    assert abs(ctl.d_hat - d) < 0.05 * abs(d)
    assert abs(ctl.turn_bias_hat - d_psi) < 0.05 * abs(d_psi)
    assert abs(plant.theta - theta_d) < 1e-3 and abs(plant.psi) < 1e-3 and abs(plant.u - 0.4) < 1e-3

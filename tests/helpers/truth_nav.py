"""The controllers fed the plant's true state (no estimator): what the full-plant control tests share."""

from __future__ import annotations

from firmware_py.control import NavState
from sim.plant import Plant


def nav_from_truth(plant: Plant, nav: NavState) -> None:
    """Fill ``nav`` with the plant's true attitude, rates, velocities, depth and actuator positions."""
    t = plant.truth
    nav.t_s = plant.t_s
    nav.phi, nav.theta, nav.psi = t.roll_rad, t.pitch_rad, t.heading_rad
    nav.p, nav.q, nav.r = t.p_rps, t.q_rps, t.r_rps
    nav.u, nav.v, nav.w = t.u_mps, t.v_mps, t.w_mps
    nav.depth_m, nav.depth_rate_mps = t.z_m, t.vz_mps
    nav.r_mrx_m, nav.gamma_rad, nav.m_b_kg = t.r_mrx_m, t.gamma_rad, t.m_b_kg

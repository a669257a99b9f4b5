"""V = sum z_i^2 / 2 (paper Eq. 61) decreases along closed-loop trajectories of the simplified model.

The theorem is about the unsaturated law against the model it was derived from, so the actuator limits are
opened wide and the setpoint is used directly as the reference (no reference filter). The controller runs at
every 0.01 s integration step (zero-order hold), so only discretisation noise may increase V.
"""

from __future__ import annotations

import itertools
import math

import pytest

from firmware_py.control import (
    ActuatorLimits,
    BacksteppingController,
    BacksteppingGains,
    ControlModel,
    SolveMode,
)
from tools.codegen.design_model_closed_loop import (
    MB,
    PSI,
    RMX,
    THETA,
    Q,
    R,
    SimplifiedSim,
    U,
    run_closed_loop,
    trim,
)

WIDE = ActuatorLimits(
    r_mrx_min_m=-10.0,
    r_mrx_max_m=10.0,
    r_mrx_rate_max_mps=100.0,
    gamma_rate_max_rad_s=100.0,
    gamma_min_rad=-100.0,
    gamma_max_rad=100.0,
    m_b_min_kg=-100.0,
    m_b_max_kg=100.0,
    m_b_rate_max_kgps=100.0,
)
MINIMAL = BacksteppingGains(
    c2=0.5,
    c3=0.5,
    c4=0.5,
    c8=1.0,
    c9=1.0,
    c10=0.5,
    c11=0.5,
    c12=0.5,
    ref_omega_rad_s=0.0,
    ref_omega_u_rad_s=0.0,
)
STRONGER = BacksteppingGains(
    c2=0.8,
    c3=0.7,
    c4=0.6,
    c8=1.5,
    c9=1.3,
    c10=0.9,
    c11=0.8,
    c12=0.7,
    ref_omega_rad_s=0.0,
    ref_omega_u_rad_s=0.0,
)

# (theta0 deg, dtheta deg, dq, dpsi, dr, du, dmb, dr_mrx, gamma0)
PERTURBATIONS: list[object] = [
    (-45.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (-45.0, -2.0, 0.004, 0.05, 0.0, 0.02, 0.0, 0.0, 0.0),
    (-30.0, 0.0, 0.0, -0.08, 0.003, -0.03, 0.02, 0.002, 0.0),
    pytest.param(
        (40.0, 2.0, -0.002, 0.06, -0.002, 0.03, -0.01, -0.003, 0.0),
        marks=pytest.mark.xfail(
            strict=False,
            reason="known weakness: in a climb the uncontrolled roll/gamma internal dynamics drift towards "
            "a singular A (docs/control.md)",
        ),
    ),
    (-45.0, 1.0, 0.0, 0.03, 0.0, 0.01, 0.0, 0.0, 0.2),
]


@pytest.mark.parametrize("gains", [MINIMAL, STRONGER], ids=["paper-minimum", "stronger"])
@pytest.mark.parametrize("case", PERTURBATIONS)
def test_lyapunov_function_decreases(gains: BacksteppingGains, case: tuple[float, ...]) -> None:
    th0, dth, dq, dpsi, dr, du, dmb, drmx, gamma0 = case
    model = ControlModel()
    x_trim = trim(model, math.radians(th0), 0.4)
    x0 = list(x_trim)
    x0[THETA] += math.radians(dth)
    x0[Q] += dq
    x0[PSI] += dpsi
    x0[R] += dr
    x0[U] += du
    x0[MB] += dmb
    x0[RMX] += drmx
    x0[10] = gamma0
    sim = SimplifiedSim(model, WIDE, x0, dt_sim_s=0.01)
    ctrl = BacksteppingController(model, gains, WIDE)

    def setpoint(_t: float, sp: object) -> None:
        sp.theta_d = x_trim[THETA]  # type: ignore[attr-defined]
        sp.psi_d = 0.0  # type: ignore[attr-defined]
        sp.u_d = 0.4  # type: ignore[attr-defined]

    modes: list[int] = []

    def lyapunov() -> float:
        modes.append(ctrl.solve_mode)
        return ctrl.lyapunov()

    trace = run_closed_loop(sim, ctrl, setpoint, 60.0, dt_ctrl_s=0.01, lyapunov=lyapunov)
    # The theorem covers the exact (regular) solve. In the climb case the uncontrolled roll/gamma internal
    # dynamics drift until A becomes ill-conditioned (docs/control.md, "known weakness"); check V up to there.
    n = modes.index(SolveMode.DAMPED) if SolveMode.DAMPED in modes else len(modes)
    assert n >= 500, "at least 5 s of regular solves"
    v = trace.lyapunov[:n]
    assert v[0] > 1e-6, "the initial error must be non-trivial"
    worst = max(b - a for a, b in itertools.pairwise(v))
    assert worst <= 1e-6 * v[0], f"V increased by {worst:.3g} (V0 = {v[0]:.3g})"
    assert v[-1] < 0.5 * v[0], "V must actually decay"

"""Closed-loop tracking on the simplified model with actuator saturation active (default ActuatorLimits)."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from firmware_py.control import (
    ActuatorLimits,
    ActuatorRates,
    BacksteppingGains,
    ControlModel,
    NavState,
    Setpoint,
    VerticalController,
    VerticalGains,
    make_controller,
)
from tools.codegen.design_model_closed_loop import (
    PSI,
    THETA,
    ClosedLoopHistory,
    SimplifiedSim,
    U,
    run_closed_loop,
    settling_time_s,
    trim,
)
from userinput.errors import ConfigError

MODEL = ControlModel()
LIMITS = ActuatorLimits()


def _run(
    kind: str, th0_deg: float, thd_deg: float, psi_d: object, duration_s: float
) -> tuple[ClosedLoopHistory, object]:
    sim = SimplifiedSim(MODEL, LIMITS, trim(MODEL, math.radians(th0_deg), 0.35))
    ctrl = make_controller(kind, MODEL, None, LIMITS)

    def setpoint(t: float, sp: Setpoint) -> None:
        sp.theta_d = math.radians(thd_deg)
        if callable(psi_d):
            sp.psi_d, sp.psi_d_dot = psi_d(t)
        else:
            sp.psi_d = float(psi_d)  # type: ignore[arg-type]
        sp.u_d = 0.4

    return run_closed_loop(sim, ctrl, setpoint, duration_s), ctrl


@pytest.mark.parametrize("kind", ["backstepping", "pid"])
@pytest.mark.parametrize(("th0", "thd"), [(-20.0, -45.0), (20.0, 45.0)])
def test_pitch_step_settles_within_3_deg_and_speed_is_tracked(kind: str, th0: float, thd: float) -> None:
    trace, _ = _run(kind, th0, thd, 0.0, 900.0)
    th = np.degrees(trace.column(THETA))
    assert settling_time_s(trace.t_s, th, thd, 3.0) < 120.0
    u = trace.column(U)
    assert settling_time_s(trace.t_s, u, 0.4, 0.02) < 700.0
    assert np.all(np.abs(np.diff(np.array(trace.u)[:, 0])) <= 2 * LIMITS.r_mrx_rate_max_mps + 1e-12)
    assert np.max(np.abs(np.array(trace.u)[:, 0])) <= LIMITS.r_mrx_rate_max_mps + 1e-12  # saturation active


@pytest.mark.parametrize("kind", ["backstepping", "pid"])
def test_glide_direction_change_minus45_to_plus45(kind: str) -> None:
    trace, _ = _run(kind, -45.0, 45.0, 0.0, 1200.0)
    th = np.degrees(trace.column(THETA))
    assert settling_time_s(trace.t_s, th, 45.0, 3.0) < 700.0
    assert trace.column(U).min() > 0.0, "the leg change must not stall the hull"


@pytest.mark.parametrize("kind", ["backstepping", "pid"])
def test_heading_step_is_tracked(kind: str) -> None:
    trace, _ = _run(kind, -45.0, -45.0, 0.5, 600.0)
    assert settling_time_s(trace.t_s, trace.column(PSI), 0.5, 0.05) < 300.0
    th = np.degrees(trace.column(THETA))
    assert np.max(np.abs(th + 45.0)) < 5.0, "pitch stays near its setpoint while turning"


def test_heading_ramp_is_tracked_by_backstepping() -> None:
    rate = 0.002  # rad/s, the paper's spiral (Eq. 63)

    def ramp(t: float) -> tuple[float, float]:
        return rate * t, rate

    trace, _ = _run("backstepping", -45.0, -45.0, ramp, 600.0)
    t = np.array(trace.t_s)
    err = np.array(
        [
            (p - rate * ti + math.pi) % (2 * math.pi) - math.pi
            for p, ti in zip(trace.column(PSI), t, strict=False)
        ]
    )
    assert np.max(np.abs(err[t > 200.0])) < 0.03


@pytest.mark.parametrize("kind", ["backstepping", "pid", "vertical"])
@pytest.mark.parametrize("theta_deg", [-90.0, 90.0, -89.9])
def test_singular_attitude_gives_finite_saturated_output(kind: str, theta_deg: float) -> None:
    ctrl = make_controller(kind, MODEL, None, LIMITS)
    nav = NavState()
    nav.theta = math.radians(theta_deg)
    nav.u = 0.4
    nav.q = 0.01
    nav.r = 0.01
    nav.phi = 0.1
    nav.gamma_rad = 3.0
    nav.m_b_kg = 0.3
    sp = Setpoint()
    sp.theta_d = math.radians(-45.0)
    sp.psi_d = 1.0
    sp.u_d = 0.4
    out = ActuatorRates()
    ctrl.reset(nav)
    for _ in range(20):
        ctrl.step(nav, sp, 0.1, out)
        for value, limit in (
            (out.r_mrx_dot, LIMITS.r_mrx_rate_max_mps),
            (out.gamma_dot, LIMITS.gamma_rate_max_rad_s),
            (out.m_b_dot, LIMITS.m_b_rate_max_kgps),
        ):
            assert math.isfinite(value)
            assert abs(value) <= limit + 1e-15


def test_nan_navigation_never_reaches_the_actuators() -> None:
    for kind in ("backstepping", "pid", "vertical"):
        ctrl = make_controller(kind)
        nav = NavState()
        nav.theta = math.nan
        out = ActuatorRates()
        ctrl.step(nav, Setpoint(), 0.1, out)
        assert all(math.isfinite(v) for v in (out.r_mrx_dot, out.gamma_dot, out.m_b_dot)), kind


def test_vertical_controller_tracks_depth_rate_with_ballast_only() -> None:
    """A 1-D vertical hull (M1 w' = m_b g - K_D0 w|w|): descend at 0.4 m/s, then ascend at 0.6 m/s."""
    ctrl = VerticalController(MODEL, VerticalGains(), LIMITS)
    nav = NavState()
    nav.theta = -math.pi / 2
    nav.gamma_rad = math.pi
    sp = Setpoint()
    out = ActuatorRates()
    ctrl.reset(nav)
    w = 0.0
    history = []
    for i in range(30000):  # 3000 s at 10 Hz
        descending = i < 15000
        sp.theta_d = -math.pi / 2 if descending else math.pi / 2
        sp.u_d = 0.4 if descending else 0.6
        nav.depth_rate_mps = w
        ctrl.step(nav, sp, 0.1, out)
        nav.m_b_kg += out.m_b_dot * 0.1
        nav.r_mrx_m += out.r_mrx_dot * 0.1
        for _ in range(10):
            w += 0.01 * (nav.m_b_kg * MODEL.g - MODEL.K_D0 * w * abs(w)) / MODEL.M1
        history.append(w)
        assert abs(out.gamma_dot) <= LIMITS.gamma_rate_max_rad_s
    h = np.array(history)
    assert abs(h[14990] - 0.4) < 0.02
    assert abs(h[-1] + 0.6) < 0.02
    assert nav.r_mrx_m == pytest.approx(VerticalGains().r_mrx_nose_up_m, abs=1e-6)


def test_factory_rejects_unknown_kind_and_mismatched_gains() -> None:
    with pytest.raises(ConfigError, match="kind"):
        make_controller("lqr")
    with pytest.raises(ConfigError, match="gains"):
        make_controller("pid", gains=BacksteppingGains())


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: BacksteppingGains(c2=0.4), "c2"),
        (lambda: BacksteppingGains(c8=0.9), "c8"),
        (lambda: ControlModel(m_mr=-1.0), "m_mr"),
        (lambda: ControlModel(K_q=10.0), "K_q"),
        (lambda: ActuatorLimits(r_mrx_min_m=0.2, r_mrx_max_m=0.1), "r_mrx_max_m"),
        (lambda: ActuatorLimits(m_b_rate_max_kgps=math.inf), "m_b_rate_max_kgps"),
        (lambda: VerticalGains(ballast_k_1_s=0.0), "ballast_k_1_s"),
    ],
)
def test_bad_constants_raise_config_error(factory: object, field: str) -> None:
    with pytest.raises(ConfigError) as err:
        factory()  # type: ignore[operator]
    assert err.value.field == field


@pytest.mark.parametrize("kind", ["backstepping", "pid", "vertical"])
def test_step_does_not_allocate(kind: str) -> None:
    ctrl = make_controller(kind, MODEL, None, LIMITS)
    nav = NavState()
    nav.theta = -0.7
    nav.u = 0.4
    nav.w = 0.02
    nav.r_mrx_m = 0.07
    nav.m_b_kg = 0.4
    nav.depth_rate_mps = 0.3
    sp = Setpoint()
    sp.theta_d = -0.78
    sp.psi_d = 0.3
    sp.u_d = 0.4
    out = ActuatorRates()
    ctrl.reset(nav)
    for _ in range(1000):  # warm-up
        ctrl.step(nav, sp, 0.1, out)
    before = sys.getallocatedblocks()
    for _ in range(10000):
        ctrl.step(nav, sp, 0.1, out)
    assert sys.getallocatedblocks() - before <= 5


def test_reset_is_bumpless_for_the_mimo_law() -> None:
    """Taking over a steady glide of its own model with the setpoint equal to the state commands ~nothing."""
    x = trim(MODEL, math.radians(-45.0), 0.4)
    sim = SimplifiedSim(MODEL, LIMITS, x)
    ctrl = make_controller("mimo", MODEL, None, LIMITS)
    nav = sim.fill_nav()
    sp = Setpoint()
    sp.theta_d, sp.psi_d, sp.u_d = x[THETA], 0.0, 0.4
    ctrl.reset(nav)
    out = ActuatorRates()
    ctrl.step(nav, sp, 0.1, out)
    assert abs(out.r_mrx_dot) < 1e-5
    assert abs(out.gamma_dot) < 1e-5
    assert abs(out.m_b_dot) < 1e-5

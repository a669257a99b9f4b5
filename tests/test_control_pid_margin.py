"""The PID pitch loop's actuator lead and gain schedule (issue 30; docs/control.md, "The pitch loop's
margin").

The margin figures are computed from the controller's own gains and its own schedule on the linearised pitch
model the schedule is derived from, so a change of gains, lead or schedule that loses the margin fails here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from firmware_py.control.gains import PidGains
from firmware_py.control.model import ActuatorLimits, ControlModel
from firmware_py.control.pid import PidController
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from userinput.errors import ConfigError

MODEL = ControlModel()
#: The glides of the stock missions: course keeping, the shallow yo's dive and climb, the paper's.
GLIDES = [(20.0, 0.3), (30.0, 0.35), (25.0, 0.35), (45.0, 0.4)]


def _pid(tau_s: float, gains: PidGains | None = None) -> PidController:
    lim = ActuatorLimits(r_mrx_tau_s=tau_s, gamma_tau_s=tau_s, m_b_tau_s=2.0 * tau_s)
    return PidController(MODEL, gains if gains is not None else PidGains(), lim)


def _plant(s: np.ndarray, theta: float, u: float) -> np.ndarray:
    """Pitch per moving-mass offset, linearised about the steady glide (PidController.pitch_peak_gain)."""
    m = MODEL
    c = math.cos(theta)
    c_z = m.m_rb * m.z_rb + m.m_mr * m.R_mr
    k = m.g * c_z / c + abs(m.K_M) * u * u
    return m.g * m.m_mr * c / (m.J2 * s * s + abs(m.K_q) * u * u * s + k)


def gain_margin_db(ctl: PidController, theta: float, u: float, tau_plant_s: float) -> float:
    """The smallest gain margin of the loop: PID (scheduled) -> inner mass loop -> lead -> lag -> pitch."""
    g = ctl.gains
    w = np.logspace(-3, 1, 40000)
    s = 1j * w
    tau_d = ctl.limits.r_mrx_tau_s
    lead = (1 + tau_d * s) / (1 + g.lead_ratio * tau_d * s) if tau_d > 0 else 1.0
    act = lead / (1 + tau_plant_s * s)
    inner = act * g.mass_pos_k_1_s / s / (1 + act * g.mass_pos_k_1_s / s)
    sc = min(1.0, max(g.sched_min, ctl._peak_ref / ctl.pitch_peak_gain(theta, u)))
    loop = (sc * (g.pitch_kp_m_per_rad + g.pitch_kd_m_s_per_rad * s) + g.pitch_ki_m_per_rad_s / s) * inner
    loop = loop * _plant(s, theta, u)
    cross = [i for i in np.where(np.diff(np.sign(loop.imag)))[0] if loop[i].real < 0]
    return float(min(-20.0 * np.log10(abs(loop[i])) for i in cross))


@pytest.mark.parametrize(("pitch_deg", "speed"), GLIDES)
def test_the_scheduled_loop_keeps_its_gain_margin_with_twice_the_lag(pitch_deg: float, speed: float) -> None:
    ctl = _pid(1.0)
    th = math.radians(pitch_deg)
    assert gain_margin_db(ctl, th, speed, 1.0) > 20.0  # the design point's 21 dB, at every glide
    assert gain_margin_db(ctl, th, speed, 2.0) > 11.0  # actuator lag x2: still > 11 dB


def test_without_lead_and_schedule_the_shallow_glide_loses_its_margin() -> None:
    """What the old PID had: at course keeping's 20 deg / 0.3 m/s, 1.9 dB nominal, unstable at lag x1.5."""
    old = _pid(0.0, PidGains(sched_min=1.0))
    th = math.radians(20.0)
    assert gain_margin_db(old, th, 0.3, 1.0) < 3.0
    assert gain_margin_db(old, th, 0.3, 1.5) < 0.0
    # the lead alone lifts it (13.5 dB), the schedule adds the rest (22.8 dB)
    assert 10.0 < gain_margin_db(_pid(1.0, PidGains(sched_min=1.0)), th, 0.3, 1.0) < 16.0
    assert gain_margin_db(_pid(1.0), th, 0.3, 1.0) > 20.0


def test_the_schedule_is_one_at_the_design_glide_and_lower_where_the_plant_is_livelier() -> None:
    ctl = _pid(1.0)
    ref = ctl._peak_ref
    assert ref / ctl.pitch_peak_gain(math.radians(45.0), 0.4) == 1.0  # the paper's gains, bit for bit
    sc = [ref / ctl.pitch_peak_gain(math.radians(p), u) for p, u in GLIDES[:3]]
    assert sc[0] == pytest.approx(0.346, abs=0.005)  # 20 deg 0.3 m/s
    assert sc[1] == pytest.approx(0.557, abs=0.005)
    assert sc[2] == pytest.approx(0.525, abs=0.005)
    assert ref / ctl.pitch_peak_gain(math.radians(60.0), 0.5) > 1.0  # steep and fast: clamped to 1 in step


def _step_once(ctl: PidController, theta_d: float, u_d: float, err_rad: float) -> float:
    nav = NavState()
    nav.theta = theta_d + err_rad
    nav.u = u_d
    nav.r_mrx_m = ctl.mass_feedforward_m(nav.theta, nav.m_b_kg)
    ctl.reset(nav)
    sp = Setpoint()
    sp.theta_d = theta_d
    sp.u_d = u_d
    out = ActuatorRates()
    ctl.step(nav, sp, 0.1, out)
    return out.r_mrx_dot


def test_the_step_applies_the_schedule_and_the_lead() -> None:
    th = math.radians(-20.0)
    err = math.radians(0.2)  # small: no rate limit
    plain = _step_once(_pid(0.0, PidGains(sched_min=1.0)), th, 0.3, err)
    sched = _step_once(_pid(0.0), th, 0.3, err)
    led = _step_once(_pid(1.0), th, 0.3, err)
    assert plain != 0.0
    # the mass command's feedback part is scaled (the feed-forward is common): the rate follows it
    ctl = _pid(0.0)
    _step_once(ctl, th, 0.3, err)
    assert ctl.pitch_schedule == pytest.approx(0.346, abs=0.005)
    # rate = k (ff(theta_d) - ff(theta)) - k sc (kp e + kd e_rate): the feed-forward part is not scheduled
    k = ctl.gains.mass_pos_k_1_s
    ff = k * (ctl.mass_feedforward_m(th, 0.0) - ctl.mass_feedforward_m(th + err, 0.0))
    assert abs(ff - plain) > 1e-6
    assert ff - sched == pytest.approx((ff - plain) * ctl.pitch_schedule, rel=1e-6)
    # the lead's first step: x + (rate - x) / ratio with x the backward-Euler low-pass of the rate
    a = 0.1 / (0.25 + 0.1)
    assert led == pytest.approx(sched * (a + (1.0 - a) / 0.25), rel=1e-6)


@pytest.mark.parametrize("field", ["lead_ratio", "sched_min"])
def test_gains_above_one_are_refused(field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        PidGains(**{field: 1.5})  # type: ignore[arg-type]

"""The backstepping glide law's pitch schedule and the margin its pitch chain keeps (issue 30;
docs/control.md, "The glide law's pitch schedule and margin").

The pitch chain is linearised about a steady glide with the controller's own gains and its own schedule
(``pitch_schedule_at``): the hull ``J2 th'' + D th' + K th = -b r`` (firmware_py/control/pitch_schedule.py),
the law's mass command (the model inversion, with its pitch-moment adaptation as an integral on z2), the
command filter, the mass chain ``u1 = r_f' - c_rmx z3 - k z2``, the actuator lead and the plant's first-order
lag. The margins come from that loop's frequency response and its stability from the closed loop's poles, so a
change of gains, lead or schedule that loses the margin fails here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from firmware_py.control.gains import GlideBacksteppingGains
from firmware_py.control.glide_backstepping import GlideBacksteppingController
from firmware_py.control.model import ActuatorLimits, ControlModel
from firmware_py.control.pitch_schedule import pitch_damping, pitch_stiffness
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from userinput.errors import ConfigError

MODEL = ControlModel()
#: The glides of the stock missions: course keeping, the shallow yo's dive and climb, the paper's.
GLIDES = [(20.0, 0.3), (-30.0, 0.35), (25.0, 0.35), (45.0, 0.4)]
W = np.logspace(-3.5, 1.5, 50000)
#: Below this the -180 deg crossing is the stiffness the law removes, above it the actuators' lag [rad/s].
W_SPLIT = 0.2


def _law(tau_s: float, gains: GlideBacksteppingGains | None = None) -> GlideBacksteppingController:
    lim = ActuatorLimits(r_mrx_tau_s=tau_s, gamma_tau_s=tau_s, m_b_tau_s=2.0 * tau_s)
    return GlideBacksteppingController(MODEL, gains if gains is not None else GlideBacksteppingGains(), lim)


def _loop_parts(
    ctl: GlideBacksteppingController, theta: float, u: float, tau_plant_s: float
) -> tuple[np.poly1d, np.poly1d]:
    """Numerator and denominator polynomials of the loop gain ``-P Gr`` (loop broken at the pitch)."""
    g = ctl.gains
    m = MODEL
    s = np.poly1d([1.0, 0.0])
    one = np.poly1d([1.0])
    sc = ctl.pitch_schedule_at(theta, u)
    ct, cq = g.c_theta, sc * g.c_q
    k_stiff = pitch_stiffness(m, theta, u)
    d_damp = pitch_damping(m, u)
    b = m.g * m.m_mr * math.cos(theta)
    j2 = m.J2
    z_hull = j2 * s * s + d_damp * s + k_stiff
    # mass command per rad of pitch, times b s: the design impedance minus the hull's, plus the moment
    # offset's adaptation (an integral of z2 = th' + c_theta th)
    ka = g.ad_moment * g.rho_q / j2
    n_cr = (j2 * ((ct + cq) * s + (ct * cq + 1.0 / g.rho_q)) - k_stiff - d_damp * s) * s + ka * (s + ct)
    wf = g.filter_omega_rad_s
    filt_d = (s + wf) * (s + wf)
    tau_d = ctl.limits.r_mrx_tau_s
    a_num = (1.0 + tau_d * s) if tau_d > 0 else one
    a_den = ((1.0 + g.lead_ratio * tau_d * s) if tau_d > 0 else one) * (1.0 + tau_plant_s * s)
    kz = -g.rho_q * b / (j2 * g.rho_rmx)
    crm = g.c_rmx
    x_num = (s + crm) * wf * wf * n_cr - kz * (s + ct) * filt_d * b * s
    # r = Gr th with Gr = a_num x_num / (filt_d b s (s a_den + crm a_num)); th = P r, P = -b / z_hull
    num = b * a_num * x_num
    den = z_hull * filt_d * b * s * (s * a_den + crm * a_num)
    return num, den


def margins(
    ctl: GlideBacksteppingController, theta: float, u: float, tau_plant_s: float
) -> tuple[float, float, float]:
    """(gain margin at the low-frequency crossing, at the high-frequency one [dB], phase margin [deg])."""
    num, den = _loop_parts(ctl, theta, u, tau_plant_s)
    loop = num(1j * W) / den(1j * W)
    low, high = math.inf, math.inf
    for i in np.where(np.diff(np.sign(loop.imag)))[0]:
        if loop[i].real < 0:
            gm = float(-20.0 * np.log10(abs(loop[i])))
            if W[i] < W_SPLIT:
                low = min(low, gm)
            else:
                high = min(high, gm)
    pm = math.inf
    for i in np.where(np.diff(np.sign(np.abs(loop) - 1.0)))[0]:
        pm = min(pm, (180.0 + math.degrees(float(np.angle(loop[i])))) % 360.0)
    return low, high, pm


def closed_loop_poles(
    ctl: GlideBacksteppingController, theta: float, u: float, tau_plant_s: float
) -> np.ndarray:
    """Roots of ``den + num``: the linearised pitch chain's closed-loop poles."""
    num, den = _loop_parts(ctl, theta, u, tau_plant_s)
    return np.roots((den + num).coeffs)


@pytest.mark.parametrize(("pitch_deg", "speed"), GLIDES)
def test_the_scheduled_chain_keeps_the_design_margin_with_twice_the_lag(
    pitch_deg: float, speed: float
) -> None:
    ctl = _law(1.0)
    th = math.radians(pitch_deg)
    low1, high1, pm1 = margins(ctl, th, speed, 1.0)
    low2, high2, pm2 = margins(ctl, th, speed, 2.0)
    # the design glide's own: 6.3 / 17.3 dB, 58.6 deg nominal; 6.2 / 12.4 dB at lag x2
    assert low1 > 6.0 and low2 > 6.0
    assert high1 > 16.5
    assert high2 > 11.0
    assert pm1 > 55.0 and pm2 > 55.0
    for tau in (1.0, 2.0):
        assert max(closed_loop_poles(ctl, th, speed, tau).real) < 0.0


@pytest.mark.parametrize(("pitch_deg", "speed"), GLIDES[:3])
def test_without_the_schedule_the_shallow_glides_lack_margin_at_twice_the_lag(
    pitch_deg: float, speed: float
) -> None:
    """The law before: lead, no schedule. Course keeping kept 2.9 dB and 15 deg at lag x2 (it rang)."""
    old = _law(1.0, GlideBacksteppingGains(sched_min=1.0))
    th = math.radians(pitch_deg)
    assert old.pitch_schedule_at(th, speed) == 1.0
    _, high2, pm2 = margins(old, th, speed, 2.0)
    assert high2 < 7.5  # 2.9 / 7.2 / 7.0 dB
    assert pm2 < 50.0  # 15.5 / 48.3 / 47.0 deg


def test_without_the_lead_or_the_schedule_course_keeping_is_unstable_at_twice_the_lag() -> None:
    bare = _law(0.0, GlideBacksteppingGains(sched_min=1.0))
    th = math.radians(20.0)
    assert max(closed_loop_poles(bare, th, 0.3, 2.0).real) > 0.0
    assert max(closed_loop_poles(_law(1.0), th, 0.3, 2.0).real) < 0.0


def test_the_schedule_is_one_at_the_design_glide_and_lower_where_the_hull_is_livelier() -> None:
    ctl = _law(1.0)
    assert ctl.pitch_schedule_at(math.radians(45.0), 0.4) == 1.0  # the paper's gains, bit for bit
    assert ctl.pitch_schedule_at(math.radians(-45.0), 0.4) == 1.0
    assert ctl.pitch_schedule_at(math.radians(20.0), 0.3) == pytest.approx(0.508, abs=0.005)
    assert ctl.pitch_schedule_at(math.radians(-30.0), 0.35) == pytest.approx(0.741, abs=0.005)
    assert ctl.pitch_schedule_at(math.radians(25.0), 0.35) == pytest.approx(0.747, abs=0.005)
    assert ctl.pitch_schedule_at(math.radians(20.0), 0.2) == 0.25  # sched_min binds (0.197)
    assert ctl.pitch_schedule_at(math.radians(60.0), 0.5) == 1.0  # steep and fast: never above the tuned


def _mass_command_after(ctl: GlideBacksteppingController, theta_d: float, u_d: float, q: float) -> float:
    """The filtered mass command after one step from a steady glide, with pitch rate ``q`` appearing."""
    nav = NavState()
    nav.theta = theta_d
    nav.u = u_d
    nav.m_b_kg = ctl.steady_ballast_kg(theta_d, u_d)
    ctl.reset(nav)
    nav.q = q  # after the bumpless reset: the reference stays still, z2 = q
    sp = Setpoint()
    sp.theta_d = theta_d
    sp.u_d = u_d
    ctl.step(nav, sp, 0.1, ActuatorRates())
    return ctl._f_rmx.y


def test_the_step_scales_the_pitch_rate_gain() -> None:
    """The mass command's pitch-rate part ``(D - J2 (c_theta + sc c_q)) q`` carries the schedule."""
    th = math.radians(-20.0)
    q = 0.002
    fast = ActuatorLimits(r_mrx_rate_max_mps=10.0)  # no rate limit in the command filter: it is linear
    delta = {}
    sc = 0.0
    for sched_min in (1.0, 0.25):
        gains = GlideBacksteppingGains(sched_min=sched_min)
        base = _mass_command_after(GlideBacksteppingController(MODEL, gains, fast), th, 0.3, 0.0)
        ctl = GlideBacksteppingController(MODEL, gains, fast)  # fresh: the moment estimate starts at 0
        delta[sched_min] = _mass_command_after(ctl, th, 0.3, q) - base
        sc = ctl.pitch_schedule
    assert sc == pytest.approx(0.508, abs=0.005)
    g = GlideBacksteppingGains()
    d_damp = pitch_damping(MODEL, 0.3)
    expected = (MODEL.J2 * (g.c_theta + sc * g.c_q) - d_damp) / (MODEL.J2 * (g.c_theta + g.c_q) - d_damp)
    assert delta[1.0] != 0.0
    assert delta[0.25] / delta[1.0] == pytest.approx(expected, rel=1e-3)


def test_sched_min_above_one_is_refused() -> None:
    with pytest.raises(ConfigError, match="sched_min"):
        GlideBacksteppingGains(sched_min=1.5)

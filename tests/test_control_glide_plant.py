"""The glide backstepping law against the full 6-DOF plant (sim.Plant), navigation from the truth.

Still, uniform water; the hull's buoyancy offset still changes with depth (compressibility), which is what
the law's estimate b_hat must follow. Cheap: ~10^4 plant steps per test.
"""

from __future__ import annotations

import math
from dataclasses import replace

from firmware_py.control import GlideBacksteppingController, make_controller
from firmware_py.control.saturation import wrap_pi
from firmware_py.core.flight import control_limits
from firmware_py.core.params import ActParams, ParamStore
from tests.test_control_full_plant import _Loop

ACT = ParamStore().section(ActParams)
LIMITS = replace(control_limits(ACT), gamma_min_rad=-ACT.ACT_GAM_GLIDE, gamma_max_rad=ACT.ACT_GAM_GLIDE)


def _law() -> GlideBacksteppingController:
    ctl = make_controller("backstepping", limits=LIMITS)
    assert isinstance(ctl, GlideBacksteppingController)
    return ctl


class _Rows:
    """Per-step samples: t, pitch, heading, u, true offset b, b_hat, |rates| / limits."""

    def __init__(self, loop: _Loop, ctl: GlideBacksteppingController) -> None:
        self.loop = loop
        self.ctl = ctl
        self.rows: list[tuple[float, ...]] = []

    def run(self, duration_s: float) -> None:
        loop = self.loop
        scratch: list[tuple[float, float, float, float]] = []
        for _ in range(round(duration_s / 0.1)):
            loop.run(0.1, scratch)
            t = loop.plant.truth
            r = loop.rates
            self.rows.append(
                (
                    loop.plant.t_s,
                    t.pitch_rad,
                    t.heading_rad,
                    t.u_mps,
                    t.m_b_kg - t.net_mass_kg,
                    self.ctl.b_hat,
                    abs(r.r_mrx_dot) / LIMITS.r_mrx_rate_max_mps,
                    abs(r.gamma_dot) / LIMITS.gamma_rate_max_rad_s,
                    abs(r.m_b_dot) / LIMITS.m_b_rate_max_kgps,
                )
            )

    def last(self, seconds: float) -> list[tuple[float, ...]]:
        t_end = self.rows[-1][0]
        return [row for row in self.rows if row[0] >= t_end - seconds]


def test_backstepping_tracks_pitch_heading_and_speed_on_the_plant() -> None:
    ctl = _law()
    loop = _Loop(ctl, 0.46, 0.03, 400.0)  # settles at ~-22 deg
    loop.sp.theta_d = math.radians(-45.0)
    loop.sp.psi_d = wrap_pi(loop.plant.truth.heading_rad + 0.8)
    loop.sp.u_d = 0.4
    rows = _Rows(loop, ctl)
    rows.run(1200.0)
    last = rows.last(300.0)
    assert max(abs(math.degrees(r[1]) + 45.0) for r in last) < 0.5
    assert max(abs(wrap_pi(r[2] - loop.sp.psi_d)) for r in last) < 0.01
    assert max(abs(r[3] - 0.4) for r in last) < 0.01
    # the rate limits hold by design (command filters), and gamma is rarely at its limit
    assert max(max(r[6], r[7], r[8]) for r in rows.rows) <= 1.0 + 1e-9
    assert sum(r[7] >= 0.999 for r in rows.rows) < 0.05 * len(rows.rows)


def test_the_buoyancy_estimate_follows_the_hulls_true_offset() -> None:
    """b_hat converges to the plant's offset (m_b minus net mass) while the offset drifts with depth."""
    ctl = _law()
    loop = _Loop(ctl, 0.46, 0.06, 400.0)
    loop.sp.theta_d = math.radians(-45.0)
    loop.sp.psi_d = loop.plant.truth.heading_rad
    loop.sp.u_d = 0.4
    rows = _Rows(loop, ctl)
    rows.run(1500.0)
    last = rows.last(600.0)
    drift = max(r[4] for r in rows.rows) - min(r[4] for r in rows.rows)
    assert drift > 0.1  # the offset really changes over the dive
    assert max(abs(r[5] - r[4]) for r in last) < 0.02
    assert abs(rows.rows[0][5]) < 1e-6  # it started from zero: it was learnt


def test_backstepping_changes_leg_from_dive_to_climb_without_flying_backwards() -> None:
    ctl = _law()
    loop = _Loop(ctl, 0.46, 0.08, 800.0)  # settles at ~-45 deg
    loop.sp.theta_d = math.radians(-45.0)
    loop.sp.psi_d = loop.plant.truth.heading_rad
    loop.sp.u_d = 0.4
    rows = _Rows(loop, ctl)
    rows.run(600.0)  # learn the offset first, as a mission's dive does
    loop.sp.theta_d = math.radians(45.0)
    rows.run(1500.0)
    change = [r for r in rows.rows if r[0] > rows.rows[0][0] + 600.0]
    assert min(r[3] for r in change) > 0.0  # no negative surge at the leg change
    last = rows.last(400.0)
    assert max(abs(math.degrees(r[1]) - 45.0) for r in last) < 0.5
    assert max(abs(r[3] - 0.4) for r in last) < 0.01
    assert loop.plant.truth.vz_mps < -0.2  # climbing


def test_gains_are_validated_and_the_factory_matches_gains_to_the_kind() -> None:
    import pytest

    from firmware_py.control import GlideBacksteppingGains, PidGains
    from userinput.errors import ConfigError

    bad: dict[str, float] = {
        "c_u": 0.0,
        "rho_turn": -1.0,
        "rate_margin": 1.2,
        "cos_theta_min": 1.0,
        "ad_buoy": math.nan,
    }
    for field, value in bad.items():
        with pytest.raises(ConfigError) as exc:
            replace(GlideBacksteppingGains(), **{field: value})
        assert field in str(exc.value)
    with pytest.raises(ConfigError):
        make_controller("backstepping", gains=PidGains())
    assert isinstance(make_controller("backstepping"), GlideBacksteppingController)
    assert not isinstance(make_controller("mimo"), GlideBacksteppingController)

"""The Argo law's learnt buoyancy offset handed to the glide law at a mode change, against the full plant.

The Argo (vertical) law's PI integral is the ballast beyond the drag balance: the hull's buoyancy offset b.
The glide law estimates the same b (net mass ~ m_b - b_hat); the flight software hands the first to the
second when an Argo mode gives way to a glide, so the glide starts near the truth instead of at zero.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware_py.control import GlideBacksteppingController, make_controller
from firmware_py.control.interface import LearnsBuoyancyOffset, ReportsBuoyancyOffset
from firmware_py.control.saturation import clamp
from firmware_py.control.vertical import SETTLED_ERR_MPS, VerticalController
from firmware_py.core.flight import FlightSoftware, build_flight_software, control_limits
from firmware_py.core.mission import load_mission
from firmware_py.core.params import ActParams, ParamStore
from protocol.enums import DuvMode
from sim.plant import Plant
from tests.helpers.argo_descent import argo_descent
from tests.helpers.mavlink_bench import MISSION as PAPER
from tests.helpers.mavlink_bench import feed_sensors

ACT = ParamStore().section(ActParams)
LIMITS = control_limits(ACT)


def _argo_descent(offset_kg: float, duration_s: float) -> tuple[VerticalController, Plant]:
    """The Argo law descending at 0.3 m/s for ``duration_s`` in a hull ``offset_kg`` heavier than nominal."""
    d = argo_descent(offset_kg, duration_s, rate_mps=0.3, start_depth_m=20.0, ballast_kg=0.0, limits=LIMITS)
    return d.ctl, d.plant


def test_the_argo_laws_offset_starts_the_glide_laws_estimate_near_the_truth() -> None:
    vertical, plant = _argo_descent(0.3, 900.0)
    t = plant.truth
    truth = t.m_b_kg - t.net_mass_kg  # the hull's offset now: net mass = m_b - b
    assert abs(t.vz_mps - 0.3) < 0.01  # a steady descent: the integral is the offset
    assert abs(truth) > 0.2  # an offset worth learning
    glide = make_controller("backstepping", limits=LIMITS)
    assert isinstance(glide, GlideBacksteppingController)
    assert isinstance(vertical, ReportsBuoyancyOffset) and isinstance(glide, LearnsBuoyancyOffset)
    assert glide.b_hat == 0.0
    glide.adopt_buoyancy_offset(vertical.buoyancy_offset_kg)
    assert abs(glide.b_hat - truth) < 0.05
    assert abs(glide.b_hat - truth) < 0.25 * abs(truth)  # far nearer than the zero it started from


def test_the_handover_keeps_the_estimate_within_its_projection() -> None:
    glide = make_controller("backstepping", limits=LIMITS)
    assert isinstance(glide, GlideBacksteppingController)
    glide.adopt_buoyancy_offset(10.0)
    assert glide.b_hat == glide.gains.buoy_max_kg
    glide.adopt_buoyancy_offset(math.nan)  # a corrupt estimate is not adopted
    assert glide.b_hat == glide.gains.buoy_max_kg


def _mode(fw: FlightSoftware) -> DuvMode:
    return fw.mode  # read afresh (each tick may change it)


def test_the_flight_software_hands_the_offset_over_at_the_argo_to_glide_mode_change(tmp_path: Path) -> None:
    """The paper mission, a long first Argo descent: at TO_GLIDE the glide starts from the Argo law's b."""
    text = PAPER.read_text(encoding="utf-8")
    text = text.replace("target_depth_m = 250.0", "target_depth_m = 1500.0")  # the leg ends by time
    text = text.replace("until_t_s = 300.0", "until_t_s = 1600.0")  # long enough to be held steady
    path = tmp_path / "long_argo.toml"
    path.write_text(text, encoding="utf-8")
    fw = build_flight_software(load_mission(path), auto_start=False)
    glide, vertical = fw.glide, fw.vertical
    assert isinstance(glide, GlideBacksteppingController) and isinstance(vertical, VerticalController)
    t = 0.0
    for _ in range(20):  # boot to SURFACE
        t = round(t + 0.1, 6)
        feed_sensors(fw, t)
        fw.tick(t)
    assert _mode(fw) is DuvMode.SURFACE
    fw.command_arm(t, force=True)  # feed_sensors sends no CTD: the pre-arm checks fail on "CTD silent"
    fw.auto_start = True
    handed = math.nan
    while _mode(fw) is not DuvMode.TO_GLIDE and t < 1700.0:
        t = round(t + 0.1, 6)
        if _mode(fw) is DuvMode.ARGO_DESCENT:
            handed = vertical.buoyancy_offset_kg  # the Argo law's estimate of the tick before the change
        feed_sensors(fw, t, depth_m=20.0 + 0.4 * t, pitch_rad=-0.5 * math.pi)  # at the leg's 0.4 m/s
        fw.tick(t)
    assert _mode(fw) is DuvMode.TO_GLIDE
    assert math.isfinite(handed) and abs(handed) > 1e-3  # held steady long enough: the Argo law knows b
    bound = glide.gains.buoy_max_kg
    assert glide.b_hat == pytest.approx(clamp(handed, -bound, bound), abs=0.01)


def test_an_argo_law_still_accelerating_hands_nothing_over() -> None:
    """A first descent from the surface that has not reached its depth rate: its integral is no offset."""
    vertical, plant = _argo_descent(0.3, 60.0)
    assert abs(plant.truth.vz_mps - 0.3) > SETTLED_ERR_MPS  # still accelerating
    assert math.isnan(vertical.buoyancy_offset_kg)
    glide = make_controller("backstepping", limits=LIMITS)
    assert isinstance(glide, GlideBacksteppingController)
    glide.b_hat = 0.1
    glide.adopt_buoyancy_offset(vertical.buoyancy_offset_kg)
    assert glide.b_hat == 0.1  # keeps its own estimate

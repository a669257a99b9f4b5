"""The boot's surface decision (issue 27, item 8): one pressure sample must not decide it.

Before: with sensor noise x3 on seed 0 the first DEPTH frame read 4.09 dbar on a hull floating at 1.5 m;
BOOT -> ARGO_ASCENT -> SAFE in 1.7 s and the paper mission never flew. Now the boot takes the median of
several pressure samples spanning ~2 s (firmware_py/core/estimator.py, ``BootDepthVote``), confirmed by the
CTD's
pressure, with a bounded wait; a disagreement ends on the safe side (come up).
"""

from __future__ import annotations

import math
import random
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.core.estimator import BOOT_CTD_WAIT_S, BOOT_MAX_WAIT_S
from firmware_py.core.flight import FlightSoftware
from firmware_py.core.mission import load_mission
from protocol.enums import DuvMode
from tests.helpers.toy_vehicle import standin_flight_software

M = DuvMode
ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "missions" / "paper_dual_mode.toml"
#: The pressure sensor's noise at 3 x the default (0.01 % of 6000 dbar) and the CTD's (0.1 dbar) [dbar].
SIGMA_P3 = 3.0 * 0.6
SIGMA_CTD3 = 3.0 * 0.1


def _boot(
    depth_m: float,
    seed: int,
    *,
    first_dbar: float | None = None,
    ctd_depth_m: float | None = None,
    ctd: bool = True,
    until_s: float = 15.0,
    force_arm: bool = False,
) -> tuple[FlightSoftware, list[tuple[float, DuvMode]]]:
    """Feed a hull hanging at ``depth_m`` (pressure noise x3, CTD at 0.5 Hz) into the flight software at
    10 Hz; returns it and its mode changes. ``force_arm``: armed before the first tick, checks skipped."""
    fw = standin_flight_software(load_mission(PAPER), ctl_period_s=0.1)
    if force_arm:
        fw.command_arm(0.0, force=True)
    rng = random.Random(seed)
    si = fw.inputs
    half = 0.25 * math.pi  # vertical, nose up
    modes = [(0.0, fw.mode)]
    ctd_at = depth_m if ctd_depth_m is None else ctd_depth_m
    for k in range(round(until_s / 0.1) + 1):
        t = k * 0.1
        p = depth_m + SIGMA_P3 * rng.gauss(0.0, 1.0)
        si.pressure_dbar = first_dbar if (k == 0 and first_dbar is not None) else p
        si.t_pressure_s = t
        si.q0, si.q1, si.q2, si.q3 = math.cos(half), 0.0, math.sin(half), 0.0
        si.p_rps = si.q_rps = si.r_rps = 0.0
        si.t_ahrs_s = t
        si.m_b_kg, si.r_mrx_m, si.gamma_rad, si.t_actuator_s = 0.0, 0.0, math.pi, t
        si.t_buoyancy_s = si.t_mass_s = t  # each actuator node (the pre-arm checks)
        si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.0, 1.0, 1000.0, t
        si.leak, si.t_leak_s = 0.0, t
        si.t_can_rx_s = si.t_ground_link_s = t
        if ctd and k % 20 == 5:  # 0.5 Hz, not in step with the first pressure sample
            si.ctd_cond_s_m, si.ctd_temp_c, si.t_ctd_s = 4.5, 15.0, t
            si.ctd_pres_dbar = ctd_at + SIGMA_CTD3 * rng.gauss(0.0, 1.0)
        fw.tick(t)
        if fw.mode is not modes[-1][1]:
            modes.append((t, fw.mode))
    return fw, modes


def test_one_noisy_first_depth_sample_does_not_decide_the_boot() -> None:
    """The issue's case: the first DEPTH frame reads 4.09 dbar on a hull floating at 1.5 m."""
    fw, modes = _boot(1.5, 0, first_dbar=4.09)
    assert modes[1][1] is M.SURFACE, modes
    assert M.ARGO_ASCENT not in [m for _, m in modes] and M.SAFE not in [m for _, m in modes]
    assert fw.sequencer.started  # the mission started from the surface
    assert modes[1][0] <= BOOT_CTD_WAIT_S  # bounded: decided within seconds


def test_a_hull_at_depth_still_boots_to_come_up() -> None:
    _, modes = _boot(40.0, 0)
    assert modes[1][1] is M.ARGO_ASCENT, modes


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=2**31 - 1), st.floats(min_value=0.0, max_value=2.0))
def test_noise_x3_never_makes_a_floating_hull_boot_submerged(seed: int, depth_m: float) -> None:
    _, modes = _boot(depth_m, seed, until_s=BOOT_MAX_WAIT_S + 1.0)
    assert modes[1][1] is M.SURFACE, modes


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=2**31 - 1), st.floats(min_value=8.0, max_value=500.0))
def test_noise_x3_never_makes_a_submerged_hull_boot_at_the_surface(seed: int, depth_m: float) -> None:
    _, modes = _boot(depth_m, seed, until_s=BOOT_MAX_WAIT_S + 1.0)
    assert modes[1][1] is M.ARGO_ASCENT, modes


def test_a_ctd_that_disagrees_holds_the_boot_then_comes_up() -> None:
    """The pressure sensor says 1.5 m, the CTD 30 m: not sure, so not a mission: wait, then come up."""
    # the disagreement fails the pre-arm checks too, so the vehicle is force-armed: what is tested is the
    # boot's own decision (coming up needs an armed vehicle; disarmed, see the next test)
    _, modes = _boot(1.5, 1, ctd_depth_m=30.0, force_arm=True)
    assert modes[1][1] is M.ARGO_ASCENT, modes
    assert modes[1][0] >= BOOT_MAX_WAIT_S - 0.2


def test_disarmed_a_disagreeing_boot_stays_in_boot_and_names_the_disagreement() -> None:
    """Arming never bypasses the pre-arm checks: disarmed, the ascent is refused and the reason named."""
    fw, modes = _boot(1.5, 1, ctd_depth_m=30.0)
    assert [m for _, m in modes] == [M.BOOT] and not fw.armed
    assert any("disagree" in reason for reason in fw.prearm_failures()), fw.prearm_failures()


def test_without_a_ctd_the_boot_waits_a_bounded_time() -> None:
    _, modes = _boot(1.5, 2, ctd=False)
    assert modes[1][1] is M.SURFACE and BOOT_CTD_WAIT_S - 0.2 <= modes[1][0] <= BOOT_CTD_WAIT_S + 0.5, modes


def test_the_depth_filter_starts_from_the_vote() -> None:
    """After the vote the estimator's depth is the median, not the first sample's 4.09 dbar."""
    fw, modes = _boot(1.5, 0, first_dbar=4.09, until_s=3.0)
    assert modes[1][1] is M.SURFACE
    assert fw.estimator.at_surface and abs(fw.estimator.nav.depth_m - 1.5) < 1.0


def test_noise_x3_seed_0_flies_the_paper_mission_from_the_surface() -> None:
    """Through the harness (the issue's command, first 30 s): BOOT -> SURFACE -> ARGO_DESCENT."""
    from hil.harness import Harness, RunConfig
    from sim.variation import from_overrides

    h = Harness(
        RunConfig(
            mission=load_mission(PAPER),
            seed=0,
            max_duration_s=30.0,
            variation=from_overrides({"plant.scale.sensor_noise": 3.0}, "test"),
        )
    )
    try:
        h.run()
    finally:
        h.close()
    names = [m["mode"] for m in h.modes]
    assert names[:2] == ["SURFACE", "ARGO_DESCENT"], names

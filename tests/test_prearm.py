"""Pre-arm checks (firmware_py/core/prearm.py): each check fails on its own constructed failure, names it, and
passes on plausible readings.

GIVEN plausible readings of every node (fresh, agreeing, a charged battery) the mask is 0; WHEN one reading
is made implausible (a node silent, the depths 6.2 m apart, a quaternion of norm 0.5, a battery below the
mission's need, a leg deeper than FS_DEPTH_MAX_M, a key without its store, a latched ABORT fault, one actuator
node silent while the other speaks) exactly that check fails, with PX4-style wording; the battery rule's mean
load is the live parameter FS_ARM_LOAD_W.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.core.inputs import SensorInputs
from firmware_py.core.mission import load_mission, parse_mission
from firmware_py.core.params import FsParams, ParamStore
from firmware_py.core.prearm import (
    DEPTH_AGREE_M,
    FRESH_BUOYANCY_S,
    FRESH_CTD_S,
    FRESH_MASS_S,
    PA_AHRS_IMPLAUSIBLE,
    PA_BATTERY_ENERGY,
    PA_BUOYANCY_SILENT,
    PA_CTD_SILENT,
    PA_DEPTH_DISAGREE,
    PA_FAULT_LATCHED,
    PA_MASS_SILENT,
    PA_MISSION_INVALID,
    PA_SIGNING_STORE,
    PreArm,
    mission_need_wh,
)
from protocol.enums import Fault
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
MISSION = load_mission(ROOT / "missions" / "argo_shallow.toml")
FS = ParamStore().section(FsParams)
T = 100.0


def _plausible(t_s: float = T) -> SensorInputs:
    si = SensorInputs()
    si.pressure_dbar, si.t_pressure_s = 1.0, t_s
    si.q0, si.q1, si.q2, si.q3 = math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0
    si.p_rps = si.q_rps = si.r_rps = 0.0
    si.t_ahrs_s = t_s
    si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5, 15.0, 1.1, t_s
    si.leak, si.t_leak_s = 0.0, t_s
    si.batt_v, si.batt_wh, si.t_power_s = 28.0, 3000.0, t_s
    si.m_b_kg, si.r_mrx_m, si.gamma_rad, si.t_actuator_s = 0.0, 0.0, math.pi, t_s
    si.t_buoyancy_s = si.t_mass_s = t_s
    return si


def _eval(si: SensorInputs, pa: PreArm | None = None, **kw: object) -> tuple[int, tuple[str, ...]]:
    pa = pa if pa is not None else PreArm(MISSION, FS)
    args: dict[str, object] = {"latched_faults": 0, "key_set": False, "store_ok": True, "lat_deg": 18.0}
    args.update(kw)
    mask = pa.evaluate(T, si, **args)  # type: ignore[arg-type]
    return mask, pa.failures()


def test_plausible_readings_pass_every_check() -> None:
    assert _eval(_plausible()) == (0, ())


def test_never_heard_nodes_are_each_named_silent() -> None:
    mask, names = _eval(SensorInputs())
    assert names[:6] == (
        "pressure sensor silent",
        "AHRS silent",
        "CTD silent",
        "leak detector silent",
        "power monitor silent",
        "buoyancy engine silent",
    )
    assert names[-1] == "mass shifter and rotator silent"
    assert not mask & (1 << PA_DEPTH_DISAGREE)  # agreement is not judged on sensors that are not there


def test_a_node_goes_silent_after_its_freshness_timeout_not_before() -> None:
    si = _plausible()
    si.t_ctd_s = T - FRESH_CTD_S + 0.01
    assert _eval(si)[0] == 0
    si.t_ctd_s = T - FRESH_CTD_S - 0.01
    assert _eval(si) == (1 << PA_CTD_SILENT, ("CTD silent",))


def test_pressure_and_ctd_depths_that_disagree_are_named_with_the_difference() -> None:
    si = _plausible()
    si.ctd_pres_dbar = si.pressure_dbar + 6.25  # ~6.2 m near the surface
    mask, names = _eval(si)
    assert mask == 1 << PA_DEPTH_DISAGREE
    assert names == ("pressure and CTD depth disagree by 6.2 m",)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 500.0), st.floats(-10.0, 10.0))
def test_depth_agreement_fails_exactly_beyond_the_bound(p_dbar: float, d_dbar: float) -> None:
    si = _plausible()
    si.pressure_dbar = p_dbar
    si.ctd_pres_dbar = max(0.0, p_dbar + d_dbar)
    pa = PreArm(MISSION, FS)
    mask, _ = _eval(si, pa)
    assert bool(mask & (1 << PA_DEPTH_DISAGREE)) == (pa.values[PA_DEPTH_DISAGREE] > DEPTH_AGREE_M)


def test_an_ahrs_outside_its_own_limits_is_implausible() -> None:
    for field, value in (("q0", 0.2), ("q2", math.nan), ("r_rps", 2.0), ("roll_rad", math.inf)):
        si = _plausible()
        setattr(si, field, value)
        mask, names = _eval(si)
        assert mask == 1 << PA_AHRS_IMPLAUSIBLE, field
        assert names[0].startswith("AHRS implausible")


def test_battery_below_the_missions_need_is_named_with_both_figures() -> None:
    need = mission_need_wh(MISSION, FS)
    assert need == pytest.approx(FS.FS_BATT_MIN_WH + 5.0 * MISSION.limits.max_duration_s / 3600.0)
    si = _plausible()
    si.batt_wh = need - 1.0
    mask, names = _eval(si)
    assert mask == 1 << PA_BATTERY_ENERGY
    assert names == (f"battery {need - 1.0:.0f} Wh below the mission's need {need:.0f} Wh",)
    si.batt_wh = need
    assert _eval(si)[0] == 0


def test_the_mean_load_of_the_battery_rule_is_the_parameter_fs_arm_load_w() -> None:
    store = ParamStore()
    base = mission_need_wh(MISSION, store.section(FsParams))
    assert store.set("FS_ARM_LOAD_W", 20.0).name == "ACCEPTED"
    fs = store.section(FsParams)
    hours = MISSION.limits.max_duration_s / 3600.0
    assert mission_need_wh(MISSION, fs) == pytest.approx(base + 15.0 * hours)
    si = _plausible()
    si.batt_wh = base + 1.0  # enough at 5 W, short at 20 W
    assert _eval(si, PreArm(MISSION, FS))[0] == 0
    assert _eval(si, PreArm(MISSION, fs))[0] == 1 << PA_BATTERY_ENERGY
    assert store.set("FS_ARM_LOAD_W", -1.0).name != "ACCEPTED"  # a load is not negative


@pytest.mark.parametrize(
    ("stamp", "bit", "name", "fresh_s"),
    [
        ("t_buoyancy_s", PA_BUOYANCY_SILENT, "buoyancy engine silent", FRESH_BUOYANCY_S),
        ("t_mass_s", PA_MASS_SILENT, "mass shifter and rotator silent", FRESH_MASS_S),
    ],
)
def test_each_actuator_node_is_named_silent_on_its_own(
    stamp: str, bit: int, name: str, fresh_s: float
) -> None:
    # a mixed bench: the other actuator node (real or simulated) speaks, so "any actuator frame" would pass
    si = _plausible()
    setattr(si, stamp, T - fresh_s - 0.01)
    assert _eval(si) == (1 << bit, (name,))
    setattr(si, stamp, T - fresh_s + 0.01)
    assert _eval(si)[0] == 0


def test_a_leg_deeper_than_the_vehicles_limit_makes_the_mission_invalid() -> None:
    store = ParamStore()
    assert store.set("FS_DEPTH_MAX_M", 20.0).name == "ACCEPTED"
    mask, names = _eval(_plausible(), PreArm(MISSION, store.section(FsParams)))
    assert mask == 1 << PA_MISSION_INVALID
    assert names[0].startswith("mission invalid: leg[0] goes to") and "FS_DEPTH_MAX_M 20 m" in names[0]
    assert _eval(_plausible(), PreArm(None, FS))[1] == ("mission invalid: no mission loaded",)


def test_a_key_without_its_signing_store_refuses() -> None:
    assert _eval(_plausible(), key_set=True, store_ok=False) == (
        1 << PA_SIGNING_STORE,
        ("signing store missing",),
    )
    assert _eval(_plausible(), key_set=True, store_ok=True)[0] == 0
    assert _eval(_plausible(), key_set=False, store_ok=False)[0] == 0


def test_a_latched_surface_or_abort_fault_refuses_but_a_warning_does_not() -> None:
    mask, names = _eval(_plausible(), latched_faults=int(Fault.CAN_SILENCE))
    assert mask == 1 << PA_FAULT_LATCHED and names == ("fault latched: CAN_SILENCE",)
    assert _eval(_plausible(), latched_faults=int(Fault.GPS_TIMEOUT))[0] == 0


def test_evaluate_allocates_nothing_per_call() -> None:
    import tracemalloc

    pa = PreArm(MISSION, FS)
    si = _plausible()
    pa.evaluate(T, si, 0, False, True, 18.0)
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for _ in range(200):
        pa.evaluate(T, si, 0, False, True, 18.0)
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename") if "prearm" in str(s.traceback))
    assert grown <= 0


def test_the_mission_file_arming_table_is_validated() -> None:
    base = {
        "name": "x",
        "limits": {"max_depth_m": 100.0, "max_duration_s": 600.0},
        "leg": [{"kind": "surface", "interval_s": 10.0}],
    }
    assert parse_mission(base, "m.toml").arm_at_start is None
    assert parse_mission({**base, "arming": {"at_start": "operator"}}, "m.toml").arm_at_start == "operator"
    with pytest.raises(ConfigError, match=r"arming\.at_start.*auto, operator"):
        parse_mission({**base, "arming": {"at_start": "yes"}}, "m.toml")
    with pytest.raises(ConfigError, match=r"arming\.when"):
        parse_mission({**base, "arming": {"at_start": "auto", "when": 1}}, "m.toml")
    assert replace(MISSION).arm_at_start is None  # every stock mission says nothing: the caller's default

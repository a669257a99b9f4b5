"""FlightSoftware end to end on the kinematic toy vehicle: mode sequences of the stock missions, commands,
actuator targets, telemetry, and no allocation per tick."""

from __future__ import annotations

import gc
import io
import math
import sys
from pathlib import Path

import pytest

from firmware_py.core.events import EventId
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.core.results import CommandResult
from firmware_py.events_text import event_text
from protocol.enums import DuvMode
from tests.helpers.toy_vehicle import PAPER_MISSION, StandInController, ToyVehicle, standin_flight_software

MISSIONS = Path(__file__).resolve().parent.parent / "missions"
M = DuvMode


def _names(modes: list[tuple[float, int]]) -> list[str]:
    return [DuvMode(m).name for _, m in modes]


def test_paper_mission_mode_sequence_and_schedule() -> None:
    buf = io.BytesIO()
    fw = standin_flight_software(load_mission(PAPER_MISSION), log_file=buf)
    toy = ToyVehicle(fw)
    modes = toy.run(12000.0)
    assert _names(modes) == [
        "BOOT", "SURFACE", "ARGO_DESCENT", "TO_GLIDE", "GLIDE_DOWN", "GLIDE_UP", "TO_ARGO", "ARGO_ASCENT",
        "SURFACE", "SAFE",
    ]  # fmt: skip
    t0 = fw.sequencer.t0_s
    at = {DuvMode(m).name: t for t, m in modes}
    assert at["TO_GLIDE"] - t0 == pytest.approx(300.0, abs=0.5)  # Eq. 63 schedule, one control period
    assert at["GLIDE_UP"] - t0 == pytest.approx(5000.0, abs=0.5)
    assert at["TO_ARGO"] - t0 == pytest.approx(7000.0, abs=0.5)
    assert fw.sequencer.done and fw.targets.release_drop_weight is False
    texts = [event_text(*e[1:]) for e in fw.events.since(0)]
    assert "mode GLIDE_DOWN -> GLIDE_UP" in texts and any(t.startswith("mission done") for t in texts)
    recs, skipped = read_records(buf.getvalue())
    assert skipped == 0
    ctd = [r for r in recs if r.type is RecordType.CTD]
    assert len(ctd) == pytest.approx(12000.0 / 2.0, abs=1)  # 0.5 Hz for the whole run
    changes = [
        r.fields[2:] for r in recs if r.type is RecordType.EVENT and r.fields[1] == EventId.MODE_CHANGED
    ]
    assert changes[0] == (M.BOOT, M.SURFACE) and changes[-1] == (M.SURFACE, M.SAFE)


def test_glider_course_keeping_goes_vertical_until_10_m_then_glides() -> None:
    fw = standin_flight_software(load_mission(MISSIONS / "glider_course_keeping.toml"))
    toy = ToyVehicle(fw)
    modes: list[tuple[float, int]] = []
    depth_at_transition = depth_at_inflection = lead = math.nan
    while toy.t_s < 30000.0 and fw.mode is not M.SAFE:
        before = fw.mode
        part = toy.run(toy.t_s + 0.5)
        if before is M.ARGO_DESCENT and fw.mode is M.TO_GLIDE:
            depth_at_transition = fw.nav.depth_m
        if before is M.GLIDE_DOWN and fw.mode is M.GLIDE_UP:
            depth_at_inflection = fw.nav.depth_m
            lead = fw.sequencer.inflection_lead_m(fw.nav)
        modes.extend(part[1:])
    assert _names(modes)[:6] == ["SURFACE", "ARGO_DESCENT", "TO_GLIDE", "GLIDE_DOWN", "GLIDE_UP", "TO_ARGO"]
    assert _names(modes)[-3:] == ["ARGO_ASCENT", "SURFACE", "SAFE"]
    assert 10.0 <= depth_at_transition < 11.0
    # at bottom_m within MIS_DEPTH_TOL_M, less the depth the ballast swap still covers (the look-ahead)
    assert 5.0 < lead < 100.0
    assert 998.0 <= depth_at_inflection + lead <= 1001.0
    assert fw.sequencer.yo_count == 0 and fw.sequencer.leg_index == 1
    t = {DuvMode(m).name: tt for tt, m in modes}
    assert t["SAFE"] - t["SURFACE"] == pytest.approx(600.0, abs=1.0)  # the surface leg's interval


def test_argo_dive_parks_at_depth() -> None:
    fw = standin_flight_software(load_mission(MISSIONS / "argo_3500m.toml"))
    toy = ToyVehicle(fw, tau_s=5.0)
    modes = toy.run(20000.0, stop_mode=int(M.ARGO_PARK))
    assert fw.mode is M.ARGO_PARK
    assert 3498.0 <= fw.nav.depth_m <= 3502.0  # parked at the target, within MIS_DEPTH_TOL_M + the lag
    modes += toy.run(30000.0)[1:]
    assert _names(modes) == ["BOOT", "SURFACE", "ARGO_DESCENT", "ARGO_PARK", "ARGO_ASCENT", "SURFACE", "SAFE"]
    t = {DuvMode(m).name: tt for tt, m in modes}
    assert t["ARGO_ASCENT"] - t["ARGO_PARK"] == pytest.approx(600.0, abs=0.5)


def test_operator_commands_return_codes_and_events() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION), auto_start=False)
    toy = ToyVehicle(fw)
    toy.run(5.0)
    assert fw.mode is M.SURFACE
    assert fw.command_set_mode(toy.t_s, int(M.GLIDE_DOWN)) is CommandResult.DENIED
    assert fw.events.since(0)[-1][1] == EventId.REQUEST_REJECTED
    assert fw.command_start_mission(toy.t_s) is CommandResult.ACCEPTED
    assert fw.mode is M.ARGO_DESCENT
    assert fw.command_start_mission(toy.t_s) is CommandResult.DENIED  # not from ARGO_DESCENT
    toy.run(50.0)
    assert fw.command_set_mode(toy.t_s, int(M.ARGO_ASCENT)) is CommandResult.ACCEPTED
    toy.run(400.0)
    assert fw.mode is M.SURFACE  # came up, mission abandoned: waits in SURFACE (an operator's end, not SAFE)
    assert fw.sequencer.done  # that mission is over: starting it again is refused (mission_ready)
    assert fw.command_start_mission(toy.t_s) is CommandResult.TEMPORARILY_REJECTED
    assert fw.command_set_mode(toy.t_s, int(M.SAFE)) is CommandResult.ACCEPTED
    assert fw.command_set_mode(toy.t_s, int(M.SURFACE)) is CommandResult.ACCEPTED
    assert fw.command_abort(toy.t_s) is CommandResult.ACCEPTED and fw.targets.release_drop_weight


def test_targets_stay_in_range_and_controllers_hand_over_bumplessly() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION))
    glide, vertical = fw.glide, fw.vertical
    assert isinstance(glide, StandInController) and isinstance(vertical, StandInController)
    toy = ToyVehicle(fw)
    act = fw.act
    worst = 0.0
    while toy.t_s < 12000.0 and fw.mode is not M.SAFE:
        toy.run(toy.t_s + 10.0)
        tg = fw.targets
        assert act.ACT_MB_MIN_KG <= tg.m_b_kg <= act.ACT_MB_MAX_KG
        assert act.ACT_RMX_MIN_M <= tg.r_mrx_m <= act.ACT_RMX_MAX_M
        assert act.ACT_GAM_MIN_RAD <= tg.gamma_rad <= act.ACT_GAM_MAX_RAD
        worst = max(worst, abs(tg.gamma_dot))
    assert worst <= act.ACT_GAM_RATE
    # one reset per hand-over into each controller: vertical at the start and after the glides, glide once
    assert vertical.resets == 2 and glide.resets == 1
    assert glide.steps > 0 and vertical.steps > 0


def test_telemetry_and_scheduler_counters() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION))
    toy = ToyVehicle(fw)
    toy.run(100.0)
    tm = fw.telemetry
    assert tm.mode == M.ARGO_DESCENT and tm.leg_index == 0
    assert fw.ctl_group.runs == 200  # t = 0 .. 99.5 s at the 0.5 s control period of these tests
    assert tm.ctl_runs == 199 and tm.ctl_slips == 0  # the 1 Hz snapshot at t = 99 s
    assert fw.hk_group.runs == 100 and fw.ctd_group.runs == 50
    assert tm.depth_m > 10.0 and tm.faults_latched == 0


def _alloc_delta(fw_tick: object, warmup: int, count: int) -> int:
    assert callable(fw_tick)
    gc.collect()  # a full collection empties CPython's float/tuple free lists ...
    gc.disable()
    try:
        for _ in range(warmup):  # ... so warm up after it, or the refill shows as ~100 blocks
            fw_tick()
        before = sys.getallocatedblocks()
        for _ in range(count):
            fw_tick()
        return sys.getallocatedblocks() - before
    finally:
        gc.enable()


@pytest.mark.parametrize("kind", ["stand-in", "backstepping", "pid"])
def test_no_allocation_per_tick(kind: str) -> None:
    mission = load_mission(PAPER_MISSION)
    log = io.BytesIO()
    fw = standin_flight_software(mission, ctl_period_s=0.1, log_file=log) if kind == "stand-in" else None
    if fw is None:
        from dataclasses import replace

        fw = build_flight_software(replace(mission, controller=kind), log_file=log)
    toy = ToyVehicle(fw)
    toy.run(2000.0, dt_s=0.1, stop_mode=int(M.GLIDE_DOWN))  # into the glide
    assert fw.mode is M.GLIDE_DOWN

    def one() -> None:
        toy.publish()
        fw.tick(toy.t_s)
        toy.step(0.1)

    # warm-up: every group, the log and CPython's adaptive interpreter caches (a one-off ~100 blocks)
    delta = _alloc_delta(one, warmup=2000, count=10_000)
    assert fw.mode is M.GLIDE_DOWN
    assert abs(delta) <= 5, delta  # ~0: a few interpreter-internal blocks at most
    log.seek(0)
    log.truncate()  # the log is the only thing that grows (in the file, not in memory blocks of ours)


def test_glide_envelope_keeps_the_eccentric_mass_under_the_axis() -> None:
    fw = standin_flight_software(load_mission(PAPER_MISSION), ctl_period_s=0.1)
    toy = ToyVehicle(fw)
    toy.run(2000.0, dt_s=0.1, stop_mode=int(M.GLIDE_DOWN))
    glide = fw.glide
    assert isinstance(glide, StandInController)
    glide.gamma_goal_rad = math.pi  # a controller that tries to rotate the mass over the top
    toy.run(toy.t_s + 60.0, dt_s=0.1)
    assert fw.mode is M.GLIDE_DOWN
    assert fw.targets.gamma_rad == pytest.approx(fw.act.ACT_GAM_GLIDE)
    assert fw.targets.gamma_dot == 0.0  # the applied rate, after the clamp

"""The vehicle's mission protocol (firmware_py/mavlink/mission_protocol.py) against a ground-side transfer.

Pins: download returns the items of the mission flying; an upload disarmed flies at once, armed is staged
and swapped at the next surfacing; a refused upload (the same rules as ``duv mission check``) is a MISSION_ACK
error plus a STATUSTEXT naming the rule and changes nothing; a partial upload (the ground goes silent) times
out and changes nothing; CLEAR_ALL, SET_CURRENT, MISSION_ITEM_REACHED and the fence; the transfer survives a
lossy link (seeded), and the vehicle reports which mission version runs (DUV_MISSION_STATE).
"""

from __future__ import annotations

import dataclasses
import random
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.core.mission import (
    CMD_GLIDE_LEG,
    GlideLeg,
    MissionItem,
    load_mission,
    mission_id_of,
    mission_to_items,
    tidy_items,
)
from firmware_py.mavlink.mission_protocol import ITEM_RETRIES, ITEM_TIMEOUT_S, STATE_PERIOD_S, fence_problem
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MISSION, MOD, Bench
from tests.helpers.mission_compare import first_difference, same
from tools.gcs.mission_client import MissionTransfer

SHALLOW = MISSION.parent / "shallow_yo.toml"
FENCE = MOD.MAV_MISSION_TYPE_FENCE


def _bench(armed: bool) -> Bench:
    bench = Bench()
    if armed:
        bench.boot_to_surface()
    else:
        bench.run(1.0)
    bench.ground.received.clear()
    return bench


def _transfer(
    bench: Bench,
    items: tuple[MissionItem, ...] | None,
    mission_type: int = 0,
    loss: float = 0.0,
    seed: int = 1,
    max_s: float = 300.0,
) -> MissionTransfer:
    """Run one transfer against the bench; ``loss``: the share of datagrams dropped, each way (seeded)."""
    rng = random.Random(seed)
    g = bench.ground

    def send(msg: Any) -> None:
        if rng.random() >= loss:
            g.send(msg)

    tr = MissionTransfer(send, g.mav, items, mission_type=mission_type)
    tr.start(bench.t_s)
    for _ in range(round(max_s / 0.1)):
        for m in bench.step():
            if rng.random() >= loss:
                tr.handle(m, bench.t_s)
        tr.poll(bench.t_s)
        if tr.done:
            break
    return tr


def _state(bench: Bench) -> Any:
    """The vehicle's latest DUV_MISSION_STATE (waiting one period for the periodic one)."""
    return bench.ground.of("DUV_MISSION_STATE", bench.run(STATE_PERIOD_S))[-1]


def test_download_returns_the_mission_flying() -> None:
    bench = _bench(armed=True)
    tr = _transfer(bench, None)
    assert tr.result == MOD.MAV_MISSION_ACCEPTED
    want = tidy_items(mission_to_items(bench.fw.mission))  # type: ignore[arg-type]
    assert same(tr.items, want), first_difference(tr.items, want)
    assert _state(bench).running_id == mission_id_of(tr.items) == bench.fw.mission_id


def test_upload_while_disarmed_flies_at_once() -> None:
    bench = _bench(armed=False)
    new = load_mission(SHALLOW)
    items = mission_to_items(new)
    tr = _transfer(bench, items)
    assert tr.result == MOD.MAV_MISSION_ACCEPTED, tr.texts
    assert bench.fw.mission is not None and same(bench.fw.mission.legs, new.legs)
    assert bench.fw.mission_id == mission_id_of(items) and bench.fw.staged_mission_id == 0
    bench.run(0.2)
    assert _state(bench).running_id == mission_id_of(items)
    assert any("accepted: flying" in t for t in tr.texts)


def test_upload_while_armed_is_staged_until_the_surfacing() -> None:
    bench = _bench(armed=True)
    old = bench.fw.mission
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    bench.run(0.5)
    assert bench.mode() is DuvMode.ARGO_DESCENT
    bench.depth_m = 30.0
    bench.run(5.0)
    new = load_mission(SHALLOW)
    items = mission_to_items(new)
    tr = _transfer(bench, items)
    assert tr.result == MOD.MAV_MISSION_ACCEPTED
    assert bench.fw.mission is old and bench.fw.staged_mission_id == mission_id_of(items)  # not half-way
    assert any("staged" in t for t in tr.texts)
    down = _transfer(bench, None)  # the plan on the vehicle: the staged one
    assert same(down.items, tidy_items(items))
    # the vehicle surfaces (an operator ascent): the new plan flies from its first leg
    bench.fw.command_set_mode(bench.t_s, DuvMode.ARGO_ASCENT)
    bench.depth_m = 0.3
    for _ in range(600):
        bench.step()
        if bench.fw.mission_id == mission_id_of(items):
            break
    assert bench.fw.mission is not None and same(bench.fw.mission.legs, new.legs)
    assert bench.fw.staged_mission_id == 0 and bench.fw.sequencer.started
    assert bench.fw.sequencer.leg_index == 0


def test_refused_upload_names_the_rule_and_changes_nothing() -> None:
    bench = _bench(armed=True)
    before = (bench.fw.mission, bench.fw.mission_id)
    items = list(mission_to_items(load_mission(SHALLOW)))
    k = next(i for i, it in enumerate(items) if it.command == CMD_GLIDE_LEG)
    items[k] = dataclasses.replace(items[k], param2=items[k].param1 - 1.0)  # bottom above top
    tr = _transfer(bench, tuple(items))
    assert tr.result == MOD.MAV_MISSION_INVALID
    assert any("Mission refused" in t and "bottom_m" in t for t in tr.texts), tr.texts
    assert (bench.fw.mission, bench.fw.mission_id) == before and bench.fw.staged_mission_id == 0
    unknown = (items[0], MissionItem(31999, 2))
    assert _transfer(bench, unknown).result == MOD.MAV_MISSION_UNSUPPORTED
    assert (bench.fw.mission, bench.fw.mission_id) == before


def test_partial_upload_times_out_and_changes_nothing() -> None:
    bench = _bench(armed=False)
    before = (bench.fw.mission, bench.fw.mission_id)
    items = mission_to_items(load_mission(SHALLOW))
    g = bench.ground
    g.send(g.mav.mission_count_encode(1, 1, len(items), 0))
    answered = 0
    msgs: list[Any] = []
    for _ in range(round((ITEM_TIMEOUT_S * (ITEM_RETRIES + 2)) / 0.1)):
        for m in bench.step():
            msgs.append(m)
            if m.get_type() == "MISSION_REQUEST_INT" and answered < 2 and m.seq == answered:
                it = items[m.seq]
                g.send(
                    g.mav.mission_item_int_encode(
                        1,
                        1,
                        m.seq,
                        it.frame,
                        it.command,
                        0,
                        1,
                        it.param1,
                        it.param2,
                        it.param3,
                        it.param4,
                        it.x,
                        it.y,
                        it.z,
                        0,
                    )
                )
                answered += 1
    acks = g.of("MISSION_ACK", msgs)
    assert [a.type for a in acks] == [MOD.MAV_MISSION_OPERATION_CANCELLED]
    assert len([m for m in msgs if m.get_type() == "MISSION_REQUEST_INT" and m.seq == 2]) == ITEM_RETRIES + 1
    assert (bench.fw.mission, bench.fw.mission_id) == before


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_upload_over_a_link_losing_30_percent_each_way(seed: int) -> None:
    bench = _bench(armed=False)
    items = mission_to_items(load_mission(MISSION))
    tr = _transfer(bench, items, loss=0.3, seed=seed)
    assert tr.result == MOD.MAV_MISSION_ACCEPTED
    assert bench.fw.mission_id == mission_id_of(items)


def test_clear_all_disarmed_clears_armed_is_denied() -> None:
    bench = _bench(armed=True)
    g = bench.ground
    g.send(g.mav.mission_clear_all_encode(1, 1, 0))
    assert [a.type for a in g.of("MISSION_ACK", bench.run(0.2))] == [MOD.MAV_MISSION_DENIED]
    assert bench.fw.mission is not None
    bench.fw.command_disarm(bench.t_s)
    g.send(g.mav.mission_clear_all_encode(1, 1, 0))
    assert [a.type for a in g.of("MISSION_ACK", bench.run(0.2))] == [MOD.MAV_MISSION_ACCEPTED]
    assert bench.fw.mission is None and bench.fw.mission_id == 0
    assert _transfer(bench, None).items == []


def test_set_current_at_the_surface_and_item_reached() -> None:
    bench = _bench(armed=False)
    g = bench.ground
    cc = load_mission(MISSION.parent / "current_crossing.toml")  # argo, surface 120 s, argo, surface, ...
    items = mission_to_items(cc)
    assert _transfer(bench, items).result == MOD.MAV_MISSION_ACCEPTED
    g.send(g.mav.mission_set_current_encode(1, 1, 3))  # not running: refused with a reason
    assert any("SET_CURRENT" in m.text for m in g.of("STATUSTEXT", bench.run(0.2)))
    bench.fw.command_arm(bench.t_s, force=True)
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    bench.run(1.0)
    assert bench.mode() is DuvMode.ARGO_DESCENT
    bench.depth_m = 101.0  # at the profile depth (once the depth filter follows): up again
    bench.run(6.0)
    assert bench.mode() is DuvMode.ARGO_ASCENT
    bench.depth_m = 0.3
    msgs: list[Any] = []
    for _ in range(300):
        msgs += bench.step()
        if bench.mode() is DuvMode.SURFACE:
            break
    msgs += bench.run(1.0)
    assert bench.mode() is DuvMode.SURFACE and bench.fw.sequencer.leg_index == 1  # the surface leg
    assert [m.seq for m in g.of("MISSION_ITEM_REACHED", msgs)] == [1]  # leg 0's item
    seqs = [i for i, it in enumerate(items) if it.command in (31101, 31102, 31103)]
    g.send(g.mav.mission_set_current_encode(1, 1, seqs[3]))  # jump to leg 3 (the second surface leg)
    msgs = bench.run(0.3)
    assert bench.fw.sequencer.leg_index == 3 and bench.mode() is DuvMode.SURFACE
    assert any("leg 3 next" in m.text for m in g.of("STATUSTEXT", msgs))
    g.send(g.mav.mission_set_current_encode(1, 1, 999))  # no such item: refused, nothing moves
    msgs = bench.run(0.3)
    assert (
        any("no such item" in m.text for m in g.of("STATUSTEXT", msgs)) and bench.fw.sequencer.leg_index == 3
    )


def test_fence_items_are_stored_and_served() -> None:
    bench = _bench(armed=True)
    poly = MOD.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
    square = ((44.0, 9.0), (44.1, 9.0), (44.1, 9.1), (44.0, 9.1))
    vertices = [MissionItem(poly, 5, 4.0, 0, 0, 0, round(a * 1e7), round(o * 1e7), 0.0) for a, o in square]
    circle = MissionItem(MOD.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, 5, 200.0, 0, 0, 0, 440500000, 90500000, 0.0)
    fence = (*vertices, circle)
    assert fence_problem(fence) == ""
    assert _transfer(bench, fence, mission_type=FENCE).result == MOD.MAV_MISSION_ACCEPTED
    assert same(_transfer(bench, None, mission_type=FENCE).items, fence)
    assert _state(bench).fence_id == mission_id_of(fence)
    bad = fence[:2]  # a polygon of 4 with 2 vertices
    assert "polygon" in fence_problem(bad)
    assert _transfer(bench, bad, mission_type=FENCE).result == MOD.MAV_MISSION_INVALID
    assert same(_transfer(bench, None, mission_type=FENCE).items, fence)  # the refused one changed nothing


def test_items_round_trip_every_stock_mission_leg_for_leg() -> None:
    from firmware_py.core.mission import mission_from_items

    for path in sorted(MISSION.parent.glob("*.toml")):
        if "network_trial" in path.name:
            continue  # fleet files
        m = load_mission(path)
        back = mission_from_items(mission_to_items(m), "items")
        assert same(back.legs, m.legs), (path, first_difference(back.legs, m.legs))
        assert back.limits == m.limits and back.controller == m.controller, path
        assert any(isinstance(leg, GlideLeg) for leg in m.legs) or path.name.startswith(("argo", "hil"))


def test_retasking_at_a_surfacing_over_the_surface_link_losing_30_percent() -> None:
    """The dive's CTD backlog queues at the surface; the mission protocol's frames go first (linkmodel's
    control class), so the new plan flies seconds after the link comes up, not minutes (the failure it fixes
    is shown with the class off)."""
    from tests.helpers.retask import retask
    from tools.gcs.linkmodel import SurfaceLinkConfig

    for seed in (1, 2, 3):
        r = retask(seed)
        assert r.seconds < 30.0 and r.result == 0, r
    slow = retask(1, priority=False)
    # behind the dive's ~300 CTD samples (~13 kB) every item request timed out: the plan flew only after the
    # backlog had drained at 300 B/s (it was > 120 s while the link's telemetry snapshot never ended and
    # took ~60 % of the budget; tests/test_surface_link_snapshot.py)
    assert slow.backlog_bytes > 10_000
    assert slow.seconds > slow.backlog_bytes / SurfaceLinkConfig().bytes_per_s, slow


def test_the_same_plan_uploaded_again_restarts_nothing() -> None:
    bench = _bench(armed=True)
    items = mission_to_items(bench.fw.mission)  # type: ignore[arg-type]
    before = bench.fw.missions_swapped
    tr = _transfer(bench, items)
    assert tr.result == MOD.MAV_MISSION_ACCEPTED and any("already on board" in t for t in tr.texts)
    assert bench.fw.staged_mission_id == 0 and bench.fw.missions_swapped == before


def test_idle_service_and_the_staging_check_allocate_nothing() -> None:
    """The per-call path with nothing due (no upload, no state due) and the core's per-tick staging check."""
    import tracemalloc

    bench = _bench(armed=True)
    mp = bench.endpoint.missions
    mp.service(bench.t_s)
    t = bench.t_s + 0.01
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for k in range(2000):
        mp.service(t + k * 1e-6)  # within one STATE_PERIOD_S: nothing due
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    blocks = sum(d.count_diff for d in after.compare_to(before, "filename"))
    assert abs(blocks) <= 5, blocks  # as tests/test_navigation.py: nothing kept per call
    assert not bench.fw._staged_pending  # the core's check is one attribute read per tick when idle


_F32 = st.one_of(st.floats(width=32), st.sampled_from([0.0, 1.0, 50.0, -30.0, 0.35]))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.sampled_from([31100, 31101, 31102, 31103, 31104, 31105, 16, 0, 31999]),
            st.sampled_from([0, 2, 5, 7]),
            _F32,
            _F32,
            _F32,
            _F32,
            st.integers(-(2**31), 2**31 - 1),
            st.integers(-(2**31), 2**31 - 1),
            _F32,
        ),
        min_size=1,
        max_size=8,
    )
)
def test_any_uploaded_items_never_raise_and_fly_only_when_valid(raw: list[tuple[Any, ...]]) -> None:
    from firmware_py.core.mission import mission_from_items, tidy_items
    from userinput.errors import ConfigError

    bench = _bench(armed=False)
    before = bench.fw.mission_id
    items = tuple(MissionItem(*r) for r in raw)
    tr = _transfer(bench, items, max_s=30.0)
    try:
        mission_from_items(tidy_items(items), "x")
        valid = True
    except ConfigError:
        valid = False
    assert tr.result == (MOD.MAV_MISSION_ACCEPTED if valid else tr.result)
    if valid:
        assert bench.fw.mission_id == mission_id_of(items)
    else:
        assert tr.result != MOD.MAV_MISSION_ACCEPTED and bench.fw.mission_id == before


def test_duv_gcs_mission_download_and_upload(tmp_path: Any, capsys: Any) -> None:
    import argparse

    from firmware_py.mavlink.endpoint import MavlinkEndpoint
    from firmware_py.udp_link import memory_link_pair
    from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
    from tools.cli.gcs_cmd import run_mission
    from tools.gcs import Client, GroundStation
    from tools.mission_convert import load_plan_file

    fw = paper_flight_software()
    veh, gnd = memory_link_pair()
    ep = MavlinkEndpoint(fw, veh)
    t = [0.0]

    def step() -> None:
        t[0] = round(t[0] + 0.1, 6)
        feed_sensors(fw, t[0])
        fw.tick(t[0])
        ep.service(t[0])

    client = Client(GroundStation(gnd), clock=lambda: t[0], pump=step)
    for _ in range(10):
        step()
    out = tmp_path / "dl.plan"
    args = argparse.Namespace(mission_action="download", file=str(out), timeout=3.0)
    assert run_mission(args, client) == 0
    assert same(load_plan_file(out).legs, fw.mission.legs, rel=1e-6)  # type: ignore[union-attr]
    up = argparse.Namespace(mission_action="upload", file=str(SHALLOW), timeout=3.0)
    assert run_mission(up, client) == 0 and "ACCEPTED" in capsys.readouterr().out
    assert fw.mission_id == mission_id_of(mission_to_items(load_mission(SHALLOW)))  # disarmed: at once
    bad = tmp_path / "bad.toml"
    bad.write_text(SHALLOW.read_text().replace("bottom_m = 700.0", "bottom_m = 7000.0"))
    from userinput.errors import ConfigError

    with pytest.raises(ConfigError, match="bottom_m"):  # bad input is found before the link (exit 2)
        run_mission(argparse.Namespace(mission_action="upload", file=str(bad), timeout=3.0), client)

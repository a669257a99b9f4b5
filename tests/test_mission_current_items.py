"""MISSION_CURRENT in item numbers and MAV_CMD_DO_SET_MISSION_CURRENT (issue 29, item 2's remainder).

A standard ground station highlights MISSION_CURRENT.seq in the plan it downloaded, so seq must be an item
number: the leg item of the leg being flown, total the item count (wave 3 sent the leg index and the leg
count; a GCS then highlighted item N for leg N). The leg index stays in DUV_MODE_DETAIL.leg_index.
MAV_CMD_DO_SET_MISSION_CURRENT follows MISSION_SET_CURRENT's rules (at the surface between legs, an item of
the plan flying) and emits MISSION_CURRENT whether or not the item changed. Pins: seq/total/mission_mode
through a mission start, a leg change and a jump; the command ACCEPTED and DENIED (no such item, a fraction,
under way) with the vehicle unmoved on a refusal.
"""

from __future__ import annotations

from typing import Any

from firmware_py.core.mission import leg_item_seqs, load_mission, mission_to_items, tidy_items
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MISSION, MOD, Bench
from tests.test_mission_protocol import _transfer

CMD = MOD.MAV_CMD_DO_SET_MISSION_CURRENT


def _acks(msgs: list[Any]) -> list[int]:
    return [m.result for m in msgs if m.get_type() == "COMMAND_ACK" and m.command == CMD]


def _current(msgs: list[Any]) -> Any:
    mc = [m for m in msgs if m.get_type() == "MISSION_CURRENT"]
    assert mc, "no MISSION_CURRENT"
    return mc[-1]


def test_mission_current_speaks_items_and_the_command_jumps_like_the_message() -> None:
    bench = Bench()
    bench.run(1.0)
    g = bench.ground
    items = tidy_items(mission_to_items(load_mission(MISSION.parent / "current_crossing.toml")))
    assert _transfer(bench, items).result == MOD.MAV_MISSION_ACCEPTED
    seqs = leg_item_seqs(items)
    assert len(seqs) >= 4 and seqs != tuple(range(len(seqs)))  # items and legs differ: the test can tell
    mc = _current(bench.run(1.5))
    assert (mc.seq, mc.total, mc.mission_mode) == (seqs[0], len(items), 2)  # held, not flown
    g.command(CMD, seqs[1])  # not running: refused, with MISSION_CURRENT anyway
    msgs = bench.run(0.3)
    assert _acks(msgs) == [MOD.MAV_RESULT_DENIED] and _current(msgs).seq == seqs[0]
    bench.fw.command_arm(bench.t_s, force=True)
    g.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    msgs = bench.run(1.0)
    assert bench.mode() is DuvMode.ARGO_DESCENT
    mc = _current(msgs)
    assert (mc.seq, mc.mission_state, mc.mission_mode) == (seqs[0], MOD.MISSION_STATE_ACTIVE, 1)
    g.command(CMD, seqs[2])  # under way: a jump would cut the leg half-way
    assert _acks(bench.run(0.3)) == [MOD.MAV_RESULT_DENIED] and bench.fw.sequencer.leg_index == 0
    bench.depth_m = 101.0
    bench.run(6.0)
    bench.depth_m = 0.3
    msgs = []
    for _ in range(300):
        msgs += bench.step()
        if bench.mode() is DuvMode.SURFACE:
            break
    msgs += bench.run(1.0)
    assert bench.fw.sequencer.leg_index == 1
    assert _current(msgs).seq == seqs[1]  # the surface leg's item, not "1"
    assert [m.leg_index for m in msgs if m.get_type() == "DUV_MODE_DETAIL"][-1] == 1  # the leg index
    g.command(CMD, 999)  # no such item (within the validator's range): DENIED with the reason
    msgs = bench.run(0.3)
    assert _acks(msgs) == [MOD.MAV_RESULT_DENIED] and bench.fw.sequencer.leg_index == 1
    assert any("no such item" in m.text for m in msgs if m.get_type() == "STATUSTEXT")
    g.command(CMD, seqs[3] + 0.5)  # a fraction: the validator refuses it
    assert _acks(bench.run(0.3)) == [MOD.MAV_RESULT_DENIED] and bench.fw.sequencer.leg_index == 1
    g.command(CMD, seqs[3])
    msgs = bench.run(0.3)
    assert _acks(msgs) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.fw.sequencer.leg_index == 3 and bench.mode() is DuvMode.SURFACE
    mc = _current(msgs)
    assert (mc.seq, mc.total) == (seqs[3], len(items))

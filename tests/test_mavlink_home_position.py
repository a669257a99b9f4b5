"""HOME_POSITION: the first accepted GPS fix, on MAV_CMD_GET_HOME_POSITION and REQUEST_MESSAGE 242.

MAVProxy's ``wp`` module sends MAV_CMD_GET_HOME_POSITION every 2 s of wall time until it has a HOME_POSITION;
answered UNSUPPORTED, its requests queued for a whole dive and their ACKs filled the next surfacing
(docs/gcs.md). GIVEN the endpoint on an in-memory link, WHEN the ground asks before the first fix, THEN the
answer is TEMPORARILY_REJECTED with no STATUSTEXT (one per request would flood the link); WHEN it asks after
it, THEN the ACK is ACCEPTED and one HOME_POSITION follows, at the first fix even after a later fix moved the
dead reckoning's origin.
"""

from __future__ import annotations

from typing import Any

import pytest

from tests.helpers import mavlink_bench
from tests.helpers.mavlink_bench import MOD, SURFACE_LAT_DEG, SURFACE_LON_DEG, Bench

GET_HOME = MOD.MAV_CMD_GET_HOME_POSITION


def _acks(msgs: list[Any], cmd: int) -> list[int]:
    return [int(m.result) for m in msgs if m.get_type() == "COMMAND_ACK" and m.command == cmd]


def test_before_the_first_fix_the_home_is_temporarily_rejected_without_a_text() -> None:
    bench = Bench()
    bench.ground.command(GET_HOME)
    msgs = bench.step()  # t = 0: BOOT, the estimator has no fix yet
    assert bench.fw.estimator.has_fix is False
    assert _acks(msgs, GET_HOME) == [MOD.MAV_RESULT_TEMPORARILY_REJECTED]
    assert bench.ground.of("HOME_POSITION", msgs) == []
    # boot's own events go out as texts; none is about the home
    assert not any("home" in m.text.lower() for m in bench.ground.of("STATUSTEXT", msgs))
    bench.ground.command(MOD.MAV_CMD_REQUEST_MESSAGE, MOD.MAVLINK_MSG_ID_HOME_POSITION)
    msgs = bench.step()
    assert _acks(msgs, MOD.MAV_CMD_REQUEST_MESSAGE) == [MOD.MAV_RESULT_TEMPORARILY_REJECTED]
    assert any("no home yet" in m.text for m in bench.ground.of("STATUSTEXT", msgs))  # one explicit request


@pytest.mark.parametrize("by_request_message", [False, True], ids=["get_home_position", "request_message"])
def test_after_the_first_fix_one_home_position_follows_the_ack(by_request_message: bool) -> None:
    bench = Bench()
    bench.boot_to_surface()
    bench.run(1.0)  # the first fix is taken as BOOT ends
    assert bench.fw.estimator.has_fix
    bench.ground.received.clear()
    if by_request_message:
        cmd = MOD.MAV_CMD_REQUEST_MESSAGE
        bench.ground.command(cmd, MOD.MAVLINK_MSG_ID_HOME_POSITION)
    else:
        cmd = GET_HOME
        bench.ground.command(cmd)
    msgs = bench.step()
    kinds = [m.get_type() for m in msgs]
    assert _acks(msgs, cmd) == [MOD.MAV_RESULT_ACCEPTED]
    assert kinds.count("HOME_POSITION") == 1 and kinds.index("COMMAND_ACK") < kinds.index("HOME_POSITION")
    home = bench.ground.of("HOME_POSITION", msgs)[0]
    assert (home.latitude, home.longitude) == (round(SURFACE_LAT_DEG * 1e7), round(SURFACE_LON_DEG * 1e7))
    assert home.altitude == 0 and (home.x, home.y, home.z) == (0.0, 0.0, 0.0)
    assert list(home.q) == [1.0, 0.0, 0.0, 0.0]
    assert home.time_usec == round(bench.t_s * 1e6)
    assert bench.endpoint.counters.cmds_accepted >= 1


def test_the_home_stays_at_the_first_fix_when_a_later_fix_moves_the_origin(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    bench = Bench()
    bench.boot_to_surface()
    bench.run(1.0)
    accepted = bench.fw.estimator.gps_accepted
    assert accepted >= 1
    # the receiver now reports 5.6 m further north (within a fix's own error: accepted, no jump)
    monkeypatch.setattr(mavlink_bench, "SURFACE_LAT_DEG", SURFACE_LAT_DEG + 5e-5)
    bench.run(2.0)
    est = bench.fw.estimator
    assert est.gps_accepted > accepted and est.ref_lat_deg == SURFACE_LAT_DEG + 5e-5
    bench.ground.received.clear()
    bench.ground.command(GET_HOME)
    home = bench.ground.of("HOME_POSITION", bench.step())[0]
    assert home.latitude == round(SURFACE_LAT_DEG * 1e7)  # the first fix, not the last
    # the home in the local frame, whose origin is the last fix: 5.6 m south of it
    assert home.x == pytest.approx(-5e-5 * 111194.9, rel=1e-4) and home.y == pytest.approx(0.0, abs=1e-9)

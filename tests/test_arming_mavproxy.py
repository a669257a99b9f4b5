"""Interop: MAVProxy's ``arm throttle`` and ``disarm`` (a ground station nobody here wrote) on our endpoint.

GIVEN the paper mission's flight software waiting for the operator behind the MAVLink endpoint on a UdpLink,
stepped in simulated time, with its CTD silent, and MAVProxy headless with its ``arm`` module repeating
``arm throttle`` every 2 s and ``disarm`` every 5 s, WHEN the first arms are refused and the CTD then
speaks, THEN MAVProxy's tlog holds its COMMAND_LONG ARM_DISARM (p1 1 p2 0, and p1 0), our DENIED ACK with
the "PreArm: CTD silent" STATUSTEXT, an ACCEPTED ACK, and MAVProxy's console says ARMED and then DISARMED,
read from our HEARTBEAT's base_mode. Bounded at 45 s of wall time.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import pytest

from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from tests.helpers.mavlink_bench import MISSION, feed_sensors
from tests.helpers.mavproxy import Mavproxy, start_mavproxy, vehicle_messages

WALL_LIMIT_S = 45.0
ARM_DISARM = 400

pytestmark = [
    pytest.mark.slow,  # an external ground-station process, up to WALL_LIMIT_S of wall time
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy is not installed"),
]


def _done(gcs: Mavproxy, fw_armed_seen: bool) -> bool:
    text = gcs.text()
    return fw_armed_seen and "ARMED" in text and "DISARMED" in text and bool(vehicle_messages(gcs.tlog))


def test_mavproxy_arms_and_disarms_and_shows_our_armed_state(tmp_path: Path) -> None:
    fw = build_flight_software(load_mission(MISSION), auto_start=False, arm_at_start="operator")
    t_s = 0.0
    ctd_on = False
    armed_seen = False
    disarmed_after = False
    repeats = "--cmd=repeat add 2 arm throttle; repeat add 5 disarm"
    with start_mavproxy(tmp_path, "misc,arm", repeats) as gcs, gcs.link() as link:
        endpoint = MavlinkEndpoint(fw, link)
        for _ in gcs.rounds(WALL_LIMIT_S):
            for _ in range(10):  # one simulated second per round
                t_s = round(t_s + 0.1, 6)
                feed_sensors(fw, t_s)
                if ctd_on:
                    si = fw.inputs
                    si.ctd_pres_dbar, si.ctd_temp_c, si.ctd_cond_s_m = si.pressure_dbar, 25.0, 5.0
                    si.t_ctd_s = t_s
                fw.tick(t_s)
                endpoint.service(t_s)
                armed_seen = armed_seen or fw.armed
                disarmed_after = disarmed_after or (armed_seen and not fw.armed)
            if not ctd_on and endpoint.counters.cmds_denied >= 1:
                ctd_on = True  # the refusal is on the wire: now let the checks pass
            if disarmed_after and int(t_s) % 3 == 0 and _done(gcs, armed_seen):
                break
        gcs.assert_running()
    tlog = gcs.tlog
    text = gcs.text()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    assert armed_seen and disarmed_after, text[-2000:]
    i_armed = text.find("ARMED\n")
    assert i_armed >= 0 and "DISARMED" in text[i_armed:], text[-2000:]  # MAVProxy read base_mode's flag
    seen = vehicle_messages(tlog)
    acks = [a for a in seen.get("COMMAND_ACK", []) if a.command == ARM_DISARM]
    assert {0, 2} <= {int(a.result) for a in acks}  # ACCEPTED and DENIED, as MAVProxy received them
    texts = [str(t.text) for t in seen.get("STATUSTEXT", [])]
    assert "PreArm: CTD silent" in texts
    sent: list[Any] = [
        m for m in vehicle_messages(tlog, system_id=255).get("COMMAND_LONG", []) if m.command == ARM_DISARM
    ]
    assert (1.0, 0.0) in {(m.param1, m.param2) for m in sent}  # `arm throttle`: what the validator accepts
    assert any(m.param1 == 0.0 for m in sent)  # `disarm`
    assert any(hb.base_mode & 128 for hb in seen["HEARTBEAT"])  # MAV_MODE_FLAG_SAFETY_ARMED on the wire

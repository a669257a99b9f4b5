"""MAVProxy 1.8.75's ``wp`` module (nobody here wrote it) gets its home and stops asking for it.

The module sends MAV_CMD_GET_HOME_POSITION every 2 s of wall time until a HOME_POSITION is in its
``master.messages``. Answered UNSUPPORTED, it never stopped; over the surface link its requests queued while
the hull was down and their ~30 COMMAND_ACKs filled the next surfacing (docs/gcs.md). GIVEN the vehicle's
MavlinkEndpoint stepped in simulated time (a GPS fix at the surface from BOOT's end) and MAVProxy headless
with ``wp`` loaded, THEN its tlog holds a HOME_POSITION from system 1 at the fix, an ACCEPTED answer to
GET_HOME_POSITION, and at most one more request from MAVProxy after the home arrived (one may be in flight)
over the next 8 s of wall time, where the module would have sent four.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import pytest

from firmware_py.mavlink.endpoint import MavlinkEndpoint
from tests.helpers.mavlink_bench import (
    MOD,
    SURFACE_LAT_DEG,
    SURFACE_LON_DEG,
    fly_second,
    paper_flight_software,
)
from tests.helpers.mavproxy import start_mavproxy, vehicle_messages

WALL_LIMIT_S = 30.0
#: Wall time flown on after the home arrived: four of the module's 2 s periods.
AFTER_HOME_S = 8.0
GCS_SYSTEM_ID = 255  # MAVProxy's own

pytestmark = [
    pytest.mark.slow,  # an external ground-station process, up to WALL_LIMIT_S of wall time
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed"),
]


def test_mavproxy_wp_module_gets_the_home_and_stops_requesting_it(tmp_path: Path) -> None:
    fw = paper_flight_software()
    t_s = 0.0
    home_seen_at: float | None = None
    with start_mavproxy(tmp_path, "wp") as gcs, gcs.link() as link:
        endpoint = MavlinkEndpoint(fw, link)
        for _ in gcs.rounds(WALL_LIMIT_S):  # one simulated second per round
            t_s = fly_second(fw, endpoint, t_s)
            if home_seen_at is None and vehicle_messages(gcs.tlog).get("HOME_POSITION"):
                home_seen_at = time.monotonic()
            if home_seen_at is not None and time.monotonic() - home_seen_at >= AFTER_HOME_S:
                break
        gcs.assert_running()
    assert home_seen_at is not None, f"no HOME_POSITION in MAVProxy's tlog: {gcs.text()[-2000:]}"
    assert time.monotonic() - home_seen_at >= AFTER_HOME_S, "the wall-time limit ended the run early"
    ours = vehicle_messages(gcs.tlog)
    home = ours["HOME_POSITION"][0]
    assert (home.latitude, home.longitude) == (round(SURFACE_LAT_DEG * 1e7), round(SURFACE_LON_DEG * 1e7))
    results = {int(a.result) for a in ours["COMMAND_ACK"] if a.command == MOD.MAV_CMD_GET_HOME_POSITION}
    assert MOD.MAV_RESULT_ACCEPTED in results and MOD.MAV_RESULT_UNSUPPORTED not in results
    asks = [
        m
        for m in vehicle_messages(gcs.tlog, GCS_SYSTEM_ID).get("COMMAND_LONG", [])
        if m.command == MOD.MAV_CMD_GET_HOME_POSITION
    ]
    assert asks, "MAVProxy's wp module never asked (is the module loaded?)"
    t_home = home._timestamp  # the tlog's own clock (MAVProxy's wall time when it logged the message)
    after = [m for m in asks if m._timestamp > t_home]
    assert len(after) <= 1, [round(m._timestamp - t_home, 2) for m in after]

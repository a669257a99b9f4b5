"""Interoperability: MAVProxy (a real ground station nobody here wrote) against the firmware endpoint.

GIVEN the vehicle's MavlinkEndpoint on a UdpLink sending to 127.0.0.1:PORT, stepped in simulated time, WHEN
MAVProxy runs headless (``--daemon --non-interactive``, no modules) listening there with a telemetry log,
THEN MAVProxy detects the vehicle and its tlog (read back with pymavlink) holds HEARTBEAT (MAV_TYPE_GENERIC,
the firmware's mode number), ATTITUDE and GLOBAL_POSITION_INT from system 1. Bounded at 25 s of wall time.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import pytest

from firmware_py.mavlink.endpoint import MavlinkEndpoint
from tests.helpers.mavlink_bench import fly_second, paper_flight_software
from tests.helpers.mavproxy import start_mavproxy, vehicle_messages

WALL_LIMIT_S = 25.0
MAV_TYPE_GENERIC = 0
WANTED = ("HEARTBEAT", "ATTITUDE", "GLOBAL_POSITION_INT")

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy is not installed (pip install mavproxy)"
)


@pytest.mark.slow  # an external ground-station process, up to WALL_LIMIT_S of wall time
def test_mavproxy_sees_heartbeat_attitude_and_position(tmp_path: Path) -> None:
    fw = paper_flight_software()
    modes_sent: set[int] = set()
    t_s = 0.0
    seen: dict[str, list[Any]] = {}
    with start_mavproxy(tmp_path, "") as gcs, gcs.link() as link:
        endpoint = MavlinkEndpoint(fw, link)
        for _ in gcs.rounds(WALL_LIMIT_S):  # one simulated second per round
            t_s = fly_second(fw, endpoint, t_s, lambda: modes_sent.add(int(fw.mode)))
            if int(t_s) % 5 == 0:
                seen = vehicle_messages(gcs.tlog)
                if all(seen.get(k) for k in WANTED) and "Detected vehicle 1:1" in gcs.text():
                    break
        gcs.assert_running()
        rx_from_mavproxy = link.rx_datagrams
    seen = vehicle_messages(gcs.tlog)
    text = gcs.text()
    assert "Detected vehicle 1:1" in text, text[-2000:]  # MAVProxy itself decoded our HEARTBEAT
    missing = [k for k in WANTED if not seen.get(k)]
    assert not missing, f"not in MAVProxy's tlog: {missing} (got {sorted(seen)})"
    for hb in seen["HEARTBEAT"]:
        assert hb.type == MAV_TYPE_GENERIC
        assert hb.custom_mode in modes_sent  # the DuvMode number, as the firmware had it
    assert seen["HEARTBEAT"][-1].custom_mode == int(fw.mode)
    pos = seen["GLOBAL_POSITION_INT"][-1]
    assert -1000 <= pos.relative_alt <= 0  # feed_sensors keeps the vehicle at 0.3 m depth
    att = seen["ATTITUDE"][-1]
    assert abs(att.pitch - fw.nav.theta) < 0.1
    assert rx_from_mavproxy > 0  # and MAVProxy talked back (its HEARTBEAT, stream requests)

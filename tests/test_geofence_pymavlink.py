"""A geofence uploaded with pymavlink's own common dialect (not our codec) is enforced (issue 29 item 2).

The ground side here is pymavlink's ``dialects.v20.common`` only: it encodes MISSION_COUNT and
MISSION_ITEM_INT of MAV_MISSION_TYPE_FENCE and decodes what the vehicle sends back (MISSION_REQUEST_INT,
MISSION_ACK, SYS_STATUS, STATUSTEXT). Pins: the upload is ACCEPTED; with the vehicle outside the inclusion
circle SYS_STATUS has GEOFENCE present+enabled and unhealthy and a STATUSTEXT gives the distance outside;
inside, healthy; cleared, the bit is "absent, healthy" again.
"""

from __future__ import annotations

import math
from typing import Any

from pymavlink.dialects.v20 import common as std

from tests.helpers.mavlink_bench import SURFACE_LAT_DEG, SURFACE_LON_DEG, Bench, feed_sensors

GEOFENCE = std.MAV_SYS_STATUS_GEOFENCE
FENCE = std.MAV_MISSION_TYPE_FENCE


class StdGround:
    """pymavlink's common dialect on the bench's ground link."""

    def __init__(self, bench: Bench) -> None:
        self.bench = bench
        self.mav = std.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True
        self.received: list[Any] = []

    def send(self, msg: Any) -> None:
        self.bench.ground_link.send(bytes(msg.pack(self.mav)))

    def step(self, n: int = 1) -> list[Any]:
        new: list[Any] = []
        for _ in range(n):
            b = self.bench  # Bench.step without its own ground's poll (which would drain the link)
            t = b._k * 0.1
            b.t_s = b.clock_s[0] = t
            feed_sensors(b.fw, t, b.depth_m)
            b.fw.tick(t)
            b.endpoint.service(t)
            b._k += 1
            while (data := self.bench.ground_link.recv()) is not None:
                for m in self.mav.parse_buffer(data) or []:
                    if m.get_type() != "BAD_DATA":
                        new.append(m)
        self.received.extend(new)
        return new

    def upload_fence(self, items: list[Any]) -> int:
        """The standard upload; returns the MISSION_ACK type."""
        self.send(self.mav.mission_count_encode(1, 1, len(items), FENCE))
        for _ in range(300):
            for m in self.step():
                if m.get_type() == "MISSION_REQUEST_INT" and m.mission_type == FENCE:
                    self.send(items[m.seq])
                elif m.get_type() == "MISSION_ACK" and m.mission_type == FENCE:
                    return int(m.type)
        raise AssertionError("no MISSION_ACK")

    def circle(self, seq: int, lat: float, lon: float, radius_m: float) -> Any:
        return self.mav.mission_item_int_encode(
            1,
            1,
            seq,
            std.MAV_FRAME_GLOBAL_INT,
            std.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
            0,
            1,
            radius_m,
            0,
            0,
            0,
            round(lat * 1e7),
            round(lon * 1e7),
            0.0,
            FENCE,
        )

    def sys_status(self) -> Any:
        got = [m for m in self.step(25) if m.get_type() == "SYS_STATUS"]
        assert got, "no SYS_STATUS in 2.5 s"
        return got[-1]


def test_a_fence_uploaded_with_pymavlinks_common_dialect_is_enforced() -> None:
    bench = Bench()
    bench.boot_to_surface()
    g = StdGround(bench)
    s = g.sys_status()
    assert s.onboard_control_sensors_health & GEOFENCE and not s.onboard_control_sensors_present & GEOFENCE
    # a 100 m circle 1 km north of the vehicle: outside by ~900 m
    north = SURFACE_LAT_DEG + 1000.0 / 111_320.0
    assert g.upload_fence([g.circle(0, north, SURFACE_LON_DEG, 100.0)]) == std.MAV_MISSION_ACCEPTED
    s = g.sys_status()
    assert s.onboard_control_sensors_present & GEOFENCE and s.onboard_control_sensors_enabled & GEOFENCE
    assert not s.onboard_control_sensors_health & GEOFENCE
    texts = [m.text for m in g.received if m.get_type() == "STATUSTEXT"]
    breach = [t for t in texts if t.startswith("geofence breach")]
    assert len(breach) == 1, texts
    assert math.isclose(float(breach[0].split()[2]), 900.0, abs_tol=5.0), breach
    assert bench.fw.geofence.breached
    # a new fence around the vehicle (a new fence, a fresh verdict): inside, healthy, no new breach
    assert g.upload_fence([g.circle(0, SURFACE_LAT_DEG, SURFACE_LON_DEG, 500.0)]) == std.MAV_MISSION_ACCEPTED
    s = g.sys_status()
    assert s.onboard_control_sensors_present & GEOFENCE and s.onboard_control_sensors_health & GEOFENCE
    texts = [m.text for m in g.received if m.get_type() == "STATUSTEXT"]
    assert len([t for t in texts if t.startswith("geofence breach")]) == 1, texts
    # cleared: no fence, the bit back to "absent, healthy"
    g.send(g.mav.mission_clear_all_encode(1, 1, FENCE))
    s = g.sys_status()
    assert not s.onboard_control_sensors_present & GEOFENCE and s.onboard_control_sensors_health & GEOFENCE
    assert bench.fw.geofence.n_zones == 0

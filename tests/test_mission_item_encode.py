"""One encoder of mission items for the vehicle (downloads) and the ground station (uploads).

GIVEN a waypoint in MAV_FRAME_GLOBAL and a DUV item in MAV_FRAME_MISSION, WHEN encoded as MISSION_ITEM_INT and
as the legacy MISSION_ITEM and decoded by pymavlink's own common dialect, THEN the _INT form carries x/y as
stored, the legacy one lat/lon in degrees for the global frame only, item 0 alone is current.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import common

import protocol.mavlink as pm
from firmware_py.core.mission import FRAME_GLOBAL, FRAME_MISSION, MissionItem


def _decode(msg: object) -> object:
    mav = pm.new_mavlink(1, 1)
    data = msg.pack(mav)  # type: ignore[attr-defined]
    return common.MAVLink(None).parse_buffer(bytes(data))[0]


def test_both_forms_decode_with_pymavlinks_common_dialect() -> None:
    mav = pm.new_mavlink(1, 1)
    wp = MissionItem(16, FRAME_GLOBAL, 0.0, 50.0, 0.0, 0.0, 180_001_000, 1_160_002_000, 0.0)
    duv = MissionItem(31102, FRAME_MISSION, 30.0, 0.0, 0.0, 0.0, 7, 0, 0.0)
    a = _decode(pm.encode_mission_item(mav, 1, 190, 0, wp, True, 0))
    assert (a.get_type(), a.x, a.y, a.current, a.autocontinue) == (
        "MISSION_ITEM_INT",
        180_001_000,
        1_160_002_000,
        1,
        1,
    )  # type: ignore[attr-defined]
    b = _decode(pm.encode_mission_item(mav, 1, 190, 0, wp, False, 0))
    assert b.get_type() == "MISSION_ITEM"  # type: ignore[attr-defined]
    assert abs(b.x - 18.0001) < 1e-6 and abs(b.y - 116.0002) < 1e-5  # type: ignore[attr-defined]
    c = _decode(pm.encode_mission_item(mav, 1, 190, 3, duv, False, 0))
    assert (c.x, c.y, c.current, c.command, c.param2) == (7.0, 0.0, 0, 31102, 0.0)  # type: ignore[attr-defined]

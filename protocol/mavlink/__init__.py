"""The DUV MAVLink dialect: a typed facade over the mavgen-generated module.

Use this package, not ``protocol.mavlink._generated``, so the generated module stays an implementation detail
(``duv mavlink regen`` rewrites it). What a ground station or the vehicle endpoint needs:

* :class:`MAVLink` (the generated codec class), :class:`MAVError`, :func:`new_mavlink` (an in-memory codec
  that never raises on bad wire input) and :func:`parse_bytes`;
* system and component ids (:data:`DUV_SYSTEM_ID_DEFAULT` ...);
* the dialect's message ids and enum values, equal to :mod:`protocol.enums` (tests hold them in step);
* :func:`mavlink_module` for anything else the generated module defines (all of common.xml).

Which message carries what, at which rate, and which commands the vehicle accepts: docs/protocol_mavlink.md.
"""

from __future__ import annotations

from types import ModuleType
from typing import Final, Protocol

from protocol.mavlink._generated import duv as _duv

#: The generated codec class (wire protocol 2.0) and its error type.
MAVLink = _duv.MAVLink
MAVLinkMessage = _duv.MAVLink_message
MAVLinkBadData = _duv.MAVLink_bad_data
MAVError = _duv.MAVError

#: Default MAVLink system id of the vehicle (one vehicle per network by default; a parameter may change it).
DUV_SYSTEM_ID_DEFAULT: Final[int] = 1
#: The flight software answers as the autopilot component.
DUV_COMPONENT_ID: Final[int] = int(_duv.MAV_COMP_ID_AUTOPILOT1)
#: The ground station's ids (MAVLink convention: system 255, component MISSIONPLANNER).
GCS_SYSTEM_ID_DEFAULT: Final[int] = 255
GCS_COMPONENT_ID: Final[int] = int(_duv.MAV_COMP_ID_MISSIONPLANNER)
#: HEARTBEAT.type the vehicle sends: MAV_TYPE_GENERIC, not MAV_TYPE_SUBMARINE. pymavlink (and MAVProxy, which
#: uses it) names custom modes by HEARTBEAT.type alone, whatever the autopilot field says: as a SUBMARINE our
#: SURFACE showed as ArduSub's "ACRO". No tool has a mode table for GENERIC; ground stations learn our names
#: from AVAILABLE_MODES (docs/firmware_mavlink.md, "Mode names").
DUV_MAV_TYPE: Final[int] = int(_duv.MAV_TYPE_GENERIC)
#: HEARTBEAT.autopilot: ours is no known autopilot stack.
DUV_MAV_AUTOPILOT: Final[int] = int(_duv.MAV_AUTOPILOT_GENERIC)

#: The dialect's message-id block (see the comment at the top of duv.xml for why it is safe).
DUV_MSG_ID_FIRST: Final[int] = 58000
DUV_MSG_ID_LAST: Final[int] = 58099
MSG_ID_DUV_CTD_SAMPLE: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_CTD_SAMPLE)
MSG_ID_DUV_ACTUATOR_STATE: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_ACTUATOR_STATE)
MSG_ID_DUV_MODE_DETAIL: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_MODE_DETAIL)
MSG_ID_DUV_SCHED_STATS: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_SCHED_STATS)
MSG_ID_DUV_LOG_SUMMARY: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_LOG_SUMMARY)
MSG_ID_DUV_CURRENT_ESTIMATE: Final[int] = int(_duv.MAVLINK_MSG_ID_DUV_CURRENT_ESTIMATE)

#: Names of the dialect's own enums in the generated module (``enums[name][value].name``).
DUV_ENUM_NAMES: Final[tuple[str, ...]] = ("DUV_MODE", "DUV_FAULT", "DUV_ACTUATOR")

#: Mission-item frames whose x/y are latitude/longitude (degE7 in the _INT messages, degrees in the legacy
#: MISSION_ITEM and in .plan/waypoint files): GLOBAL, GLOBAL_RELATIVE_ALT, GLOBAL_INT,
#: GLOBAL_RELATIVE_ALT_INT, GLOBAL_TERRAIN_ALT, GLOBAL_TERRAIN_ALT_INT. One rule for the vehicle, the ground
#: station and the file converters (the ground's legacy encode once scaled only NAV_WAYPOINTs).
GLOBAL_FRAMES: Final[frozenset[int]] = frozenset(
    int(getattr(_duv, f"MAV_FRAME_{n}"))
    for n in (
        "GLOBAL",
        "GLOBAL_RELATIVE_ALT",
        "GLOBAL_INT",
        "GLOBAL_RELATIVE_ALT_INT",
        "GLOBAL_TERRAIN_ALT",
        "GLOBAL_TERRAIN_ALT_INT",
    )
)

#: The commands the vehicle accepts in COMMAND_LONG (docs/protocol_mavlink.md says how each is used).
ACCEPTED_COMMANDS: Final[frozenset[int]] = frozenset(
    {
        int(_duv.MAV_CMD_DO_SET_MODE),
        int(_duv.MAV_CMD_MISSION_START),
        int(_duv.MAV_CMD_DO_FLIGHTTERMINATION),
        int(_duv.MAV_CMD_SET_MESSAGE_INTERVAL),
        int(_duv.MAV_CMD_REQUEST_MESSAGE),
        int(_duv.MAV_CMD_COMPONENT_ARM_DISARM),
        int(_duv.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES),
        int(_duv.MAV_CMD_DO_SET_MISSION_CURRENT),
        int(_duv.MAV_CMD_GET_HOME_POSITION),
    }
)


def mavlink_module() -> ModuleType:
    """The generated module itself (every common.xml constant, message class and the ``enums`` table)."""
    return _duv


def enum_values(enum_name: str) -> dict[str, int]:
    """Entry name -> value of one generated enum, without mavgen's synthetic ``*_ENUM_END`` entry."""
    table = _duv.enums[enum_name]
    return {entry.name: int(value) for value, entry in table.items() if not entry.name.endswith("_ENUM_END")}


def new_mavlink(system_id: int, component_id: int) -> _duv.MAVLink:
    """An in-memory codec (no file): ``msg.pack(mav)`` gives bytes, :func:`parse_bytes` reads them back.

    ``robust_parsing`` is on, so bad wire input (garbage, CRC errors, rejected signatures) comes back as
    :class:`MAVLinkBadData` messages and counters instead of exceptions: wire input never raises.
    """
    if not 1 <= system_id <= 255:
        raise ValueError(f"system_id must be in [1, 255] (got {system_id})")
    if not 0 <= component_id <= 255:
        raise ValueError(f"component_id must be in [0, 255] (got {component_id})")
    mav = _duv.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
    mav.robust_parsing = True
    return mav


def parse_bytes(mav: _duv.MAVLink, data: bytes) -> list[_duv.MAVLink_message]:
    """Feed ``data`` to ``mav``; return every complete message, bad data included (check ``get_type()``)."""
    out = mav.parse_buffer(data)
    return [] if out is None else out


__all__ = [
    "ACCEPTED_COMMANDS",
    "DUV_COMPONENT_ID",
    "DUV_ENUM_NAMES",
    "DUV_MAV_AUTOPILOT",
    "DUV_MAV_TYPE",
    "DUV_MSG_ID_FIRST",
    "DUV_MSG_ID_LAST",
    "DUV_SYSTEM_ID_DEFAULT",
    "GCS_COMPONENT_ID",
    "GCS_SYSTEM_ID_DEFAULT",
    "MSG_ID_DUV_ACTUATOR_STATE",
    "MSG_ID_DUV_CTD_SAMPLE",
    "MSG_ID_DUV_CURRENT_ESTIMATE",
    "MSG_ID_DUV_LOG_SUMMARY",
    "MSG_ID_DUV_MODE_DETAIL",
    "MSG_ID_DUV_SCHED_STATS",
    "MAVError",
    "MAVLink",
    "MAVLinkBadData",
    "MAVLinkMessage",
    "enum_values",
    "mavlink_module",
    "new_mavlink",
    "parse_bytes",
]


class MissionItemFields(Protocol):
    """What a mission item carries on the wire (firmware_py.core.mission.MissionItem is one)."""

    @property
    def command(self) -> int: ...
    @property
    def frame(self) -> int: ...
    @property
    def param1(self) -> float: ...
    @property
    def param2(self) -> float: ...
    @property
    def param3(self) -> float: ...
    @property
    def param4(self) -> float: ...
    @property
    def x(self) -> int: ...
    @property
    def y(self) -> int: ...
    @property
    def z(self) -> float: ...


def encode_mission_item(
    mav: _duv.MAVLink, target_system: int, target_component: int, seq: int, it: MissionItemFields,
    as_int: bool, mission_type: int,
) -> _duv.MAVLink_message:  # fmt: skip
    """MISSION_ITEM_INT (``as_int``) or the legacy MISSION_ITEM of ``it`` for whoever requested it.

    The vehicle serving a download and the ground station serving an upload send the same message: x/y as
    stored (degE7 or integers) in the _INT form, lat/lon in degrees in the legacy one for the
    :data:`GLOBAL_FRAMES`; item 0 is ``current``, every item autocontinues.
    """
    current = 1 if seq == 0 else 0
    if as_int:
        return mav.mission_item_int_encode(
            target_system, target_component, seq, it.frame, it.command, current, 1,
            it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, mission_type,
        )  # fmt: skip
    glob = it.frame in GLOBAL_FRAMES
    return mav.mission_item_encode(
        target_system, target_component, seq, it.frame, it.command, current, 1,
        it.param1, it.param2, it.param3, it.param4,
        it.x / 1e7 if glob else float(it.x), it.y / 1e7 if glob else float(it.y), it.z, mission_type,
    )  # fmt: skip

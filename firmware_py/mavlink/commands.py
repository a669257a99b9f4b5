"""Every command the vehicle accepts, declared as data, and the one validator that runs before any handler.

A :class:`CommandSpec` names the command and declares each parameter it reads (:class:`ParamSpec`: name,
unit, inclusive range, integer or not). :func:`validate` checks every declared parameter of an incoming
COMMAND_LONG / COMMAND_INT: NaN, +-inf, a fraction where an integer is declared, or a value outside the range
is refused (COMMAND_ACK DENIED, a STATUSTEXT naming the parameter) and no handler sees it. Parameters a
command does not declare are not read (MAVLink lets senders fill them with anything, NaN included).

docs/protocol_mavlink.md lists the same table for the ground side; ``tests/test_hardening_mavlink.py``
holds the two in step with :data:`protocol.mavlink.ACCEPTED_COMMANDS`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.core.mission import MAX_ITEMS
from protocol.enums import DuvMode

_mod = pm.mavlink_module()

#: Largest MAVLink 2 message id (24 bits).
MSG_ID_MAX: Final[int] = (1 << 24) - 1
#: Longest SET_MESSAGE_INTERVAL interval accepted [us] (the streams' rate floors are checked afterwards).
INTERVAL_MAX_US: Final[float] = 1e9
#: MAV_CMD_COMPONENT_ARM_DISARM param2 that forces the arm or disarm (MAVLink common.xml; PX4 and ArduPilot).
ARM_DISARM_FORCE: Final[int] = 21196


@dataclass(frozen=True)
class ParamSpec:
    """One declared command parameter: ``index`` 1..7 (param1..param7), inclusive range, integer or not."""

    index: int
    name: str
    unit: str
    lo: float
    hi: float
    integer: bool = False

    def check(self, value: float) -> str:
        """'' when ``value`` is acceptable, else the reason (short: it goes into a STATUSTEXT)."""
        if not math.isfinite(value):
            return f"p{self.index} {self.name} not finite"
        if self.integer and value != math.floor(value):
            return f"p{self.index} {self.name} not an integer"
        if not self.lo <= value <= self.hi:
            return f"p{self.index} {self.name} not in [{self.lo:g},{self.hi:g}]"
        return ""


@dataclass(frozen=True)
class CommandSpec:
    """One accepted command: MAV_CMD id, short name (for STATUSTEXT) and the parameters it reads."""

    command: int
    name: str
    params: tuple[ParamSpec, ...]


COMMANDS: Final[dict[int, CommandSpec]] = {
    s.command: s
    for s in (
        CommandSpec(
            int(_mod.MAV_CMD_DO_SET_MODE),
            "SET_MODE",
            (
                ParamSpec(1, "base_mode", "MAV_MODE_FLAG", 0, 255, integer=True),
                ParamSpec(2, "custom_mode", "DuvMode", 0, len(DuvMode) - 1, integer=True),
            ),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_MISSION_START),
            "MISSION_START",
            (
                ParamSpec(1, "first_item", "", 0, 0, integer=True),  # whole missions only
                ParamSpec(2, "last_item", "", 0, 0, integer=True),
            ),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_DO_FLIGHTTERMINATION),
            "TERMINATION",
            (ParamSpec(1, "terminate", "", 0.0, 1.0),),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_SET_MESSAGE_INTERVAL),
            "SET_MSG_INTERVAL",
            (
                ParamSpec(1, "message_id", "", 0, MSG_ID_MAX, integer=True),
                ParamSpec(2, "interval", "us", -1.0, INTERVAL_MAX_US),
            ),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_REQUEST_MESSAGE),
            "REQUEST_MESSAGE",
            (ParamSpec(1, "message_id", "", 0, MSG_ID_MAX, integer=True),),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES),
            "REQ_CAPABILITIES",
            (ParamSpec(1, "version", "", 1, 1, integer=True),),  # 1: request AUTOPILOT_VERSION (the only use)
        ),
        CommandSpec(
            int(_mod.MAV_CMD_COMPONENT_ARM_DISARM),
            "ARM_DISARM",
            (
                ParamSpec(1, "arm", "", 0, 1, integer=True),  # 1 arm, 0 disarm
                # 0 normal, ARM_DISARM_FORCE forced; the handler refuses the values between (ArduPilot's
                # 2989 "force arm" included: a force must be the spec's, never a surprise)
                ParamSpec(2, "force", "", 0, ARM_DISARM_FORCE, integer=True),
            ),
        ),
        CommandSpec(
            int(_mod.MAV_CMD_DO_SET_MISSION_CURRENT),
            "SET_MISSION_CUR",
            (
                # the item to fly next (MISSION_SET_CURRENT's rules: a leg's item, at the surface between
                # legs); param2 "reset mission" is not offered: a plan restarts from item 0's leg instead
                ParamSpec(1, "seq", "", 0, MAX_ITEMS - 1, integer=True),
                ParamSpec(2, "reset", "", 0, 0, integer=True),
            ),
        ),
        # HOME_POSITION after the ACK (the deprecated form of REQUEST_MESSAGE 242, which MAVProxy's wp
        # module sends every 2 s until it has one); it reads no parameter
        CommandSpec(int(_mod.MAV_CMD_GET_HOME_POSITION), "GET_HOME", ()),
    )
}


def validate(spec: CommandSpec, params: Sequence[float]) -> str:
    """'' when every declared parameter of ``spec`` in ``params`` (param1..7) is valid, else why not."""
    for p in spec.params:
        reason = p.check(float(params[p.index - 1]))
        if reason:
            return f"{spec.name}: {reason}"
    return ""


def command_params(msg: Any, is_command_int: bool) -> tuple[float, ...]:
    """param1..param7 of a COMMAND_LONG, or of a COMMAND_INT (there x, y are int32 and z is param7)."""
    if is_command_int:
        return (
            float(msg.param1),
            float(msg.param2),
            float(msg.param3),
            float(msg.param4),
            float(msg.x),
            float(msg.y),
            float(msg.z),
        )
    return (
        float(msg.param1),
        float(msg.param2),
        float(msg.param3),
        float(msg.param4),
        float(msg.param5),
        float(msg.param6),
        float(msg.param7),
    )

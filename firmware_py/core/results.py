"""Result codes of commands, mode requests and parameter sets, numbered as MAVLink's MAV_RESULT."""

from __future__ import annotations

from enum import IntEnum


class CommandResult(IntEnum):
    """Outcome of a request; the values are MAV_RESULT's so COMMAND_ACK can carry them unchanged."""

    ACCEPTED = 0
    TEMPORARILY_REJECTED = 1  # valid, but not now (e.g. a guard that may become true)
    DENIED = 2  # valid request, refused (e.g. a value out of range, a transition the mode forbids)
    UNSUPPORTED = 3  # unknown (mode, event) pair or unknown parameter
    FAILED = 4  # malformed (wrong type, NaN)

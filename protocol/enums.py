"""Shared enumerations: the numbers on the wire (CAN signals, MAVLink custom modes and dialect enums).

The MAVLink dialect (protocol/mavlink/duv.xml) and the CAN database (protocol/duv.dbc) carry these numbers;
tests hold them in step. Never renumber a member: logs and ground stations depend on the values.
"""

from __future__ import annotations

from enum import IntEnum, IntFlag


class DuvMode(IntEnum):
    """Top-level vehicle modes (MAVLink HEARTBEAT custom_mode; CAN firmware heartbeat ``mode``)."""

    BOOT = 0
    SURFACE = 1  # vertical, antenna up: GPS fix, ground link
    ARGO_DESCENT = 2
    ARGO_PARK = 3
    ARGO_ASCENT = 4
    TO_GLIDE = 5  # vertical -> glide transition (rotate the eccentric mass under, shift the mass)
    GLIDE_DOWN = 6
    GLIDE_UP = 7
    TO_ARGO = 8  # glide -> vertical transition
    ABORT = 9  # drop weight, full buoyancy, vertical
    SAFE = 10  # at the surface after an abort or the mission end: hold buoyancy, wait for the ground


class Fault(IntFlag):
    """Fault bits (CAN firmware heartbeat ``faults``; MAVLink dialect ``DUV_FAULT``)."""

    NONE = 0
    LEAK = 1 << 0
    DEPTH_LIMIT = 1 << 1
    PRESSURE_TIMEOUT = 1 << 2
    AHRS_TIMEOUT = 1 << 3
    CTD_TIMEOUT = 1 << 4
    ACTUATOR_BUOYANCY = 1 << 5
    ACTUATOR_SHIFTER = 1 << 6
    ACTUATOR_ROTATOR = 1 << 7
    BATTERY_LOW = 1 << 8
    MISSION_TIMEOUT = 1 << 9
    ATTITUDE_EXCURSION = 1 << 10
    CAN_SILENCE = 1 << 11
    GROUND_LINK_LOST = 1 << 12
    GPS_TIMEOUT = 1 << 13


class Actuator(IntEnum):
    """Actuator identifiers (CAN status frames, MAVLink dialect ``DUV_ACTUATOR``)."""

    BUOYANCY = 0
    SHIFTER = 1
    ROTATOR = 2
    DROP_WEIGHT = 3


class NodeId(IntEnum):
    """CAN node identifiers (heartbeats, diagnostics)."""

    FIRMWARE = 1
    SAFETY = 2
    BUOYANCY = 3
    MASS = 4  # mass shifter and rotator share one motor controller
    DEPTH = 5
    AHRS = 6
    CTD = 7
    GPS = 8
    POWER = 9
    PLANT_CLOCK = 10  # the simulator's time source in lockstep (absent on a real vehicle)


class Severity(IntEnum):
    """Event severity, numbered as MAVLink's MAV_SEVERITY."""

    EMERGENCY = 0
    ALERT = 1
    CRITICAL = 2
    ERROR = 3
    WARNING = 4
    NOTICE = 5
    INFO = 6
    DEBUG = 7

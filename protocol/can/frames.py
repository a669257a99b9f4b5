"""Signal index constants per CAN frame: GENERATED from protocol/duv.dbc by ``duv can docs``.

Do not edit. ``values[AHRS_EULER.PITCH]`` indexes the list a codec or Receiver fills.
"""

from __future__ import annotations

from typing import Final


class SAFETY_DROP_WEIGHT_CMD:  # noqa: N801 - named as in the DBC
    """0x010: Drop-weight release ordered by the independent safety node (watchdog expired). Event frame,
    repeated while releasing. Its own id: two nodes must never send the same id.
    """

    NAME: Final = "SAFETY_DROP_WEIGHT_CMD"
    FRAME_ID: Final = 0x010
    LENGTH: Final = 8
    RELEASE: Final = 0
    SOURCE: Final = 1
    ARM_KEY: Final = 2


class DROP_WEIGHT_CMD:  # noqa: N801 - named as in the DBC
    """0x011: Drop-weight release ordered by the firmware (abort). Event frame, repeated while releasing."""

    NAME: Final = "DROP_WEIGHT_CMD"
    FRAME_ID: Final = 0x011
    LENGTH: Final = 8
    RELEASE: Final = 0
    SOURCE: Final = 1
    ARM_KEY: Final = 2


class LEAK:
    """0x012: Leak detectors (read by the independent safety node so it can act without the firmware)."""

    NAME: Final = "LEAK"
    FRAME_ID: Final = 0x012
    LENGTH: Final = 6
    FLAGS: Final = 0
    HUMIDITY: Final = 1
    SEQ: Final = 2


class DROP_WEIGHT_STATUS:  # noqa: N801 - named as in the DBC
    """0x013: Drop-weight release mechanism (hosted by the buoyancy-engine node in the tail fairing)."""

    NAME: Final = "DROP_WEIGHT_STATUS"
    FRAME_ID: Final = 0x013
    LENGTH: Final = 6
    STATE: Final = 0
    SOURCE: Final = 1
    SEQ: Final = 2


class SAFETY_HEARTBEAT:  # noqa: N801 - named as in the DBC
    """0x014: Independent safety node: watchdog on FW_HEARTBEAT."""

    NAME: Final = "SAFETY_HEARTBEAT"
    FRAME_ID: Final = 0x014
    LENGTH: Final = 7
    STATE: Final = 0
    ARMED: Final = 1
    FW_SILENCE: Final = 2
    TRIP: Final = 3


class FW_HEARTBEAT:  # noqa: N801 - named as in the DBC
    """0x015: Firmware heartbeat (1 Hz; cycle time = the fastest it may be sent); the safety node's
    watchdog listens to it.
    """

    NAME: Final = "FW_HEARTBEAT"
    FRAME_ID: Final = 0x015
    LENGTH: Final = 8
    MODE: Final = 0
    FAULTS: Final = 1
    LEG: Final = 2
    SEQ: Final = 3


class SYNC:
    """0x020: Lockstep clock: the plant published this step's sensor frames (simulation only)."""

    NAME: Final = "SYNC"
    FRAME_ID: Final = 0x020
    LENGTH: Final = 8
    STEP: Final = 0
    SIM_TIME: Final = 1


class STEP_DONE:  # noqa: N801 - named as in the DBC
    """0x021: Lockstep answer: the firmware sent its actuator frames for this step (simulation only)."""

    NAME: Final = "STEP_DONE"
    FRAME_ID: Final = 0x021
    LENGTH: Final = 6
    STEP: Final = 0
    TICKS: Final = 1
    NODE: Final = 2


class BUOYANCY_CMD:  # noqa: N801 - named as in the DBC
    """0x100: Buoyancy engine set-point."""

    NAME: Final = "BUOYANCY_CMD"
    FRAME_ID: Final = 0x100
    LENGTH: Final = 5
    TARGET_M_B: Final = 0
    ENABLE: Final = 1


class SHIFTER_CMD:  # noqa: N801 - named as in the DBC
    """0x101: Moving-mass shifter set-point."""

    NAME: Final = "SHIFTER_CMD"
    FRAME_ID: Final = 0x101
    LENGTH: Final = 5
    TARGET_R_MRX: Final = 0
    ENABLE: Final = 1


class ROTATOR_CMD:  # noqa: N801 - named as in the DBC
    """0x102: Eccentric-mass rotator set-point."""

    NAME: Final = "ROTATOR_CMD"
    FRAME_ID: Final = 0x102
    LENGTH: Final = 5
    TARGET_GAMMA: Final = 0
    ENABLE: Final = 1


class BUOYANCY_STATUS:  # noqa: N801 - named as in the DBC
    """0x180: Buoyancy engine state."""

    NAME: Final = "BUOYANCY_STATUS"
    FRAME_ID: Final = 0x180
    LENGTH: Final = 8
    M_B: Final = 0
    OIL_VOLUME: Final = 1
    PUMP_STATE: Final = 2
    FAULT_FLAGS: Final = 3


class MASS_STATUS:  # noqa: N801 - named as in the DBC
    """0x181: Moving-mass shifter and rotator state."""

    NAME: Final = "MASS_STATUS"
    FRAME_ID: Final = 0x181
    LENGTH: Final = 8
    R_MRX: Final = 0
    GAMMA: Final = 1
    MOVING: Final = 2
    FAULT_FLAGS: Final = 3


class DEPTH:
    """0x200: Depth (pressure) sensor; depth limits are safety functions, hence counter + CRC."""

    NAME: Final = "DEPTH"
    FRAME_ID: Final = 0x200
    LENGTH: Final = 8
    PRESSURE: Final = 0
    STATUS: Final = 1
    SEQ: Final = 2


class AHRS_QUAT:  # noqa: N801 - named as in the DBC
    """0x201: Attitude quaternion (body to NED), Q0 scalar."""

    NAME: Final = "AHRS_QUAT"
    FRAME_ID: Final = 0x201
    LENGTH: Final = 8
    Q0: Final = 0
    Q1: Final = 1
    Q2: Final = 2
    Q3: Final = 3


class AHRS_EULER:  # noqa: N801 - named as in the DBC
    """0x202: Euler angles (ZYX)."""

    NAME: Final = "AHRS_EULER"
    FRAME_ID: Final = 0x202
    LENGTH: Final = 7
    ROLL: Final = 0
    PITCH: Final = 1
    HEADING: Final = 2
    STATUS: Final = 3


class AHRS_RATES:  # noqa: N801 - named as in the DBC
    """0x203: Body angular rates."""

    NAME: Final = "AHRS_RATES"
    FRAME_ID: Final = 0x203
    LENGTH: Final = 6
    P: Final = 0
    Q: Final = 1
    R: Final = 2


class CTD:
    """0x280: One CTD sample in one frame (24-bit fields keep C, T and p together)."""

    NAME: Final = "CTD"
    FRAME_ID: Final = 0x280
    LENGTH: Final = 8
    CONDUCTIVITY: Final = 0
    TEMPERATURE: Final = 1
    PRESSURE: Final = 2


class GPS_POS:  # noqa: N801 - named as in the DBC
    """0x290: GPS position (valid only when GPS_STATUS.FIX > 0)."""

    NAME: Final = "GPS_POS"
    FRAME_ID: Final = 0x290
    LENGTH: Final = 8
    LAT: Final = 0
    LON: Final = 1


class GPS_STATUS:  # noqa: N801 - named as in the DBC
    """0x291: GPS receiver status."""

    NAME: Final = "GPS_STATUS"
    FRAME_ID: Final = 0x291
    LENGTH: Final = 4
    FIX: Final = 0
    SATS: Final = 1
    HDOP: Final = 2


class POWER:
    """0x2A0: Battery and power bus."""

    NAME: Final = "POWER"
    FRAME_ID: Final = 0x2A0
    LENGTH: Final = 7
    VOLTAGE: Final = 0
    CURRENT: Final = 1
    ENERGY: Final = 2
    SOC: Final = 3


class DIAG_FIRMWARE:  # noqa: N801 - named as in the DBC
    """0x681: Receive diagnostics of node FIRMWARE."""

    NAME: Final = "DIAG_FIRMWARE"
    FRAME_ID: Final = 0x681
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_SAFETY:  # noqa: N801 - named as in the DBC
    """0x682: Receive diagnostics of node SAFETY."""

    NAME: Final = "DIAG_SAFETY"
    FRAME_ID: Final = 0x682
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_BUOYANCY:  # noqa: N801 - named as in the DBC
    """0x683: Receive diagnostics of node BUOYANCY."""

    NAME: Final = "DIAG_BUOYANCY"
    FRAME_ID: Final = 0x683
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_MASS:  # noqa: N801 - named as in the DBC
    """0x684: Receive diagnostics of node MASS."""

    NAME: Final = "DIAG_MASS"
    FRAME_ID: Final = 0x684
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_DEPTH:  # noqa: N801 - named as in the DBC
    """0x685: Receive diagnostics of node DEPTH."""

    NAME: Final = "DIAG_DEPTH"
    FRAME_ID: Final = 0x685
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_AHRS:  # noqa: N801 - named as in the DBC
    """0x686: Receive diagnostics of node AHRS."""

    NAME: Final = "DIAG_AHRS"
    FRAME_ID: Final = 0x686
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_CTD:  # noqa: N801 - named as in the DBC
    """0x687: Receive diagnostics of node CTD."""

    NAME: Final = "DIAG_CTD"
    FRAME_ID: Final = 0x687
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_GPS:  # noqa: N801 - named as in the DBC
    """0x688: Receive diagnostics of node GPS."""

    NAME: Final = "DIAG_GPS"
    FRAME_ID: Final = 0x688
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_POWER:  # noqa: N801 - named as in the DBC
    """0x689: Receive diagnostics of node POWER."""

    NAME: Final = "DIAG_POWER"
    FRAME_ID: Final = 0x689
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class DIAG_PLANT_CLOCK:  # noqa: N801 - named as in the DBC
    """0x68A: Receive diagnostics of node PLANT_CLOCK."""

    NAME: Final = "DIAG_PLANT_CLOCK"
    FRAME_ID: Final = 0x68A
    LENGTH: Final = 8
    NODE: Final = 0
    BAD_LENGTH: Final = 1
    BAD_CRC: Final = 2
    OUT_OF_RANGE: Final = 3
    UNKNOWN_ID: Final = 4
    STALE: Final = 5
    REPEATED: Final = 6
    MISSING: Final = 7


class NODE_HB_FIRMWARE:  # noqa: N801 - named as in the DBC
    """0x701: Node heartbeat of FIRMWARE (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_FIRMWARE"
    FRAME_ID: Final = 0x701
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_SAFETY:  # noqa: N801 - named as in the DBC
    """0x702: Node heartbeat of SAFETY (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_SAFETY"
    FRAME_ID: Final = 0x702
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_BUOYANCY:  # noqa: N801 - named as in the DBC
    """0x703: Node heartbeat of BUOYANCY (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_BUOYANCY"
    FRAME_ID: Final = 0x703
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_MASS:  # noqa: N801 - named as in the DBC
    """0x704: Node heartbeat of MASS (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_MASS"
    FRAME_ID: Final = 0x704
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_DEPTH:  # noqa: N801 - named as in the DBC
    """0x705: Node heartbeat of DEPTH (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_DEPTH"
    FRAME_ID: Final = 0x705
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_AHRS:  # noqa: N801 - named as in the DBC
    """0x706: Node heartbeat of AHRS (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_AHRS"
    FRAME_ID: Final = 0x706
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_CTD:  # noqa: N801 - named as in the DBC
    """0x707: Node heartbeat of CTD (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_CTD"
    FRAME_ID: Final = 0x707
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_GPS:  # noqa: N801 - named as in the DBC
    """0x708: Node heartbeat of GPS (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_GPS"
    FRAME_ID: Final = 0x708
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_POWER:  # noqa: N801 - named as in the DBC
    """0x709: Node heartbeat of POWER (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_POWER"
    FRAME_ID: Final = 0x709
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3


class NODE_HB_PLANT_CLOCK:  # noqa: N801 - named as in the DBC
    """0x70A: Node heartbeat of PLANT_CLOCK (CANopen-style 0x700 + node id)."""

    NAME: Final = "NODE_HB_PLANT_CLOCK"
    FRAME_ID: Final = 0x70A
    LENGTH: Final = 8
    NODE: Final = 0
    STATE: Final = 1
    UPTIME: Final = 2
    ERRORS: Final = 3

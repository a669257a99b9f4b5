"""The firmware's two interface objects with the bus: what arrived (sensors) and what to send (targets).

The CAN node (:mod:`firmware_py.can_node`) decodes received frames into preallocated buffers, copies
the fresh values into :class:`SensorInputs` at each tick and encodes :class:`ActuatorTargets` into frames;
the pure core (:mod:`firmware_py.core.flight`) only reads the one and writes the other. Both are slotted
objects
of plain floats, allocated once: updating them overwrites fields, allocates nothing.

Receive times ``t_*_s`` are simulated (lockstep) or monotonic (real time) seconds; NaN means "never received",
which the failsafes treat as a timeout counted from start-up.
"""

from __future__ import annotations

import math

from duv_native.slots import slot_names

_NAN = math.nan


class SensorInputs:
    """The latest value of every sensor and actuator feedback, with the time it was received."""

    __slots__ = (
        # depth sensor
        "pressure_dbar",
        "t_pressure_s",
        # AHRS: quaternion body->inertial (w, x, y, z), Euler angles [rad] and body rates [rad/s]
        "q0",
        "q1",
        "q2",
        "q3",
        "roll_rad",
        "pitch_rad",
        "heading_rad",
        "p_rps",
        "q_rps",
        "r_rps",
        "t_ahrs_s",
        # CTD (Sea-Bird 49 in the paper): conductivity [S/m], temperature [deg C], pressure [dbar]
        "ctd_cond_s_m",
        "ctd_temp_c",
        "ctd_pres_dbar",
        "t_ctd_s",
        # GPS (only at the surface): position [deg] and fix (0 none, 1 = 2D/3D fix)
        "gps_lat_deg",
        "gps_lon_deg",
        "gps_fix",
        "t_gps_s",
        # leak detector (0 dry, 1 wet)
        "leak",
        "t_leak_s",
        # power: battery voltage [V], current [A], remaining energy [Wh]
        "batt_v",
        "batt_a",
        "batt_wh",
        "t_power_s",
        # actuator feedback: ballast [kg], moving-mass position [m], eccentric-mass angle [rad]
        "m_b_kg",
        "r_mrx_m",
        "gamma_rad",
        "drop_weight_released",
        "actuator_faults",  # bit 0 buoyancy, bit 1 shifter, bit 2 rotator (the actuators' own flags)
        "t_actuator_s",  # any actuator status frame (the failsafes' stall and timeout checks)
        # each actuator node's own status frame (the pre-arm checks name the silent node): BUOYANCY_STATUS
        # of the buoyancy engine, MASS_STATUS of the mass node (shifter and rotator)
        "t_buoyancy_s",
        "t_mass_s",
        # link liveness: last frame of any kind on the CAN bus, last message from the ground station
        "t_can_rx_s",
        "t_ground_link_s",
        # CAN frames the node refused so far (telemetry): corrupt (length, CRC, range), stale (repeated,
        # replayed, implausible, timed out), unknown id
        "can_rx_corrupt",
        "can_rx_stale",
        "can_rx_unknown",
    )

    pressure_dbar: float
    t_pressure_s: float
    q0: float
    q1: float
    q2: float
    q3: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    p_rps: float
    q_rps: float
    r_rps: float
    t_ahrs_s: float
    ctd_cond_s_m: float
    ctd_temp_c: float
    ctd_pres_dbar: float
    t_ctd_s: float
    gps_lat_deg: float
    gps_lon_deg: float
    gps_fix: float
    t_gps_s: float
    leak: float
    t_leak_s: float
    batt_v: float
    batt_a: float
    batt_wh: float
    t_power_s: float
    m_b_kg: float
    r_mrx_m: float
    gamma_rad: float
    drop_weight_released: float
    actuator_faults: float
    t_actuator_s: float
    t_buoyancy_s: float
    t_mass_s: float
    t_can_rx_s: float
    t_ground_link_s: float
    can_rx_corrupt: float
    can_rx_stale: float
    can_rx_unknown: float

    def __init__(self) -> None:
        for name in slot_names(SensorInputs):
            setattr(self, name, _NAN)
        self.gps_fix = 0.0
        self.leak = 0.0
        self.drop_weight_released = 0.0
        self.actuator_faults = 0.0
        self.can_rx_corrupt = 0.0
        self.can_rx_stale = 0.0
        self.can_rx_unknown = 0.0


#: SensorInputs' field names, in slot order (for callers that iterate them).
SENSOR_INPUT_FIELDS: tuple[str, ...] = slot_names(SensorInputs)


class ActuatorTargets:
    """What the firmware puts on the bus: actuator position TARGETS, plus the commanded rates as telemetry."""

    __slots__ = (
        "m_b_kg",
        "r_mrx_m",
        "gamma_rad",
        "release_drop_weight",  # latched True once an abort has fired
        "m_b_dot",
        "r_mrx_dot",
        "gamma_dot",
    )

    def __init__(self) -> None:
        self.m_b_kg = 0.0
        self.r_mrx_m = 0.0
        self.gamma_rad = 0.0
        self.release_drop_weight = False
        self.m_b_dot = 0.0
        self.r_mrx_dot = 0.0
        self.gamma_dot = 0.0

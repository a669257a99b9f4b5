"""The plant's true state as plain floats, refreshed after every plant step.

Written by :class:`sim.plant.Plant`; read by the sensors (which add noise, bias, rates and faults), by the
harness's checks and by reports. A slotted object of floats so reading it allocates nothing.
Frames as in docs/model.md: inertial x north, y east, z down (z = depth); body x bow, y starboard, z keel.
"""

from __future__ import annotations

from duv_native.slots import slot_names


class Truth:
    """Ground truth of the simulated vehicle at time ``t_s`` (SI units, angles in radians)."""

    __slots__ = (
        "t_s",
        # position, inertial frame [m]; z is depth (down positive)
        "x_m",
        "y_m",
        "z_m",
        # attitude quaternion body->inertial (w, x, y, z) and the Euler angles derived from it
        "q0",
        "q1",
        "q2",
        "q3",
        "roll_rad",
        "pitch_rad",
        "heading_rad",
        # body velocity [m/s] and body rates [rad/s]
        "u_mps",
        "v_mps",
        "w_mps",
        "p_rps",
        "q_rps",
        "r_rps",
        # velocity relative to the water, speed through water [m/s], inertial velocity [m/s]
        "speed_through_water_mps",
        "vx_mps",
        "vy_mps",
        "vz_mps",
        # internal actuator states
        "r_mrx_m",
        "gamma_rad",
        "m_b_kg",
        "oil_volume_m3",
        "drop_weight_released",
        # environment at the vehicle
        "pressure_dbar",
        "temperature_c",
        "salinity_psu",
        "conductivity_s_per_m",
        "density_kg_m3",
        "current_n_mps",
        "current_e_mps",
        # hull and power
        "leak",
        "battery_energy_wh",
        "battery_voltage_v",
        "battery_current_a",
        "at_surface",
        # flight diagnostics (added by the plant): net mass m_0 = m - m_d [kg] (+ heavy), angle of attack and
        # sideslip [rad], submerged fraction of the hull [0, 1]
        "net_mass_kg",
        "alpha_rad",
        "beta_rad",
        "submerged_fraction",
    )

    # Declared for type checkers (the slots are filled in __init__); keep in step with __slots__.
    t_s: float
    x_m: float
    y_m: float
    z_m: float
    q0: float
    q1: float
    q2: float
    q3: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    u_mps: float
    v_mps: float
    w_mps: float
    p_rps: float
    q_rps: float
    r_rps: float
    speed_through_water_mps: float
    vx_mps: float
    vy_mps: float
    vz_mps: float
    r_mrx_m: float
    gamma_rad: float
    m_b_kg: float
    oil_volume_m3: float
    drop_weight_released: bool
    pressure_dbar: float
    temperature_c: float
    salinity_psu: float
    conductivity_s_per_m: float
    density_kg_m3: float
    current_n_mps: float
    current_e_mps: float
    leak: bool
    battery_energy_wh: float
    battery_voltage_v: float
    battery_current_a: float
    at_surface: bool
    net_mass_kg: float
    alpha_rad: float
    beta_rad: float
    submerged_fraction: float

    def __init__(self) -> None:
        for name in slot_names(Truth):  # a bool slot rejects 0 when compiled (docs/architecture.md)
            setattr(self, name, False if name in ("leak", "drop_weight_released", "at_surface") else 0.0)
        self.q0 = 1.0
        self.leak = False
        self.drop_weight_released = False
        self.at_surface = True
        self.submerged_fraction = 1.0

"""Plain data the controllers read and write: the navigation state, the setpoint and the actuator rates.

Slotted objects of floats, allocated once at start-up and overwritten every tick (no allocation per tick).
Angles in radians; pitch positive nose up (Argo descent hangs at -pi/2), heading clockwise from north.
"""

from __future__ import annotations

from duv_native.slots import slot_names


class NavState:
    """The estimator's best knowledge of the vehicle, as the controllers need it."""

    __slots__ = (
        "t_s",
        "phi",  # roll [rad]
        "theta",  # pitch [rad], + nose up
        "psi",  # heading [rad]
        "p",  # body rates [rad/s]
        "q",
        "r",
        "u",  # surge speed through water [m/s] (estimated: there is no DVL)
        "v",
        "w",
        "depth_m",
        "depth_rate_mps",  # + descending
        "r_mrx_m",  # moving-mass axial position, actuator feedback [m]
        "gamma_rad",  # eccentric-mass rotation angle, actuator feedback [rad]
        "m_b_kg",  # variable ballast, actuator feedback [kg], + heavier
    )
    # Declared for type checkers (the slots above hold them; all floats).
    t_s: float
    phi: float
    theta: float
    psi: float
    p: float
    q: float
    r: float
    u: float
    v: float
    w: float
    depth_m: float
    depth_rate_mps: float
    r_mrx_m: float
    gamma_rad: float
    m_b_kg: float

    def __init__(self) -> None:
        for name in slot_names(NavState):
            setattr(self, name, 0.0)


class Setpoint:
    """What the mode machine asks of the controller: y_d = (theta, psi, u) and their rates (feed-forward)."""

    __slots__ = ("theta_d", "psi_d", "u_d", "theta_d_dot", "psi_d_dot", "u_d_dot")
    theta_d: float
    psi_d: float
    u_d: float
    theta_d_dot: float
    psi_d_dot: float
    u_d_dot: float

    def __init__(self) -> None:
        for name in slot_names(Setpoint):
            setattr(self, name, 0.0)


class ActuatorRates:
    """The control inputs u_c = (r_mrx_dot [m/s], gamma_dot [rad/s], m_b_dot [kg/s]), already saturated."""

    __slots__ = ("r_mrx_dot", "gamma_dot", "m_b_dot")

    def __init__(self) -> None:
        self.r_mrx_dot = 0.0
        self.gamma_dot = 0.0
        self.m_b_dot = 0.0

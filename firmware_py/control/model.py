"""The controllers' model constants and actuator limits: frozen, validated dataclasses.

Defaults are the paper's Table A1 plus the reading of the moving-mass travel in docs/parameters.md:
``r_mrx`` is measured from the trim position where gamma = 0 gives a level hull (``x_mr0``, computed from the
fixed mass), range about [-0.21, 0.171] m. The lead wires the final consistent values from the plant's
parameter files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from userinput.errors import ConfigError

from ._backstepping_gen import PARAM_NAMES

_SOURCE = "control model"

#: Body-x of the moving mass at r_mrx = 0 that levels the hull at gamma = 0 with Table A1's fixed mass [m].
X_MR0_TRIM_M = -170.6 * 0.052 / 20.0


def _require(source: str, name: str, ok: bool, allowed: str, value: float) -> None:
    if not ok:
        raise ConfigError(source, name, f"{allowed} (got {value!r})")


@dataclass(frozen=True)
class ControlModel:
    """Constants of the controller's simplified model (SI units; symbols as in docs/model.md / Table A1)."""

    g: float = 9.81  # gravity [m/s^2]
    m_rb: float = 170.6  # fixed (rigid-body) mass [kg]
    x_rb: float = 0.052  # fixed mass's centre of gravity, body x [m]
    z_rb: float = 0.0057  # ... body z (+ below the CB) [m]
    m_mr: float = 20.0  # moving/rotating mass [kg]
    R_mr: float = 0.035  # eccentricity of the rotating mass [m] (consistent set; Table A1: 0.028)
    x_mr0: float = X_MR0_TRIM_M  # body x of the moving mass at r_mrx = 0 [m]
    x_b: float = 0.015  # ballast position, body x [m]
    z_b: float = 0.00033  # ballast position, body z [m]
    I_rb1: float = 3.25  # fixed-mass inertia [kg m^2]
    I_rb2: float = 103.45
    I_rb3: float = 104.06
    I_mr1: float = 2.12  # moving-mass inertia I_mr0 [kg m^2]
    I_mr2: float = 15.4
    I_mr3: float = 1.85
    M_f1: float = 6.48  # added mass [kg]
    M_f2: float = 95.58
    M_f3: float = 98.92
    I_f1: float = 3.55  # added inertia [kg m^2]
    I_f2: float = 44.88
    I_f3: float = 40.18
    K_D0: float = 18.6  # drag [kg/m]
    K_D: float = 380.29  # induced drag [kg/(m rad^2)] (not in the simplified model; kept for the record)
    K_L0: float = 0.0  # lift [kg/m]
    K_L: float = 330.99  # lift slope [kg/(m rad)]
    K_beta: float = -160.65  # side force [kg/(m rad)]
    K_MR: float = -132.27  # roll moment from sideslip [kg/rad]
    K_p: float = -42.23  # roll damping [kg s/rad]
    K_M0: float = 0.0  # pitch moment [kg]
    K_M: float = -116.74  # pitch moment slope [kg/rad]
    K_q: float = -292.64  # pitch damping [kg s/rad]
    K_MY: float = 96.1  # yaw moment from sideslip [kg/rad]
    K_r: float = -263.3  # yaw damping [kg s/rad]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            _require(
                _SOURCE, f.name, isinstance(value, float | int) and math.isfinite(value), "finite", value
            )
        positive: tuple[str, ...] = (
            "g",
            "m_rb",
            "m_mr",
            "R_mr",
            "M_f1",
            "M_f2",
            "M_f3",
            "I_f1",
            "I_f2",
            "I_f3",
            "K_D0",
        )
        positive += ("I_rb1", "I_rb2", "I_rb3", "I_mr1", "I_mr2", "I_mr3")
        for name in positive:
            _require(_SOURCE, name, getattr(self, name) > 0.0, "must be > 0", getattr(self, name))
        for name in ("K_p", "K_q", "K_r"):  # damping must damp
            _require(_SOURCE, name, getattr(self, name) < 0.0, "must be < 0 (damping)", getattr(self, name))
        _require(_SOURCE, "R_mr", self.R_mr < 0.5, "must be < 0.5 m (inside the hull)", self.R_mr)
        _require(_SOURCE, "x_mr0", abs(self.x_mr0) < 1.5, "must be within the hull, |x| < 1.5 m", self.x_mr0)

    @property
    def m(self) -> float:
        """Vehicle mass without ballast [kg]."""
        return self.m_rb + self.m_mr

    @property
    def M1(self) -> float:
        """Surge mass incl. added mass [kg]."""
        return self.m + self.M_f1

    @property
    def M2(self) -> float:
        """Sway mass incl. added mass [kg]."""
        return self.m + self.M_f2

    @property
    def M3(self) -> float:
        """Heave mass incl. added mass [kg]."""
        return self.m + self.M_f3

    @property
    def J1(self) -> float:
        """Roll inertia incl. added inertia [kg m^2] (constant: the gamma dependence is dropped)."""
        return self.I_rb1 + self.I_mr1 + self.I_f1

    @property
    def J2(self) -> float:
        """Pitch inertia incl. added inertia [kg m^2]."""
        return self.I_rb2 + self.I_mr2 + self.I_f2

    @property
    def J3(self) -> float:
        """Yaw inertia incl. added inertia [kg m^2]."""
        return self.I_rb3 + self.I_mr3 + self.I_f3

    def gen_params(self) -> list[float]:
        """The constants in the order the generated code expects (``PARAM_NAMES``); call once at start-up."""
        return [float(getattr(self, name)) for name in PARAM_NAMES]


@dataclass(frozen=True)
class ActuatorLimits:
    """Range and rate limits of the three actuators (paper Eq. 27); positions as the actuators report them."""

    r_mrx_min_m: float = -0.21
    r_mrx_max_m: float = 0.171
    r_mrx_rate_max_mps: float = 0.004
    gamma_min_rad: float = -math.pi
    gamma_max_rad: float = math.pi
    gamma_rate_max_rad_s: float = 0.2
    m_b_min_kg: float = -1.5
    m_b_max_kg: float = 1.5
    m_b_rate_max_kgps: float = 1.0e-3
    #: The ballast's rate limit when it gets heavier [kg/s] (the valve lets the sea push the oil back in,
    #: much faster than the pump pushes it out; 0: m_b_rate_max_kgps). Only the vertical law uses it: the
    #: glide laws' filters and the inflection look-ahead stay on the symmetric pump rate.
    m_b_bleed_rate_max_kgps: float = 0.0
    #: The pump's rate at the surface [kg/s] (0: m_b_rate_max_kgps at every depth): the vertical law's
    #: lighter rate falls linearly from it at 0 m to m_b_rate_max_kgps at PUMP_RATED_DEPTH_M.
    m_b_pump0_rate_kgps: float = 0.0
    #: First-order time constants of the actuators' approach to their targets [s] (0: none). The glide law
    #: inverts them with a lead (docs/control.md, "Actuator dynamics"); the vehicle's ACT_*_TAU_S.
    r_mrx_tau_s: float = 0.0
    gamma_tau_s: float = 0.0
    m_b_tau_s: float = 0.0

    def __post_init__(self) -> None:
        src = "actuator limits"
        for f in fields(self):
            value = getattr(self, f.name)
            _require(src, f.name, isinstance(value, float | int) and math.isfinite(value), "finite", value)
        for lo, hi in (
            ("r_mrx_min_m", "r_mrx_max_m"),
            ("gamma_min_rad", "gamma_max_rad"),
            ("m_b_min_kg", "m_b_max_kg"),
        ):
            _require(src, hi, getattr(self, hi) > getattr(self, lo), f"must be > {lo}", getattr(self, hi))
        for name in ("r_mrx_rate_max_mps", "gamma_rate_max_rad_s", "m_b_rate_max_kgps"):
            _require(src, name, getattr(self, name) > 0.0, "must be > 0", getattr(self, name))
        for name in ("m_b_bleed_rate_max_kgps", "m_b_pump0_rate_kgps"):
            _require(src, name, getattr(self, name) >= 0.0, "must be >= 0", getattr(self, name))
        for name in ("r_mrx_tau_s", "gamma_tau_s", "m_b_tau_s"):
            _require(src, name, 0.0 <= getattr(self, name) <= 100.0, "in [0, 100] s", getattr(self, name))

"""Gains of the three controllers: frozen, validated dataclasses (meaning and units in docs/control.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from userinput.errors import ConfigError


def _check_all(obj: object, source: str, nonneg: tuple[str, ...] = ()) -> None:
    """Every field finite; the named ones >= 0; every other one > 0."""
    for f in fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        if not (isinstance(value, float | int) and math.isfinite(value)):
            raise ConfigError(source, f.name, f"must be a finite number (got {value!r})")
        if f.name in nonneg:
            if value < 0.0:
                raise ConfigError(source, f.name, f"must be >= 0 (got {value!r})")
        elif value <= 0.0:
            raise ConfigError(source, f.name, f"must be > 0 (got {value!r})")


@dataclass(frozen=True)
class BacksteppingGains:
    """Gains c_i of the backstepping chains [1/s] and the reference filter and singularity guards.

    The paper's Lyapunov argument (Eq. 62) needs c2, c3, c4, c10, c11, c12 >= 0.5 and c8, c9 >= 1; strict
    inequality makes V strictly decrease. ``ref_omega_rad_s`` is the bandwidth of the third-order reference
    filter that turns setpoint steps into smooth references (0: no filter, the setpoint is the reference).
    """

    c2: float = 0.6  # pitch error
    c3: float = 0.6  # heading error
    c4: float = 0.6  # speed error
    c8: float = 1.2  # pitch-rate error
    c9: float = 1.2  # heading-rate error
    c10: float = 0.6  # pitch-acceleration error
    c11: float = 0.6  # heading-acceleration error
    c12: float = 0.6  # speed-acceleration error
    ref_omega_rad_s: float = 0.12  # pitch/heading reference filter bandwidth (0 = off)
    ref_omega_u_rad_s: float = 0.05  # speed reference filter bandwidth (0 = off)
    ref_rate_max_rad_s: float = 0.02  # max reference pitch/heading rate
    det_min: float = 1.0e-4  # |det A| / (|A|_F^2) below which the 2x2 solve is damped
    damping: float = 1.0e-3  # damped-least-squares lambda (relative to |A|_F)
    cos_theta_min: float = 0.1  # |cos theta| below this: heading channel off (near vertical)
    sin_theta_min: float = 0.15  # |sin theta| below this: the speed channel is damped (level attitude)

    def __post_init__(self) -> None:
        _check_all(self, "backstepping gains", nonneg=("ref_omega_rad_s", "ref_omega_u_rad_s"))
        for name in ("c2", "c3", "c4", "c10", "c11", "c12"):
            if getattr(self, name) < 0.5:
                raise ConfigError("backstepping gains", name, f"must be >= 0.5 (got {getattr(self, name)!r})")
        for name in ("c8", "c9"):
            if getattr(self, name) < 1.0:
                raise ConfigError("backstepping gains", name, f"must be >= 1 (got {getattr(self, name)!r})")
        for name in ("cos_theta_min", "sin_theta_min"):
            if getattr(self, name) >= 1.0:
                raise ConfigError("backstepping gains", name, "must be < 1")

    def chain(self) -> list[float]:
        """c2, c3, c4, c8, c9, c10, c11, c12 in the generated code's order."""
        return [self.c2, self.c3, self.c4, self.c8, self.c9, self.c10, self.c11, self.c12]


@dataclass(frozen=True)
class PidGains:
    """Baseline glider: PID pitch -> mass position, PID heading -> roll-mass angle, PI speed -> ballast."""

    pitch_kp_m_per_rad: float = 0.12  # moving-mass offset per rad of pitch error
    pitch_ki_m_per_rad_s: float = 0.004
    pitch_kd_m_s_per_rad: float = 0.6
    pitch_i_max_m: float = 0.04  # bound of the pitch integral's mass offset (it trims the feed-forward)
    mass_pos_k_1_s: float = 0.2  # inner loop: mass rate = k * (position command - position)
    heading_kp: float = 1.0  # eccentric-mass angle per rad of heading error [rad/rad]
    heading_ki_1_s: float = 0.005
    heading_kd_s: float = 6.0
    gamma_max_rad: float = 1.0  # roll-mass angle limit in glide (the firmware's ACT_GAM_GLIDE)
    gamma_k_1_s: float = 1.0  # inner loop: gamma rate = k * (angle command - angle)
    speed_kp_kg_s_per_m: float = 1.0  # ballast per m/s of speed error
    speed_ki_kg_per_m: float = 0.01
    ballast_k_1_s: float = 0.05  # inner loop: ballast rate = k * (ballast command - ballast)
    sin_theta_min: float = 0.15  # below this |sin theta_d| the ballast feed-forward is capped
    on_leg_rad: float = 0.2  # |theta - theta_d| below this: on the leg, the integrators run
    sched_ref_pitch_rad: float = math.radians(45.0)  # the glide the pitch gains were tuned at (the paper's)
    sched_ref_speed_mps: float = 0.4
    sched_min: float = 0.25  # lowest pitch-gain scale (1: no schedule)
    lead_ratio: float = 0.25  # actuator lead's pole over its zero: tau_f = lead_ratio x the actuator's tau

    def __post_init__(self) -> None:
        _check_all(
            self,
            "pid gains",
            nonneg=(
                "pitch_ki_m_per_rad_s",
                "pitch_kd_m_s_per_rad",
                "heading_ki_1_s",
                "heading_kd_s",
                "speed_ki_kg_per_m",
                "speed_kp_kg_s_per_m",
            ),
        )
        if self.lead_ratio > 1.0:
            raise ConfigError("pid gains", "lead_ratio", "must be <= 1 (a lead, not a lag)")
        if self.sched_min > 1.0:
            raise ConfigError("pid gains", "sched_min", "must be <= 1 (the schedule only lowers the gains)")


@dataclass(frozen=True)
class VerticalGains:
    """Argo (vertical): gamma held at pi, mass parked, depth rate by ballast (PI + drag feed-forward)."""

    gamma_k_1_s: float = 1.0  # gamma rate = k * wrap(pi - gamma)
    mass_pos_k_1_s: float = 0.2  # mass rate = k * (park position - position)
    rate_kp_kg_s_per_m: float = 2.0  # ballast per m/s of depth-rate error
    rate_ki_kg_per_m: float = 0.06
    ballast_k_1_s: float = 0.1  # ballast rate = k * (ballast command - ballast)
    r_mrx_nose_down_m: float = 0.171  # mass park position for a nose-down hang (theta_d < 0)
    r_mrx_nose_up_m: float = -0.21  # ... for a nose-up hang (theta_d > 0)

    def __post_init__(self) -> None:
        src = "vertical gains"
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, float | int) and math.isfinite(value)):
                raise ConfigError(src, f.name, f"must be a finite number (got {value!r})")
        for name in ("gamma_k_1_s", "mass_pos_k_1_s", "ballast_k_1_s"):
            if getattr(self, name) <= 0.0:
                raise ConfigError(src, name, f"must be > 0 (got {getattr(self, name)!r})")
        for name in ("rate_kp_kg_s_per_m", "rate_ki_kg_per_m"):
            if getattr(self, name) < 0.0:
                raise ConfigError(src, name, f"must be >= 0 (got {getattr(self, name)!r})")


@dataclass(frozen=True)
class GlideBacksteppingGains:
    """Gains of the command-filtered adaptive backstepping glide law (docs/control.md, "The glide law").

    Three chains, each ``output -> rate -> actuator``: pitch (theta -> pitch rate -> r_mrx), heading (psi ->
    turn rate -> gamma, the roll path) and speed (u -> m_b). ``c_*`` are the chains' gains [1/s], ``rho_*``
    the weights of the actuator (and rate) errors in the Lyapunov function (any value > 0 keeps V
    decreasing; they set how hard the actuator step corrects the step before it). ``ad_*`` are the
    adaptation gains, ``*_max`` the projection bounds of the estimates.
    """

    c_theta: float = 0.15  # pitch error [1/s]
    c_q: float = 0.5  # pitch-rate error [1/s] (at the design glide; scheduled by glide pitch and speed)
    rho_q: float = 25.0  # weight of the pitch-rate error [s^2]
    c_rmx: float = 0.5  # moving-mass error [1/s]
    rho_rmx: float = 2.0e3  # weight of the moving-mass error [1/m^2] (V's terms in rad^2)
    c_psi: float = 0.04  # heading error [1/s]
    c_turn: float = 0.1  # turn-rate error [1/s]
    c_gamma: float = 0.5  # eccentric-mass angle error [1/s]
    rho_turn: float = 400.0  # weight of the turn-rate error [s^2]
    rho_gamma: float = 0.5  # weight of the angle error [-]
    c_u: float = 0.03  # speed error [1/s]
    c_mb: float = 0.1  # ballast error [1/s]
    rho_mb: float = 3.0  # weight of the ballast error [m^2/(kg^2 s^2)] (V's speed terms in m^2/s^2)
    ad_buoy: float = 0.5  # buoyancy-offset adaptation gain [kg^2 s^2 / m^2]
    obs_gain_1_s: float = 0.04  # gain l of the surge predictor that drives the composite adaptation [1/s]
    obs_weight: float = 1.0  # weight kappa of the prediction error in the composite adaptation
    buoy_max_kg: float = 1.5  # |b_hat| projection bound [kg]
    ad_moment: float = 20.0  # pitch-moment-offset adaptation gain [N^2 m^2]
    moment_max_nm: float = 3.0  # |d_hat| projection bound [N m]
    ad_turn: float = 2.0e-4  # turn-bias adaptation gain [-]
    turn_bias_max_rad_s: float = 0.02  # |turn-bias estimate| projection bound [rad/s]
    turn_gain_level: float = 0.041  # turn rate per rad of gamma at level pitch [1/s]
    turn_gain_slope: float = 0.037  # its decrease per unit sin(theta) (diving turns faster) [1/s]
    turn_gain_min: float = 0.008  # floor of the scheduled turn gain [1/s]
    turn_tau_s: float = 4.0  # time constant of the turn rate's response to gamma [s]
    filter_omega_rad_s: float = 0.5  # command-filter bandwidth (moving mass, gamma) [rad/s]
    filter_omega_mb_rad_s: float = 0.2  # command-filter bandwidth (ballast) [rad/s]
    rate_margin: float = 0.9  # fraction of each actuator rate limit the command filter may use
    lead_ratio: float = 0.25  # actuator lead's pole over its zero: tau_f = lead_ratio x the actuator's tau
    sched_ref_pitch_rad: float = math.radians(45.0)  # the glide the pitch chain was tuned at (the paper's)
    sched_ref_speed_mps: float = 0.4
    sched_min: float = 0.25  # lowest scale of c_q (1: no schedule; docs/control.md, "pitch schedule")
    ref_omega_rad_s: float = 0.12  # pitch/heading reference filter bandwidth (0 = off)
    ref_omega_u_rad_s: float = 0.05  # speed reference filter bandwidth (0 = off)
    ref_rate_max_rad_s: float = 0.02  # max reference pitch/heading rate
    cos_theta_min: float = 0.2  # |cos theta| floor of the moving-mass lever (near vertical)
    sin_theta_min: float = 0.15  # |sin theta| below this: the speed chain is off (no lever), ballast driven

    def __post_init__(self) -> None:
        _check_all(self, "backstepping gains", nonneg=("ref_omega_rad_s", "ref_omega_u_rad_s"))
        for name in ("cos_theta_min", "sin_theta_min"):
            if getattr(self, name) >= 1.0:
                raise ConfigError("backstepping gains", name, "must be < 1")
        if self.rate_margin > 1.0:
            raise ConfigError("backstepping gains", "rate_margin", "must be <= 1")
        if self.lead_ratio > 1.0:
            raise ConfigError("backstepping gains", "lead_ratio", "must be <= 1 (a lead, not a lag)")
        if self.sched_min > 1.0:
            raise ConfigError(
                "backstepping gains", "sched_min", "must be <= 1 (the schedule only lowers the gains)"
            )

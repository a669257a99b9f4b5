"""Navigation that knows what it can reach: the glide polar against the estimated current.

A glider's speed through the water comes from its net buoyancy: in a steady glide at pitch theta (the path
angle, the angle of attack neglected) drag balances the along-path weight, ``K_D0 u^2 = m_b g sin(theta)``,
so the ballast the buoyancy engine can give (:data:`NAV_MB_MAX_KG`) caps the speed at

    u_max(theta) = sqrt(m_b_max g sin(theta) / K_D0)

and the horizontal speed through the water is ``u cos(theta)``. In a yo band of height H the engine also has
to swap the ballast at every inflection (``2 m_b`` at the pump's rate), a time the glide flies slow; the mean
horizontal speed over a half-yo is, with the swap counted at half speed (:data:`SWAP_SPEED_SHARE`),

    V_h = u cos(theta) T_g / (T_g + (1 - SWAP_SPEED_SHARE) T_s),  T_g = H / (u sin theta),  T_s = 2 m_b / pump

so a faster glide needs more ballast and spends longer swapping it: the polar has an optimum inside the
mission's limits, not at their corner. Through a current c (north, east) toward a goal along course chi the
vehicle crabs (firmware_py/core/current_estimate.py) and makes good, toward the goal,

    progress = V_h cos(crab) + c_along,   sin(crab) = clip(c_perp / V_h, +-MAX_CRAB_SIN)

:class:`Navigator` evaluates that on a fixed grid of (pitch, speed) within the leg's limits (``pitch_min_deg``
to its pitch, ``speed_mps`` to ``max_speed_mps``) and keeps the glide of best progress, the progress, and the
time of arrival ``distance / progress`` (NaN when no glide makes progress: the waypoint is unreachable, and
the leg's ``on_unreachable`` policy decides what the vehicle does). Plain floats; no allocation per call.
"""

from __future__ import annotations

import math

from firmware_py.core.current_estimate import MAX_CRAB_SIN

#: The net buoyancy [kg] the navigator lets a glide use: two thirds of the 1.5 kg engine, leaving the rest for
#: the trim error the glide law learns (a hull +-0.3 kg off) and for braking at the band edges.
NAV_MB_MAX_KG = 1.0
#: Share of the nominal speed the glide keeps, on average, while the ballast swaps at an inflection. 0.5 is
#: the linear run-down; the measured current_crossing glides (0.198 m/s mean surge for 0.35 asked, 25 deg,
#: a 90 m band) sit between that and no speed at all (docs/firmware.md, "Navigation").
SWAP_SPEED_SHARE = 0.5
#: Below this progress toward the goal [m/s] a waypoint is unreachable (an ETA beyond ~55 h at 1 km).
NAV_MIN_PROGRESS_MPS = 0.005
#: The shortest leg [s] whose fix-to-fix progress is believed (a glide leg of one yo takes ~1,800 s).
MADE_GOOD_MIN_S = 600.0
#: Grid of the glide search: pitch magnitudes x speeds.
N_PITCH = 7
N_SPEED = 6
G = 9.81
#: Below this share of the glide's steady horizontal speed the heading setpoint stops turning (see
#: :func:`turn_share`): a hull at a twentieth of its glide speed has no turn to speak of.
TURN_MIN_SHARE = 0.05


def turn_share(horiz_speed_mps: float, glide_horiz_mps: float) -> float:
    """How much of the setpoint's turn rate the hull can follow now: its horizontal speed over the glide's.

    A glider turns by rolling its lift: the yaw rate it gets is proportional to its speed through the water,
    and at an inflection that speed all but vanishes (the ballast swaps, the pitch passes level). A heading
    setpoint ramping on at its full rate there runs away from a hull that cannot follow (current_crossing
    against 0.1 m/s following: 1.0-1.5 rad of error at each half turn that met an inflection, 85 % of the
    square of GLIDE_DOWN's 0.447 rad rms), so the ramp is scaled by this share: 1 gliding, 0 at a stop.
    """
    if not glide_horiz_mps > 0.0 or horiz_speed_mps != horiz_speed_mps:
        return 1.0
    share = horiz_speed_mps / glide_horiz_mps
    if share < TURN_MIN_SHARE:
        return 0.0
    return share if share < 1.0 else 1.0


def glide_speed_max(pitch_rad: float, k_d0: float, mb_max_kg: float) -> float:
    """The fastest steady glide [m/s] at pitch magnitude ``pitch_rad`` the ballast ``mb_max_kg`` can give."""
    s = abs(math.sin(pitch_rad))
    return math.sqrt(mb_max_kg * G * s / k_d0)


def mean_horizontal_speed(
    pitch_rad: float, speed_mps: float, band_m: float, k_d0: float, pump_kgps: float
) -> float:
    """Mean horizontal speed through the water [m/s] of yos at (``pitch_rad``, ``speed_mps``) in ``band_m``.

    The steady glide's ``u cos(theta)`` derated by the inflections' ballast swaps (module docstring).
    """
    s = abs(math.sin(pitch_rad))
    if s < 1e-3 or speed_mps <= 0.0:
        return 0.0
    m_b = k_d0 * speed_mps * speed_mps / (G * s)
    t_glide = band_m / (speed_mps * s) if band_m > 0.0 else 0.0
    t_swap = 2.0 * m_b / pump_kgps
    duty = t_glide / (t_glide + (1.0 - SWAP_SPEED_SHARE) * t_swap) if t_glide > 0.0 else 1.0
    return speed_mps * math.cos(pitch_rad) * duty


def progress_toward(course_rad: float, v_h_mps: float, cur_n_mps: float, cur_e_mps: float) -> float:
    """Speed made good along ``course_rad`` [m/s] at ``v_h_mps`` through the water, crabbing."""
    c = math.cos(course_rad)
    s = math.sin(course_rad)
    along = cur_n_mps * c + cur_e_mps * s
    if v_h_mps <= 1e-6:
        return along
    x = (-cur_n_mps * s + cur_e_mps * c) / v_h_mps
    if x > MAX_CRAB_SIN:
        x = MAX_CRAB_SIN
    elif x < -MAX_CRAB_SIN:
        x = -MAX_CRAB_SIN
    return v_h_mps * math.sqrt(1.0 - x * x) + along


class Navigator:
    """The glide of best progress toward a goal through the estimated current, and the arrival time."""

    __slots__ = (
        "k_d0",
        "pump_kgps",
        "mb_max_kg",
        "pitch_rad",
        "speed_mps",
        "v_h_mps",
        "progress_mps",
        "hold_pitch_rad",
        "hold_speed_mps",
        "hold_v_h_mps",
        "eta_s",
        "distance_m",
        "reachable",
        "made_good_mps",
        "leg_t0_s",
        "leg_d0_m",
        "leg_wp_lat",
        "leg_wp_lon",
        "leg_arrived",
    )

    def __init__(
        self, k_d0: float = 18.6, pump_kgps: float = 1.5e-3, mb_max_kg: float = NAV_MB_MAX_KG
    ) -> None:
        self.k_d0 = k_d0
        self.pump_kgps = pump_kgps
        self.mb_max_kg = mb_max_kg
        #: The chosen glide: pitch magnitude [rad], speed through water [m/s], its mean horizontal speed.
        self.pitch_rad = math.nan
        self.speed_mps = math.nan
        self.v_h_mps = 0.0
        #: Best speed made good toward the goal [m/s] (negative: losing ground whatever the glide).
        self.progress_mps = math.nan
        #: The glide of the fastest horizontal speed through the water (station keeping into the current).
        self.hold_pitch_rad = math.nan
        self.hold_speed_mps = math.nan
        self.hold_v_h_mps = 0.0
        #: Time of arrival from now [s] at the present progress (NaN: unreachable or no plan).
        self.eta_s = math.nan
        self.distance_m = math.nan
        self.reachable = True
        #: What the last glide leg to this waypoint made good toward it [m/s], from fix to fix (NaN: none).
        #: The polar and the estimate are models (the estimate takes the dead reckoning's speed error for
        #: water); this is the ground's word, and the plan takes the lower of the two.
        self.made_good_mps = math.nan
        self.leg_t0_s = math.nan
        self.leg_d0_m = math.nan
        self.leg_wp_lat = math.nan
        self.leg_wp_lon = math.nan
        #: The waypoint was reached on the leg under way (what it then made good is station keeping's).
        self.leg_arrived = False

    def start_leg(self, t_s: float, distance_m: float, wp_lat_deg: float, wp_lon_deg: float) -> None:
        """A waypoint leg begins ``distance_m`` from its waypoint (at the surface: a fix).

        If the previous waypoint leg went to the same waypoint, what it made good since its start becomes
        :attr:`made_good_mps` (the first glide leg of current_crossing is one yo and a surfacing for this);
        not if it got there (:attr:`leg_arrived`): a hull loitering about the point makes nothing good, and
        a "hold" or "surface" policy must not take that for an unreachable waypoint.
        """
        same = wp_lat_deg == self.leg_wp_lat and wp_lon_deg == self.leg_wp_lon and not self.leg_arrived
        self.leg_arrived = False
        dt = t_s - self.leg_t0_s
        if same and dt >= MADE_GOOD_MIN_S:
            self.made_good_mps = (self.leg_d0_m - distance_m) / dt
        else:
            self.made_good_mps = math.nan
        self.leg_t0_s = t_s
        self.leg_d0_m = distance_m
        self.leg_wp_lat = wp_lat_deg
        self.leg_wp_lon = wp_lon_deg

    def configure(self, k_d0: float, pump_kgps: float, mb_max_kg: float = NAV_MB_MAX_KG) -> None:
        """The drag K_D0 [kg/m], the pump's rate [kg/s] and the ballast a glide may use [kg]."""
        self.k_d0 = k_d0
        self.pump_kgps = pump_kgps
        self.mb_max_kg = mb_max_kg

    def plan(
        self,
        course_rad: float,
        distance_m: float,
        cur_n_mps: float,
        cur_e_mps: float,
        pitch_lo_rad: float,
        pitch_hi_rad: float,
        speed_lo_mps: float,
        speed_hi_mps: float,
        band_m: float,
    ) -> None:
        """Search the (pitch, speed) grid of the leg's limits for the best progress along ``course_rad``.

        Pitch magnitudes in [``pitch_lo_rad``, ``pitch_hi_rad``], speeds in [``speed_lo_mps``,
        ``speed_hi_mps``], each capped at what the ballast can give at that pitch.
        """
        best = -math.inf
        best_vh = -1.0
        k = self.k_d0
        mb = self.mb_max_kg
        pump = self.pump_kgps
        for i in range(N_PITCH):
            p = pitch_lo_rad + (pitch_hi_rad - pitch_lo_rad) * i / (N_PITCH - 1)
            u_cap = glide_speed_max(p, k, mb)
            for j in range(N_SPEED):
                u = speed_lo_mps + (speed_hi_mps - speed_lo_mps) * j / (N_SPEED - 1)
                if u > u_cap:
                    u = u_cap
                vh = mean_horizontal_speed(p, u, band_m, k, pump)
                prog = progress_toward(course_rad, vh, cur_n_mps, cur_e_mps)
                if prog > best + 1e-9:
                    best = prog
                    self.pitch_rad = p
                    self.speed_mps = u
                    self.v_h_mps = vh
                if vh > best_vh + 1e-9:
                    best_vh = vh
                    self.hold_pitch_rad = p
                    self.hold_speed_mps = u
                    self.hold_v_h_mps = vh
        mg = self.made_good_mps
        if mg == mg and mg < best:
            best = mg  # the ground said less than the polar: believe the ground
        self.progress_mps = best
        self.reachable = best > NAV_MIN_PROGRESS_MPS
        self.update_eta(distance_m)

    def update_eta(self, distance_m: float) -> None:
        """Arrival time [s] over ``distance_m`` at the planned progress (NaN when unreachable)."""
        self.distance_m = distance_m
        p = self.progress_mps
        self.eta_s = distance_m / p if p > NAV_MIN_PROGRESS_MPS and distance_m == distance_m else math.nan

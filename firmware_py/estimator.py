"""The navigation estimator: attitude, depth, vertical speed, speed through water, dead-reckoned position.

- Attitude from the AHRS quaternion (body -> inertial, w x y z; robust at pitch +-90 deg where Argo mode
  hangs), converted to Euler angles (ZYX, pitch + nose up); the AHRS Euler fields are the fallback when the
  quaternion is missing or not unit-norm.
- Depth from pressure with the UNESCO 1983 formula (Fofonoff & Millard, Saunders-Fofonoff), math only: the
  firmware carries no TEOS-10 library. Latitude from the last GPS fix, else the parameter EST_LAT_DEG.
- Depth and vertical speed: a critically damped alpha-beta filter (Brown's double exponential smoothing, theta
  = exp(-dt/EST_VZ_TAU_S), alpha = 1 - theta^2, beta = (1 - theta)^2) run on each pressure SAMPLE with the
  samples' receive times, not the tick: it follows a constant descent without lag and, at the sensor's 0.6
  dbar noise and 10 Hz, gives about 0.008 m/s of vertical-speed noise at the default 5 s. The surface flag
  uses the filtered depth with 0.5 m of hysteresis above EST_SURF_M.
- Speed through water (there is no DVL): from the vertical speed and the pitch with the steady-glide model of
  docs/model.md (Eq. 24): the angle of attack alpha solves pitch = xi(alpha) - alpha with tan xi = (K_D0 + K_D
  alpha^2) / (K_L alpha) on the low-alpha branch (tabulated at start-up), the path angle is xi = |pitch| +
  alpha and the speed is U = |dz/dt| / sin(xi); surge u = U cos(alpha), heave w = U sin(alpha). Above
  EST_VERT_DEG of |pitch| the hull is vertical and u = -dz/dt sin(pitch). When the motion disagrees with the
  nose (sinking nose up), no glide is assumed: u = -dz/dt sin(pitch), w = dz/dt cos(pitch).
- Position: dead reckoning while submerged (horizontal speed U cos(xi) along the heading, plus the current
  estimated from the previous dives: firmware_py/current_estimate.py), reset to the GPS fix at the surface;
  the first fix after a dive refines the current estimate.
"""

from __future__ import annotations

import math
from array import array

from firmware_py.control.types import NavState
from firmware_py.current_estimate import CurrentEstimate
from firmware_py.inputs import SensorInputs
from firmware_py.params import EstParams

EARTH_RADIUS_M = 6371000.0
TWO_PI = 2.0 * math.pi
GAMMA_CUT = 0.5 * math.pi  # nav.gamma_rad is in [-pi/2, 3 pi/2)
_ALPHA_TABLE_STEP_DEG = 0.25
#: Largest steady-glide angle of attack the estimator models [rad] (~29 deg; a glider stalls far below it).
#: It bounds the alpha table whatever EST_KD is: sqrt(K_D0 / K_D) grows without limit as K_D -> 0, and with
#: it the table length (memory and start-up time) and the cost of a parameter change in the control loop.
ALPHA_MAX_RAD = 0.5
#: So the table never has more than this many entries ((90 deg + 29 deg) / 0.25 deg + 2).
ALPHA_TABLE_MAX_LEN = int((90.0 + math.degrees(ALPHA_MAX_RAD)) / _ALPHA_TABLE_STEP_DEG) + 2


def depth_from_pressure_m(p_dbar: float, lat_deg: float) -> float:
    """Depth [m] from pressure [dbar] at latitude [deg]: UNESCO Tech. Paper 44 (1983), check value 9712.653 m.

    Fofonoff & Millard's formula for the standard ocean (0 deg C, 35 PSU); accurate to about 0.1 m in the open
    ocean, ample for the depth loops (TEOS-10 in the plant gives slightly different numbers).
    """
    x = math.sin(lat_deg / 57.29578)
    x = x * x
    gr = 9.780318 * (1.0 + (5.2788e-3 + 2.36e-5 * x) * x) + 1.092e-6 * p_dbar
    return ((((-1.82e-15 * p_dbar + 2.279e-10) * p_dbar - 2.2512e-5) * p_dbar + 9.72659) * p_dbar) / gr


def glide_path_deg(alpha_rad: float, K_D0: float, K_D: float, K_L: float) -> float:
    """Steady-glide path angle xi [deg] at angle of attack alpha > 0 (docs/model.md, steady-glide polar)."""
    return math.degrees(math.atan2(K_D0 + K_D * alpha_rad * alpha_rad, K_L * alpha_rad))


class Estimator:
    """Fills a :class:`NavState` from :class:`SensorInputs`; no allocation per update."""

    __slots__ = (
        "prm",
        "nav",
        "alpha_tab",
        "pitch_min_deg",
        "alpha_max_rad",
        "_last_p_t",
        "depth_raw_m",
        "lat_deg",
        "lon_deg",
        "ref_lat_deg",
        "ref_lon_deg",
        "north_m",
        "east_m",
        "speed_mps",
        "horiz_speed_mps",
        "path_rad",
        "alpha_rad",
        "at_surface",
        "has_fix",
        "attitude_source",
        "_last_gps_t",
        "_last_t",
        "current",
    )

    def __init__(self, prm: EstParams) -> None:
        self.nav = NavState()
        self.prm = prm
        self.alpha_tab = array("d")
        self.pitch_min_deg = 0.0
        self.alpha_max_rad = 0.0
        self.configure(prm)
        self._last_p_t = math.nan
        self.depth_raw_m = math.nan
        self.lat_deg = math.nan
        self.lon_deg = math.nan
        self.ref_lat_deg = math.nan
        self.ref_lon_deg = math.nan
        self.north_m = 0.0
        self.east_m = 0.0
        self.speed_mps = 0.0
        self.horiz_speed_mps = 0.0
        self.path_rad = 0.0
        self.alpha_rad = 0.0
        self.at_surface = True
        self.has_fix = False
        self.attitude_source = 0  # 0 none yet, 1 quaternion, 2 Euler fallback
        self._last_gps_t = math.nan
        self._last_t = math.nan
        #: Depth-averaged current from the surfacing fixes (dead reckoning adds it).
        self.current = CurrentEstimate()

    def configure(self, prm: EstParams) -> None:
        """Apply parameters and tabulate alpha(|pitch|) of the steady glide."""
        self.prm = prm
        kd0, kd, kl = prm.EST_KD0, prm.EST_KD, prm.EST_KL
        # minimum path angle (the polar's tangent point), capped: pitch(alpha) still decreases on (0, a_star]
        a_star = min(math.sqrt(kd0 / kd), ALPHA_MAX_RAD) if kd > 0.0 else ALPHA_MAX_RAD
        self.alpha_max_rad = a_star
        self.pitch_min_deg = glide_path_deg(a_star, kd0, kd, kl) - math.degrees(a_star)
        n = min(int((90.0 - self.pitch_min_deg) / _ALPHA_TABLE_STEP_DEG) + 2, ALPHA_TABLE_MAX_LEN)
        tab = array("d", [0.0]) * n
        for i in range(n):
            target = min(self.pitch_min_deg + i * _ALPHA_TABLE_STEP_DEG, 90.0)
            lo, hi = 1e-9, a_star  # pitch(alpha) decreases on (0, a_star]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if glide_path_deg(mid, kd0, kd, kl) - math.degrees(mid) > target:
                    lo = mid
                else:
                    hi = mid
            tab[i] = 0.5 * (lo + hi)
        self.alpha_tab = tab

    def alpha_for_pitch(self, abs_pitch_deg: float) -> float:
        """Steady-glide angle of attack [rad] for |pitch| [deg] (the stall-side limit below the minimum)."""
        x = (abs_pitch_deg - self.pitch_min_deg) / _ALPHA_TABLE_STEP_DEG
        if x <= 0.0:
            return self.alpha_max_rad
        tab = self.alpha_tab
        i = int(x)
        if i >= len(tab) - 1:
            return tab[len(tab) - 1]
        f = x - i
        return tab[i] + f * (tab[i + 1] - tab[i])

    def reset_position(self, lat_deg: float, lon_deg: float) -> None:
        """Restart dead reckoning at a known position."""
        self.ref_lat_deg = lat_deg
        self.ref_lon_deg = lon_deg
        self.lat_deg = lat_deg
        self.lon_deg = lon_deg
        self.north_m = 0.0
        self.east_m = 0.0

    def update(self, t_s: float, si: SensorInputs) -> NavState:
        """One estimator step at tick time ``t_s``."""
        nav = self.nav
        prm = self.prm
        dt = 0.0 if math.isnan(self._last_t) else t_s - self._last_t
        self._last_t = t_s
        nav.t_s = t_s
        # attitude
        q0, q1, q2, q3 = si.q0, si.q1, si.q2, si.q3
        n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
        if n2 == n2 and abs(n2 - 1.0) < 0.2:  # n2 == n2: not NaN
            s = 2.0 * (q0 * q2 - q3 * q1) / n2
            s = 1.0 if s > 1.0 else (-1.0 if s < -1.0 else s)
            nav.theta = math.asin(s)
            nav.phi = math.atan2(2.0 * (q0 * q1 + q2 * q3), n2 - 2.0 * (q1 * q1 + q2 * q2))
            nav.psi = math.atan2(2.0 * (q0 * q3 + q1 * q2), n2 - 2.0 * (q2 * q2 + q3 * q3))
            self.attitude_source = 1
        elif si.pitch_rad == si.pitch_rad:
            nav.phi = si.roll_rad
            nav.theta = si.pitch_rad
            nav.psi = si.heading_rad
            self.attitude_source = 2
        if si.p_rps == si.p_rps:
            nav.p = si.p_rps
            nav.q = si.q_rps
            nav.r = si.r_rps
        # actuator feedback
        if si.m_b_kg == si.m_b_kg:
            nav.m_b_kg = si.m_b_kg
            nav.r_mrx_m = si.r_mrx_m
            # gamma arrives wrapped ([0, 2 pi) on the CAN bus); the firmware's branch cut is at -pi/2, a side
            # position the transitions (0 <-> pi via +pi/2) never cross, so glide turns (|gamma| < pi/2)
            # and the vertical hang (pi) are both continuous
            nav.gamma_rad = (si.gamma_rad + GAMMA_CUT) % TWO_PI - GAMMA_CUT
        lat = self.lat_deg if self.has_fix else prm.EST_LAT_DEG
        # depth and vertical speed from new pressure samples only
        tp = si.t_pressure_s
        if tp == tp and tp != self._last_p_t:
            depth = depth_from_pressure_m(si.pressure_dbar, lat)
            self.depth_raw_m = depth
            if self._last_p_t == self._last_p_t:
                dts = tp - self._last_p_t
                if dts > 0.0:
                    # alpha-beta filter, critically damped (Brown's double smoothing): no lag on a ramp
                    th = math.exp(-dts / prm.EST_VZ_TAU_S)
                    z = nav.depth_m + nav.depth_rate_mps * dts
                    r = depth - z
                    nav.depth_m = z + (1.0 - th * th) * r
                    nav.depth_rate_mps += (1.0 - th) * (1.0 - th) / dts * r
            else:
                nav.depth_m = depth
                nav.depth_rate_mps = 0.0
            self._last_p_t = tp
            # surface flag with 0.5 m hysteresis on the filtered depth (the pressure noise is ~0.6 dbar)
            if self.at_surface:
                self.at_surface = nav.depth_m < prm.EST_SURF_M + 0.5
            else:
                self.at_surface = nav.depth_m < prm.EST_SURF_M
        # GPS (after the depth, which says whether we are at the surface): dead-reckoning reset, latitude
        if (
            self.at_surface
            and si.gps_fix > 0.0
            and si.t_gps_s == si.t_gps_s
            and si.t_gps_s != self._last_gps_t
        ):
            self._last_gps_t = si.t_gps_s
            if self.has_fix:  # the water's drift over the dive: fix minus dead reckoning
                k = math.radians(EARTH_RADIUS_M)
                self.current.at_fix(
                    (si.gps_lat_deg - self.lat_deg) * k,
                    (si.gps_lon_deg - self.lon_deg) * k * math.cos(math.radians(self.lat_deg)),
                )
            else:  # no fix before the dive: the dead reckoning had no origin, nothing to learn
                self.current.submerged_s = 0.0
            self.reset_position(si.gps_lat_deg, si.gps_lon_deg)
            self.has_fix = True
        self._speed(nav)
        # dead reckoning while submerged
        if dt > 0.0 and not self.at_surface:
            vh = self.horiz_speed_mps
            cur = self.current
            cur.submerged_s += dt
            self.north_m += (vh * math.cos(nav.psi) + cur.north_mps) * dt
            self.east_m += (vh * math.sin(nav.psi) + cur.east_mps) * dt
            if self.ref_lat_deg == self.ref_lat_deg:
                self.lat_deg = self.ref_lat_deg + math.degrees(self.north_m / EARTH_RADIUS_M)
                self.lon_deg = self.ref_lon_deg + math.degrees(
                    self.east_m / (EARTH_RADIUS_M * math.cos(math.radians(self.ref_lat_deg)))
                )
        return nav

    def _speed(self, nav: NavState) -> None:
        vz = nav.depth_rate_mps
        th = nav.theta
        abs_pitch_deg = abs(th) * 57.29577951308232
        nav.v = 0.0
        if abs_pitch_deg >= self.prm.EST_VERT_DEG or vz * th >= 0.0:
            # vertical hull, or motion against the nose: only the vertical velocity is known
            nav.u = -vz * math.sin(th)
            nav.w = vz * math.cos(th)
            self.speed_mps = abs(vz)
            self.horiz_speed_mps = 0.0
            self.alpha_rad = 0.0
            self.path_rad = 1.5707963267948966
            return
        alpha = self.alpha_for_pitch(abs_pitch_deg)
        path = abs(th) + alpha
        speed = abs(vz) / math.sin(path)
        self.alpha_rad = alpha if vz > 0.0 else -alpha
        self.path_rad = path
        self.speed_mps = speed
        self.horiz_speed_mps = speed * math.cos(path)
        nav.u = speed * math.cos(alpha)
        nav.w = speed * math.sin(self.alpha_rad)

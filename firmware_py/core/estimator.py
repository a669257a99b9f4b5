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
  estimated from the previous dives: firmware_py/core/current_estimate.py), reset to the GPS fix at the
  surface;
  the first fix after a dive refines the current estimate.
- GPS plausibility (issue 27: one frame heard while submerged was kept and used at the next surfacing; one
  spoofed frame at a surfacing made a 1.5 m/s current). A fix is used only while the surface flag is set,
  only if it was received after the surfacing (``t_surfaced_s``), and only if its distance from dead
  reckoning is within :meth:`CurrentEstimate.max_fix_jump_m` of the time since the last accepted fix (time x
  plausible current + navigation error). Each received fix is looked at once; a refused one is counted in
  :attr:`Estimator.gps_rejected` by reason (``GPS_REJECT_*``; the flight software logs an event and telemetry
  reports the count). A vehicle whose dead reckoning really is off is not locked out: when
  :data:`GPS_REACQUIRE_N` refused fixes in a row agree with each other (each within :data:`GPS_AGREE_M` of
  the previous) over at least :data:`GPS_REACQUIRE_S`, the position is reset to them (the current estimate
  learns nothing from that dive). One genuine fix between them (accepted) restarts the count.
- Depth source: the pressure sensor; when it is stale (no sample for FS_SENS_TO_S, the PRESSURE_TIMEOUT
  condition, :meth:`Estimator.set_timeouts`) the same filter runs on the CTD's pressure samples (0.5 Hz, the
  same UNESCO conversion, less how far the CTD's port sits below the pressure sensor's at the current
  attitude, :meth:`Estimator.ctd_below_m` from EST_CTD_DX_M and EST_CTD_DZ_M, so the depth stays the pressure
  sensor's and does not step at the hand-over), so an ABORT for a dead pressure sensor still sees the vehicle
  rise and reach the surface (GPS fixes are used again, ABORT ends in SAFE). A new pressure sample takes the
  depth back at once. When the CTD is stale too (no sample for FS_CTD_TO_S) nothing feeds the filter: the last
  depth is held and the surface flag stays as it was. A pressure sensor never heard is stale from the first
  update on (the failsafe counts from start-up); with no depth ever (a bench with neither sensor) there is
  nothing to hold, and the source stays. :attr:`Estimator.depth_source` (``DEPTH_SRC_*``) says which; the
  flight software reports each change (event DEPTH_SOURCE).
- Boot: :class:`BootDepthVote` decides "at the surface" from the median of several pressure samples spanning
  seconds, confirmed by the CTD's pressure (a second source, at the pressure sensor's height), within a
  bounded wait; the flight software then seeds the depth filter with it (:meth:`Estimator.settle_depth`). One
  noisy first sample decided it before. From that decision until the vehicle leaves BOOT the vote alone owns
  the surface flag (:attr:`Estimator.surface_by_vote`): the filter still runs on each pressure sample, but
  does not move the flag. Before, a sample above the surface line raised the flag again in every update while
  the vote (its two sources disagreeing) lowered it every tick, and the fixes that came in between were used.
"""

from __future__ import annotations

import math
from array import array

from firmware_py.control.types import NavState
from firmware_py.core.current_estimate import CurrentEstimate
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.params import SCHEMAS, EstParams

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


#: Why a GPS fix was refused (``Estimator.gps_reject_reason``, the GPS_REJECTED event's first argument).
GPS_REJECT_SUBMERGED = 1  # received while the surface flag was down: the antenna is under water
GPS_REJECT_STALE = 2  # received before the surfacing it would be used for
GPS_REJECT_JUMP = 3  # further from dead reckoning than the water can have carried the vehicle
#: Re-acquisition after refused jumps: this many refused fixes in a row, each within GPS_AGREE_M [m] (3 m GPS
#: noise per axis and 1 s of surface drift, with margin) of the one before, spanning GPS_REACQUIRE_S [s].
GPS_REACQUIRE_N = 30
GPS_REACQUIRE_S = 60.0
GPS_AGREE_M = 30.0

#: Where the depth comes from (``Estimator.depth_source``, the DEPTH_SOURCE event's first argument).
DEPTH_SRC_PRESSURE = 0  # the pressure sensor (normal)
DEPTH_SRC_CTD = 1  # the pressure sensor is stale: the CTD's pressure
DEPTH_SRC_NONE = 2  # both stale: the last depth is held

#: Boot surface vote: at least this many pressure samples, spanning at least this long [s] (at 10 Hz: 20
#: samples; their median at 3 x the sensor's noise, 1.8 dbar, has 0.5 dbar of noise: the 2 dbar between a
#: hull floating at 1.5 m and the 3.5 m threshold is 4 sigma; a slow sensor gives 10 samples over longer) ...
BOOT_MIN_SAMPLES = 10
BOOT_MIN_SPAN_S = 1.9
#: ... or, sooner, when every one of at least BOOT_MIN_SAMPLES samples spanning this long [s] is on the same
#: side of the threshold (and any CTD sample too): the usual boot, decided in 1 s. Ten samples all on the
#: wrong side is 0.13^10 at 3 x noise for a hull at 1.5 m; one sample across the line means the full vote.
BOOT_QUICK_SPAN_S = 0.9
#: ... and a CTD sample (0.5 Hz) if one comes within this long [s] of the first pressure sample ...
BOOT_CTD_WAIT_S = 5.0
#: ... but never longer than this [s]: then decide with what there is (disagreement: submerged, come up).
BOOT_MAX_WAIT_S = 10.0
_BOOT_CAPACITY = 32
_BOOT_CTD_CAPACITY = 8


def _insert_sorted(buf: array[float], n: int, x: float) -> int:
    """Insert ``x`` into the sorted first ``n`` entries of ``buf`` (full: ignored); returns the new count."""
    if n >= len(buf):
        return n
    i = n
    while i > 0 and buf[i - 1] > x:
        buf[i] = buf[i - 1]
        i -= 1
    buf[i] = x
    return n + 1


def _median(buf: array[float], n: int) -> float:
    """Median of the sorted first ``n`` (> 0) entries of ``buf``."""
    h = n // 2
    return buf[h] if n % 2 else 0.5 * (buf[h - 1] + buf[h])


class BootDepthVote:
    """The boot's "at the surface" decision from several consistent samples and two pressure sources.

    Fed every tick in BOOT (:meth:`update`); it answers -1 (not yet), 1 (at the surface) or 0 (submerged).
    The pressure sensor's samples go into a sorted buffer; once :data:`BOOT_MIN_SAMPLES` of them span
    :data:`BOOT_MIN_SPAN_S` and a CTD sample has come (or :data:`BOOT_CTD_WAIT_S` passed without one), the
    median depth decides, and the CTD's median must agree. When every sample is on the same side of the
    threshold (all agree), :data:`BOOT_QUICK_SPAN_S` is enough. While the two sources disagree the vote goes
    on collecting (up to 32 samples, a steadier median) until they agree or :data:`BOOT_MAX_WAIT_S`, and then
    says submerged: the vehicle comes up and stays SAFE rather than start a mission on a depth it is not sure
    of. One outlier (the 4.09 dbar first frame of a hull floating at 1.5 m, issue 27) moves a median by one
    rank. Preallocated; no allocation per update.
    """

    __slots__ = (
        "p",
        "n",
        "n_deep",
        "ctd",
        "n_ctd",
        "t_first",
        "t_last",
        "_last_tp",
        "_last_tc",
        "depth_m",
        "ctd_depth_m",
    )

    def __init__(self) -> None:
        self.p = array("d", [0.0]) * _BOOT_CAPACITY
        self.ctd = array("d", [0.0]) * _BOOT_CTD_CAPACITY
        self.n = 0
        self.n_deep = 0  # samples at or below the threshold
        self.n_ctd = 0
        self.t_first = math.nan
        self.t_last = math.nan
        self._last_tp = math.nan
        self._last_tc = math.nan
        #: The medians [m] the decision used (NaN before).
        self.depth_m = math.nan
        self.ctd_depth_m = math.nan

    def update(self, t_s: float, si: SensorInputs, lat_deg: float, surface_m: float, ctd_dz_m: float) -> int:
        """Take the new samples; -1 while undecided, else 1 (shallower than ``surface_m``) or 0.

        ``ctd_dz_m`` is how far the CTD's pressure port sits below the pressure sensor's now [m]
        (:meth:`Estimator.ctd_below_m`): it is taken off each CTD depth, so both medians are the pressure
        sensor's depth.
        """
        tp = si.t_pressure_s
        if tp == tp and tp != self._last_tp and math.isfinite(si.pressure_dbar):
            self._last_tp = tp
            if self.n == 0:
                self.t_first = tp
            self.t_last = tp
            depth = depth_from_pressure_m(si.pressure_dbar, lat_deg)
            if self.n < len(self.p):
                self.n_deep += 1 if depth >= surface_m else 0
            self.n = _insert_sorted(self.p, self.n, depth)
        tc = si.t_ctd_s
        if tc == tc and tc != self._last_tc and math.isfinite(si.ctd_pres_dbar):
            self._last_tc = tc
            self.n_ctd = _insert_sorted(
                self.ctd, self.n_ctd, depth_from_pressure_m(si.ctd_pres_dbar, lat_deg) - ctd_dz_m
            )
        if self.n == 0:
            return -1
        waited = t_s - self.t_first
        timed_out = waited >= BOOT_MAX_WAIT_S
        span = self.t_last - self.t_first
        many = self.n >= BOOT_MIN_SAMPLES
        unanimous = self.n_deep == 0 or self.n_deep == self.n
        quick = many and span >= BOOT_QUICK_SPAN_S and unanimous
        full = many and span >= BOOT_MIN_SPAN_S and (self.n_ctd > 0 or waited >= BOOT_CTD_WAIT_S)
        if not (timed_out or quick or full):
            return -1
        self.depth_m = _median(self.p, self.n)
        surface = self.depth_m < surface_m
        if self.n_ctd > 0:
            self.ctd_depth_m = _median(self.ctd, self.n_ctd)
            if (self.ctd_depth_m < surface_m) != surface:
                return 0 if timed_out else -1
        return 1 if surface else 0


def depth_from_pressure_m(p_dbar: float, lat_deg: float) -> float:
    """Depth [m] from pressure [dbar] at latitude [deg]: UNESCO Tech. Paper 44 (1983), check value 9712.653 m.

    Fofonoff & Millard's formula for the standard ocean (0 deg C, 35 PSU); accurate to about 0.1 m in the open
    ocean, ample for the depth loops (TEOS-10 in the plant gives slightly different numbers).
    """
    x = math.sin(lat_deg / 57.29578)
    x = x * x
    gr = 9.780318 * (1.0 + (5.2788e-3 + 2.36e-5 * x) * x) + 1.092e-6 * p_dbar
    return ((((-1.82e-15 * p_dbar + 2.279e-10) * p_dbar - 2.2512e-5) * p_dbar + 9.72659) * p_dbar) / gr


def _fs_default(name: str) -> float:
    """A failsafe parameter's default (the estimator's stale-source timeouts until ``set_timeouts``)."""
    for d in SCHEMAS["FS"]:
        if d.name == name:
            return float(d.default)
    raise KeyError(name)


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
        "_last_z_t",
        "_t0",
        "depth_raw_m",
        "depth_source",
        "pressure_timeout_s",
        "ctd_timeout_s",
        "surface_by_vote",
        "lat_deg",
        "lon_deg",
        "ref_lat_deg",
        "ref_lon_deg",
        "home_lat_deg",
        "home_lon_deg",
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
        "t_surfaced_s",
        "gps_hold",
        "gps_rejected",
        "gps_accepted",
        "gps_reject_reason",
        "gps_reject_jump_m",
        "gps_reacquired",
        "_t_fix_s",
        "_rej_lat",
        "_rej_lon",
        "_rej_t0",
        "_rej_n",
    )

    def __init__(self, prm: EstParams) -> None:
        self.nav = NavState()
        self.prm = prm
        self.alpha_tab = array("d")
        self.pitch_min_deg = 0.0
        self.alpha_max_rad = 0.0
        self.configure(prm)
        self._last_p_t = math.nan
        self._last_z_t = math.nan  # the last depth sample the filter took (either source)
        self._t0 = math.nan  # the first update: a pressure sensor never heard is stale from then on
        self.depth_raw_m = math.nan
        #: Which source feeds the depth filter now (DEPTH_SRC_*; module docstring, "Depth source").
        self.depth_source = DEPTH_SRC_PRESSURE
        #: A source is stale after this long without a sample [s]: FS_SENS_TO_S and FS_CTD_TO_S, so the
        #: CTD takes over exactly when PRESSURE_TIMEOUT is raised (:meth:`set_timeouts`).
        self.pressure_timeout_s = _fs_default("FS_SENS_TO_S")
        self.ctd_timeout_s = _fs_default("FS_CTD_TO_S")
        #: True from the boot vote's decision until BOOT ends: the vote owns the surface flag
        #: (:meth:`settle_depth`), the depth filter does not move it.
        self.surface_by_vote = False
        self.lat_deg = math.nan
        self.lon_deg = math.nan
        self.ref_lat_deg = math.nan
        self.ref_lon_deg = math.nan
        #: The home: the first fix this boot accepted (NaN before one), as MAVLink's HOME_POSITION reports
        #: it; later fixes move the dead reckoning's origin, never the home.
        self.home_lat_deg = math.nan
        self.home_lon_deg = math.nan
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
        #: When the surface flag last went up (pressure sample time; -inf: at the surface since start-up).
        self.t_surfaced_s = -math.inf
        #: True while the boot has not settled the depth: received fixes wait (not used, not refused).
        self.gps_hold = False
        #: Fixes refused so far (any reason), the last reason (GPS_REJECT_*) and, for a jump, its size [m].
        self.gps_rejected = 0
        #: Fixes used so far (a re-acquisition counts too): the flight software ends a run of refusals on one.
        self.gps_accepted = 0
        self.gps_reject_reason = 0
        self.gps_reject_jump_m = 0.0
        #: Times the position was reset to a run of agreeing refused fixes (see the module docstring).
        self.gps_reacquired = 0
        self._t_fix_s = math.nan
        self._rej_lat = math.nan
        self._rej_lon = math.nan
        self._rej_t0 = math.nan
        self._rej_n = 0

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

    def set_timeouts(self, pressure_s: float, ctd_s: float) -> None:
        """When the pressure sensor and the CTD count as stale [s] (FS_SENS_TO_S, FS_CTD_TO_S)."""
        self.pressure_timeout_s = pressure_s
        self.ctd_timeout_s = ctd_s

    def ctd_below_m(self) -> float:
        """How far the CTD's pressure port sits below the pressure sensor's now [m] (above: negative).

        The ports' offset in the hull (EST_CTD_DX_M ahead along the hull axis, EST_CTD_DZ_M below, body x
        forward and z down) turned to the vertical by the current attitude: the third row of the ZYX rotation,
        -dx sin(pitch) + dz cos(pitch) cos(roll). A CTD 0.6 m aft of the pressure port is 0.25 m above it
        diving nose down at 25 deg, 0.25 m below it climbing, 0.6 m below it hanging vertically at the
        surface: one fixed vertical offset would be wrong in sign on every other glide.
        """
        nav = self.nav
        prm = self.prm
        th = nav.theta
        return prm.EST_CTD_DZ_M * math.cos(th) * math.cos(nav.phi) - prm.EST_CTD_DX_M * math.sin(th)

    def settle_depth(self, depth_m: float, at_surface: bool) -> None:
        """The boot vote (:class:`BootDepthVote`): seed the depth filter at rest, set the surface flag.

        The vote owns the flag from here on (:attr:`surface_by_vote`); the flight software clears that when
        the vehicle leaves BOOT, and the depth filter goes on from the vote's value.
        """
        if math.isfinite(depth_m):
            self.nav.depth_m = depth_m
            self.nav.depth_rate_mps = 0.0
        self.at_surface = at_surface
        self.surface_by_vote = True
        self.gps_hold = False

    def _refuse_fix(self, reason: int, jump_m: float) -> None:
        self.gps_rejected += 1
        self.gps_reject_reason = reason
        self.gps_reject_jump_m = jump_m

    def _gps(self, si: SensorInputs) -> None:
        """One new GPS sample (module docstring: at the surface, newer than the surfacing, plausible)."""
        t = si.t_gps_s
        self._last_gps_t = t
        if si.gps_fix <= 0.0:
            return  # the receiver itself says it has no fix: nothing claimed, nothing refused
        if not self.at_surface:
            self._refuse_fix(GPS_REJECT_SUBMERGED, 0.0)
            return
        if t < self.t_surfaced_s:
            self._refuse_fix(GPS_REJECT_STALE, 0.0)
            return
        lat, lon = si.gps_lat_deg, si.gps_lon_deg
        k = math.radians(EARTH_RADIUS_M)
        if self.has_fix:  # the water's drift over the dive: fix minus dead reckoning
            cos_lat = math.cos(math.radians(self.lat_deg))
            err_n = (lat - self.lat_deg) * k
            err_e = (lon - self.lon_deg) * k * cos_lat
            jump = math.sqrt(err_n * err_n + err_e * err_e)
            if not jump <= self.current.max_fix_jump_m(t - self._t_fix_s):  # NaN refused too
                self._refuse_fix(GPS_REJECT_JUMP, jump)
                if self._rej_n > 0:
                    dn = (lat - self._rej_lat) * k
                    de = (lon - self._rej_lon) * k * cos_lat
                    agree = dn * dn + de * de <= GPS_AGREE_M * GPS_AGREE_M
                else:
                    agree = False
                if agree:
                    self._rej_n += 1
                else:
                    self._rej_n = 1
                    self._rej_t0 = t
                self._rej_lat = lat
                self._rej_lon = lon
                if self._rej_n >= GPS_REACQUIRE_N and t - self._rej_t0 >= GPS_REACQUIRE_S:
                    # the receiver insists, consistently, for a minute: dead reckoning was wrong. Take the
                    # position, learn nothing about the water from this dive.
                    self.gps_reacquired += 1
                    self.current.submerged_s = 0.0
                    self._accept_fix(t, lat, lon)
                return
            self.current.at_fix(err_n, err_e)
        else:  # no fix before the dive: the dead reckoning had no origin, nothing to learn
            self.current.submerged_s = 0.0
        self._accept_fix(t, lat, lon)

    def _accept_fix(self, t: float, lat: float, lon: float) -> None:
        self.reset_position(lat, lon)
        if not self.has_fix:
            self.home_lat_deg = lat
            self.home_lon_deg = lon
        self.has_fix = True
        self._t_fix_s = t
        self.gps_accepted += 1
        self._rej_n = 0

    def update(self, t_s: float, si: SensorInputs) -> NavState:
        """One estimator step at tick time ``t_s``."""
        nav = self.nav
        prm = self.prm
        dt = 0.0 if math.isnan(self._last_t) else t_s - self._last_t
        if self._t0 != self._t0:
            self._t0 = t_s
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
        # depth and vertical speed from new pressure samples; the CTD's while the pressure sensor is stale
        tp = si.t_pressure_s
        if tp == tp and tp != self._last_p_t:
            self._last_p_t = tp
            self._depth_sample(tp, si.pressure_dbar, lat, 0.0)
            self.depth_source = DEPTH_SRC_PRESSURE
        elif t_s - (tp if tp == tp else self._t0) > self.pressure_timeout_s:
            tc = si.t_ctd_s
            if tc == tc and t_s - tc <= self.ctd_timeout_s:
                # each CTD sample once, and only one newer than the last sample the filter took
                if not tc <= self._last_z_t and math.isfinite(si.ctd_pres_dbar):
                    # at the pressure sensor's height (ctd_below_m): no step at the hand-over
                    self._depth_sample(tc, si.ctd_pres_dbar, lat, self.ctd_below_m())
                self.depth_source = DEPTH_SRC_CTD
            elif self._last_z_t == self._last_z_t:
                self.depth_source = DEPTH_SRC_NONE  # nothing to go on: hold the last depth
            # (no depth ever, e.g. a bench with no sensor: nothing held, the source stays as it was)
        # GPS (after the depth, which says whether we are at the surface): each new sample is looked at once
        if not self.gps_hold and si.t_gps_s == si.t_gps_s and si.t_gps_s != self._last_gps_t:
            self._gps(si)
        self._speed(nav)
        # dead reckoning while submerged
        if dt > 0.0 and not self.at_surface:
            vh = self.horiz_speed_mps
            cur = self.current
            cur.dive_tick(dt, nav.depth_m)  # the time and the depths the estimate will stand for
            self.north_m += (vh * math.cos(nav.psi) + cur.north_mps) * dt
            self.east_m += (vh * math.sin(nav.psi) + cur.east_mps) * dt
            if self.ref_lat_deg == self.ref_lat_deg:
                self.lat_deg = self.ref_lat_deg + math.degrees(self.north_m / EARTH_RADIUS_M)
                self.lon_deg = self.ref_lon_deg + math.degrees(
                    self.east_m / (EARTH_RADIUS_M * math.cos(math.radians(self.ref_lat_deg)))
                )
        return nav

    def _depth_sample(self, t: float, p_dbar: float, lat: float, dz_m: float) -> None:
        """One depth sample (pressure [dbar] received at ``t``, either source, its port ``dz_m`` [m] below
        the pressure sensor's) through the filter and the surface flag."""
        nav = self.nav
        prm = self.prm
        depth = depth_from_pressure_m(p_dbar, lat) - dz_m
        self.depth_raw_m = depth
        last = self._last_z_t
        if last == last:
            dts = t - last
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
        self._last_z_t = t
        if self.surface_by_vote:
            return  # BOOT after the vote: the vote owns the surface flag (module docstring, "Boot")
        # surface flag with 0.5 m hysteresis on the filtered depth (the pressure noise is ~0.6 dbar)
        if self.at_surface:
            self.at_surface = nav.depth_m < prm.EST_SURF_M + 0.5
        else:
            self.at_surface = nav.depth_m < prm.EST_SURF_M
            if self.at_surface:
                self.t_surfaced_s = t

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

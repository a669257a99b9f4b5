"""Depth-averaged ocean current from the surfacing fix, and the heading that holds a course through it.

A glider has no velocity over ground while submerged: it dead-reckons with its speed through water. The
first GPS fix after a dive shows how far the water carried it, so (fix - dead-reckoned position) / time
submerged is the current averaged over the dive (the estimate real gliders report). Dead reckoning already
adds the present estimate, so each dive's residual refines it. The heading that makes the course over ground
follow a desired course chi through a current c at horizontal speed V through water crabs into it:

    psi = chi - asin(c_perp / V),   c_perp = -c_n sin(chi) + c_e cos(chi)  (the current across the course).

Two plausibility bounds keep one bad fix from steering the vehicle (docs/security.md, "Navigation"):
the estimator (firmware_py/core/estimator.py) refuses a fix whose jump from dead reckoning the water cannot
explain
(:func:`max_fix_jump_m`), and this class refuses an estimate faster than any ocean current it could fly in
(:data:`MAX_PLAUSIBLE_CURRENT_MPS`): the previous estimate is kept and the refusal counted (:attr:`refused`).

Each estimate is the water of the dive that gave it, and that dive's depths are kept with it
(:attr:`CurrentEstimate.depth_max_m`, :attr:`CurrentEstimate.depth_mean_m`): under shear a deep Argo
profile and a shallow glide see different water, so a waypoint leg plans with the estimate of a dive
flown in its own band (missions/current_crossing.toml surfaces after its first yo for it).

Plain floats; no allocation.
"""

from __future__ import annotations

import math

#: A shorter time under water says too little about the current: the fix only resets the position.
MIN_DIVE_S = 300.0
#: The largest depth-averaged current [m/s] an estimate may show; a faster one is refused, not flown.
#: Why 1.0 m/s: the fastest western boundary currents (Gulf Stream, Kuroshio) run at about 2 m/s in a thin
#: surface core, but averaged over a dive of tens to hundreds of metres they stay well below 1 m/s; and a
#: glider at 0.3-0.5 m/s through the water can crab against at most MAX_CRAB_SIN of its speed, so an estimate
#: of twice its speed could not be flown anyway. The one-frame GPS spoof of issue 27 (+0.05 deg) made 1.5 m/s.
MAX_PLAUSIBLE_CURRENT_MPS = 1.0
#: Dead-reckoning speed error [m/s] allowed on top of the water: the speed through water is modelled from
#: the depth rate and pitch (no DVL); 25 % of a 0.4 m/s glide.
DR_SPEED_ERROR_MPS = 0.1
#: Position error [m] any fix may show against dead reckoning whatever the time: GPS noise (3 m per axis,
#: 5 sigma), the filtered-depth surface flag's timing (~10 s of drift at 1 m/s) and rounding, with margin.
NAV_ERROR_M = 100.0
#: |c_perp / V| above this cannot be crabbed against: the correction is capped there.
MAX_CRAB_SIN = 0.8


class CurrentEstimate:
    """The depth-averaged current [m/s] (north, east) and the time submerged since the last fix."""

    __slots__ = (
        "east_mps",
        "north_mps",
        "submerged_s",
        "updates",
        "refused",
        "refused_n_mps",
        "refused_e_mps",
        "dive_max_m",
        "dive_depth_s",
        "depth_max_m",
        "depth_mean_m",
    )

    def __init__(self) -> None:
        self.north_mps = 0.0
        self.east_mps = 0.0
        self.submerged_s = 0.0
        #: How many dives have refined the estimate (0: none yet, the estimate is zero).
        self.updates = 0
        #: How many estimates were refused as faster than :data:`MAX_PLAUSIBLE_CURRENT_MPS`, and the last one.
        self.refused = 0
        self.refused_n_mps = 0.0
        self.refused_e_mps = 0.0
        #: The dive under way: its deepest point [m] and its depth integrated over time [m s].
        self.dive_max_m = 0.0
        self.dive_depth_s = 0.0
        #: Where the water of the estimate was measured: the deepest point [m] and the time-weighted mean
        #: depth [m] of the dive that gave it (NaN: no estimate yet). A glide's yos between 30 and 120 m
        #: measure that band, a 200 m Argo profile the whole column: under shear they differ (the campaign's
        #: sheared current: 0.46 of the surface speed over the profile's dive, 0.53 over a yo's).
        self.depth_max_m = math.nan
        self.depth_mean_m = math.nan

    def dive_tick(self, dt_s: float, depth_m: float) -> None:
        """One submerged step of ``dt_s`` at ``depth_m``: the time under water and the depths flown."""
        if self.submerged_s == 0.0:  # a new dive (every fix, accepted or not, zeroes the time)
            self.dive_max_m = 0.0
            self.dive_depth_s = 0.0
        self.submerged_s += dt_s
        if depth_m == depth_m:
            if depth_m > self.dive_max_m:
                self.dive_max_m = depth_m
            self.dive_depth_s += depth_m * dt_s

    def at_fix(self, err_north_m: float, err_east_m: float) -> bool:
        """A GPS fix: ``err`` = fix minus the dead-reckoned position [m]. True if the estimate moved.

        An estimate beyond :data:`MAX_PLAUSIBLE_CURRENT_MPS` is refused: the previous one stays in force and
        :attr:`refused` counts it (the flight software logs an event).
        """
        t = self.submerged_s
        self.submerged_s = 0.0
        if t < MIN_DIVE_S or not (math.isfinite(err_north_m) and math.isfinite(err_east_m)):
            return False
        n = self.north_mps + err_north_m / t
        e = self.east_mps + err_east_m / t
        if n * n + e * e > MAX_PLAUSIBLE_CURRENT_MPS * MAX_PLAUSIBLE_CURRENT_MPS:
            self.refused += 1
            self.refused_n_mps = n
            self.refused_e_mps = e
            return False
        self.north_mps = n
        self.east_mps = e
        self.depth_max_m = self.dive_max_m
        self.depth_mean_m = self.dive_depth_s / t
        self.updates += 1
        return True

    def max_fix_jump_m(self, since_fix_s: float) -> float:
        """How far [m] a fix may lie from dead reckoning ``since_fix_s`` after the last accepted fix.

        Dead reckoning already adds this estimate, so what the water can still explain is the true current
        minus the estimate: at most ``MAX_PLAUSIBLE_CURRENT_MPS + |estimate|``, plus the dead-reckoning speed
        error, for the time since the last fix, plus the fix's own error (:data:`NAV_ERROR_M`).
        """
        c = math.sqrt(self.north_mps * self.north_mps + self.east_mps * self.east_mps)
        t = since_fix_s if since_fix_s > 0.0 else 0.0
        return NAV_ERROR_M + (MAX_PLAUSIBLE_CURRENT_MPS + c + DR_SPEED_ERROR_MPS) * t

    def heading_for_course(self, course_rad: float, speed_mps: float) -> float:
        """The heading [rad] whose velocity through water plus the current points along ``course_rad``."""
        return crab_heading(course_rad, speed_mps, self.north_mps, self.east_mps)


def crab_heading(course_rad: float, speed_mps: float, north_mps: float, east_mps: float) -> float:
    """The heading [rad] that flies ``course_rad`` over ground at ``speed_mps`` through a current (n, e).

    The crab is capped at asin(:data:`MAX_CRAB_SIN`); below 0.05 m/s through the water there is none.
    """
    if speed_mps <= 0.05:
        return course_rad
    across = -north_mps * math.sin(course_rad) + east_mps * math.cos(course_rad)
    s = across / speed_mps
    if s > MAX_CRAB_SIN:
        s = MAX_CRAB_SIN
    elif s < -MAX_CRAB_SIN:
        s = -MAX_CRAB_SIN
    return course_rad - math.asin(s)

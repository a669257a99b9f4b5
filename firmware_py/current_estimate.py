"""Depth-averaged ocean current from the surfacing fix, and the heading that holds a course through it.

A glider has no velocity over ground while submerged: it dead-reckons with its speed through water. The
first GPS fix after a dive shows how far the water carried it, so (fix - dead-reckoned position) / time
submerged is the current averaged over the dive (the estimate real gliders report). Dead reckoning already
adds the present estimate, so each dive's residual refines it. The heading that makes the course over ground
follow a desired course chi through a current c at horizontal speed V through water crabs into it:

    psi = chi - asin(c_perp / V),   c_perp = -c_n sin(chi) + c_e cos(chi)  (the current across the course).

Plain floats; no allocation.
"""

from __future__ import annotations

import math

#: A shorter time under water says too little about the current: the fix only resets the position.
MIN_DIVE_S = 300.0
#: Bound of each component of the estimate [m/s] (a larger residual is a navigation fault, not water).
MAX_CURRENT_MPS = 1.5
#: |c_perp / V| above this cannot be crabbed against: the correction is capped there.
MAX_CRAB_SIN = 0.8


class CurrentEstimate:
    """The depth-averaged current [m/s] (north, east) and the time submerged since the last fix."""

    __slots__ = ("east_mps", "north_mps", "submerged_s", "updates")

    def __init__(self) -> None:
        self.north_mps = 0.0
        self.east_mps = 0.0
        self.submerged_s = 0.0
        #: How many dives have refined the estimate (0: none yet, the estimate is zero).
        self.updates = 0

    def at_fix(self, err_north_m: float, err_east_m: float) -> bool:
        """A GPS fix: ``err`` = fix minus the dead-reckoned position [m]. True if the estimate moved."""
        t = self.submerged_s
        self.submerged_s = 0.0
        if t < MIN_DIVE_S or not (math.isfinite(err_north_m) and math.isfinite(err_east_m)):
            return False
        n = self.north_mps + err_north_m / t
        e = self.east_mps + err_east_m / t
        self.north_mps = max(-MAX_CURRENT_MPS, min(MAX_CURRENT_MPS, n))
        self.east_mps = max(-MAX_CURRENT_MPS, min(MAX_CURRENT_MPS, e))
        self.updates += 1
        return True

    def heading_for_course(self, course_rad: float, speed_mps: float) -> float:
        """The heading [rad] whose velocity through water plus the current points along ``course_rad``."""
        if speed_mps <= 0.05:
            return course_rad
        across = -self.north_mps * math.sin(course_rad) + self.east_mps * math.cos(course_rad)
        s = across / speed_mps
        if s > MAX_CRAB_SIN:
            s = MAX_CRAB_SIN
        elif s < -MAX_CRAB_SIN:
            s = -MAX_CRAB_SIN
        return course_rad - math.asin(s)

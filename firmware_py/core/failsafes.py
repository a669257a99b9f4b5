"""Failsafes: prioritised conditions, persistence-filtered in simulated time, each with a documented action.

A condition must hold continuously for its persistence time before its fault is *raised* (a glitch shorter
than the filter does nothing). A raised fault is latched: its action stays requested until
:meth:`Failsafes.clear` (an operator command) even when the condition goes away; :attr:`active` shows the live
conditions and :attr:`latched` the raised faults (protocol.enums.Fault bits). :attr:`action` is the most
severe latched action: ABORT wins over SURFACE wins over WARN.

| fault | condition | action |
|---|---|---|
| LEAK | leak detector wet | ABORT |
| DEPTH_LIMIT | depth > min(FS_DEPTH_MAX_M, mission max_depth_m) | ABORT |
| PRESSURE_TIMEOUT | no pressure sample for FS_SENS_TO_S | ABORT (depth from the CTD meanwhile; both: held) |
| CAN_SILENCE | no CAN frame at all for FS_CAN_TO_S | ABORT |
| ACTUATOR_BUOYANCY | flag, or commanded motion without feedback change for FS_ACT_STALL_S | ABORT |
| AHRS_TIMEOUT | no AHRS sample for FS_SENS_TO_S | SURFACE (buoyancy needs no attitude) |
| ACTUATOR_SHIFTER / _ROTATOR | flag, or stall as above | SURFACE |
| BATTERY_LOW | voltage < FS_BATT_MIN_V or energy < FS_BATT_MIN_WH | SURFACE |
| MISSION_TIMEOUT | mission time > limits.max_duration_s | SURFACE |
| ATTITUDE_EXCURSION | |roll| > FS_ROLL_MAX_DEG in a glide mode | SURFACE |
| CTD_TIMEOUT | no CTD sample for FS_CTD_TO_S (submerged) | WARN |
| GPS_TIMEOUT | at the surface, no GPS fix for FS_GPS_TO_S | WARN |
| GROUND_LINK_LOST | at the surface, no ground message for FS_LINK_TO_S | WARN |

Timeouts of a sensor never heard count from start-up; the surface-only ones (GPS, ground link) from the
arrival at the surface. Persistence: FS_LEAK_S for the leak, FS_ACT_STALL_S is itself the stall filter,
FS_PERSIST_S for the others (timeouts are their own filter: persistence 0).
"""

from __future__ import annotations

import math
from array import array
from enum import IntEnum

from firmware_py.control.types import NavState
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.inputs import ActuatorTargets, SensorInputs
from firmware_py.core.params import ActParams, FsParams
from protocol.enums import Fault


class FailsafeAction(IntEnum):
    """What a raised fault asks for (ordered: the larger wins)."""

    NONE = 0
    WARN = 1
    SURFACE = 2
    ABORT = 3


A = FailsafeAction
#: (fault, action) in priority order (most severe first); the index is the row of the filter arrays.
FAILSAFES: tuple[tuple[Fault, FailsafeAction], ...] = (
    (Fault.LEAK, A.ABORT),
    (Fault.DEPTH_LIMIT, A.ABORT),
    (Fault.PRESSURE_TIMEOUT, A.ABORT),
    (Fault.CAN_SILENCE, A.ABORT),
    (Fault.ACTUATOR_BUOYANCY, A.ABORT),
    (Fault.AHRS_TIMEOUT, A.SURFACE),
    (Fault.ACTUATOR_SHIFTER, A.SURFACE),
    (Fault.ACTUATOR_ROTATOR, A.SURFACE),
    (Fault.BATTERY_LOW, A.SURFACE),
    (Fault.MISSION_TIMEOUT, A.SURFACE),
    (Fault.ATTITUDE_EXCURSION, A.SURFACE),
    (Fault.CTD_TIMEOUT, A.WARN),
    (Fault.GPS_TIMEOUT, A.WARN),
    (Fault.GROUND_LINK_LOST, A.WARN),
)
_N = len(FAILSAFES)
_BITS = tuple(int(f) for f, _ in FAILSAFES)
_ACTIONS = tuple(int(a) for _, a in FAILSAFES)
_ROW = {f: i for i, (f, _) in enumerate(FAILSAFES)}
#: The fault bits whose action is ABORT (the flight software aborts once per newly latched bit, not per tick).
ABORT_FAULT_BITS: int = sum(int(f) for f, a in FAILSAFES if a is A.ABORT)
# actuator feedback movement smaller than this (fraction of the range) is "no change"
_STALL_FRACTION = 0.01  # well above the feedback noise (2 g, 0.2 mm, 2 mrad)
_ACT_FLAG_BITS = (1, 2, 4)  # SensorInputs.actuator_faults bits: buoyancy, shifter, rotator


class FailsafeInputs:
    """Context the failsafes need beyond sensors: mode class, mission time and limits."""

    __slots__ = ("glide_mode", "at_surface", "mission_elapsed_s", "max_depth_m", "max_duration_s", "mb_held")

    def __init__(self) -> None:
        self.glide_mode = False
        #: The active law holds the ballast target back (control.vertical's engine bound): it wants motion the
        #: target no longer shows, so a stopped engine is still "commanded motion without feedback change".
        self.mb_held = False
        self.at_surface = True
        self.mission_elapsed_s = math.nan  # NaN: no mission running
        self.max_depth_m = math.inf
        self.max_duration_s = math.inf


class Failsafes:
    """Evaluates every condition each call, persistence in simulated time; raises and latches faults."""

    __slots__ = (
        "fs",
        "act",
        "events",
        "t_start_s",
        "since",
        "persist",
        "active",
        "latched",
        "action",
        "_fb",
        "_fb_t",
        "_span",
        "_cond",
        "raised_count",
        "_surf_t",
    )

    def __init__(self, fs: FsParams, act: ActParams, events: EventRing, t_start_s: float = 0.0) -> None:
        self.events = events
        self.t_start_s = t_start_s
        self.since = array("d", [math.nan]) * _N  # time each condition became true (NaN: false)
        self.persist = array("d", [0.0]) * _N
        self._cond = array("b", [0]) * _N
        self._fb = array("d", [math.nan]) * 3  # last feedback value that counted as movement
        self._fb_t = array("d", [t_start_s]) * 3
        self._span = array("d", [1.0]) * 3
        self.active = 0
        self.latched = 0
        self.action = FailsafeAction.NONE
        self.raised_count = 0
        self._surf_t = t_start_s  # when the vehicle last reached the surface (NaN while submerged)
        self.fs = fs
        self.act = act
        self.configure(fs, act)

    def configure(self, fs: FsParams, act: ActParams) -> None:
        """Apply parameters (start-up / parameter change)."""
        self.fs = fs
        self.act = act
        for i in range(_N):
            self.persist[i] = fs.FS_PERSIST_S
        self.persist[_ROW[Fault.LEAK]] = fs.FS_LEAK_S
        for f in (
            Fault.PRESSURE_TIMEOUT,
            Fault.AHRS_TIMEOUT,
            Fault.CTD_TIMEOUT,
            Fault.GPS_TIMEOUT,
            Fault.CAN_SILENCE,
            Fault.GROUND_LINK_LOST,
            Fault.ACTUATOR_BUOYANCY,
            Fault.ACTUATOR_SHIFTER,
            Fault.ACTUATOR_ROTATOR,
            Fault.MISSION_TIMEOUT,
        ):
            self.persist[_ROW[f]] = 0.0  # their condition already contains the time
        self._span[0] = act.ACT_MB_MAX_KG - act.ACT_MB_MIN_KG
        self._span[1] = act.ACT_RMX_MAX_M - act.ACT_RMX_MIN_M
        self._span[2] = act.ACT_GAM_MAX_RAD - act.ACT_GAM_MIN_RAD

    def _stale(self, t_s: float, t_rx: float, timeout: float) -> bool:
        ref = t_rx if t_rx == t_rx else self.t_start_s  # never received: count from start-up
        return t_s - ref > timeout

    def _stale_at_surface(self, t_s: float, t_rx: float, timeout: float) -> bool:
        """Surface-only timeouts count from the arrival at the surface, not from the last dive."""
        ref = self._surf_t
        if t_rx == t_rx and t_rx > ref:
            ref = t_rx
        return t_s - ref > timeout

    def _stalled(self, i: int, t_s: float, target: float, feedback: float, flags: int, held: bool) -> bool:
        if flags & _ACT_FLAG_BITS[i]:
            return True
        if feedback != feedback:
            return False  # no feedback at all is the timeout's business
        eps = _STALL_FRACTION * self._span[i]
        last = self._fb[i]
        if last != last or abs(feedback - last) > eps:
            self._fb[i] = feedback
            self._fb_t[i] = t_s
            return False
        if abs(target - feedback) <= 2.0 * eps and not held:
            self._fb_t[i] = t_s  # at the target: not moving is correct
            return False
        return t_s - self._fb_t[i] > self.fs.FS_ACT_STALL_S

    def update(
        self, t_s: float, si: SensorInputs, nav: NavState, tg: ActuatorTargets, ctx: FailsafeInputs
    ) -> int:
        """Evaluate all conditions at ``t_s``; returns the latched fault bits."""
        fs = self.fs
        c = self._cond
        if not ctx.at_surface:
            self._surf_t = math.nan
        elif self._surf_t != self._surf_t:
            self._surf_t = t_s
        flags = 0 if si.actuator_faults != si.actuator_faults else int(si.actuator_faults)
        depth_limit = min(fs.FS_DEPTH_MAX_M, ctx.max_depth_m)
        c[0] = si.leak > 0.5
        c[1] = nav.depth_m > depth_limit
        c[2] = self._stale(t_s, si.t_pressure_s, fs.FS_SENS_TO_S)
        c[3] = self._stale(t_s, si.t_can_rx_s, fs.FS_CAN_TO_S)
        fresh = si.m_b_kg == si.m_b_kg  # feedback from nav: gamma unwrapped like the targets
        c[4] = self._stalled(0, t_s, tg.m_b_kg, nav.m_b_kg if fresh else math.nan, flags, ctx.mb_held)
        c[5] = self._stale(t_s, si.t_ahrs_s, fs.FS_SENS_TO_S)
        c[6] = self._stalled(1, t_s, tg.r_mrx_m, nav.r_mrx_m if fresh else math.nan, flags, False)
        c[7] = self._stalled(2, t_s, tg.gamma_rad, nav.gamma_rad if fresh else math.nan, flags, False)
        c[8] = si.batt_v < fs.FS_BATT_MIN_V or si.batt_wh < fs.FS_BATT_MIN_WH  # NaN compares False
        c[9] = ctx.mission_elapsed_s > ctx.max_duration_s
        c[10] = ctx.glide_mode and abs(nav.phi) > math.radians(fs.FS_ROLL_MAX_DEG)
        c[11] = (not ctx.at_surface) and self._stale(t_s, si.t_ctd_s, fs.FS_CTD_TO_S)
        t_fix = si.t_gps_s if si.gps_fix > 0.0 else math.nan
        c[12] = ctx.at_surface and self._stale_at_surface(t_s, t_fix, fs.FS_GPS_TO_S)
        c[13] = ctx.at_surface and self._stale_at_surface(t_s, si.t_ground_link_s, fs.FS_LINK_TO_S)
        active = 0
        for i in range(_N):
            if c[i]:
                active |= _BITS[i]
                since = self.since[i]
                if since != since:
                    self.since[i] = t_s
                    since = t_s
                if t_s - since >= self.persist[i] and not self.latched & _BITS[i]:
                    self.latched |= _BITS[i]
                    self.raised_count += 1
                    if _ACTIONS[i] > self.action:
                        self.action = FailsafeAction(_ACTIONS[i])
                    self.events.push(t_s, EventId.FAULT_RAISED, float(_BITS[i]), float(_ACTIONS[i]))
            else:
                self.since[i] = math.nan
        self.active = active
        return self.latched

    def clear(self, t_s: float, bits: int) -> None:
        """Operator: un-latch ``bits`` (they are raised again if their condition still holds long enough)."""
        for i in range(_N):
            if self.latched & bits & _BITS[i]:
                self.latched &= ~_BITS[i]
                self.since[i] = math.nan
                self.events.push(t_s, EventId.FAULT_CLEARED, float(_BITS[i]), 0.0)
        worst = 0
        for i in range(_N):
            if self.latched & _BITS[i] and _ACTIONS[i] > worst:
                worst = _ACTIONS[i]
        self.action = FailsafeAction(worst)


# ---------------------------------------------------------------------- geofence (MAVLink FENCE items)
#: Zone kinds of :class:`Geofence` (the four MAV_CMD_NAV_FENCE_* items).
FENCE_POLY_IN = 0
FENCE_POLY_OUT = 1
FENCE_CIRCLE_IN = 2
FENCE_CIRCLE_OUT = 3
#: The most fence items (vertices and circles); the arrays are this long from construction on.
FENCE_MAX_ITEMS = 64
#: Fence actions (a mission's ``[limits] fence_action``): surface and wait for orders, or report only.
FENCE_ACTIONS: tuple[str, ...] = ("surface", "report")
_M_PER_DEG = 111_320.0  # local metres per degree of latitude (fences are a few km: the flat Earth is enough)


class Geofence:
    """Inclusion / exclusion zones on local metres; :meth:`check` is allocation-free (preallocated arrays).

    The zones (:meth:`load`, outside the tick) are polygons of vertices and circles in latitude/longitude,
    turned once into metres north/east of the first item (east scaled by cos(latitude) there). The vehicle is
    *outside* the fence when inclusion zones exist and it is in none of them (their union is the allowed
    area, as PX4 reads several inclusion zones), or when it is inside any exclusion zone. :meth:`check` keeps
    :attr:`breached` and :attr:`outside_m`: how far outside the allowed area (to the nearest edge of the
    nearest inclusion zone, or how deep inside an exclusion zone).
    """

    __slots__ = (
        "n_items",
        "n_zones",
        "n_inclusion",
        "lat0",
        "lon0",
        "kx",
        "vn",
        "ve",
        "z_kind",
        "z_start",
        "z_count",
        "z_radius",
        "breached",
        "outside_m",
        "checks",
    )

    def __init__(self) -> None:
        self.n_items = 0
        self.n_zones = 0
        self.n_inclusion = 0
        self.lat0 = 0.0
        self.lon0 = 0.0
        self.kx = 1.0
        self.vn = array("d", [0.0]) * FENCE_MAX_ITEMS  # vertex (or circle centre) metres north
        self.ve = array("d", [0.0]) * FENCE_MAX_ITEMS  # ... and east
        self.z_kind = array("i", [0]) * FENCE_MAX_ITEMS
        self.z_start = array("i", [0]) * FENCE_MAX_ITEMS
        self.z_count = array("i", [0]) * FENCE_MAX_ITEMS
        self.z_radius = array("d", [0.0]) * FENCE_MAX_ITEMS
        self.breached = False
        self.outside_m = 0.0
        self.checks = 0

    def clear(self) -> None:
        """No fence (nothing is checked)."""
        self.n_items = 0
        self.n_zones = 0
        self.n_inclusion = 0
        self.breached = False
        self.outside_m = 0.0

    def load(
        self, kinds: list[int], counts: list[int], radii: list[float], lats: list[float], lons: list[float]
    ) -> None:
        """Replace the zones: one entry per fence item (``counts``: a polygon's vertex count, repeated on each
        of its vertices; ``radii``: a circle's radius [m]). The caller checked the form
        (mission_protocol.fence_problem); more than :data:`FENCE_MAX_ITEMS` items raise ValueError."""
        n = len(kinds)
        if n > FENCE_MAX_ITEMS:
            raise ValueError(f"at most {FENCE_MAX_ITEMS} fence items (got {n})")
        self.clear()
        if n == 0:
            return
        self.lat0 = lats[0]
        self.lon0 = lons[0]
        self.kx = _M_PER_DEG * math.cos(math.radians(lats[0]))
        for i in range(n):
            self.vn[i] = (lats[i] - self.lat0) * _M_PER_DEG
            self.ve[i] = (lons[i] - self.lon0) * self.kx
        i = 0
        z = 0
        while i < n:
            k = kinds[i]
            self.z_kind[z] = k
            self.z_start[z] = i
            if k in (FENCE_CIRCLE_IN, FENCE_CIRCLE_OUT):
                self.z_count[z] = 1
                self.z_radius[z] = radii[i]
                i += 1
            else:
                c = max(3, counts[i])
                self.z_count[z] = c
                self.z_radius[z] = 0.0
                i += c
            if k in (FENCE_POLY_IN, FENCE_CIRCLE_IN):
                self.n_inclusion += 1
            z += 1
        self.n_items = n
        self.n_zones = z

    def _zone(self, z: int, n: float, e: float) -> float:
        """Signed distance to zone ``z``'s boundary [m]: > 0 inside, < 0 outside."""
        s = self.z_start[z]
        if self.z_count[z] == 1 and self.z_kind[z] >= FENCE_CIRCLE_IN:
            dn = n - self.vn[s]
            de = e - self.ve[s]
            return self.z_radius[z] - math.sqrt(dn * dn + de * de)
        c = self.z_count[z]
        inside = False
        best = math.inf
        j = s + c - 1
        for i in range(s, s + c):
            ni = self.vn[i]
            ei = self.ve[i]
            nj = self.vn[j]
            ej = self.ve[j]
            # crossing number (ray toward +east)
            if (ni > n) != (nj > n):
                e_cross = ei + (n - ni) * (ej - ei) / (nj - ni)
                if e < e_cross:
                    inside = not inside
            # distance to the edge j -> i
            dn = ni - nj
            de = ei - ej
            l2 = dn * dn + de * de
            u = 0.0 if l2 <= 0.0 else ((n - nj) * dn + (e - ej) * de) / l2
            u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
            pn = nj + u * dn - n
            pe = ej + u * de - e
            d = math.sqrt(pn * pn + pe * pe)
            if d < best:
                best = d
            j = i
        return best if inside else -best

    def check(self, lat_deg: float, lon_deg: float) -> bool:
        """Is the position outside the fence? Updates :attr:`breached` and :attr:`outside_m` (no fence, or
        no position (NaN): False and the last verdict kept)."""
        if self.n_zones == 0 or lat_deg != lat_deg or lon_deg != lon_deg:
            return self.breached if self.n_zones else False
        self.checks += 1
        n = (lat_deg - self.lat0) * _M_PER_DEG
        e = (lon_deg - self.lon0) * self.kx
        best_in = -math.inf  # the deepest inside any inclusion zone (negative: outside all of them)
        worst_out = 0.0  # the deepest inside an exclusion zone
        for z in range(self.n_zones):
            d = self._zone(z, n, e)
            if self.z_kind[z] == FENCE_POLY_IN or self.z_kind[z] == FENCE_CIRCLE_IN:
                if d > best_in:
                    best_in = d
            elif d > worst_out:
                worst_out = d
        out = 0.0
        if self.n_inclusion and best_in < 0.0:
            out = -best_in
        if worst_out > out:
            out = worst_out
        self.outside_m = out
        self.breached = out > 0.0
        return self.breached

"""Events: a fixed table of (severity, text template) and a fixed-size ring the loop writes without
allocating.

The loop pushes ``(t_s, event_id, a0, a1)`` as plain numbers into preallocated arrays; the text is formatted
only when a consumer (MAVLink STATUSTEXT, the log reader, a test) asks for it, by
:func:`firmware_py.events_text.event_text` (host side: it names modes, pre-arm checks and mode events, so it
imports the modules that import this one; the core never imports it). A full ring overwrites the
oldest event and counts the loss in :attr:`EventRing.dropped`.
"""

from __future__ import annotations

import math
from array import array
from enum import IntEnum

from protocol.enums import Severity


class EventId(IntEnum):
    """Every event the firmware can emit. Numbers are logged: never renumber."""

    BOOTED = 0
    MODE_CHANGED = 1  # a0 = from mode, a1 = to mode
    REQUEST_REJECTED = 2  # a0 = mode, a1 = mode event (99: disarm) * 100 + result code
    FAULT_RAISED = 3  # a0 = fault bit, a1 = action
    FAULT_CLEARED = 4  # a0 = fault bit
    LEG_STARTED = 5  # a0 = leg index, a1 = leg kind
    LEG_DONE = 6  # a0 = leg index
    INFLECTION = 7  # a0 = yo count, a1 = depth [m]
    MISSION_DONE = 8  # a0 = legs completed
    DROP_WEIGHT = 9
    GPS_FIX = 10  # a0 = lat [deg], a1 = lon [deg]
    RESUMED = 11  # a0 = leg index, a1 = mission elapsed [s]
    SCHED_OVERRUN = 12  # a0 = group index, a1 = execution time [us]
    PARAM_SET = 13  # a0 = parameter index, a1 = new value
    LOG_WRITE_FAILED = 14
    CURRENT_ESTIMATE = 15  # a0 = north [m/s], a1 = east [m/s] (depth-averaged, from the surfacing fix)
    GPS_REJECTED = 16  # a0 = reason (estimator.GPS_REJECT_*), a1 = jump from dead reckoning [m] (0: n/a)
    CURRENT_REFUSED = 17  # a0 = north [m/s], a1 = east [m/s] of the refused (implausibly fast) estimate
    GPS_REACQUIRED = 18  # a0 = refused fixes so far, a1 = jump from dead reckoning [m]
    BOOT_DEPTH = 19  # a0 = median depth [m] (pressure sensor), a1 = CTD's, at its height (NaN: none)
    ARMED = 20  # a0 = 1 forced (pre-arm checks bypassed), 0 not; a1 = failed pre-arm checks (prearm mask)
    DISARMED = 21  # a0 = 1 forced, 0 not; a1 = the mode it disarmed in
    ARM_REFUSED = 22  # a0 = failed pre-arm checks (prearm mask), a1 = how many
    # 20-23 left to the arming gate (issue 28), appended in the same wave
    NAV_UNREACHABLE = 24  # a0 = best progress toward the waypoint [m/s], a1 = current speed [m/s]
    NAV_REACHABLE = 25  # a0 = progress toward the waypoint [m/s], a1 = time of arrival from now [s]
    GEOFENCE_BREACH = 26  # a0 = metres outside the allowed area, a1 = fence action (0 surface, 1 report)
    GEOFENCE_INSIDE = 27  # a0 = fence checks so far
    # 30-31: the in-flight actuator-lag check (issue 30; 28-29 left free by the wave that added them)
    ACT_LAG_RMX = 30  # a0 = measured moving-mass lag [s], a1 = ACT_RMX_TAU_S [s]
    ACT_LAG_GAM = 31  # a0 = measured eccentric-mass lag [s], a1 = ACT_GAM_TAU_S [s]
    NAV_LATE = 32  # a0 = distance left [m] and progress [m/s] packed (pack_late), a1 = mission time left [s]
    DEPTH_SOURCE = 33  # a0 = the depth's new source (estimator.DEPTH_SRC_*), a1 = the depth then [m]


#: Severity and template of each event; ``{0}``/``{1}`` are the numeric arguments, named by
#: :func:`firmware_py.events_text.event_text` (NAV_LATE's four fields are its two arguments unpacked:
#: distance, progress, the time that needs, time left).
EVENT_TABLE: dict[EventId, tuple[Severity, str]] = {
    EventId.BOOTED: (Severity.INFO, "firmware booted"),
    EventId.MODE_CHANGED: (Severity.INFO, "mode {0} -> {1}"),
    EventId.REQUEST_REJECTED: (Severity.WARNING, "in {0}: request rejected ({1})"),
    EventId.FAULT_RAISED: (Severity.CRITICAL, "fault {0}: action {1}"),
    EventId.FAULT_CLEARED: (Severity.NOTICE, "fault {0} cleared"),
    EventId.LEG_STARTED: (Severity.INFO, "leg {0} started (kind {1})"),
    EventId.LEG_DONE: (Severity.INFO, "leg {0} done"),
    EventId.INFLECTION: (Severity.INFO, "inflection {0} at {1} m"),
    EventId.MISSION_DONE: (Severity.NOTICE, "mission done at leg {0}"),
    EventId.DROP_WEIGHT: (Severity.EMERGENCY, "drop weight released"),
    EventId.GPS_FIX: (Severity.INFO, "GPS fix {0} {1}"),
    EventId.RESUMED: (Severity.NOTICE, "resumed at leg {0}, mission time {1} s"),
    EventId.SCHED_OVERRUN: (Severity.WARNING, "rate group {0} overran: {1} us"),
    EventId.PARAM_SET: (Severity.INFO, "parameter {0} set to {1}"),
    EventId.LOG_WRITE_FAILED: (Severity.ERROR, "onboard log write failed"),
    EventId.CURRENT_ESTIMATE: (Severity.INFO, "current estimate {0} m/s north, {1} m/s east"),
    EventId.GPS_REJECTED: (Severity.WARNING, "GPS fix rejected: {0}{1}"),
    EventId.CURRENT_REFUSED: (
        Severity.WARNING,
        "current estimate refused: {0} m/s north, {1} m/s east is beyond a plausible current",
    ),
    EventId.GPS_REACQUIRED: (
        Severity.NOTICE,
        "GPS position re-acquired after {0} refused fixes ({1} m jump)",
    ),
    EventId.BOOT_DEPTH: (Severity.INFO, "boot depth {0} m (pressure median), {1} m (CTD)"),
    # STATUSTEXT carries 50 characters: these stay within them for any progress and current the bounds allow
    EventId.NAV_UNREACHABLE: (Severity.WARNING, "cannot reach WP: best {0} m/s, current {1} m/s"),
    EventId.NAV_REACHABLE: (Severity.NOTICE, "WP reachable: progress {0} m/s, ETA {1} s"),
    EventId.GEOFENCE_BREACH: (Severity.CRITICAL, "geofence breach: {0} m outside, action {1}"),
    EventId.GEOFENCE_INSIDE: (Severity.NOTICE, "back inside the geofence"),
    # 50 characters for a waypoint under 1 km, a need under 100,000 s, under 10,000 s left; more: chunks
    EventId.NAV_LATE: (Severity.WARNING, "WP late: {0} m at {1} m/s = {2} s, {3} s left"),
    # "depth from the CTD at 1234.5 m": a pressure sensor gone stale, the CTD's pressure instead (and back)
    EventId.DEPTH_SOURCE: (Severity.WARNING, "depth from {0} at {1} m"),
    EventId.ACT_LAG_RMX: (Severity.WARNING, "moving mass lags {0} s, design {1} s"),
    EventId.ACT_LAG_GAM: (Severity.WARNING, "roll mass lags {0} s, design {1} s"),
    EventId.ARMED: (Severity.NOTICE, "armed{0}{1}"),
    EventId.DISARMED: (Severity.NOTICE, "disarmed{0} in {1}"),
    EventId.ARM_REFUSED: (Severity.WARNING, "arm refused: {0} ({1} pre-arm checks failed)"),
}


#: NAV_LATE's a0 is ``whole metres * LATE_PACK + progress in mm/s``: an event carries two numbers, and the
#: warning has three (distance, speed, time left). Exact in a double up to 9e11 m; progress capped at
#: 9.999 m/s.
LATE_PACK = 10_000.0


def pack_late(distance_m: float, progress_mps: float) -> float:
    """NAV_LATE's a0: ``distance_m`` in whole metres and ``progress_mps`` in mm/s ([0, 9999]), one double."""
    mm = float(round(progress_mps * 1000.0))
    if mm < 0.0:
        mm = 0.0
    elif mm > LATE_PACK - 1.0:
        mm = LATE_PACK - 1.0
    return float(round(distance_m)) * LATE_PACK + mm


def unpack_late(a0: float) -> tuple[float, float]:
    """(distance [m], progress [m/s]) of a NAV_LATE's a0 (:func:`pack_late`)."""
    metres = math.floor(a0 / LATE_PACK)
    return float(metres), (a0 - metres * LATE_PACK) / 1000.0


def event_severity(event_id: int) -> Severity:
    """The severity of an event id."""
    return EVENT_TABLE[EventId(event_id)][0]


class EventRing:
    """A fixed-size ring of events: numeric columns in preallocated arrays, written without allocation."""

    __slots__ = ("capacity", "t_s", "event_id", "a0", "a1", "head", "count", "total", "dropped")

    def __init__(self, capacity: int = 64) -> None:
        if capacity < 1:
            raise ValueError("capacity must be >= 1")
        self.capacity = capacity
        self.t_s = array("d", [0.0]) * capacity
        self.event_id = array("l", [0]) * capacity
        self.a0 = array("d", [0.0]) * capacity
        self.a1 = array("d", [0.0]) * capacity
        self.head = 0  # index of the next write
        self.count = 0  # events currently held
        self.total = 0  # events ever pushed (a consumer's cursor counts against this)
        self.dropped = 0

    def push(self, t_s: float, event_id: int, a0: float = 0.0, a1: float = 0.0) -> None:
        """Append one event (overwrites the oldest when full)."""
        i = self.head
        self.t_s[i] = t_s
        self.event_id[i] = event_id
        self.a0[i] = a0
        self.a1[i] = a1
        self.head = (i + 1) % self.capacity
        if self.count < self.capacity:
            self.count += 1
        else:
            self.dropped += 1
        self.total += 1

    def first_since(self, cursor: int) -> int:
        """The sequence number (0 = the first event ever pushed) of the oldest event after ``cursor`` (a
        previous :attr:`total`) still in the ring; events ``first_since(cursor) .. total - 1`` are
        readable."""
        oldest = self.total - self.count
        return cursor if cursor > oldest else oldest

    def slot(self, n: int) -> int:
        """The ring index holding event number ``n`` (``first_since(c) <= n < total``)."""
        return (self.head - (self.total - n)) % self.capacity

    def since(self, cursor: int) -> list[tuple[float, int, float, float]]:
        """Events pushed after ``cursor`` (a previous :attr:`total`) still in the ring, oldest first.

        Builds a list (host side and the MAVLink shell); the core's 1 Hz drain into the onboard log reads
        the same sequence through :meth:`first_since` and :meth:`slot` without allocating
        (:mod:`firmware_py.core.event_drain`)."""
        out = []
        for n in range(self.first_since(cursor), self.total):
            i = self.slot(n)
            out.append((self.t_s[i], int(self.event_id[i]), self.a0[i], self.a1[i]))
        return out

"""The text of an event: :data:`firmware_py.core.events.EVENT_TABLE`'s template filled with named arguments.

Host side and the MAVLink shell's (STATUSTEXT, the log reader, tests); it allocates and is never called inside
the loop. It lives apart from :mod:`firmware_py.core.events` because it names mode events
(:mod:`firmware_py.core.modes`) and pre-arm checks (:mod:`firmware_py.core.prearm`), which import the event
ring: here
the imports run one way, with no circle (tests/test_import_cycles.py).
"""

from __future__ import annotations

from firmware_py.core.events import EVENT_TABLE, EventId, unpack_late
from firmware_py.core.modes import ModeEvent
from firmware_py.core.prearm import mask_names
from firmware_py.core.results import CommandResult
from protocol.enums import DuvMode, Fault

_MODE_ARGS = {EventId.MODE_CHANGED: (True, True), EventId.REQUEST_REJECTED: (True, False)}
_ACTION_NAMES = ("NONE", "WARN", "SURFACE", "ABORT")
#: GPS_REJECTED's reason codes (firmware_py.core.estimator.GPS_REJECT_*), as text.
_GPS_REJECT_NAMES = ("?", "submerged", "older than the surfacing", "jump")
#: DEPTH_SOURCE's sources (firmware_py.core.estimator.DEPTH_SRC_*), as text.
_DEPTH_SOURCE_NAMES = ("the pressure sensor", "the CTD", "no sensor (held)")


def _num(x: float) -> str:
    if x != x or x in (float("inf"), float("-inf")):
        return str(x)
    return str(int(x)) if x == int(x) else f"{x:.6g}"


def event_text(event_id: int, a0: float, a1: float) -> str:
    """The human-readable text of an event (host side; allocates, never called inside the loop)."""
    eid = EventId(event_id)
    _, template = EVENT_TABLE[eid]
    if eid is EventId.NAV_LATE:  # whole metres and seconds, the progress to the mm/s it is packed in
        dist, v = unpack_late(a0)
        need = dist / v if v > 0.0 else float("inf")
        return template.format(f"{dist:.0f}", f"{v:.3f}", f"{need:.0f}", f"{a1:.0f}")
    s0, s1 = _num(a0), _num(a1)
    modes = _MODE_ARGS.get(eid)
    if modes is not None:
        if modes[0]:
            s0 = DuvMode(int(a0)).name
        if modes[1]:
            s1 = DuvMode(int(a1)).name
    if eid is EventId.REQUEST_REJECTED:
        ev = int(a1) // 100  # 99: a disarm request (FlightSoftware.command_disarm), not a mode event
        ev_name = "DISARM" if ev == 99 else ModeEvent(ev).name
        s1 = f"{ev_name}: {CommandResult(int(a1) % 100).name}"
    if eid is EventId.GPS_REJECTED:
        r = int(a0)
        s0 = _GPS_REJECT_NAMES[r] if 0 <= r < len(_GPS_REJECT_NAMES) else s0
        s1 = f" of {a1:.0f} m from dead reckoning" if r == 3 else ""
    if eid is EventId.DEPTH_SOURCE:
        r = int(a0)
        s0 = _DEPTH_SOURCE_NAMES[r] if 0 <= r < len(_DEPTH_SOURCE_NAMES) else s0
        s1 = f"{a1:.1f}"
    if eid in (EventId.NAV_UNREACHABLE, EventId.NAV_REACHABLE):  # m/s to the cm/s, seconds whole
        s0 = f"{a0:.2f}"
        s1 = f"{a1:.2f}" if eid is EventId.NAV_UNREACHABLE else f"{a1:.0f}"
    if eid in (EventId.ARMED, EventId.ARM_REFUSED):
        if eid is EventId.ARMED:
            s0 = " (forced)" if a0 >= 0.5 else ""
            s1 = f", bypassing: {mask_names(int(a1))}" if int(a1) else ""
        else:
            s0 = mask_names(int(a0))
    if eid is EventId.DISARMED:
        s0 = " (forced)" if a0 >= 0.5 else ""
        s1 = DuvMode(int(a1)).name
    if eid is EventId.GEOFENCE_BREACH:
        s0 = f"{a0:.0f}"
        s1 = "SURFACE" if int(a1) == 0 else "REPORT"
    if eid in (EventId.FAULT_RAISED, EventId.FAULT_CLEARED):
        s0 = Fault(int(a0)).name or "NONE"
        if eid is EventId.FAULT_RAISED:
            s1 = _ACTION_NAMES[int(a1)]
    return template.format(s0, s1)

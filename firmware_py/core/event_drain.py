"""The event ring drained into the onboard log (the 1 Hz housekeeping group's first job).

The ring (:class:`~firmware_py.core.events.EventRing`) is written by every part of the core; the onboard log
takes each event once. A cursor (the ring's :attr:`~firmware_py.core.events.EventRing.total` at the last
drain) says where the log stopped; events the ring overwrote since are lost to the log (the ring counts them
as dropped). The ring's own cursor arithmetic (``first_since``/``slot``, which ``EventRing.since`` also uses)
is used, so no list is built per drain.
"""

from __future__ import annotations

from firmware_py.core.events import EventRing
from firmware_py.core.onboard_log import OnboardLog


def drain_events(ev: EventRing, log: OnboardLog, cursor: int) -> int:
    """Log every event pushed after ``cursor`` that the ring still holds, oldest first; the new cursor."""
    for n in range(ev.first_since(cursor), ev.total):
        i = ev.slot(n)
        log.event(ev.t_s[i], ev.event_id[i], ev.a0[i], ev.a1[i])
    return ev.total

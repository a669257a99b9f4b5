"""A synthetic onboard log, written by the firmware's own :class:`OnboardLog` (the log download tests)."""

from __future__ import annotations

import io
import math

from firmware_py.core.events import EventRing
from firmware_py.core.onboard_log import OnboardLog


def onboard_log_bytes(n_samples: int) -> bytes:
    """A log as the firmware writes it: a boot, CTD samples every 2 s, progress records and events."""
    buf = io.BytesIO()
    log = OnboardLog(buf, EventRing(16))
    log.boot(0.0, 0)
    for k in range(n_samples):
        t = 2.0 * k
        log.ctd(t, 4.2 + 1e-3 * k, 28.0 - 0.01 * k, 0.5 * k, 0.497 * k)
        if k % 10 == 0:
            log.progress(t, t, k // 100, 0, 3, t, 0)
        if k % 97 == 0:
            log.event(t, 5, float(k), math.pi)
    return buf.getvalue()

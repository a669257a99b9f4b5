"""SYNC plausibility: the lockstep clock frame unwrapped and checked before a node lets it move its time.

SYNC carries the low 16 bits of the plant's step and the simulated time (1 ms). Its CRC-8 and rolling
counter (checked by :class:`~protocol.can.health.CanReceiver`) catch corruption and repeats;
:class:`SyncGuard`
adds what only the content can tell: the step moves forward by 1 to :data:`MAX_STEP_JUMP` (unwrapped to a
full count, so STEP_DONE can echo it), and the time neither goes back nor jumps more than
:data:`MAX_TIME_JUMP_S` ahead. A random frame that passes CRC-8 by chance (1 in 256) would otherwise move
the firmware's clock by up to 50 days and trip every timeout failsafe at once. The first SYNC a node sees
sets its baseline (a node started mid-run joins the current step).
"""

from __future__ import annotations

from typing import Final

#: SYNC.STEP is the step modulo this.
STEP_MODULO: Final[int] = 1 << 16
#: Largest forward step jump accepted (SYNCs lost in between); a lockstep run never skips even one.
MAX_STEP_JUMP: Final[int] = 100
#: Largest forward time jump accepted [s] (100 steps of 0.1 s).
MAX_TIME_JUMP_S: Final[float] = 10.0


class SyncGuard:
    """Unwraps SYNC.STEP and refuses implausible SYNCs; :meth:`accept` returns the full step or -1."""

    __slots__ = ("step", "t_s", "rejected")

    def __init__(self) -> None:
        #: Full (unwrapped) step and time of the last accepted SYNC (-1 / NaN before the first).
        self.step = -1
        self.t_s = float("nan")
        #: SYNCs refused as implausible.
        self.rejected = 0

    def accept(self, raw_step: float, t_s: float) -> int:
        """The unwrapped step of a SYNC with ``raw_step`` and ``t_s``, or -1 (counted) when implausible."""
        raw = int(raw_step) % STEP_MODULO
        last = self.step
        if last < 0:
            self.step = raw
            self.t_s = t_s
            return raw
        jump = (raw - last) % STEP_MODULO
        dt = t_s - self.t_s
        if jump == 0 or jump > MAX_STEP_JUMP or not 0.0 <= dt <= MAX_TIME_JUMP_S:
            self.rejected += 1
            return -1
        self.step = last + jump
        self.t_s = t_s
        return self.step

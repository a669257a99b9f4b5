"""Garbage-collector discipline for a real-time loop: no collection may land inside a control tick.

CPython's cyclic collector runs whenever allocations outnumber deallocations by a threshold, wherever that
happens, a control tick included. :class:`GcDiscipline` takes that decision away from the allocator:

* :meth:`GcDiscipline.start` (after start-up): one full collection, then ``gc.freeze()`` moves every object
  alive now (modules, the mission, preallocated buffers) to a permanent generation no collection ever scans
  again, and the automatic collector is disabled;
* :meth:`GcDiscipline.idle` (in the loop's idle slot, after the tick and the telemetry work): collects the
  young generation when at least :attr:`GcDiscipline.min_slack_s` remains before the next tick (every
  :attr:`GcDiscipline.full_every`-th time all generations, when :attr:`GcDiscipline.min_slack_full_s`
  remains: the frozen objects are not scanned, but a loaded machine made one take 24 ms), so the garbage
  the MAVLink endpoint makes (message objects, text) is reclaimed off the control path;
* :meth:`GcDiscipline.stop` re-enables the collector as it was.

Reference counting still frees almost everything at once; the collector only reclaims cycles, so skipping a
busy slot is harmless. Measured effect: docs/security.md ("Real time").
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable


class GcDiscipline:
    """See the module docstring. ``clock``: monotonic seconds (injectable for tests)."""

    def __init__(
        self,
        min_slack_s: float = 0.02,
        full_every: int = 600,
        min_slack_full_s: float = 0.06,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.min_slack_s = min_slack_s
        self.full_every = full_every
        self.min_slack_full_s = min_slack_full_s
        self._clock = clock
        self._was_enabled = gc.isenabled()
        self.started = False
        #: Young-generation collections run in idle slots, slots skipped for lack of time, worst pause [s].
        self.collections = 0
        self.skipped = 0
        self.max_pause_s = 0.0

    def start(self) -> None:
        """After start-up: collect, freeze the survivors, disable automatic collection."""
        self._was_enabled = gc.isenabled()
        gc.collect()
        gc.freeze()
        gc.disable()
        self.started = True

    def idle(self, next_tick_s: float) -> bool:
        """In an idle slot: collect generation 0 if ``next_tick_s`` (same clock) leaves enough slack."""
        if not self.started:
            return False
        now = self._clock()
        full = (self.collections + 1) % self.full_every == 0
        if next_tick_s - now < (self.min_slack_full_s if full else self.min_slack_s):
            self.skipped += 1
            return False
        gc.collect(2 if full else 0)
        pause = self._clock() - now
        self.collections += 1
        if pause > self.max_pause_s:
            self.max_pause_s = pause
        return True

    def stop(self) -> None:
        """Back to the collector as it was before :meth:`start` (frozen objects are unfrozen)."""
        if not self.started:
            return
        gc.unfreeze()
        if self._was_enabled:
            gc.enable()
        self.started = False

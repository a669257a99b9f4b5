"""Rate groups driven by an injected clock (lockstep or real time), with overrun and jitter telemetry.

``Scheduler.run_due(t_s)`` runs every group whose next tick is due at ``t_s``. Time is converted once to
integer microseconds and each group's ticks are ``k * period_us``: no float accumulation, so a 10 Hz group
runs exactly 36,000 times in an hour of simulated time however the caller's steps fall. In lockstep the
plant's time is passed in; in real time a monotonic clock is.

Cycle slips (F Prime's rate-group idea): when ``t_s`` skips past more than one tick of a group, the group runs
once and the missed ticks are counted as ``slips``. Overruns: a group whose execution (measured with the
injected ``perf_counter_ns``) exceeds its period. Jitter: how late the tick ran against its nominal time.

The tick timer is an input like the clock. In real time it is the wall clock (``time.perf_counter_ns``, the
default). In lockstep it must not be: a process descheduled on a loaded host would log an overrun that a
quiet host does not, and two runs of one seed would differ. There :func:`modelled_exec_clock` stands in, an
execution-time model under which every group's run takes ``MODEL_EXEC_US``.

The ground-link service shares the control slot: :meth:`Scheduler.run_service` runs it (after the tick) on
the same timer, and a call longer than what the tick left of the control period (its budget) is a service
overrun and an overrun of the control group, so ``overruns``, DUV_SCHED_STATS, the SCHED_OVERRUN event and
the executable's exit line see a slow service as they see a slow tick (docs/security.md: a 40 s stall in the
service used to report 0 overruns). The slips that follow are counted by :meth:`Scheduler.run_due` as ever.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from typing import Final

#: The lockstep execution-time model: every rate group's run takes this long [us] (far below any period).
MODEL_EXEC_US: Final[int] = 1


def modelled_exec_clock(exec_us: int = MODEL_EXEC_US) -> Callable[[], int]:
    """A tick timer for lockstep: a counter [ns] that advances ``exec_us`` per reading.

    The scheduler reads it once before and once after a group's run, so every run measures exactly
    ``exec_us``, whatever the host's load: overruns and the execution-time telemetry are then functions of
    the simulated run alone.
    """
    if exec_us < 0:
        raise ValueError("exec_us must be >= 0")
    return itertools.count(0, exec_us * 1000).__next__


class RateGroup:
    """One periodic task and its counters (read as telemetry)."""

    __slots__ = (
        "name",
        "period_us",
        "fn",
        "next_due_us",
        "runs",
        "slips",
        "overruns",
        "last_exec_us",
        "max_exec_us",
        "last_jitter_us",
        "max_jitter_us",
        "max_late_us",
    )

    def __init__(self, name: str, period_us: int, fn: Callable[[float], None]) -> None:
        self.name = name
        self.period_us = period_us
        self.fn = fn
        self.next_due_us = 0
        self.runs = 0
        self.slips = 0
        self.overruns = 0
        self.last_exec_us = 0.0
        self.max_exec_us = 0.0
        self.last_jitter_us = 0
        self.max_jitter_us = 0
        #: Worst lateness of a run against the tick it was due at [us] (jitter plus the slipped periods).
        self.max_late_us = 0


class Scheduler:
    """Fixed set of rate groups, run in the order added (put the control group first)."""

    __slots__ = (
        "groups",
        "_perf_ns",
        "_n",
        "_cycle_exec_us",
        "service_runs",
        "service_overruns",
        "service_last_exec_us",
        "service_max_exec_us",
    )

    def __init__(self, perf_counter_ns: Callable[[], int] | None = None) -> None:
        """``perf_counter_ns``: the tick timer (default: the wall clock, looked up now)."""
        self.groups: list[RateGroup] = []
        self._perf_ns = perf_counter_ns if perf_counter_ns is not None else time.perf_counter_ns
        self._n = 0
        self._cycle_exec_us = 0.0  # execution of the groups the last run_due ran [us]
        #: Calls of :meth:`run_service`, those over their budget, and their execution times [us].
        self.service_runs = 0
        self.service_overruns = 0
        self.service_last_exec_us = 0.0
        self.service_max_exec_us = 0.0

    def add(self, name: str, period_s: float, fn: Callable[[float], None], start_s: float = 0.0) -> RateGroup:
        """Register a group called with the tick's nominal time ``fn(t_s)``; first tick at ``start_s``."""
        period_us = round(period_s * 1e6)
        if period_us < 1:
            raise ValueError(f"rate group {name!r}: period must be >= 1 us")
        group = RateGroup(name, period_us, fn)
        group.next_due_us = round(start_s * 1e6)
        self.groups.append(group)
        self._n = len(self.groups)
        return group

    def reset(self, start_s: float) -> None:
        """Re-align every group so its first tick is at ``start_s`` (after a resume)."""
        start_us = round(start_s * 1e6)
        for g in self.groups:
            g.next_due_us = start_us

    def run_due(self, t_s: float) -> int:
        """Run every group due at ``t_s``; returns how many ran. Never raises for late or repeated times."""
        t_us = round(t_s * 1e6)
        ran = 0
        perf = self._perf_ns
        cycle_us = 0.0
        for i in range(self._n):
            g = self.groups[i]
            due = g.next_due_us
            if t_us < due:
                continue
            late_us = t_us - due
            if late_us > g.max_late_us:
                g.max_late_us = late_us
            period = g.period_us
            missed = late_us // period
            if missed:
                g.slips += missed
            nominal_us = due + missed * period  # the latest tick boundary at or before t_us
            jitter = t_us - nominal_us
            g.last_jitter_us = jitter
            if jitter > g.max_jitter_us:
                g.max_jitter_us = jitter
            t0 = perf()
            g.fn(nominal_us * 1e-6)
            exec_us = (perf() - t0) * 1e-3
            g.last_exec_us = exec_us
            cycle_us += exec_us
            if exec_us > g.max_exec_us:
                g.max_exec_us = exec_us
            if exec_us > period:
                g.overruns += 1
            g.runs += 1
            g.next_due_us = nominal_us + period
            ran += 1
        self._cycle_exec_us = cycle_us
        return ran

    def run_service(self, fn: Callable[[float], None], t_s: float) -> float:
        """Run ``fn(t_s)`` (the ground-link service, after :meth:`run_due`) in the control slot, timed on the
        tick timer; returns its execution time [us].

        Its budget is the first group's period less what the last :meth:`run_due` spent. Over budget: a
        service overrun, and an overrun of the first group (unless its tick had overrun the period alone,
        which :meth:`run_due` counted already).
        """
        perf = self._perf_ns
        t0 = perf()
        fn(t_s)
        exec_us = (perf() - t0) * 1e-3
        self.service_runs += 1
        self.service_last_exec_us = exec_us
        if exec_us > self.service_max_exec_us:
            self.service_max_exec_us = exec_us
        if self._n:
            g = self.groups[0]
            used = self._cycle_exec_us
            if used + exec_us > g.period_us:
                self.service_overruns += 1
                if used <= g.period_us:
                    g.overruns += 1
        self._cycle_exec_us = 0.0  # one service per cycle: a second call has the whole period again
        return exec_us

"""Check windows: the spans of a run a check measures, by leg, by mode or by mission time.

A window is a set of time intervals. ``leg = N`` is every row while the firmware flew leg N (0-based, as
``leg[i]`` counts in the mission file); ``mode = "GLIDE_UP"`` every span in that mode (``occurrence = k``
keeps only the k-th, 0-based); ``t_from_s``/``t_to_s`` bound either or stand alone. Each interval is then
trimmed: ``skip_s`` from its start, ``end_skip_s`` from its end, and cut to ``duration_s``. A window that
never occurs is reported with its reason, so the check fails saying why instead of passing on nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hil.check_spec import Check
from hil.trace import Trace
from protocol.enums import DuvMode


@dataclass(frozen=True)
class Window:
    """The rows a check measures (``mask``), its intervals, how it reads, and why it is empty (if so)."""

    mask: np.ndarray
    intervals: tuple[tuple[float, float], ...]
    label: str
    empty_reason: str = ""

    def contains(self, t_s: float) -> bool:
        """Whether mission time ``t_s`` falls in one of the intervals."""
        return any(lo <= t_s <= hi for lo, hi in self.intervals)


def _runs(flag: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [start, end] (inclusive) where ``flag`` is true."""
    if not flag.any():
        return []
    padded = np.concatenate(([False], flag, [False]))
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _num(check: Check, key: str) -> float:
    v = check.get(key)
    return float(v) if v is not None else math.nan


def select(trace: Trace, check: Check) -> Window:
    """The window of ``check`` over ``trace`` (the whole run when the check has no window keys)."""
    t = trace.col("t_s")
    n = len(t)
    leg, mode = _num(check, "window.leg"), check.get("window.mode")
    occurrence = _num(check, "window.occurrence")
    t_from, t_to = _num(check, "window.t_from_s"), _num(check, "window.t_to_s")
    if math.isnan(t_from):  # the plain time-span form of the older metrics
        t_from = _num(check, "t_from_s")
    if math.isnan(t_to):
        t_to = _num(check, "t_to_s")
    skip, end_skip = _num(check, "window.skip_s"), _num(check, "window.end_skip_s")
    duration = _num(check, "window.duration_s")

    parts: list[str] = []
    if not math.isnan(leg):
        legs = trace.col("leg")
        if n and np.isnan(legs).all():
            return Window(np.zeros(n, bool), (), f"leg {leg:g}", "the firmware's leg is not known here")
        flag = legs == leg
        parts.append(f"leg {leg:g}")
    elif mode is not None:
        flag = trace.col("mode") == float(DuvMode[str(mode)].value)
        parts.append(f"mode {mode}")
    else:
        flag = np.ones(n, bool)
    lo_bound = -math.inf if math.isnan(t_from) else t_from
    hi_bound = math.inf if math.isnan(t_to) else t_to
    if not math.isnan(t_from) or not math.isnan(t_to):
        flag = flag & (t >= lo_bound) & (t <= hi_bound)
        parts.append(f"t in [{lo_bound:g}, {hi_bound:g}] s")
    runs = _runs(flag)
    if not math.isnan(occurrence):
        k = int(occurrence)
        parts.append(f"occurrence {k}")
        runs = runs[k : k + 1]
    label = ", ".join(parts) or "the whole run"
    if not runs:
        return Window(np.zeros(n, bool), (), label, f"{label} never occurs in the run")
    trims = []
    if not math.isnan(skip):
        trims.append(f"+{skip:g} s")
    if not math.isnan(end_skip):
        trims.append(f"-{end_skip:g} s at the end")
    if not math.isnan(duration):
        trims.append(f"{duration:g} s long")
    if trims:
        label += " (" + ", ".join(trims) + ")"
    mask = np.zeros(n, bool)
    intervals: list[tuple[float, float]] = []
    for a, b in runs:
        # Between trace rows (1 Hz) the window reaches to the neighbouring row or its time bound, so events
        # stamped between rows (mode changes at t + 0.2 s) fall in the span they happened in.
        lo = max(float(t[a - 1]) + 1e-6, lo_bound) if a > 0 else float(t[a])
        hi = min(float(t[b + 1]) - 1e-6, hi_bound) if b + 1 < n else float(t[b])
        lo += 0.0 if math.isnan(skip) else skip
        hi -= 0.0 if math.isnan(end_skip) else end_skip
        if not math.isnan(duration):
            hi = min(hi, lo + duration)
        if hi < lo:
            continue
        intervals.append((lo, hi))
        mask |= (t >= lo) & (t <= hi)
    if not intervals:
        return Window(mask, (), label, f"{label} is shorter than its trims")
    return Window(mask, tuple(intervals), label)

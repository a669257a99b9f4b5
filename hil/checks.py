"""Mission checks: each ``[[check]]`` of a mission file evaluated on a finished run.

A check yields ``{"ok": bool, "value": float | str, "limit": str}`` as summary.json records it. Metrics are
those :data:`hil.check_spec.CHECK_METRICS` declares; all angles in the trace are radians. The window
metrics (``rms``, ``max_abs``, ``p95_abs``, ``mean``, ``fraction_above``, ``mode_changes``, ``event_count``)
measure a whole window (hil/check_windows.py) of a signal (hil/check_signals.py): a verdict one lucky sample
cannot pass.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from firmware_py.core.mission import Mission
from hil.check_signals import SIGNALS, signal, wrap
from hil.check_spec import Check, mission_checks
from hil.check_windows import Window, select
from hil.trace import Trace
from userinput.errors import ConfigError
from userinput.keys import nearest

#: Statistics of a signal over a window, NaN rows ignored.
STATISTICS: dict[str, Callable[[np.ndarray, float], float]] = {
    "rms": lambda x, _: float(np.sqrt(np.mean(x * x))),
    "max_abs": lambda x, _: float(np.max(np.abs(x))),
    "p95_abs": lambda x, _: float(np.percentile(np.abs(x), 95.0)),
    "mean": lambda x, _: float(np.mean(x)),
    "fraction_above": lambda x, thr: float(np.mean(x > thr)),
    "minimum": lambda x, _: float(np.min(x)),
    "maximum": lambda x, _: float(np.max(x)),
}


def _num(check: Check, key: str, default: float = math.nan) -> float:
    value = check.get(key, default)
    return float(value) if value is not None else default


def _window(trace: Trace, check: Check) -> np.ndarray:
    """The rows of the point checks' ``t_from_s``/``t_to_s`` span (hil/check_windows.py reads those keys
    too)."""
    return select(trace, check).mask


def _result(ok: bool, value: float | str, limit: str) -> dict[str, Any]:
    if isinstance(value, float):
        value = round(value, 6) if math.isfinite(value) else None  # type: ignore[assignment]
    return {"ok": bool(ok), "value": value, "limit": limit}


def evaluate(
    check: Check, trace: Trace, events: Sequence[dict[str, Any]], modes: Sequence[dict[str, Any]]
) -> dict[str, Any]:
    """Evaluate one check; an empty window fails with value None rather than raising."""
    t = trace.col("t_s")
    depth = trace.col("depth_m")
    m = check.metric
    if m == "depth_at_time":
        lo, hi = _num(check, "min_m"), _num(check, "max_m")
        ts = _num(check, "t_s")
        if len(t) == 0 or ts > t[-1]:
            return _result(False, math.nan, f"[{lo:g}, {hi:g}] m at t = {ts:g} s (run ended first)")
        v = float(np.interp(ts, t, depth))
        return _result(lo <= v <= hi, v, f"[{lo:g}, {hi:g}] m at t = {ts:g} s")
    if m == "pitch_settled":
        sel = _window(trace, check)
        target, tol = _num(check, "value_deg"), _num(check, "tol_deg")
        span = f"[{_num(check, 't_from_s'):g}, {_num(check, 't_to_s'):g}] s"
        limit = f"|pitch - {target:g}| <= {tol:g} deg over {span}"
        if not sel.any():
            return _result(False, math.nan, limit)
        err = float(np.max(np.abs(np.degrees(trace.col("pitch_rad")[sel]) - target)))
        return _result(err <= tol, err, limit)
    if m == "heading_reached":
        sel = _window(trace, check)
        target, tol = _num(check, "value_rad"), _num(check, "tol_rad")
        limit = f"|heading - {target:g}| <= {tol:g} rad at some time"
        if not sel.any():
            return _result(False, math.nan, limit)
        err = float(np.min(np.abs(wrap(trace.col("heading_rad")[sel] - target))))
        return _result(err <= tol, err, limit)
    if m == "max_depth_between":
        sel = _window(trace, check)
        lo, hi = _num(check, "min_m"), _num(check, "max_m")
        limit = f"max depth in [{lo:g}, {hi:g}] m"
        if not sel.any():
            return _result(False, math.nan, limit)
        v = float(np.max(depth[sel]))
        return _result(lo <= v <= hi, v, limit)
    if m == "reaches_surface":
        # The vertical hull floats with its centre of buoyancy ~1.5 m deep (tail and antenna out).
        surface_m = _num(check, "depth_m", 2.0)
        by = _num(check, "by_t_s", math.inf)
        limit = f"depth <= {surface_m:g} m after the deepest point"
        limit += "" if math.isinf(by) else f", by {by:g} s"
        if len(depth) == 0:
            return _result(False, math.nan, limit)
        deepest = int(np.argmax(depth))
        after = np.nonzero(depth[deepest:] <= surface_m)[0]
        if len(after) == 0:
            return _result(False, float(np.min(depth[deepest:])), limit)
        t_surf = float(t[deepest + after[0]])
        return _result(t_surf <= by, t_surf, limit)
    if m == "min_speed_at_pitch":
        sel = _window(trace, check)
        pitch, tol, vmin = _num(check, "pitch_deg"), _num(check, "tol_deg"), _num(check, "min_mps")
        sel &= np.abs(np.degrees(trace.col("pitch_rad")) - pitch) <= tol
        limit = f"median speed >= {vmin:g} m/s while pitch within {pitch:g} +- {tol:g} deg"
        if not sel.any():
            return _result(False, math.nan, limit + " (never at that pitch)")
        v = float(np.median(trace.col("speed_mps")[sel]))
        return _result(v >= vmin, v, limit)
    if m == "argo_overshoot":
        target, most = _num(check, "target_m"), _num(check, "max_overshoot_m")
        v = float(np.max(depth)) - target if len(depth) else math.nan
        return _result(math.isfinite(v) and v <= most, v, f"max depth - {target:g} m <= {most:g} m")
    if m == "event_seen":
        text = str(check.get("text"))
        seen = [e for e in events if text in str(e.get("text", ""))]
        return _result(bool(seen), seen[0]["text"] if seen else "", f"an event containing '{text}'")
    if m == "mode_seen":
        mode = str(check.get("mode"))
        return _result(any(x["mode"] == mode for x in modes), mode, f"mode {mode} entered")
    if m == "final_mode":
        mode = str(check.get("mode"))
        final = modes[-1]["mode"] if modes else ""
        return _result(final == mode, final, f"final mode {mode}")
    if m in STATISTICS or m in ("mode_changes", "event_count"):
        return _bounded(check, trace, events, modes)
    if m == "final_position":
        x, y, most = _num(check, "x_m"), _num(check, "y_m"), _num(check, "max_error_m")
        limit = f"final position within {most:g} m of ({x:g}, {y:g}) m north/east"
        if len(t) == 0:
            return _result(False, math.nan, limit)
        err = math.hypot(float(trace.col("x_m")[-1]) - x, float(trace.col("y_m")[-1]) - y)
        return _result(err <= most, err, limit)
    if m == "closest_approach":
        x, y, most = _num(check, "x_m"), _num(check, "y_m"), _num(check, "max_error_m")
        win = select(trace, check)
        limit = f"closest approach within {most:g} m of ({x:g}, {y:g}) m north/east over {win.label}"
        if win.empty_reason or not win.mask.any():
            return _result(False, math.nan, f"{limit}: {win.empty_reason or 'empty window'}")
        d = np.hypot(trace.col("x_m")[win.mask] - x, trace.col("y_m")[win.mask] - y)
        v = float(np.min(d))
        return _result(v <= most, v, limit)
    return _result(False, f"unknown metric {m}", "a known metric")


def _bounds_text(check: Check) -> tuple[float, float, str]:
    lo, hi = _num(check, "min", -math.inf), _num(check, "max", math.inf)
    if math.isinf(lo):
        return lo, hi, f"<= {hi:g}"
    if math.isinf(hi):
        return lo, hi, f">= {lo:g}"
    return lo, hi, f"in [{lo:g}, {hi:g}]"


def _bounded(
    check: Check, trace: Trace, events: Sequence[dict[str, Any]], modes: Sequence[dict[str, Any]]
) -> dict[str, Any]:
    """A statistic or a count over the check's window, held to its ``min``/``max``."""
    m = check.metric
    lo, hi, bound = _bounds_text(check)
    win: Window = select(trace, check)
    if m in STATISTICS:
        name = str(check.get("signal"))
        what = f"{m}({name}" + (f" > {_num(check, 'threshold'):g})" if m == "fraction_above" else ")")
    else:
        what = "mode changes" if m == "mode_changes" else f"events containing '{check.get('text')}'"
    limit = f"{what} {bound} over {win.label}"
    if win.empty_reason:
        return _result(False, math.nan, f"{limit}: {win.empty_reason}")
    if m == "mode_changes":
        # the first entry is the mode the firmware booted into, not a change
        v = float(sum(1 for x in list(modes)[1:] if win.contains(float(x["t_s"]))))
    elif m == "event_count":
        text = str(check.get("text"))
        v = float(sum(1 for e in events if text in str(e.get("text", "")) and win.contains(float(e["t_s"]))))
    else:
        x = signal(trace, str(check.get("signal")))[win.mask]
        x = x[np.isfinite(x)]
        if len(x) == 0:
            return _result(False, math.nan, f"{limit}: no defined samples in the window")
        v = STATISTICS[m](x, _num(check, "threshold"))
    return _result(lo <= v <= hi, v, limit)


def validate_checks(checks: Sequence[Check], source: str) -> None:
    """Reject checks naming a signal the trace does not have (ConfigError naming the check)."""
    for i, c in enumerate(checks):
        name = c.get("signal")
        if name is not None and name not in SIGNALS:
            hint = nearest(str(name), SIGNALS)
            said = f"did you mean '{hint}'? " if hint is not None else ""
            raise ConfigError(
                source, f"check[{i}].signal", f"{said}must be one of {', '.join(SIGNALS)} (got {name!r})"
            )


def evaluate_all(
    mission: Mission, trace: Trace, events: Sequence[dict[str, Any]], modes: Sequence[dict[str, Any]]
) -> dict[str, dict[str, Any]]:
    """Every check of the mission, by name, in file order."""
    return {c.name: evaluate(c, trace, events, modes) for c in mission_checks(mission)}

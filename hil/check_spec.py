"""The ``[[check]]`` vocabulary: which metrics a mission or scenario file may name, and their validation.

A check is the harness's, not the vehicle's: the flight software keeps a mission's ``[[check]]`` tables raw
(:attr:`firmware_py.core.mission.Mission.check_tables`) and this module parses and validates them into
:class:`Check` values that :mod:`hil.checks` evaluates on a finished run. The rules and every message are
those the mission parser applied before the vocabulary moved here (``check[2].tol_deg``, "did you mean",
``must be unique``); the tables are read with the mission's own validating reader
(:class:`firmware_py.core.mission.Table`), so a check names its fields exactly as a leg does. See
docs/missions.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from firmware_py.core.mission import KNOWN_KEYS, MAX_DEPTH_M, MAX_SPEED_MPS, Mission, Table
from protocol.enums import DuvMode
from userinput.errors import ConfigError


@dataclass(frozen=True)
class Check:
    """A post-run check for the HIL harness: ``metric`` with its parameters (``params`` as sorted pairs)."""

    name: str
    metric: str
    params: tuple[tuple[str, float | str], ...]

    def get(self, key: str, default: float | str | None = None) -> float | str | None:
        """The value of one parameter (``default`` when absent)."""
        for k, v in self.params:
            if k == key:
                return v
        return default


# metric -> (required keys, optional keys); values are numbers except "text" and "mode"
CHECK_METRICS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "depth_at_time": (("t_s", "min_m", "max_m"), ()),
    "pitch_settled": (("t_from_s", "t_to_s", "value_deg", "tol_deg"), ()),
    # in degrees in the file; kept as value_rad / tol_rad in Check.params (hil/checks.py's unit)
    "heading_reached": (("value_deg", "tol_deg"), ("t_from_s", "t_to_s")),
    "max_depth_between": (("min_m", "max_m"), ("t_from_s", "t_to_s")),
    "reaches_surface": ((), ("by_t_s", "depth_m")),
    "min_speed_at_pitch": (("pitch_deg", "tol_deg", "min_mps"), ("t_from_s", "t_to_s")),
    "argo_overshoot": (("target_m", "max_overshoot_m"), ()),
    "event_seen": (("text",), ()),
    "mode_seen": (("mode",), ()),
    "final_mode": (("mode",), ()),
    # statistics of a signal over a window (hil/checks.py names the signals); min and/or max bound them
    "rms": (("signal",), ("window", "min", "max")),
    "max_abs": (("signal",), ("window", "min", "max")),
    "p95_abs": (("signal",), ("window", "min", "max")),
    "mean": (("signal",), ("window", "min", "max")),
    "fraction_above": (("signal", "threshold"), ("window", "min", "max")),
    "minimum": (("signal",), ("window", "min", "max")),
    "maximum": (("signal",), ("window", "min", "max")),
    # counts over a window: mode changes, events whose text contains ``text``
    "mode_changes": ((), ("window", "min", "max")),
    "event_count": (("text",), ("window", "min", "max")),
    "final_position": (("x_m", "y_m", "max_error_m"), ()),
    # the closest the track came to a point (x north, y east) over the window: did the leg get there at all
    "closest_approach": (("x_m", "y_m", "max_error_m"), ("window",)),
}
#: Metrics bounded by ``min``/``max`` (at least one of them is required).
BOUNDED_METRICS = (
    "rms",
    "max_abs",
    "p95_abs",
    "mean",
    "fraction_above",
    "minimum",
    "maximum",
    "mode_changes",
    "event_count",
)
_STRING_CHECK_KEYS = ("text", "mode", "signal")
#: Keys of a check's ``window`` table: by leg (0-based, as ``leg[i]`` counts), by mode, or by mission time;
#: then trimmed by ``skip_s`` from the start, ``end_skip_s`` from the end, cut to ``duration_s``.
WINDOW_KEYS = ("leg", "mode", "occurrence", "t_from_s", "t_to_s", "skip_s", "end_skip_s", "duration_s")
#: Unbounded check values (a signal statistic's limits, a position in the local frame).
_FREE_CHECK_KEYS = ("min", "max", "threshold", "x_m", "y_m")
#: Every key a mission or check table reads: never taken for a misspelling of a missing required key.
_CHECK_KNOWN_KEYS = frozenset(
    (
        *KNOWN_KEYS,
        "metric",
        *(k for req, opt in CHECK_METRICS.values() for k in (*req, *opt)),
        *WINDOW_KEYS,
    )
)


def _window(t: Table) -> list[tuple[str, float | str]]:
    """A check's ``window`` table, flattened to ``window.<key>`` parameters."""
    w = t.sub("window")
    assert w is not None
    params: list[tuple[str, float | str]] = []
    if w.has("leg"):
        params.append(("window.leg", float(w.integer("leg", 0, 9999))))
    if w.has("mode"):
        params.append(("window.mode", w.choice("mode", tuple(m.name for m in DuvMode))))
    if w.has("occurrence"):
        params.append(("window.occurrence", float(w.integer("occurrence", 0, 100000))))
    for key in ("t_from_s", "t_to_s", "skip_s", "end_skip_s", "duration_s"):
        if w.has(key):
            params.append((f"window.{key}", w.number(key, 0.0, 1e7, "s")))
    w.done()
    if not params:
        raise ConfigError(t.source, t.field("window"), f"give at least one of {', '.join(WINDOW_KEYS)}")
    if w.has("leg") and w.has("mode"):
        raise ConfigError(t.source, w.field("mode"), "give leg or mode, not both")
    if w.has("t_from_s") and w.has("t_to_s") and w.data["t_to_s"] < w.data["t_from_s"]:
        raise ConfigError(t.source, w.field("t_to_s"), f"must be >= t_from_s ({w.data['t_from_s']})")
    return params


def _check(t: Table) -> Check:
    name = t.string("name")
    metric = t.choice("metric", tuple(CHECK_METRICS))
    required, optional = CHECK_METRICS[metric]
    params: list[tuple[str, float | str]] = []
    for key in required + optional:
        if metric == "heading_reached" and key in ("value_deg", "tol_deg"):
            # the evaluation's unit is radians (hil/checks.py); the file's is degrees
            params.append((key.replace("_deg", "_rad"), t.angle(key, -360.0, 360.0, "deg")))
            continue
        if key not in t.data and key in optional:
            t.used.add(key)
            continue
        if key == "window":
            params.extend(_window(t))
            continue
        if key in _FREE_CHECK_KEYS:
            params.append((key, t.number(key, -1e9, 1e9, "")))
            continue
        if key in _STRING_CHECK_KEYS:
            if key == "mode":
                value: float | str = t.choice(key, tuple(m.name for m in DuvMode))
            else:
                value = t.string(key)
        elif key.endswith("_deg"):
            value = t.number(key, -360.0, 360.0, "deg")
        elif key.endswith("_rad"):
            value = t.number(key, -2 * math.pi, 2 * math.pi, "rad")
        elif key.endswith("_mps"):
            value = t.number(key, 0.0, MAX_SPEED_MPS, "m/s")
        elif key.endswith("_m"):
            value = t.number(key, 0.0, MAX_DEPTH_M, "m")
        else:  # times
            value = t.number(key, 0.0, 1e7, "s")
        params.append((key, value))
    t.done()
    if metric in BOUNDED_METRICS and not (t.has("min") or t.has("max")):
        raise ConfigError(t.source, t.field("max"), f"{metric} needs min and/or max")
    lo_hi = [
        (a, b)
        for a, b in (("min_m", "max_m"), ("t_from_s", "t_to_s"), ("min", "max"))
        if t.has(a) and t.has(b)
    ]
    for lo, hi in lo_hi:
        if t.data[hi] < t.data[lo]:
            raise ConfigError(t.source, t.field(hi), f"must be >= {lo} ({t.data[lo]})")
    return Check(name=name, metric=metric, params=tuple(sorted(params)))


def parse_checks(tables: Any, source: str) -> tuple[Check, ...]:
    """Validate raw ``[[check]]`` tables (a TOML array of tables) into checks, in file order.

    ConfigError naming ``source`` and the field (``check[2].tol_deg``; checks counted from 0) on the first
    problem: an unknown metric or key (with the nearest valid one), a value out of range, a repeated name.
    """
    if not isinstance(tables, list | tuple):
        raise ConfigError(source, "check", "must be an array of tables ([[check]])")
    checks = tuple(
        _check(Table(raw, source, f"check[{i}]", known=_CHECK_KNOWN_KEYS)) for i, raw in enumerate(tables)
    )
    names = [c.name for c in checks]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise ConfigError(source, f"check[{i}].name", f"must be unique ({n!r} repeats)")
    return checks


def mission_checks(mission: Mission) -> tuple[Check, ...]:
    """The checks of a mission's raw ``[[check]]`` tables (ConfigError naming the mission file)."""
    return parse_checks(mission.check_tables, mission.source)

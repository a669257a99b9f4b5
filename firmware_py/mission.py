"""Missions: TOML files with a validated schema, loaded into frozen dataclasses.

A mission is a list of legs (``[[leg]]`` with ``kind`` = ``"argo"``, ``"glide"`` or ``"surface"``),
``[limits]``, ``[controller]`` and ``[[check]]`` entries that the HIL harness evaluates after a run. Times
(``until_t_s``, check times) are seconds since the mission start, because the paper's scenario (Eq. 63) is
time-scheduled. Angles carry their unit in the key (``_deg`` or ``_rad``). Every problem raises
:class:`userinput.errors.ConfigError` naming the file, the field (``leg[2].pitch_down_deg``, legs and checks
counted from 0) and what is allowed; unknown keys are rejected. See docs/missions.md.

Values that are sent on a wire are bounded by that wire field (:mod:`firmware_py.wire_limits`, read from the
dialect and the DBC): the number of legs by the fields carrying the leg index (MISSION_CURRENT's uint16
seq and total, DUV_MODE_DETAIL.leg_index and the CAN FW_HEARTBEAT.LEG byte, the tightest: 255 legs), a glide
leg's ``yo_count`` by DUV_MODE_DETAIL.yo_count. A mission with 65,536 legs used to pass and then kill the
flight executable when MISSION_CURRENT's uint16 fields overflowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from firmware_py import wire_limits as wl
from protocol.enums import DuvMode
from userinput.errors import ConfigError
from userinput.toml_file import read_toml

MAX_DEPTH_M = 6000.0
MAX_SPEED_MPS = 1.5
#: The most legs a mission may have, and the wire field that sets it (every leg index, done included, fits).
MAX_LEGS, MAX_LEGS_FIELD = wl.max_legs()
#: The largest glide ``yo_count``: the vehicle's own bound, or the wire field's if that were tighter.
MAX_YO_COUNT = min(10000, wl.max_yo_count()[0])


@dataclass(frozen=True)
class HeadingProfile:
    """Heading setpoint of a leg: hold ``hold_rad``, or ramp from ``start_rad`` at ``ramp_rate_rad_s`` to it.

    ``waypoint_lat_deg``/``waypoint_lon_deg`` (when not NaN) steer towards a point instead.
    """

    hold_rad: float = 0.0
    ramp_rate_rad_s: float = 0.0  # 0: no ramp
    start_rad: float = 0.0
    waypoint_lat_deg: float = math.nan
    waypoint_lon_deg: float = math.nan

    def at(self, t_leg_s: float) -> tuple[float, float]:
        """(heading [rad], heading rate [rad/s]) ``t_leg_s`` seconds into the leg."""
        rate = self.ramp_rate_rad_s
        if rate == 0.0:
            return self.hold_rad, 0.0
        psi = self.start_rad + rate * t_leg_s
        if (rate > 0.0 and psi >= self.hold_rad) or (rate < 0.0 and psi <= self.hold_rad):
            return self.hold_rad, 0.0
        return psi, rate

    @property
    def has_waypoint(self) -> bool:
        """True when the leg steers to a waypoint."""
        return not math.isnan(self.waypoint_lat_deg)


@dataclass(frozen=True)
class ArgoLeg:
    """A vertical profile on the buoyancy engine: descend, park, ascend (or start with the ascent)."""

    target_depth_m: float
    park_depth_m: float
    park_time_s: float
    descent_speed_mps: float
    ascent_speed_mps: float
    start: str = "descent"  # or "ascent" (e.g. the paper's final Argo ascent after a glide)
    heading_deg: float = 0.0
    until_t_s: float = math.nan  # end the leg at this mission time (NaN: end when surfaced)
    end: str = "surface"  # or "depth": the leg ends at target_depth_m (after the park) without ascending
    kind: str = "argo"


@dataclass(frozen=True)
class GlideLeg:
    """A sawtooth glide between ``top_m`` and ``bottom_m`` (``yo_count`` down+up cycles, 0 = until time)."""

    pitch_down_deg: float
    pitch_up_deg: float
    heading: HeadingProfile
    top_m: float
    bottom_m: float
    yo_count: int
    speed_mps: float
    speed_up_mps: float
    start: str = "down"  # or "up"
    until_t_s: float = math.nan
    #: "through_water" (the heading is the hull's) or "over_ground" (crab into the current to fly it as a
    #: course); a waypoint leg always steers over ground.
    course: str = "through_water"
    #: A waypoint leg's policy when no glide makes progress: "continue", "hold" (station-keep into the
    #: current) or "surface" (abandon the mission, surface and wait for orders). firmware_py/navigation.py.
    on_unreachable: str = "continue"
    #: The glide the navigator may choose on a waypoint leg: pitch magnitudes from pitch_min_deg to the leg's
    #: pitches, speeds from speed_mps to max_speed_mps (NaN: the leg's own, no choice).
    pitch_min_deg: float = math.nan
    max_speed_mps: float = math.nan
    kind: str = "glide"


@dataclass(frozen=True)
class SurfaceLeg:
    """Stay at the surface (vertical, antenna up: GPS fix, ground link) for ``interval_s``."""

    interval_s: float
    until_t_s: float = math.nan
    kind: str = "surface"


Leg = ArgoLeg | GlideLeg | SurfaceLeg

LEG_KIND_CODE: dict[str, int] = {"argo": 0, "glide": 1, "surface": 2}


@dataclass(frozen=True)
class Limits:
    """Mission-wide limits (the failsafes enforce them)."""

    max_depth_m: float
    max_duration_s: float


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


@dataclass(frozen=True)
class Mission:
    """A validated mission."""

    name: str
    source: str
    legs: tuple[Leg, ...]
    limits: Limits
    controller: str
    checks: tuple[Check, ...]
    description: str = ""
    #: ``[arming] at_start``: "auto" (arm once the pre-arm checks pass), "operator" (wait for the arm
    #: command), or None when the file does not say (the caller's default: the lockstep harness and
    #: ``duv run`` auto, the flight executable operator; docs/firmware.md, "Arming").
    arm_at_start: str | None = None


# metric -> (required keys, optional keys); values are numbers except "text" and "mode"
CHECK_METRICS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "depth_at_time": (("t_s", "min_m", "max_m"), ()),
    "pitch_settled": (("t_from_s", "t_to_s", "value_deg", "tol_deg"), ()),
    "heading_reached": (("value_rad", "tol_rad"), ("t_from_s", "t_to_s")),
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
CONTROLLER_KINDS = ("backstepping", "mimo", "pid")
#: ``[arming] at_start`` values.
ARM_AT_START = ("auto", "operator")


class _Table:
    """A TOML table being validated: typed getters that raise ConfigError naming the field path."""

    def __init__(self, data: Any, source: str, path: str) -> None:
        if not isinstance(data, dict):
            raise ConfigError(source, path, "must be a table")
        self.data: dict[str, Any] = data
        self.source = source
        self.path = path
        self.used: set[str] = set()

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def number(self, key: str, lo: float, hi: float, unit: str, default: float | None = None) -> float:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ConfigError(
                    self.source, self.field(key), f"required: a number in [{lo:g}, {hi:g}] {unit}"
                )
            return default
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ConfigError(
                self.source, self.field(key), f"must be a number in [{lo:g}, {hi:g}] {unit} (got {v!r})"
            )
        if not lo <= v <= hi:
            raise ConfigError(self.source, self.field(key), f"must be in [{lo:g}, {hi:g}] {unit} (got {v!r})")
        return float(v)

    def integer(self, key: str, lo: int, hi: int, default: int | None = None) -> int:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ConfigError(self.source, self.field(key), f"required: an integer in [{lo}, {hi}]")
            return default
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ConfigError(self.source, self.field(key), f"must be an integer in [{lo}, {hi}] (got {v!r})")
        return v

    def choice(self, key: str, allowed: tuple[str, ...], default: str | None = None) -> str:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ConfigError(self.source, self.field(key), f"required: one of {', '.join(allowed)}")
            return default
        v = self.data[key]
        if v not in allowed:
            raise ConfigError(
                self.source, self.field(key), f"must be one of {', '.join(allowed)} (got {v!r})"
            )
        return str(v)

    def string(self, key: str, default: str | None = None) -> str:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ConfigError(self.source, self.field(key), "required: a string")
            return default
        v = self.data[key]
        if not isinstance(v, str):
            raise ConfigError(self.source, self.field(key), f"must be a string (got {v!r})")
        return v

    def sub(self, key: str) -> _Table | None:
        self.used.add(key)
        if key not in self.data:
            return None
        return _Table(self.data[key], self.source, self.field(key))

    def done(self) -> None:
        """Reject keys nobody asked for."""
        for key in self.data:
            if key not in self.used:
                allowed = ", ".join(sorted(self.used)) or "none"
                raise ConfigError(self.source, self.field(key), f"unknown key; allowed: {allowed}")


def _until(t: _Table) -> float:
    """Optional leg end by mission time (NaN when absent)."""
    return t.number("until_t_s", 0.0, 1e7, "s", default=math.nan)


def _argo_leg(t: _Table, limits: Limits) -> ArgoLeg:
    start = t.choice("start", ("descent", "ascent"), default="descent")
    need = start == "descent"
    target = t.number("target_depth_m", 0.0, limits.max_depth_m, "m", default=None if need else 0.0)
    park = t.number("park_depth_m", 0.0, limits.max_depth_m, "m", default=target)
    if need and park > target:
        raise ConfigError(t.source, t.field("park_depth_m"), f"must be <= target_depth_m ({target:g} m)")
    leg = ArgoLeg(
        target_depth_m=target,
        park_depth_m=park,
        park_time_s=t.number("park_time_s", 0.0, 1e7, "s", default=0.0),
        descent_speed_mps=t.number(
            "descent_speed_mps", 0.01, MAX_SPEED_MPS, "m/s", default=None if need else 0.1
        ),
        ascent_speed_mps=t.number("ascent_speed_mps", 0.01, MAX_SPEED_MPS, "m/s"),
        start=start,
        heading_deg=t.number("heading_deg", -360.0, 360.0, "deg", default=0.0),
        until_t_s=_until(t),
        end=t.choice("end", ("surface", "depth"), default="surface"),
    )
    if leg.end == "depth" and start != "descent":
        raise ConfigError(t.source, t.field("end"), '"depth" needs start = "descent" (a leg that goes down)')
    t.done()
    return leg


def _heading(t: _Table) -> HeadingProfile:
    options = [k for k in ("heading_deg", "heading", "waypoint") if t.has(k)]
    for k in ("heading_deg", "heading", "waypoint"):
        t.used.add(k)
    if len(options) != 1:
        raise ConfigError(
            t.source, t.field("heading_deg"), "give exactly one of heading_deg, heading, waypoint"
        )
    key = options[0]
    if key == "heading_deg":
        return HeadingProfile(hold_rad=math.radians(t.number("heading_deg", -360.0, 360.0, "deg")))
    sub = _Table(t.data[key], t.source, t.field(key))
    if key == "waypoint":
        prof = HeadingProfile(
            waypoint_lat_deg=sub.number("lat_deg", -90.0, 90.0, "deg"),
            waypoint_lon_deg=sub.number("lon_deg", -180.0, 180.0, "deg"),
        )
    else:
        prof = HeadingProfile(
            hold_rad=sub.number("hold_rad", -2 * math.pi, 2 * math.pi, "rad"),
            ramp_rate_rad_s=sub.number("ramp_rate_rad_s", -0.1, 0.1, "rad/s", default=0.0),
            start_rad=sub.number("start_rad", -2 * math.pi, 2 * math.pi, "rad", default=0.0),
        )
    sub.done()
    return prof


def _glide_leg(t: _Table, limits: Limits) -> GlideLeg:
    down = t.number("pitch_down_deg", -60.0, -10.0, "deg")
    up = t.number("pitch_up_deg", 10.0, 60.0, "deg")
    heading = _heading(t)
    top = t.number("top_m", 0.0, limits.max_depth_m, "m")
    bottom = t.number("bottom_m", 0.0, limits.max_depth_m, "m")
    if bottom <= top:
        raise ConfigError(t.source, t.field("bottom_m"), f"must be deeper than top_m ({top:g} m)")
    yo = t.integer("yo_count", 0, MAX_YO_COUNT, default=1)
    speed = t.number("speed_mps", 0.01, MAX_SPEED_MPS, "m/s")
    until = _until(t)
    if yo == 0 and math.isnan(until):
        raise ConfigError(t.source, t.field("yo_count"), "0 (unlimited) needs until_t_s")
    leg = GlideLeg(
        pitch_down_deg=down,
        pitch_up_deg=up,
        heading=heading,
        top_m=top,
        bottom_m=bottom,
        yo_count=yo,
        speed_mps=speed,
        speed_up_mps=t.number("speed_up_mps", 0.01, MAX_SPEED_MPS, "m/s", default=speed),
        start=t.choice("start", ("down", "up"), default="down"),
        until_t_s=until,
        **_navigation_keys(t, heading, min(-down, up), speed),
    )
    t.done()
    return leg


def _navigation_keys(t: _Table, heading: HeadingProfile, pitch_deg: float, speed: float) -> dict[str, Any]:
    """A glide leg's navigation keys: course, on_unreachable, pitch_min_deg, max_speed_mps."""
    course = t.choice("course", ("through_water", "over_ground"), default="through_water")
    wp = heading.has_waypoint
    if wp and t.has("course"):
        raise ConfigError(
            t.source, t.field("course"), "a waypoint leg always steers over ground: drop course"
        )
    for key in ("on_unreachable", "pitch_min_deg", "max_speed_mps"):
        if t.has(key) and not wp:
            raise ConfigError(t.source, t.field(key), "needs a waypoint (the goal progress is measured to)")
    policy = t.choice("on_unreachable", ("continue", "hold", "surface"), default="continue")
    pmin = t.number("pitch_min_deg", 10.0, pitch_deg, "deg", default=math.nan)
    vmax = t.number("max_speed_mps", speed, MAX_SPEED_MPS, "m/s", default=math.nan)
    return {"course": course, "on_unreachable": policy, "pitch_min_deg": pmin, "max_speed_mps": vmax}


def _surface_leg(t: _Table) -> SurfaceLeg:
    leg = SurfaceLeg(interval_s=t.number("interval_s", 0.0, 1e7, "s"), until_t_s=_until(t))
    t.done()
    return leg


def _window(t: _Table) -> list[tuple[str, float | str]]:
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


def _check(t: _Table) -> Check:
    name = t.string("name")
    metric = t.choice("metric", tuple(CHECK_METRICS))
    required, optional = CHECK_METRICS[metric]
    params: list[tuple[str, float | str]] = []
    for key in required + optional:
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


def parse_mission(data: dict[str, Any], source: str) -> Mission:
    """Validate a parsed TOML document into a :class:`Mission` (ConfigError on any problem)."""
    root = _Table(data, source, "")
    name = root.string("name")
    description = root.string("description", default="")
    lim = root.sub("limits")
    if lim is None:
        raise ConfigError(source, "limits", "required: a table with max_depth_m, max_duration_s")
    limits = Limits(
        max_depth_m=lim.number("max_depth_m", 1.0, MAX_DEPTH_M, "m"),
        max_duration_s=lim.number("max_duration_s", 1.0, 1e7, "s"),
    )
    lim.done()
    ctl = root.sub("controller")
    controller = "backstepping"
    if ctl is not None:
        controller = ctl.choice("kind", CONTROLLER_KINDS)
        ctl.done()
    arming = root.sub("arming")
    arm_at_start: str | None = None
    if arming is not None:
        arm_at_start = arming.choice("at_start", ARM_AT_START)
        arming.done()
    # The plant and ocean the harness simulates this mission against (sim/variation.py validates them):
    # the flight software neither reads nor needs them, exactly as a real vehicle cannot know its sea.
    root.used.update(("plant", "ocean"))
    root.used.add("leg")
    raw_legs = data.get("leg")
    if not isinstance(raw_legs, list) or not raw_legs:
        raise ConfigError(source, "leg", "required: at least one [[leg]] with kind = argo | glide | surface")
    if len(raw_legs) > MAX_LEGS:
        raise ConfigError(
            source,
            "leg",
            f"at most {MAX_LEGS} legs (the leg index is sent in {wl.describe(MAX_LEGS_FIELD)}, "
            f"[0, {MAX_LEGS}]; got {len(raw_legs)})",
        )
    legs: list[Leg] = []
    last_until = 0.0
    for i, raw in enumerate(raw_legs):
        t = _Table(raw, source, f"leg[{i}]")
        kind = t.choice("kind", tuple(LEG_KIND_CODE))
        leg: Leg
        if kind == "argo":
            leg = _argo_leg(t, limits)
        elif kind == "glide":
            leg = _glide_leg(t, limits)
        else:
            leg = _surface_leg(t)
        if not math.isnan(leg.until_t_s):
            if leg.until_t_s <= last_until:
                raise ConfigError(
                    source, f"leg[{i}].until_t_s", f"must be later than the previous leg's ({last_until:g} s)"
                )
            if leg.until_t_s > limits.max_duration_s:
                raise ConfigError(
                    source,
                    f"leg[{i}].until_t_s",
                    f"must be <= limits.max_duration_s ({limits.max_duration_s:g} s)",
                )
            last_until = leg.until_t_s
        legs.append(leg)
    root.used.add("check")
    raw_checks = data.get("check", [])
    if not isinstance(raw_checks, list):
        raise ConfigError(source, "check", "must be an array of tables ([[check]])")
    checks = tuple(_check(_Table(raw, source, f"check[{i}]")) for i, raw in enumerate(raw_checks))
    names = [c.name for c in checks]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise ConfigError(source, f"check[{i}].name", f"must be unique ({n!r} repeats)")
    root.done()
    return Mission(
        name=name,
        source=source,
        legs=tuple(legs),
        limits=limits,
        controller=controller,
        checks=checks,
        description=description,
        arm_at_start=arm_at_start,
    )


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file."""
    return parse_mission(read_toml(path), str(path))

"""Missions: TOML files with a validated schema, loaded into frozen dataclasses.

A mission is a list of legs (``[[leg]]`` with ``kind`` = ``"argo"``, ``"glide"`` or ``"surface"``),
``[limits]``, ``[controller]`` and ``[[check]]`` entries that the HIL harness evaluates after a run (kept
raw here: their vocabulary is the harness's, hil/check_spec.py validates them). Times
(``until_t_s``, check times) are seconds since the mission start, because the paper's scenario (Eq. 63) is
time-scheduled. Every angle in a file is in degrees (``_deg`` keys; the radians of the dataclasses are
converted at the parse); the old ``_rad`` keys are still read for one release with a one-line deprecation
warning on stderr (:data:`DEPRECATED_RAD_KEYS`). Every problem raises :class:`userinput.errors.ConfigError`
naming the file, the field (``leg[2].pitch_down_deg``, legs and checks counted from 0) and what is allowed;
unknown keys are rejected, named with the nearest valid one ("did you mean 'pitch_down_deg'?"), also when
the misspelling hides a required key. :func:`fit_problems` estimates whether a mission fits its own
``max_duration_s`` (``duv mission check``). See docs/missions.md.

Values that are sent on a wire are bounded by that wire field (:mod:`firmware_py.wire_limits`, read from the
dialect and the DBC): the number of legs by the fields carrying the leg index (MISSION_CURRENT's uint16
seq and total, DUV_MODE_DETAIL.leg_index and the CAN FW_HEARTBEAT.LEG byte, the tightest: 255 legs), a glide
leg's ``yo_count`` by DUV_MODE_DETAIL.yo_count. A mission with 65,536 legs used to pass and then kill the
flight executable when MISSION_CURRENT's uint16 fields overflowed.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from firmware_py import wire_limits as wl
from userinput.errors import ConfigError
from userinput.keys import nearest, unknown_key
from userinput.toml_file import read_toml

MAX_DEPTH_M = 6000.0
MAX_SPEED_MPS = 1.5
#: The most legs a mission may have, and the wire field that sets it (every leg index, done included, fits).
MAX_LEGS, MAX_LEGS_FIELD = wl.max_legs()
#: The largest glide ``yo_count``: the vehicle's own bound, or the wire field's if that were tighter.
MAX_YO_COUNT = min(10000, wl.max_yo_count()[0])
#: The fastest heading ramp [deg/s] (the 0.1 rad/s the radian key allowed).
MAX_RAMP_DEG_S = math.degrees(0.1)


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
    #: current) or "surface" (abandon the mission, surface and wait for orders).
    # firmware_py/core/navigation.py.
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
    #: What the vehicle does when its estimated position leaves the geofence (MAVLink FENCE items):
    #: "surface" (the operator's ascent: the mission ends in SURFACE, waiting for orders) or "report" (an
    #: event and SYS_STATUS's GEOFENCE health bit only). Item 0's ``x`` carries it (0 surface, 1 report).
    fence_action: str = "surface"

    @property
    def fence_action_code(self) -> int:
        """0 surface, 1 report (item 0's ``x``)."""
        return 1 if self.fence_action == "report" else 0


@dataclass(frozen=True)
class Mission:
    """A validated mission."""

    name: str
    source: str
    legs: tuple[Leg, ...]
    limits: Limits
    controller: str
    #: The raw ``[[check]]`` tables, as the file has them: the harness's, not the vehicle's (hil/check_spec.py
    #: parses and validates them, naming ``source``); the flight software never reads them.
    check_tables: tuple[Any, ...]
    description: str = ""
    #: ``[arming] at_start``: "auto" (arm once the pre-arm checks pass), "operator" (wait for the arm
    #: command), or None when the file does not say (the caller's default: the lockstep harness and
    #: ``duv run`` auto, the flight executable operator; docs/firmware.md, "Arming").
    arm_at_start: str | None = None


CONTROLLER_KINDS = ("backstepping", "mimo", "pid")
#: ``[arming] at_start`` values.
ARM_AT_START = ("auto", "operator")


class _Table:
    """A TOML table being validated: typed getters that raise ConfigError naming the field path."""

    def __init__(self, data: Any, source: str, path: str, known: frozenset[str] | None = None) -> None:
        if not isinstance(data, dict):
            raise ConfigError(source, path, "must be a table")
        self.data: dict[str, Any] = data
        self.source = source
        self.path = path
        self.used: set[str] = set()
        #: Keys never taken for a misspelling (:data:`KNOWN_KEYS`; hil/check_spec.py adds the checks').
        self.known: frozenset[str] = _KNOWN_KEYS if known is None else known

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def missing(self, key: str, allowed: str) -> ConfigError:
        """The error for a required ``key`` that is absent: a misspelling of it named first, if any."""
        strays = [k for k in self.data if k not in self.used and k != key and k not in self.known]
        for k in strays:
            if nearest(k, (key,)) is not None:
                return ConfigError(self.source, self.field(k), f"unknown key; did you mean '{key}'?")
        return ConfigError(self.source, self.field(key), allowed)

    def number(self, key: str, lo: float, hi: float, unit: str, default: float | None = None) -> float:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise self.missing(key, f"required: a number in [{lo:g}, {hi:g}] {unit}")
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
                raise self.missing(key, f"required: an integer in [{lo}, {hi}]")
            return default
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ConfigError(self.source, self.field(key), f"must be an integer in [{lo}, {hi}] (got {v!r})")
        return v

    def choice(self, key: str, allowed: tuple[str, ...], default: str | None = None) -> str:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise self.missing(key, f"required: one of {', '.join(allowed)}")
            return default
        v = self.data[key]
        if v not in allowed:
            hint = nearest(v, allowed) if isinstance(v, str) else None
            said = f"did you mean '{hint}'? " if hint is not None else ""
            raise ConfigError(
                self.source, self.field(key), f"{said}must be one of {', '.join(allowed)} (got {v!r})"
            )
        return str(v)

    def string(self, key: str, default: str | None = None) -> str:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise self.missing(key, "required: a string")
            return default
        v = self.data[key]
        if not isinstance(v, str):
            raise ConfigError(self.source, self.field(key), f"must be a string (got {v!r})")
        return v

    def sub(self, key: str) -> _Table | None:
        self.used.add(key)
        if key not in self.data:
            return None
        return _Table(self.data[key], self.source, self.field(key), self.known)

    def angle(self, key: str, lo: float, hi: float, unit: str, default: float | None = None) -> float:
        """A ``*_deg`` key (``unit`` "deg" or "deg/s") returned in radians; the old ``*_rad`` key still read.

        The deprecated key is converted and named on stderr with the line to write instead (one release).
        """
        old = DEPRECATED_RAD_KEYS[key]
        self.used.add(old)
        if old in self.data:
            if key in self.data:
                raise ConfigError(self.source, self.field(old), f"give {key} only (the degrees), not both")
            v = self.data[old]
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                deg = math.degrees(v)
                _deprecated(self.source, self.field(old), f"{key} = {deg:.10g}")
                if not lo <= deg <= hi:
                    raise ConfigError(
                        self.source,
                        self.field(old),
                        f"must be in [{lo:g}, {hi:g}] {unit} as {key} (got {v!r} = {deg:.6g} {unit})",
                    )
                return float(v)  # the radians as written: no round trip through degrees
        return math.radians(self.number(key, lo, hi, unit, default=default))

    def done(self) -> None:
        """Reject keys nobody asked for, naming the nearest valid one."""
        valid = sorted(k for k in self.used if k not in _OLD_KEYS)
        for key in self.data:
            if key not in self.used:
                raise unknown_key(self.source, self.field(key), key, valid)


#: ``*_deg`` key -> the ``*_rad`` key it replaces; the old one is read for one release (docs/missions.md).
DEPRECATED_RAD_KEYS: dict[str, str] = {
    "hold_deg": "hold_rad",
    "start_deg": "start_rad",
    "ramp_rate_deg_s": "ramp_rate_rad_s",
    "value_deg": "value_rad",
    "tol_deg": "tol_rad",
}
_OLD_KEYS = frozenset(DEPRECATED_RAD_KEYS.values())
#: Every key some mission table reads: a key in here is never taken for a misspelling of a missing one.
_KNOWN_KEYS = frozenset(
    (
        *("name", "description", "limits", "controller", "arming", "plant", "ocean", "leg", "check"),
        *("max_depth_m", "max_duration_s", "at_start", "kind", "start", "until_t_s", "end"),
        *("target_depth_m", "park_depth_m", "park_time_s", "descent_speed_mps", "ascent_speed_mps"),
        *("heading_deg", "heading", "waypoint", "lat_deg", "lon_deg", "top_m", "bottom_m", "yo_count"),
        *("pitch_down_deg", "pitch_up_deg", "speed_mps", "speed_up_mps", "course", "on_unreachable"),
        *("pitch_min_deg", "max_speed_mps", "interval_s", *DEPRECATED_RAD_KEYS, *_OLD_KEYS),
    )
)
#: The mission tables' known keys and their validating reader, public for hil/check_spec.py: the harness's
#: ``[[check]]`` tables are read by the same rules (and messages) as a leg.
KNOWN_KEYS = _KNOWN_KEYS
Table = _Table


def _deprecated(source: str, field: str, instead: str) -> None:
    """One line on stderr: the old key still works this release, and what to write instead."""
    print(
        f"{source}: field '{field}': deprecated (radians); write {instead} (degrees): "
        "the _rad keys are removed in the next release",
        file=sys.stderr,
    )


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
    if not options:
        raise t.missing("heading_deg", "give exactly one of heading_deg, heading, waypoint")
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
        # degrees in the file, radians in the profile (what the sequencer steers)
        prof = HeadingProfile(
            hold_rad=sub.angle("hold_deg", -360.0, 360.0, "deg"),
            ramp_rate_rad_s=sub.angle(
                "ramp_rate_deg_s", -MAX_RAMP_DEG_S, MAX_RAMP_DEG_S, "deg/s", default=0.0
            ),
            start_rad=sub.angle("start_deg", -360.0, 360.0, "deg", default=0.0),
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


def parse_mission(data: dict[str, Any], source: str) -> Mission:
    """Validate a parsed TOML document into a :class:`Mission` (ConfigError on any problem)."""
    root = _Table(data, source, "")
    name = root.string("name")
    description = root.string("description", default="")
    lim = root.sub("limits")
    if lim is None:
        raise root.missing("limits", "required: a table with max_depth_m, max_duration_s")
    limits = Limits(
        max_depth_m=lim.number("max_depth_m", 1.0, MAX_DEPTH_M, "m"),
        max_duration_s=lim.number("max_duration_s", 1.0, 1e7, "s"),
        fence_action=lim.choice("fence_action", _FENCE_ACTIONS, default="surface"),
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
        allowed = "required: at least one [[leg]] with kind = argo | glide | surface"
        raise root.missing("leg", allowed) if raw_legs is None else ConfigError(source, "leg", allowed)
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
    # kept raw: the harness validates and evaluates them (hil/check_spec.py), the vehicle never reads them
    root.done()
    return Mission(
        name=name,
        source=source,
        legs=tuple(legs),
        limits=limits,
        controller=controller,
        check_tables=tuple(raw_checks),
        description=description,
        arm_at_start=arm_at_start,
    )


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file."""
    return parse_mission(read_toml(path), str(path))


# ---------------------------------------------------------------------- mission items (the MAVLink protocol)
#: MAVLink mission item commands (protocol/mavlink/duv.xml, the user range) and the standard NAV_WAYPOINT.
CMD_MISSION_LIMITS = 31100
CMD_ARGO_PROFILE = 31101
CMD_GLIDE_LEG = 31102
CMD_SURFACE_INTERVAL = 31103
CMD_LEG_OPTIONS = 31104
CMD_HEADING = 31105
CMD_NAV_WAYPOINT = 16
#: Item frames: MAV_FRAME_MISSION for the DUV items, MAV_FRAME_GLOBAL for a waypoint (lat/lon, z unused).
FRAME_MISSION = 2
FRAME_GLOBAL = 0
FRAME_GLOBAL_INT = 5
#: The most items a mission may have: the header and, per leg, the leg, its options, heading and waypoint.
MAX_ITEMS = 1 + 4 * MAX_LEGS
_ON_UNREACHABLE = ("continue", "hold", "surface")
_ARM_CODES = (None, "auto", "operator")
_FENCE_ACTIONS = ("surface", "report")  # firmware_py.core.failsafes.FENCE_ACTIONS, item 0's x


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item as MISSION_ITEM_INT carries it: x/y are lat/lon in 1e-7 deg for a waypoint,
    else the integer param5/param6; NaN in a float param means "absent" (the leg's default)."""

    command: int
    frame: int
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0


def mission_to_dict(m: Mission) -> dict[str, Any]:
    """The TOML document of ``m`` (what :func:`parse_mission` reads back to an equal mission)."""
    doc: dict[str, Any] = {"name": m.name}
    if m.description:
        doc["description"] = m.description
    doc["limits"] = {"max_depth_m": m.limits.max_depth_m, "max_duration_s": m.limits.max_duration_s}
    if m.limits.fence_action != "surface":
        doc["limits"]["fence_action"] = m.limits.fence_action
    doc["controller"] = {"kind": m.controller}
    if m.arm_at_start is not None:
        doc["arming"] = {"at_start": m.arm_at_start}
    legs: list[dict[str, Any]] = []
    for leg in m.legs:
        d: dict[str, Any] = {"kind": leg.kind}
        if isinstance(leg, ArgoLeg):
            d.update(
                start=leg.start,
                target_depth_m=leg.target_depth_m,
                park_depth_m=leg.park_depth_m,
                park_time_s=leg.park_time_s,
                descent_speed_mps=leg.descent_speed_mps,
                ascent_speed_mps=leg.ascent_speed_mps,
                heading_deg=leg.heading_deg,
                end=leg.end,
            )
        elif isinstance(leg, GlideLeg):
            h = leg.heading
            d.update(
                pitch_down_deg=leg.pitch_down_deg,
                pitch_up_deg=leg.pitch_up_deg,
                top_m=leg.top_m,
                bottom_m=leg.bottom_m,
                yo_count=leg.yo_count,
                speed_mps=leg.speed_mps,
                speed_up_mps=leg.speed_up_mps,
                start=leg.start,
            )
            if h.has_waypoint:
                d["waypoint"] = {"lat_deg": h.waypoint_lat_deg, "lon_deg": h.waypoint_lon_deg}
                d["on_unreachable"] = leg.on_unreachable
                if not math.isnan(leg.pitch_min_deg):
                    d["pitch_min_deg"] = leg.pitch_min_deg
                if not math.isnan(leg.max_speed_mps):
                    d["max_speed_mps"] = leg.max_speed_mps
            else:
                if h.ramp_rate_rad_s == 0.0 and h.start_rad == 0.0:
                    d["heading_deg"] = math.degrees(h.hold_rad)
                else:
                    d["heading"] = {
                        "hold_deg": math.degrees(h.hold_rad),
                        "ramp_rate_deg_s": math.degrees(h.ramp_rate_rad_s),
                        "start_deg": math.degrees(h.start_rad),
                    }
                d["course"] = leg.course
        else:
            d["interval_s"] = leg.interval_s
        if not math.isnan(leg.until_t_s):
            d["until_t_s"] = leg.until_t_s
        legs.append(d)
    doc["leg"] = legs
    return doc


def mission_to_items(m: Mission) -> tuple[MissionItem, ...]:
    """The mission as MAVLink items: item 0 the limits, then each leg's item and its modifier items.

    Harness ``[[check]]`` entries, the name and the description are not flight data and have no item.
    """
    out: list[MissionItem] = [
        MissionItem(
            CMD_MISSION_LIMITS,
            FRAME_MISSION,
            m.limits.max_depth_m,
            m.limits.max_duration_s,
            float(CONTROLLER_KINDS.index(m.controller)),
            float(_ARM_CODES.index(m.arm_at_start)),
            m.limits.fence_action_code,
        )
    ]
    for leg in m.legs:
        nan = math.nan
        if isinstance(leg, ArgoLeg):
            flags = (1 if leg.start == "ascent" else 0) | (2 if leg.end == "depth" else 0)
            out.append(
                MissionItem(
                    CMD_ARGO_PROFILE,
                    FRAME_MISSION,
                    leg.target_depth_m,
                    leg.park_depth_m,
                    leg.park_time_s,
                    leg.descent_speed_mps,
                    flags,
                    0,
                    leg.ascent_speed_mps,
                )
            )
            if not math.isnan(leg.until_t_s):
                out.append(MissionItem(CMD_LEG_OPTIONS, FRAME_MISSION, leg.until_t_s, nan, nan, nan))
            if leg.heading_deg != 0.0:
                out.append(MissionItem(CMD_HEADING, FRAME_MISSION, leg.heading_deg, 0.0, 0.0, 0.0))
        elif isinstance(leg, GlideLeg):
            h = leg.heading
            flags = (
                (1 if leg.start == "up" else 0)
                | (2 if leg.course == "over_ground" else 0)
                | (_ON_UNREACHABLE.index(leg.on_unreachable) << 2)
            )
            out.append(
                MissionItem(
                    CMD_GLIDE_LEG,
                    FRAME_MISSION,
                    leg.top_m,
                    leg.bottom_m,
                    leg.pitch_down_deg,
                    leg.pitch_up_deg,
                    leg.yo_count,
                    flags,
                    leg.speed_mps,
                )
            )
            opts = (
                leg.until_t_s,
                nan if leg.speed_up_mps == leg.speed_mps else leg.speed_up_mps,
                leg.pitch_min_deg,
                leg.max_speed_mps,
            )
            if not all(math.isnan(v) for v in opts):
                out.append(MissionItem(CMD_LEG_OPTIONS, FRAME_MISSION, *opts))
            if h.has_waypoint:
                out.append(
                    MissionItem(
                        CMD_NAV_WAYPOINT,
                        FRAME_GLOBAL,
                        0.0,
                        0.0,
                        0.0,
                        nan,
                        round(h.waypoint_lat_deg * 1e7),
                        round(h.waypoint_lon_deg * 1e7),
                        0.0,
                    )
                )
            else:
                out.append(
                    MissionItem(
                        CMD_HEADING,
                        FRAME_MISSION,
                        math.degrees(h.hold_rad),
                        math.degrees(h.ramp_rate_rad_s),
                        math.degrees(h.start_rad),
                        0.0,
                    )
                )
        else:
            out.append(MissionItem(CMD_SURFACE_INTERVAL, FRAME_MISSION, leg.interval_s))
            if not math.isnan(leg.until_t_s):
                out.append(MissionItem(CMD_LEG_OPTIONS, FRAME_MISSION, leg.until_t_s, nan, nan, nan))
    return tuple(out)


def leg_item_seqs(items: tuple[MissionItem, ...] | list[MissionItem]) -> tuple[int, ...]:
    """The item seq of each leg's leg item (MISSION_CURRENT.seq and MISSION_ITEM_REACHED name these)."""
    return tuple(i for i, it in enumerate(items) if it.command in _LEG_COMMANDS)


_LEG_COMMANDS = (CMD_ARGO_PROFILE, CMD_GLIDE_LEG, CMD_SURFACE_INTERVAL)


def _code(source: str, field: str, v: float, allowed: tuple[Any, ...]) -> Any:
    if not (0 <= v < len(allowed) and v == math.floor(v)):  # range first: floor(inf) raises, NaN fails it
        raise ConfigError(source, field, f"must be an integer in [0, {len(allowed) - 1}] (got {v!r})")
    return allowed[int(v)]


def items_to_dict(
    items: tuple[MissionItem, ...] | list[MissionItem], source: str, name: str
) -> dict[str, Any]:
    """The TOML document the items say (for :func:`parse_mission`, the one validator of every mission).

    ConfigError naming the item (``item[3].command``) when the items do not form a mission at all: an
    unknown command, a modifier without a leg before it, a missing header.
    """
    if not items:
        raise ConfigError(source, "item", "no items: item 0 must be MAV_CMD_DUV_MISSION_LIMITS")
    if len(items) > MAX_ITEMS:
        raise ConfigError(source, "item", f"at most {MAX_ITEMS} items (got {len(items)})")
    head = items[0]
    if head.command != CMD_MISSION_LIMITS:
        raise ConfigError(
            source, "item[0].command", f"must be MAV_CMD_DUV_MISSION_LIMITS ({CMD_MISSION_LIMITS})"
        )
    doc: dict[str, Any] = {
        "name": name,
        "limits": {"max_depth_m": head.param1, "max_duration_s": head.param2},
        "controller": {"kind": _code(source, "item[0].param3", head.param3, CONTROLLER_KINDS)},
    }
    if head.x:
        if not 0 <= head.x < len(_FENCE_ACTIONS):
            raise ConfigError(
                source, "item[0].x", f"fence action must be 0 (surface) or 1 (report) (got {head.x})"
            )
        doc["limits"]["fence_action"] = _FENCE_ACTIONS[head.x]
    arm = _code(source, "item[0].param4", head.param4, _ARM_CODES)
    if arm is not None:
        doc["arming"] = {"at_start": arm}
    legs: list[dict[str, Any]] = []
    kinds: list[str] = []
    for i in range(1, len(items)):
        it = items[i]
        f = f"item[{i}]"
        c = it.command
        if c == CMD_ARGO_PROFILE:
            flags = it.x
            if not 0 <= flags <= 3:
                raise ConfigError(source, f + ".x", f"flags must be in [0, 3] (got {flags})")
            d: dict[str, Any] = {"kind": "argo", "start": "ascent" if flags & 1 else "descent"}
            for key, v in (
                ("target_depth_m", it.param1),
                ("park_depth_m", it.param2),
                ("park_time_s", it.param3),
                ("descent_speed_mps", it.param4),
                ("ascent_speed_mps", it.z),
            ):
                if v == v:
                    d[key] = v
            d["end"] = "depth" if flags & 2 else "surface"
            legs.append(d)
            kinds.append("argo")
        elif c == CMD_GLIDE_LEG:
            flags = it.y
            if not 0 <= flags <= 11 or (flags >> 2) > 2:
                raise ConfigError(source, f + ".y", f"flags: bits 0-1 and on_unreachable 0-2 (got {flags})")
            d = {
                "kind": "glide",
                "top_m": it.param1,
                "bottom_m": it.param2,
                "pitch_down_deg": it.param3,
                "pitch_up_deg": it.param4,
                "yo_count": it.x,
                "speed_mps": it.z,
                "start": "up" if flags & 1 else "down",
            }
            if flags & 2:
                d["course"] = "over_ground"
            if flags >> 2:
                d["on_unreachable"] = _ON_UNREACHABLE[flags >> 2]
            legs.append(d)
            kinds.append("glide")
        elif c == CMD_SURFACE_INTERVAL:
            legs.append({"kind": "surface", "interval_s": it.param1})
            kinds.append("surface")
        elif c in (CMD_LEG_OPTIONS, CMD_HEADING, CMD_NAV_WAYPOINT):
            if not legs:
                raise ConfigError(source, f + ".command", "a leg option needs a leg item before it")
            d = legs[-1]
            if c == CMD_LEG_OPTIONS:
                for key, v in (
                    ("until_t_s", it.param1),
                    ("speed_up_mps", it.param2),
                    ("pitch_min_deg", it.param3),
                    ("max_speed_mps", it.param4),
                ):
                    if v == v:
                        d[key] = v
            elif c == CMD_HEADING:
                if kinds[-1] == "argo" or (it.param2 == 0.0 and it.param3 == 0.0):
                    d["heading_deg"] = it.param1
                else:
                    d["heading"] = {
                        "hold_deg": it.param1,
                        "ramp_rate_deg_s": it.param2,
                        "start_deg": it.param3,
                    }
            else:
                if it.frame not in (FRAME_GLOBAL, FRAME_GLOBAL_INT, 3, 6):  # GLOBAL(_INT), ..._RELATIVE_ALT
                    raise ConfigError(
                        source, f + ".frame", f"a waypoint needs a global frame (got {it.frame})"
                    )
                d["waypoint"] = {"lat_deg": it.x / 1e7, "lon_deg": it.y / 1e7}
                d.pop("course", None)
        else:
            raise ConfigError(
                source,
                f + ".command",
                f"unknown mission command {c} "
                f"(DUV items {CMD_MISSION_LIMITS}-{CMD_HEADING}, NAV_WAYPOINT 16)",
            )
    doc["leg"] = legs
    return doc


def mission_from_items(
    items: tuple[MissionItem, ...] | list[MissionItem], source: str, name: str = "uploaded"
) -> Mission:
    """Build and validate a mission from MAVLink items: :func:`items_to_dict` then :func:`parse_mission`,
    the same rules as ``duv mission check`` (ConfigError naming the field, e.g. ``leg[1].bottom_m``)."""
    return parse_mission(items_to_dict(items, source, name), source)


def tidy_float32(v: float) -> float:
    """A float32 value back to the decimal it most likely was (0.15, not 0.15000000596): float32 holds about
    7 significant digits, so the 7-digit decimal is what the sender meant; NaN and inf stay."""
    if not math.isfinite(v):
        return v
    return float(f"{v:.7g}")


def tidy_items(items: tuple[MissionItem, ...] | list[MissionItem]) -> tuple[MissionItem, ...]:
    """The items as they read after a trip through MAVLink's float32 params (:func:`tidy_float32`)."""
    t = tidy_float32
    return tuple(
        MissionItem(
            it.command, it.frame, t(it.param1), t(it.param2), t(it.param3), t(it.param4), it.x, it.y, t(it.z)
        )
        for it in items
    )


def mission_id_of(items: tuple[MissionItem, ...] | list[MissionItem]) -> int:
    """The opaque mission id (non-zero): a CRC-32 of the items as the wire carries them (float32, tidied),
    so the same plan keeps the same id on the vehicle and after a download."""
    import struct
    import zlib

    crc = 0
    for it in tidy_items(items):
        crc = zlib.crc32(
            struct.pack(
                "<HBffffiif",
                it.command,
                it.frame,
                it.param1,
                it.param2,
                it.param3,
                it.param4,
                it.x,
                it.y,
                it.z,
            ),
            crc,
        )
    return crc or 1


# ---- does the mission fit its own limits? (duv mission check, and uploads: the same rule) ----

#: The drag coefficient K_D0 [kg/m] and pump rate [kg/s] of the fit estimate: the defaults of EST_KD0 and
#: ACT_MB_RATE, the glide polar the navigator plans with (firmware_py/core/navigation.py).
FIT_K_D0 = 18.6
FIT_PUMP_KGPS = 1.5e-3
#: A waypoint within this distance [m] counts as reached (the navigator's arrival radius).
FIT_ARRIVAL_M = 50.0
_FIT_EARTH_RADIUS_M = 6371000.0


def glide_horizontal_speed(leg: GlideLeg) -> float:
    """The fastest mean horizontal speed through the water [m/s] the leg's glides can fly in its band.

    The navigator's polar (``mean_horizontal_speed``: the steady ``u cos theta`` derated by the ballast
    swaps at the inflections, each speed capped by the 1 kg of ballast it may use) over a 7 x 6 grid of the
    glides the leg allows: pitch magnitudes from ``pitch_min_deg`` to the leg's pitch, speeds from
    ``speed_mps`` to ``max_speed_mps``. current_crossing's waypoint leg (90 m band): 0.205 m/s (measured in
    flight: 0.18-0.195).
    """
    from firmware_py.core.navigation import NAV_MB_MAX_KG, glide_speed_max, mean_horizontal_speed

    pitch_hi = min(-leg.pitch_down_deg, leg.pitch_up_deg)
    pitch_lo = pitch_hi if math.isnan(leg.pitch_min_deg) else leg.pitch_min_deg
    v_lo = leg.speed_mps
    v_hi = v_lo if math.isnan(leg.max_speed_mps) else leg.max_speed_mps
    band = leg.bottom_m - leg.top_m
    best = 0.0
    for i in range(7):
        th = math.radians(pitch_lo + (pitch_hi - pitch_lo) * i / 6.0)
        cap = glide_speed_max(th, FIT_K_D0, NAV_MB_MAX_KG)
        for j in range(6):
            u = min(v_lo + (v_hi - v_lo) * j / 5.0, cap)
            best = max(best, mean_horizontal_speed(th, u, band, FIT_K_D0, FIT_PUMP_KGPS))
    return best


def _argo_time(leg: ArgoLeg, depth_m: float) -> tuple[float, float, str]:
    """(seconds at least, depth after [m], how) of an Argo leg started at ``depth_m``."""
    if leg.start == "ascent":
        return depth_m / leg.ascent_speed_mps, 0.0, f"ascent {depth_m:.0f} m at {leg.ascent_speed_mps:g} m/s"
    down = max(0.0, leg.target_depth_m - depth_m) / leg.descent_speed_mps
    how = f"descent to {leg.target_depth_m:g} m at {leg.descent_speed_mps:g} m/s ({down:.0f} s)"
    t = down + leg.park_time_s
    if leg.park_time_s > 0.0:
        how += f", park {leg.park_time_s:g} s"
    if leg.end == "depth":
        return t, leg.target_depth_m, how
    up = leg.target_depth_m / leg.ascent_speed_mps
    return t + up, 0.0, how + f", ascent at {leg.ascent_speed_mps:g} m/s ({up:.0f} s)"


def _glide_time(leg: GlideLeg, depth_m: float) -> tuple[float, float, str]:
    """(seconds at least, depth after [m], how) of a glide leg's ``yo_count`` yos (inf when 0: by time)."""
    if leg.yo_count == 0:
        return math.inf, leg.top_m, "yos until until_t_s"
    w_down = leg.speed_mps * math.sin(math.radians(-leg.pitch_down_deg))
    w_up = leg.speed_up_mps * math.sin(math.radians(leg.pitch_up_deg))
    band = leg.bottom_m - leg.top_m
    yo = band / w_down + band / w_up
    # the first half-yo starts from where the vehicle is, not from the band's edge
    first = max(0.0, leg.bottom_m - depth_m) / w_down if leg.start == "down" else depth_m / w_up
    t = first + (leg.yo_count - 1) * yo + (band / w_up if leg.start == "down" else band / w_down)
    how = f"{leg.yo_count} yo {leg.top_m:g}-{leg.bottom_m:g} m at {w_down:.3g}/{w_up:.3g} m/s vertical"
    return t, leg.top_m if leg.start == "down" else leg.bottom_m, how


def fit_problems(mission: Mission, start_lat_deg: float, start_lon_deg: float) -> list[tuple[str, str]]:
    """What in ``mission`` cannot fit its ``max_duration_s``: (field, problem) pairs ([] when it fits).

    A lower bound on the time, leg by leg (docs/missions.md, "Does it fit?"): vertical travel at the leg's own
    speeds (Argo: the descent, park and ascent; glide: ``yo_count`` yos at ``speed * sin(pitch)``; surface:
    ``interval_s``), no time for the transitions, a leg with ``until_t_s`` ending then at the latest; a
    waypoint leg needs its distance (less the 50 m arrival radius) from the previous waypoint or
    ``start_lat_deg``/``start_lon_deg`` (NaN: not known, the first waypoint's distance is not counted) at
    :func:`glide_horizontal_speed`, current ignored; a waypoint leg moves the vehicle along the straight line
    as far as its time takes it. A problem is a leg that ends past ``max_duration_s``, or a waypoint not
    reached by then.
    """
    limit = mission.limits.max_duration_s
    out: list[tuple[str, str]] = []
    t = 0.0
    depth = 0.0
    lat, lon = start_lat_deg, start_lon_deg
    for i, leg in enumerate(mission.legs):
        until = leg.until_t_s
        if isinstance(leg, ArgoLeg):
            need, after, how = _argo_time(leg, depth)
        elif isinstance(leg, GlideLeg):
            need, after, how = _glide_time(leg, depth)
        else:
            need, after, how = leg.interval_s, 0.0, f"surface {leg.interval_s:g} s"
        end = t + need
        if not math.isnan(until) and until < end:
            end = max(t, until)
            # cut by time: where it is then is not known; the shallowest it can be (a lower bound later)
            if isinstance(leg, ArgoLeg) and leg.start == "descent":
                after = min(leg.target_depth_m, depth + leg.descent_speed_mps * (end - t))
                after = after if end - t <= leg.target_depth_m / leg.descent_speed_mps else 0.0
            elif isinstance(leg, GlideLeg):
                after = leg.top_m
        if isinstance(leg, GlideLeg) and leg.heading.has_waypoint:
            k = math.radians(1.0) * _FIT_EARTH_RADIUS_M
            dn = (leg.heading.waypoint_lat_deg - lat) * k
            de = (leg.heading.waypoint_lon_deg - lon) * k * math.cos(math.radians(lat))
            # an unknown launch point (NaN): the first waypoint's distance is not known, the later ones are
            dist = 0.0 if math.isnan(lat) else math.hypot(dn, de)
            v_h = glide_horizontal_speed(leg)
            arrive = t + max(0.0, dist - FIT_ARRIVAL_M) / v_h if v_h > 0.0 else math.inf
            if arrive > limit:
                out.append(
                    (
                        f"leg[{i}]",
                        f"glide: waypoint {dist:.0f} m away at {v_h:.3f} m/s horizontal "
                        f"(the leg's best glide in its {leg.bottom_m - leg.top_m:g} m band) needs "
                        f"{arrive - t:.0f} s from t = {t:.0f} s, arriving ~{arrive:.0f} s "
                        f"> limits.max_duration_s = {limit:g} s",
                    )
                )
            # on along the straight line as far as the leg's time takes it (a later leg may fly on to it)
            share = 1.0 if dist <= 0.0 else min(1.0, v_h * (min(end, limit) - t) / dist)
            if math.isnan(lat):
                lat, lon = leg.heading.waypoint_lat_deg, leg.heading.waypoint_lon_deg
            lat += (leg.heading.waypoint_lat_deg - lat) * share
            lon += (leg.heading.waypoint_lon_deg - lon) * share
        if end > limit:
            out.append(
                (
                    f"leg[{i}]",
                    f"{leg.kind}: {how} needs >= {need:.0f} s from t = {t:.0f} s, ending ~{end:.0f} s "
                    f"> limits.max_duration_s = {limit:g} s",
                )
            )
            break  # the later legs cannot start: one line says it
        t, depth = end, after
    return out


def check_fit(mission: Mission, start_lat_deg: float, start_lon_deg: float) -> None:
    """Raise ConfigError (one line: the first leg that cannot fit, with its numbers) when it cannot fit."""
    problems = fit_problems(mission, start_lat_deg, start_lon_deg)
    if problems:
        field, what = problems[0]
        raise ConfigError(mission.source, field, f"cannot fit its limits: {what}")

"""Parameters: one schema per subsystem (PX4 ``*_params.yaml`` style, as Python data).

Each :class:`ParamDef` has a name with its subsystem prefix (<= 16 characters, the MAVLink PARAM id limit), a
type, default, range, unit and description, and says when a new value takes effect: ``reboot=False``
(applied live: :meth:`firmware_py.core.flight.FlightSoftware.set_param` hands it to the component that uses it
at
once) or ``reboot=True`` (read once at start-up; a live set is refused, because nothing would store it for
the next boot, and PARAM_VALUE keeps reporting the value in force). A parameter whose value reaches a wire
field (``wire``: an actuator target on the CAN bus, a period in a MAVLink message) has its range bounded by
that field as the wire schema declares it (:mod:`firmware_py.wire_limits`); a declared bound of -inf/+inf
means "the wire field's", a finite one outside it is an error at import. :class:`ParamStore` holds the live
values; ``set`` validates and returns a :class:`~firmware_py.core.results.CommandResult` (never raises: the
MAVLink
PARAM_SET handler calls it). ``section(...)`` snapshots a subsystem into its frozen dataclass, which the
subsystem reads on the hot path. The Markdown table in docs/parameters.md is generated from these schemas
(:mod:`firmware_py.params_doc`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, TypeVar

from firmware_py import wire_limits as wl
from firmware_py.core.results import CommandResult
from userinput.errors import ConfigError
from userinput.toml_file import read_toml

#: A parameter name must fit PARAM_VALUE.param_id (char[16] in the dialect).
MAX_NAME_LEN = wl.max_param_name_len()
#: ``(wire, message, field, scale)``: the parameter's value times ``scale`` is sent in that field.
WireUse = tuple[str, str, str, float]


@dataclass(frozen=True)
class ParamDef:
    """One parameter: name (subsystem prefix), type, default, inclusive range, unit, description."""

    name: str
    type: type
    default: float
    min: float
    max: float
    unit: str
    description: str
    #: True: read at start-up only (a live set is refused); False: applied live.
    reboot: bool = False
    #: The wire fields the value reaches besides PARAM_VALUE (its range lies inside theirs).
    wire: tuple[WireUse, ...] = ()

    def __post_init__(self) -> None:
        if len(self.name) > MAX_NAME_LEN:
            raise ValueError(f"parameter name {self.name!r} longer than {MAX_NAME_LEN}")
        if self.type not in (int, float):
            raise ValueError(f"{self.name}: type must be int or float")
        if not self.min <= self.default <= self.max:
            raise ValueError(f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")

    def check(self, value: object) -> CommandResult:
        """ACCEPTED if ``value`` is valid for this parameter, else the reason as a result code."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            return CommandResult.FAILED
        if not math.isfinite(value):
            return CommandResult.FAILED
        if self.type is int and value != int(value):
            return CommandResult.FAILED
        if not self.min <= value <= self.max:
            return CommandResult.DENIED
        return CommandResult.ACCEPTED


def wire_bounds(typ: type, wire: tuple[WireUse, ...]) -> tuple[float, float]:
    """The range a parameter's values must keep to fit its wire fields (PARAM_VALUE's float included)."""
    lo, hi = wl.wire_range(wl.PARAM_VALUE_FIELD)
    if typ is int:  # an integer parameter travels in PARAM_VALUE's float32: exact only up to 2^24
        lo, hi = -float(wl.FLOAT32_EXACT_INT), float(wl.FLOAT32_EXACT_INT)
    for kind, message, field, scale in wire:
        wlo, whi = wl.wire_range((kind, message, field))
        lo, hi = max(lo, wlo / scale), min(hi, whi / scale)
    return lo, hi


def _p(
    name: str,
    typ: type,
    default: float,
    lo: float,
    hi: float,
    unit: str,
    desc: str,
    reboot: bool = False,
    wire: tuple[WireUse, ...] = (),
) -> ParamDef:
    """A parameter; -inf/+inf bounds take the wire fields' (a finite bound outside them is an error)."""
    wlo, whi = wire_bounds(typ, wire)
    if lo < wlo or hi > whi:
        if math.isinf(lo) and lo < 0.0:
            lo = wlo
        if math.isinf(hi) and hi > 0.0:
            hi = whi
        if lo < wlo or hi > whi:
            raise ValueError(f"{name}: range [{lo}, {hi}] exceeds its wire fields' [{wlo}, {whi}]")
    return ParamDef(name, typ, default, lo, hi, unit, desc, reboot, wire)


_TICK_PERIOD_US: WireUse = ("mavlink", "DUV_SCHED_STATS", "tick_period_us", 1e6)
_TARGET_M_B: WireUse = ("can", "BUOYANCY_CMD", "TARGET_M_B", 1.0)
_TARGET_R_MRX: WireUse = ("can", "SHIFTER_CMD", "TARGET_R_MRX", 1.0)


#: Subsystem -> its parameters. The prefix of each name is the subsystem's.
SCHEMAS: dict[str, tuple[ParamDef, ...]] = {
    "SCH": (
        _p(
            "SCH_CTL_PER_S",
            float,
            0.1,
            0.01,
            1.0,
            "s",
            "Control rate group period (estimator, modes, controller)",
            # the controllers' integration step and the estimator's filters are built on it at start-up;
            # changing it under a running control law would step it
            reboot=True,
            wire=(_TICK_PERIOD_US,),
        ),
        _p(
            "SCH_HK_PER_S",
            float,
            1.0,
            0.1,
            10.0,
            "s",
            "Housekeeping period (progress log, telemetry snapshot)",
        ),
        _p("SCH_CTD_PER_S", float, 2.0, 0.5, 60.0, "s", "CTD sampling period (0.5 Hz in the paper)"),
    ),
    "EST": (
        _p(
            "EST_LAT_DEG", float, 30.0, -90.0, 90.0, "deg", "Latitude for depth from pressure until a GPS fix"
        ),
        _p("EST_VZ_TAU_S", float, 5.0, 0.1, 120.0, "s", "Time constant of the depth / vertical-speed filter"),
        _p("EST_KD0", float, 18.6, 0.1, 1000.0, "kg/m", "Drag coefficient K_D0 of the glide-angle model"),
        _p(
            "EST_KD", float, 380.29, 0.0, 10000.0, "kg/(m rad^2)", "Induced drag K_D of the glide-angle model"
        ),
        _p("EST_KL", float, 330.99, 1.0, 10000.0, "kg/(m rad)", "Lift slope K_L of the glide-angle model"),
        _p(
            "EST_VERT_DEG",
            float,
            75.0,
            45.0,
            89.0,
            "deg",
            "Above this |pitch| the hull is vertical: u = |dz/dt|",
        ),
        _p(
            "EST_SURF_M",
            float,
            3.0,
            0.1,
            10.0,
            "m",
            "At the surface when shallower (filtered depth; hull floats ~1.5 m)",
        ),
        _p(
            "EST_CTD_DX_M",
            float,
            0.0,
            -3.0,
            3.0,
            "m",
            "CTD pressure port ahead of the pressure sensor's along the hull axis (aft: negative)",
        ),
        _p(
            "EST_CTD_DZ_M",
            float,
            0.0,
            -3.0,
            3.0,
            "m",
            "CTD pressure port below the pressure sensor's, hull level (above: negative)",
        ),
    ),
    "FS": (
        _p("FS_LEAK_S", float, 2.0, 0.0, 60.0, "s", "Leak must persist this long before ABORT"),
        _p("FS_PERSIST_S", float, 5.0, 0.0, 600.0, "s", "Persistence of the other failsafe conditions"),
        _p(
            "FS_DEPTH_MAX_M",
            float,
            4000.0,
            10.0,
            6000.0,
            "m",
            "Vehicle depth limit (ABORT beyond min(this, mission))",
        ),
        _p("FS_SENS_TO_S", float, 5.0, 0.5, 120.0, "s", "Pressure, AHRS and actuator feedback timeout"),
        _p("FS_CTD_TO_S", float, 10.0, 1.0, 600.0, "s", "CTD timeout (warning only)"),
        _p("FS_GPS_TO_S", float, 300.0, 10.0, 3600.0, "s", "GPS fix timeout at the surface (warning only)"),
        _p("FS_CAN_TO_S", float, 3.0, 0.5, 60.0, "s", "No CAN frame at all for this long: ABORT"),
        _p(
            "FS_LINK_TO_S",
            float,
            900.0,
            10.0,
            86400.0,
            "s",
            "No ground-station message at the surface: warning",
        ),
        _p(
            "FS_ACT_STALL_S",
            float,
            30.0,
            1.0,
            600.0,
            "s",
            "Commanded motion without feedback change: actuator fault",
        ),
        _p("FS_BATT_MIN_V", float, 22.0, 0.0, 60.0, "V", "Battery voltage below this: surface"),
        _p("FS_BATT_MIN_WH", float, 200.0, 0.0, 10000.0, "Wh", "Remaining energy below this: surface"),
        _p(
            "FS_ARM_LOAD_W",
            float,
            5.0,
            0.0,
            500.0,
            "W",
            "Mean mission load for the pre-arm battery need (FS_BATT_MIN_WH + this x duration)",
        ),
        _p("FS_ROLL_MAX_DEG", float, 60.0, 10.0, 180.0, "deg", "|roll| beyond this in glide modes: surface"),
    ),
    "MIS": (
        _p(
            "MIS_GLIDE_ST_M",
            float,
            10.0,
            0.0,
            200.0,
            "m",
            "From the surface, start the glide transition below this",
        ),
        _p("MIS_SURF_M", float, 3.0, 0.1, 20.0, "m", "Shallower than this counts as surfaced (ascent ends)"),
        _p(
            "MIS_TRANS_TOL",
            float,
            0.1,
            0.01,
            1.0,
            "rad",
            "Transition done: gamma within this of 0 (glide) or pi",
        ),
        _p(
            "MIS_TR_PITCH_DEG",
            float,
            10.0,
            1.0,
            45.0,
            "deg",
            "TO_GLIDE done: pitch this close to the glide pitch",
        ),
        _p(
            "MIS_TRANS_MAX_S",
            float,
            900.0,
            10.0,
            7200.0,
            "s",
            "Transition not done within this: declared done, warn",
        ),
        _p(
            "MIS_DEPTH_TOL_M",
            float,
            2.0,
            0.1,
            100.0,
            "m",
            "Depth-reached tolerance (Argo target, glide band)",
        ),
    ),
    "ACT": (
        _p(
            "ACT_MB_MIN_KG",
            float,
            -1.5,
            -math.inf,
            0.0,
            "kg",
            "Ballast target lower limit (most buoyant)",
            wire=(_TARGET_M_B,),
        ),
        _p(
            "ACT_MB_MAX_KG",
            float,
            1.5,
            0.0,
            math.inf,
            "kg",
            "Ballast target upper limit (heaviest)",
            wire=(_TARGET_M_B,),
        ),
        _p(
            "ACT_MB_RATE",
            float,
            1.5e-3,
            1e-5,
            0.1,
            "kg/s",
            "Ballast rate limit (pump: 1.5 mL/s at 4500 dbar)",
        ),
        _p(
            "ACT_RMX_MIN_M",
            float,
            -0.21,
            -math.inf,
            0.0,
            "m",
            "Moving-mass position lower limit (from trim)",
            wire=(_TARGET_R_MRX,),
        ),
        _p(
            "ACT_RMX_MAX_M",
            float,
            0.171,
            0.0,
            math.inf,
            "m",
            "Moving-mass position upper limit (from trim)",
            wire=(_TARGET_R_MRX,),
        ),
        _p("ACT_RMX_RATE", float, 3e-3, 1e-5, 0.1, "m/s", "Moving-mass rate limit (shifter: 3 mm/s)"),
        _p("ACT_GAM_MIN_RAD", float, -1.5, -1.57, 0.0, "rad", "Eccentric-mass angle lower limit"),
        _p(
            "ACT_GAM_GLIDE",
            float,
            1.0,
            0.1,
            1.5,
            "rad",
            "|gamma| limit in glide modes (mass stays under the axis)",
        ),
        _p(
            "ACT_GAM_MAX_RAD",
            float,
            3.2,
            0.0,
            3.3,
            "rad",
            "Eccentric-mass angle upper limit (pi = vertical hang)",
        ),
        _p("ACT_GAM_RATE", float, 0.1, 1e-3, 2.0, "rad/s", "Eccentric-mass rate limit (rotator: 0.1 rad/s)"),
        _p(
            "ACT_RMX_TAU_S",
            float,
            1.0,
            0.0,
            100.0,
            "s",
            "Moving-mass lag time constant (the glide law's lead inverts it)",
            reboot=True,
        ),
        _p(
            "ACT_GAM_TAU_S",
            float,
            1.0,
            0.0,
            100.0,
            "s",
            "Eccentric-mass lag time constant (the glide law's lead inverts it)",
            reboot=True,
        ),
        _p(
            "ACT_MB_TAU_S",
            float,
            2.0,
            0.0,
            100.0,
            "s",
            "Ballast lag time constant (the glide law's lead inverts it)",
            reboot=True,
        ),
        _p(
            "ACT_MB_BLEED",
            float,
            1.0e-2,
            1e-5,
            0.1,
            "kg/s",
            "Ballast rate limit heavier (valve: 10 mL/s; the vertical law)",
            reboot=True,
        ),
        _p(
            "ACT_MB_PUMP0",
            float,
            4.5e-3,
            1e-5,
            0.1,
            "kg/s",
            "Ballast rate lighter at 0 m (pump: 5 mL/s; the vertical law)",
            reboot=True,
        ),
    ),
    "LOG": (
        _p(
            "LOG_FSYNC_S",
            float,
            10.0,
            0.0,
            3600.0,
            "s",
            "fsync the onboard log at most this often (0: every record)",
        ),
        _p("LOG_CTD", int, 1, 0, 1, "", "Log CTD samples (1) or not (0)"),
    ),
}


@dataclass(frozen=True)
class SchedParams:
    """Scheduler periods [s]."""

    SCH_CTL_PER_S: float
    SCH_HK_PER_S: float
    SCH_CTD_PER_S: float


@dataclass(frozen=True)
class EstParams:
    """Estimator settings (see :mod:`firmware_py.core.estimator`)."""

    EST_LAT_DEG: float
    EST_VZ_TAU_S: float
    EST_KD0: float
    EST_KD: float
    EST_KL: float
    EST_VERT_DEG: float
    EST_SURF_M: float
    EST_CTD_DX_M: float
    EST_CTD_DZ_M: float


@dataclass(frozen=True)
class FsParams:
    """Failsafe thresholds and persistence (see :mod:`firmware_py.core.failsafes`)."""

    FS_LEAK_S: float
    FS_PERSIST_S: float
    FS_DEPTH_MAX_M: float
    FS_SENS_TO_S: float
    FS_CTD_TO_S: float
    FS_GPS_TO_S: float
    FS_CAN_TO_S: float
    FS_LINK_TO_S: float
    FS_ACT_STALL_S: float
    FS_BATT_MIN_V: float
    FS_BATT_MIN_WH: float
    FS_ARM_LOAD_W: float
    FS_ROLL_MAX_DEG: float


@dataclass(frozen=True)
class MisParams:
    """Mission sequencer settings."""

    MIS_GLIDE_ST_M: float
    MIS_SURF_M: float
    MIS_TRANS_TOL: float
    MIS_TR_PITCH_DEG: float
    MIS_TRANS_MAX_S: float
    MIS_DEPTH_TOL_M: float


@dataclass(frozen=True)
class ActParams:
    """Actuator target limits and rate limits."""

    ACT_MB_MIN_KG: float
    ACT_MB_MAX_KG: float
    ACT_MB_RATE: float
    ACT_RMX_MIN_M: float
    ACT_RMX_MAX_M: float
    ACT_RMX_RATE: float
    ACT_GAM_MIN_RAD: float
    ACT_GAM_GLIDE: float
    ACT_GAM_MAX_RAD: float
    ACT_GAM_RATE: float
    ACT_RMX_TAU_S: float
    ACT_GAM_TAU_S: float
    ACT_MB_TAU_S: float
    ACT_MB_BLEED: float
    ACT_MB_PUMP0: float


@dataclass(frozen=True)
class LogParams:
    """Onboard log policy."""

    LOG_FSYNC_S: float
    LOG_CTD: int


_SECTION_OF: dict[type, str] = {
    SchedParams: "SCH",
    EstParams: "EST",
    FsParams: "FS",
    MisParams: "MIS",
    ActParams: "ACT",
    LogParams: "LOG",
}

T = TypeVar("T")


def all_defs() -> tuple[ParamDef, ...]:
    """Every parameter, in schema order (its position is its MAVLink PARAM index)."""
    return tuple(d for defs in SCHEMAS.values() for d in defs)


def default_of(name: str) -> float:
    """The schema's default of parameter ``name`` (the one place a default is written)."""
    for d in all_defs():
        if d.name == name:
            return d.default
    raise KeyError(name)


if len(all_defs()) > wl.max_param_count():  # PARAM_VALUE.param_count / param_index number them
    raise ValueError(f"{len(all_defs())} parameters: PARAM_VALUE can number {wl.max_param_count()}")


class ParamStore:
    """The live parameter values: validated ``set``, typed ``get``, frozen per-subsystem snapshots."""

    def __init__(self) -> None:
        self.defs: dict[str, ParamDef] = {d.name: d for d in all_defs()}
        self.index: dict[str, int] = {name: i for i, name in enumerate(self.defs)}
        self._values: dict[str, float] = {d.name: d.default for d in self.defs.values()}

    def get(self, name: str) -> float:
        """Current value of ``name`` (KeyError if unknown)."""
        return self._values[name]

    def set(self, name: str, value: object) -> CommandResult:
        """Validate and store; UNSUPPORTED for an unknown name, DENIED out of range, FAILED for a bad type."""
        d = self.defs.get(name)
        if d is None:
            return CommandResult.UNSUPPORTED
        result = d.check(value)
        if result is CommandResult.ACCEPTED:
            assert isinstance(value, int | float)
            self._values[name] = d.type(value)
        return result

    def section(self, cls: type[T]) -> T:
        """The frozen dataclass of one subsystem, filled from the current values."""
        prefix = _SECTION_OF[cls]
        names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
        assert all(n.startswith(prefix + "_") for n in names)
        kwargs: dict[str, Any] = {n: self.defs[n].type(self._values[n]) for n in names}
        return cls(**kwargs)

    def load_toml(self, path: str | Path) -> None:
        """Apply a ``[params]`` table (NAME = value) (ConfigError names file and field)."""
        self.apply(read_toml(path), str(path))

    def apply(self, data: dict[str, Any], source: str) -> None:
        """Apply a parsed ``{"params": {...}}`` mapping (all or nothing)."""
        unknown = [k for k in data if k != "params"]
        if unknown:
            raise ConfigError(source, unknown[0], "unknown key; allowed: params")
        table = data.get("params", {})
        if not isinstance(table, dict):
            raise ConfigError(source, "params", "must be a table of NAME = value")
        staged = dict(self._values)
        for name, value in table.items():
            d = self.defs.get(name)
            field = f"params.{name}"
            if d is None:
                raise ConfigError(source, field, "unknown parameter; see docs/parameters.md")
            result = d.check(value)
            if result is not CommandResult.ACCEPTED:
                kind = "an integer" if d.type is int else "a number"
                raise ConfigError(
                    source, field, f"must be {kind} in [{d.min:g}, {d.max:g}] {d.unit} (got {value!r})"
                )
            staged[name] = d.type(value)
        self._values = staged

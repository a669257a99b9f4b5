"""Vehicle parameters: one schema, TOML files with units, frozen validated dataclasses.

A parameter file has one table per section and one inline table per field, ``value`` plus ``unit``::

    [mass]
    m_rb = { value = 170.6, unit = "kg" }
    r_rb = { value = [0.052, 0.0, 0.0057], unit = "m" }

Every field has exactly one canonical unit (no conversions: a wrong unit is an error that says which unit is
expected), a range, and a source. :func:`load_params` accepts ``"paper"`` (Table A1 as printed),
``"consistent"`` (what the simulation uses; see docs/parameters.md) or a path to a file. Anything wrong
(unknown section or key, missing field, wrong unit, wrong shape, out of range, inconsistent pair) raises
:class:`userinput.errors.ConfigError` naming the file, the field and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError
from userinput.toml_file import read_toml

DATA_DIR = Path(__file__).resolve().parent / "data"
BUILTIN_SETS: tuple[str, ...] = ("paper", "consistent")

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class FieldSpec:
    """One parameter: where it lives, its canonical unit, its allowed range, its shape and what it means."""

    section: str
    key: str
    unit: str
    lo: float
    hi: float
    doc: str
    vector: bool = False  # True: a 3-vector (each component must lie in [lo, hi])


# The schema. Ranges are physical plausibility bounds for a ~200 kg, ~3 m vehicle, not tuning limits.
SCHEMA: tuple[FieldSpec, ...] = (
    # --- masses and their positions (Table A1) ---
    FieldSpec("mass", "m_rb", "kg", 1.0, 1000.0, "fixed (hull) mass, includes the drop weight"),
    FieldSpec("mass", "r_rb", "m", -1.0, 1.0, "centre of the fixed mass in body axes (from the CB)", True),
    FieldSpec("mass", "I_rb", "kg m^2", 0.0, 1000.0, "fixed-mass inertia about the CB (diagonal)", True),
    FieldSpec("mass", "m_mr", "kg", 0.1, 200.0, "moving/rotating (battery) mass"),
    FieldSpec("mass", "R_mr", "m", 0.0, 0.2, "eccentricity of the rotating mass from the body x axis"),
    FieldSpec("mass", "I_mr0", "kg m^2", 0.0, 100.0, "rotating mass inertia about its own centre", True),
    FieldSpec("mass", "r_mrx_trim", "m", -2.0, 2.0, "body x of the moving mass at r_mrx = 0"),
    FieldSpec("mass", "r_mrx_min", "m", -1.0, 1.0, "moving-mass travel, aft end (from the trim position)"),
    FieldSpec(
        "mass", "r_mrx_max", "m", -1.0, 1.0, "moving-mass travel, forward end (from the trim position)"
    ),
    FieldSpec("mass", "m_b_min", "kg", -20.0, 0.0, "variable ballast, lightest (most oil outside)"),
    FieldSpec("mass", "m_b_max", "kg", 0.0, 20.0, "variable ballast, heaviest (all oil inside)"),
    FieldSpec("mass", "r_b", "m", -1.0, 1.0, "position of the variable ballast (oil bladder)", True),
    # --- hull geometry, volume and compressibility ---
    FieldSpec("hull", "length", "m", 0.5, 10.0, "hull length"),
    FieldSpec("hull", "diameter", "m", 0.05, 2.0, "hull diameter"),
    FieldSpec("hull", "volume_ref", "m^3", 0.001, 5.0, "displaced volume at p = 0, T = T_ref, m_b = 0"),
    FieldSpec("hull", "T_ref", "degC", -2.0, 40.0, "reference temperature of volume_ref"),
    FieldSpec("hull", "compressibility", "1/Pa", 0.0, 1e-8, "hull volume loss per pascal"),
    FieldSpec("hull", "thermal_expansion", "1/K", 0.0, 1e-3, "hull volume change per kelvin"),
    FieldSpec("hull", "rho_oil_conversion", "kg/m^3", 900.0, 1100.0, "m_b per external oil volume"),
    # --- added mass (Table A1; M_f, I_f diagonal, D_f = 0) ---
    FieldSpec("added_mass", "M_f", "kg", 0.0, 1000.0, "added mass, diagonal", True),
    FieldSpec("added_mass", "I_f", "kg m^2", 0.0, 1000.0, "added inertia, diagonal", True),
    FieldSpec("added_mass", "N_vdot", "kg m", -100.0, 100.0, "coupled added mass (listed, not used: D_f=0)"),
    FieldSpec("added_mass", "Z_qdot", "kg m", -100.0, 100.0, "coupled added mass (listed, not used: D_f=0)"),
    # --- quasi-steady hydrodynamics (Table A1, paper Eq. 24-25) ---
    FieldSpec("hydro", "K_D0", "kg/m", 0.0, 1000.0, "zero-lift drag"),
    FieldSpec("hydro", "K_D", "kg/(m rad^2)", 0.0, 10000.0, "induced drag"),
    FieldSpec("hydro", "K_L0", "kg/m", -1000.0, 1000.0, "lift at zero angle of attack"),
    FieldSpec("hydro", "K_L", "kg/(m rad)", 0.0, 10000.0, "lift slope"),
    FieldSpec("hydro", "K_beta", "kg/(m rad)", -10000.0, 0.0, "side-force slope (opposes sideslip)"),
    FieldSpec("hydro", "K_MR", "kg/rad", -10000.0, 10000.0, "roll moment from sideslip"),
    FieldSpec("hydro", "K_p", "kg s/rad", -10000.0, 0.0, "roll damping"),
    FieldSpec("hydro", "K_M0", "kg", -1000.0, 1000.0, "pitch moment at zero angle of attack"),
    FieldSpec("hydro", "K_M", "kg/rad", -10000.0, 10000.0, "pitch moment slope"),
    FieldSpec("hydro", "K_q", "kg s/rad", -10000.0, 0.0, "pitch damping"),
    FieldSpec("hydro", "K_MY", "kg/rad", -10000.0, 10000.0, "yaw moment from sideslip"),
    FieldSpec("hydro", "K_r", "kg s/rad", -10000.0, 0.0, "yaw damping"),
    # --- small linear damping (not in the paper: zero-speed rotations, surface bobbing) ---
    FieldSpec("damping", "linear", "N s/m", 0.0, 1000.0, "linear damping of body velocity", True),
    FieldSpec("damping", "angular", "N m s/rad", 0.0, 1000.0, "linear damping of body rates", True),
    FieldSpec(
        "damping", "surface_heave", "N s/m", 0.0, 10000.0, "heave damping while the waterline is on the hull"
    ),
    # --- buoyancy engine ---
    FieldSpec("buoyancy_engine", "pump_rate_surface", "m^3/s", 1e-8, 1e-3, "pump flow at p = 0"),
    FieldSpec("buoyancy_engine", "pump_rate_rated", "m^3/s", 0.0, 1e-3, "pump flow at the rated pressure"),
    FieldSpec("buoyancy_engine", "rated_pressure", "Pa", 1e5, 1e8, "above this the pump stalls"),
    FieldSpec("buoyancy_engine", "bleed_rate", "m^3/s", 1e-8, 1e-3, "valve flow, oil back inside (heavier)"),
    FieldSpec("buoyancy_engine", "pump_efficiency", "1", 0.01, 1.0, "hydraulic power / electric power"),
    FieldSpec("buoyancy_engine", "pump_overhead_power", "W", 0.0, 100.0, "motor controller while pumping"),
    FieldSpec("buoyancy_engine", "valve_power", "W", 0.0, 100.0, "solenoid valve while bleeding"),
    FieldSpec("buoyancy_engine", "time_constant", "s", 0.01, 100.0, "first-order approach to the target"),
    # --- mass shifter and rotator ---
    FieldSpec("shifter", "speed_max", "m/s", 1e-5, 0.1, "moving-mass travel speed limit"),
    FieldSpec("shifter", "time_constant", "s", 0.01, 100.0, "first-order approach to the target"),
    FieldSpec("shifter", "power", "W", 0.0, 100.0, "electric power while moving"),
    FieldSpec("rotator", "rate_max", "rad/s", 1e-4, 10.0, "rotation rate limit"),
    FieldSpec("rotator", "time_constant", "s", 0.01, 100.0, "first-order approach to the target"),
    FieldSpec("rotator", "power", "W", 0.0, 100.0, "electric power while moving"),
    # --- drop weight (emergency ejection) ---
    FieldSpec("drop_weight", "mass", "kg", 0.0, 50.0, "in-water mass released (part of m_rb)"),
    FieldSpec("drop_weight", "position", "m", -2.0, 2.0, "body position of the drop weight", True),
    # --- battery and hotel load ---
    FieldSpec("battery", "capacity", "Wh", 1.0, 1e6, "usable energy when full"),
    FieldSpec("battery", "v_full", "V", 1.0, 1000.0, "open-circuit voltage when full"),
    FieldSpec("battery", "v_empty", "V", 1.0, 1000.0, "open-circuit voltage when empty"),
    FieldSpec("battery", "r_internal", "ohm", 0.0, 100.0, "internal resistance (voltage sag with current)"),
    FieldSpec("battery", "hotel_power", "W", 0.0, 1000.0, "always-on electronics and sensors"),
)


@dataclass(frozen=True)
class MassParams:
    """Masses, positions and inertias (body axes, origin at the centre of buoyancy)."""

    m_rb: float
    r_rb: Vec3
    I_rb: Vec3
    m_mr: float
    R_mr: float
    I_mr0: Vec3
    r_mrx_trim: float
    r_mrx_min: float
    r_mrx_max: float
    m_b_min: float
    m_b_max: float
    r_b: Vec3


@dataclass(frozen=True)
class HullParams:
    """Hull geometry and displaced volume model V(p, T) = V_ref (1 - kappa p)(1 + alpha (T - T_ref))."""

    length: float
    diameter: float
    volume_ref: float
    T_ref: float
    compressibility: float
    thermal_expansion: float
    rho_oil_conversion: float


@dataclass(frozen=True)
class AddedMassParams:
    """Diagonal added mass and inertia."""

    M_f: Vec3
    I_f: Vec3
    N_vdot: float
    Z_qdot: float


@dataclass(frozen=True)
class HydroParams:
    """Quasi-steady lift, drag, side force and moment coefficients (forces = K * |V_r|^2 * angle)."""

    K_D0: float
    K_D: float
    K_L0: float
    K_L: float
    K_beta: float
    K_MR: float
    K_p: float
    K_M0: float
    K_M: float
    K_q: float
    K_MY: float
    K_r: float


@dataclass(frozen=True)
class DampingParams:
    """Small linear damping added to the paper's model (zero-speed rotations, waterline bobbing)."""

    linear: Vec3
    angular: Vec3
    surface_heave: float


@dataclass(frozen=True)
class BuoyancyEngineParams:
    """Oil pump and bleed valve."""

    pump_rate_surface: float
    pump_rate_rated: float
    rated_pressure: float
    bleed_rate: float
    pump_efficiency: float
    pump_overhead_power: float
    valve_power: float
    time_constant: float


@dataclass(frozen=True)
class ShifterParams:
    """Moving-mass linear drive."""

    speed_max: float
    time_constant: float
    power: float


@dataclass(frozen=True)
class RotatorParams:
    """Eccentric-mass rotation drive."""

    rate_max: float
    time_constant: float
    power: float


@dataclass(frozen=True)
class DropWeightParams:
    """Emergency drop weight."""

    mass: float
    position: Vec3


@dataclass(frozen=True)
class BatteryParams:
    """Battery and always-on load."""

    capacity: float
    v_full: float
    v_empty: float
    r_internal: float
    hotel_power: float


@dataclass(frozen=True)
class VehicleParams:
    """Every parameter of the simulated DUV, validated. ``source`` names the file it came from."""

    source: str
    mass: MassParams
    hull: HullParams
    added_mass: AddedMassParams
    hydro: HydroParams
    damping: DampingParams
    buoyancy_engine: BuoyancyEngineParams
    shifter: ShifterParams
    rotator: RotatorParams
    drop_weight: DropWeightParams
    battery: BatteryParams

    @property
    def m_total_kg(self) -> float:
        """m = m_rb + m_mr (ballast at zero)."""
        return self.mass.m_rb + self.mass.m_mr


_SECTION_TYPES: dict[str, type] = {
    "mass": MassParams,
    "hull": HullParams,
    "added_mass": AddedMassParams,
    "hydro": HydroParams,
    "damping": DampingParams,
    "buoyancy_engine": BuoyancyEngineParams,
    "shifter": ShifterParams,
    "rotator": RotatorParams,
    "drop_weight": DropWeightParams,
    "battery": BatteryParams,
}


def resolve_path(name_or_path: str) -> Path:
    """``"paper"``/``"consistent"`` -> the packaged file; anything else is a path."""
    if name_or_path in BUILTIN_SETS:
        return DATA_DIR / f"{name_or_path}.toml"
    return Path(name_or_path)


def load_params(name_or_path: str) -> VehicleParams:
    """Load and validate a parameter set: ``"paper"``, ``"consistent"`` or a TOML file path.

    Raises :class:`ConfigError` (source = the file, field = ``section.key``) on any problem.
    """
    path = resolve_path(name_or_path)
    source = str(path) if name_or_path not in BUILTIN_SETS else f"sim/data/{name_or_path}.toml"
    if not path.exists():
        raise ConfigError(source, "-", f"no such file; use one of {', '.join(BUILTIN_SETS)} or a path")
    try:
        raw = read_toml(path)
    except ConfigError as exc:  # the built-in sets are named by their short source
        raise ConfigError(source, exc.field, exc.allowed) from None
    return params_from_dict(raw, source)


def params_from_dict(raw: dict[str, Any], source: str) -> VehicleParams:
    """Validate a parsed parameter document (see the module docstring) into :class:`VehicleParams`."""
    by_section: dict[str, dict[str, FieldSpec]] = {}
    for spec in SCHEMA:
        by_section.setdefault(spec.section, {})[spec.key] = spec
    for section, table in raw.items():
        if section not in by_section:
            raise ConfigError(source, section, f"unknown section; allowed: {', '.join(by_section)}")
        if not isinstance(table, dict):
            raise ConfigError(source, section, "must be a table of fields")
        for key in table:
            if key not in by_section[section]:
                allowed = ", ".join(by_section[section])
                raise ConfigError(
                    source, f"{section}.{key}", f"unknown field; allowed in [{section}]: {allowed}"
                )
    values: dict[str, dict[str, Any]] = {s: {} for s in by_section}
    for spec in SCHEMA:
        entry = raw.get(spec.section, {}).get(spec.key)
        values[spec.section][spec.key] = _check_field(spec, entry, source)
    sections = {name: _SECTION_TYPES[name](**values[name]) for name in _SECTION_TYPES}
    params = VehicleParams(source=source, **sections)
    _check_consistency(params, source)
    return params


def _check_field(spec: FieldSpec, entry: Any, source: str) -> float | Vec3:
    name = f"{spec.section}.{spec.key}"
    shape = "3 numbers" if spec.vector else "a number"
    expected = f'{{ value = <{shape} in [{spec.lo:g}, {spec.hi:g}]>, unit = "{spec.unit}" }}'
    if entry is None:
        raise ConfigError(source, name, f"missing; expected {expected}")
    if not isinstance(entry, dict) or set(entry) != {"value", "unit"}:
        raise ConfigError(source, name, f"must be {expected}")
    if entry["unit"] != spec.unit:
        raise ConfigError(source, name, f'unit must be "{spec.unit}" (got "{entry["unit"]}")')
    value = entry["value"]
    if spec.vector:
        if not (isinstance(value, list) and len(value) == 3):
            raise ConfigError(source, name, f"value must be {shape} (a list of 3), in {spec.unit}")
        comps = tuple(_check_number(name, v, spec, source) for v in value)
        return (comps[0], comps[1], comps[2])
    return _check_number(name, value, spec, source)


def _check_number(name: str, value: Any, spec: FieldSpec, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(source, name, f"must be a finite number in [{spec.lo:g}, {spec.hi:g}] {spec.unit}")
    if not spec.lo <= value <= spec.hi:
        raise ConfigError(source, name, f"must be in [{spec.lo:g}, {spec.hi:g}] {spec.unit} (got {value:g})")
    return float(value)


def _check_consistency(p: VehicleParams, source: str) -> None:
    """Cross-field rules a single range cannot express."""
    if not p.mass.r_mrx_min < 0.0 < p.mass.r_mrx_max:
        raise ConfigError(source, "mass.r_mrx_min", "travel must satisfy r_mrx_min < 0 < r_mrx_max (m)")
    if not p.mass.m_b_min < 0.0 < p.mass.m_b_max:
        raise ConfigError(source, "mass.m_b_min", "ballast must satisfy m_b_min < 0 < m_b_max (kg)")
    if p.battery.v_empty >= p.battery.v_full:
        raise ConfigError(source, "battery.v_empty", f"must be below battery.v_full ({p.battery.v_full:g} V)")
    if p.buoyancy_engine.pump_rate_rated > p.buoyancy_engine.pump_rate_surface:
        raise ConfigError(
            source,
            "buoyancy_engine.pump_rate_rated",
            "must not exceed pump_rate_surface (the pump slows with depth)",
        )
    if p.drop_weight.mass >= p.mass.m_rb:
        raise ConfigError(source, "drop_weight.mass", f"must be below mass.m_rb ({p.mass.m_rb:g} kg)")


def schema_table() -> list[tuple[str, str, str, str]]:
    """(field, unit, allowed range, description) rows for docs."""
    return [(f"{s.section}.{s.key}", s.unit, f"[{s.lo:g}, {s.hi:g}]", s.doc) for s in SCHEMA]


def field_names(section_type: type) -> tuple[str, ...]:
    """Names of the fields of one section dataclass (for docs and tests)."""
    return tuple(f.name for f in fields(section_type))

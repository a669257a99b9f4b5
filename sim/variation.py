"""Plant, ocean and sensor variation as data: the sea and the vehicle a mission is flown against.

The flight software's own constants never change (that is the point: a real vehicle does not know how far
its hydrodynamics, its trim or the current differ from its model). A plant file::

    [scale]                      # multipliers, default 1.0
    hydro_longitudinal = 0.7     # K_D0, K_D, K_L0, K_L, K_M0, K_M, K_q (drag, lift, pitch moment)
    hydro_lateral = 1.0          # K_beta, K_MR, K_p, K_MY, K_r (side force, roll and yaw moments)
    added_mass = 1.0             # M_f, I_f, N_vdot, Z_qdot
    inertia = 1.0                # I_rb, I_mr0
    actuator_rate = 1.0          # rate limits: shifter speed, rotator rate, pump and bleed rates
    actuator_lag = 1.0           # actuator time constants
    sensor_noise = 1.0           # every sensor noise standard deviation
    [offset]                     # additive, default 0
    buoyancy_kg = 0.0            # net weight: + heavier (the hull displaces buoyancy_kg / 1025 m^3 less)
    mass_kg = 0.0                # fixed-mass error (at the fixed mass's centre)
    heading_bias_deg = 0.0       # compass bias
    depth_bias_m = 0.0           # pressure-sensor bias (1 dbar per metre)

An ocean file::

    [current]                    # replaces the default current (0.15 m/s at the surface decaying to 0.02)
    speed_mps = 0.2              # uniform at every depth ...
    toward_deg = 90.0            # ... flowing toward this bearing (clockwise from north)
    # or a depth profile: surface_mps, deep_mps, decay_depth_m (and toward_deg)
    [eddy]
    currents = true              # the seeded eddy's geostrophic swirl
    current_max_mps = 0.3        # peak swirl speed at its radius
    radius_m = 50000.0

A mission may carry the same tables as ``[plant.scale]``, ``[ocean.current]``, ...; ``duv run --plant FILE
--ocean FILE`` overrides them key by key, and a campaign's ``"plant.scale.hydro_lateral"`` factor overrides
both. Every value is validated: one :class:`ConfigError` naming the file and the field, before anything runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

from sim.ocean import OceanConfig
from sim.parameters import VehicleParams
from sim.sensors import SensorConfig
from userinput.errors import ConfigError
from userinput.keys import unknown_key

#: Reference density for the buoyancy offset [kg/m^3] (the hull's volume_ref is set at this density).
RHO_REF = 1025.0

#: table -> key -> (default, lo, hi, unit, what it means). The names are a contract (campaigns, tests).
PLANT_SCHEMA: dict[str, dict[str, tuple[float, float, float, str, str]]] = {
    "scale": {
        "hydro_longitudinal": (1.0, 0.1, 10.0, "x", "K_D0, K_D, K_L0, K_L, K_M0, K_M, K_q"),
        "hydro_lateral": (1.0, 0.1, 10.0, "x", "K_beta, K_MR, K_p, K_MY, K_r"),
        "added_mass": (1.0, 0.1, 10.0, "x", "M_f, I_f, N_vdot, Z_qdot"),
        "inertia": (1.0, 0.5, 2.0, "x", "I_rb, I_mr0"),
        "actuator_rate": (1.0, 0.1, 10.0, "x", "shifter speed, rotator rate, pump and bleed rates"),
        "actuator_lag": (1.0, 0.1, 100.0, "x", "actuator time constants"),
        "sensor_noise": (1.0, 0.0, 100.0, "x", "every sensor noise standard deviation"),
    },
    "offset": {
        "buoyancy_kg": (0.0, -2.0, 2.0, "kg", "net weight added (+ heavier)"),
        "mass_kg": (0.0, -20.0, 20.0, "kg", "fixed-mass error"),
        "heading_bias_deg": (0.0, -30.0, 30.0, "deg", "compass bias"),
        "depth_bias_m": (0.0, -10.0, 10.0, "m", "pressure-sensor bias"),
    },
}

#: table -> key -> (lo, hi, unit, what it means); every key optional (absent: the default ocean's value).
OCEAN_SCHEMA: dict[str, dict[str, tuple[float, float, str, str]]] = {
    "current": {
        "speed_mps": (0.0, 3.0, "m/s", "uniform current at every depth"),
        "surface_mps": (0.0, 3.0, "m/s", "depth profile: speed at the surface"),
        "deep_mps": (0.0, 3.0, "m/s", "depth profile: speed at depth"),
        "decay_depth_m": (1.0, 10_000.0, "m", "depth profile: e-folding depth"),
        "toward_deg": (-360.0, 360.0, "deg", "direction the current flows toward, clockwise from north"),
    },
    "eddy": {
        "currents": (0.0, 1.0, "bool", "the eddy's geostrophic swirl on"),
        "current_max_mps": (0.0, 3.0, "m/s", "peak swirl speed, at the radius"),
        "radius_m": (1_000.0, 500_000.0, "m", "e-folding radius"),
        "displacement_m": (0.0, 100.0, "m", "isotherm displacement at the centre"),
        "decay_depth_m": (50.0, 10_000.0, "m", "e-folding depth of the vertical structure"),
        "drift_speed_mps": (0.0, 1.0, "m/s", "drift speed (direction seeded)"),
        "north_m": (-1e6, 1e6, "m", "initial centre north of the origin (with east_m; default seeded)"),
        "east_m": (-1e6, 1e6, "m", "initial centre east of the origin (with north_m)"),
        "polarity": (0.0, 0.0, "choice", "warm, cold or random (seeded)"),
    },
    "tide": {  # the internal tide (M2-like plane wave)
        "amplitude_m": (0.0, 50.0, "m", "isotherm heave amplitude at the peak depth"),
        "period_s": (600.0, 1e6, "s", "period (default M2, 44712 s)"),
        "wavelength_m": (500.0, 1e6, "m", "wavelength (direction seeded)"),
        "peak_depth_m": (10.0, 2_000.0, "m", "depth of the mode-1-like peak (both waves)"),
    },
    "wave": {  # the second, shorter internal wave
        "amplitude_m": (0.0, 50.0, "m", "isotherm heave amplitude at the peak depth"),
        "period_s": (600.0, 1e6, "s", "period (default 10800 s)"),
        "wavelength_m": (500.0, 1e6, "m", "wavelength (direction seeded)"),
    },
    "stratification": {
        "profile": (0.0, 0.0, "choice", "the background T(z), S(z): south_china_sea or sargasso_sea"),
    },
}
#: The allowed values of the ``choice`` keys of :data:`OCEAN_SCHEMA`.
OCEAN_CHOICES: dict[tuple[str, str], tuple[str, ...]] = {
    ("eddy", "polarity"): ("warm", "cold", "random"),
    ("stratification", "profile"): ("south_china_sea", "sargasso_sea"),
}
#: (table, key) of :data:`OCEAN_SCHEMA` -> the :class:`OceanConfig` field it sets (current and the eddy's
#: swirl are mapped in :meth:`Variation.ocean_config` by hand: a uniform speed sets two fields).
_OCEAN_FIELDS: dict[tuple[str, str], str] = {
    ("eddy", "displacement_m"): "eddy_displacement_m",
    ("eddy", "decay_depth_m"): "eddy_decay_depth_m",
    ("eddy", "drift_speed_mps"): "eddy_drift_speed_mps",
    ("eddy", "north_m"): "eddy_north_m",
    ("eddy", "east_m"): "eddy_east_m",
    ("eddy", "polarity"): "eddy_polarity",
    ("tide", "amplitude_m"): "internal_wave_amplitude_m",
    ("tide", "period_s"): "internal_wave_period_s",
    ("tide", "wavelength_m"): "internal_wave_wavelength_m",
    ("tide", "peak_depth_m"): "internal_wave_peak_depth_m",
    ("wave", "amplitude_m"): "internal_wave2_amplitude_m",
    ("wave", "period_s"): "internal_wave2_period_s",
    ("wave", "wavelength_m"): "internal_wave2_wavelength_m",
    ("stratification", "profile"): "profile",
}


def _number(source: str, field: str, v: Any, lo: float, hi: float, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or not lo <= v <= hi:
        raise ConfigError(source, field, f"must be a number in [{lo:g}, {hi:g}] {unit} (got {v!r})"[:200])
    return float(v)


def _tables(raw: Any, source: str, prefix: str, allowed: tuple[str, ...]) -> dict[str, dict[str, Any]]:
    if not isinstance(raw, Mapping):
        raise ConfigError(source, prefix or "-", "must be a table")
    out: dict[str, dict[str, Any]] = {}
    for name, table in raw.items():
        field = f"{prefix}{name}"
        if name not in allowed:
            raise unknown_key(source, field, str(name), allowed, "table")
        if not isinstance(table, Mapping):
            raise ConfigError(source, field, "must be a table")
        out[str(name)] = dict(table)
    return out


def validate_plant(raw: Any, source: str, prefix: str = "") -> dict[str, dict[str, float]]:
    """Check a plant document (``[scale]``, ``[offset]``); returns only the keys it sets."""
    out: dict[str, dict[str, float]] = {}
    for table, values in _tables(raw, source, prefix, tuple(PLANT_SCHEMA)).items():
        schema = PLANT_SCHEMA[table]
        for key, v in values.items():
            field = f"{prefix}{table}.{key}"
            if key not in schema:
                raise unknown_key(source, field, str(key), schema)
            _, lo, hi, unit, _ = schema[key]
            out.setdefault(table, {})[key] = _number(source, field, v, lo, hi, unit)
    return out


def validate_ocean(raw: Any, source: str, prefix: str = "") -> dict[str, dict[str, float | bool | str]]:
    """Check an ocean document (``[current]``, ``[eddy]``, ``[tide]``, ``[wave]``, ``[stratification]``);
    returns only the keys it sets."""
    out: dict[str, dict[str, float | bool | str]] = {}
    for table, values in _tables(raw, source, prefix, tuple(OCEAN_SCHEMA)).items():
        schema = OCEAN_SCHEMA[table]
        for key, v in values.items():
            field = f"{prefix}{table}.{key}"
            if key not in schema:
                raise unknown_key(source, field, str(key), schema)
            lo, hi, unit, _ = schema[key]
            if unit == "choice":
                allowed = OCEAN_CHOICES[(table, key)]
                if v not in allowed:
                    raise ConfigError(source, field, f"must be one of {', '.join(allowed)} (got {v!r})"[:200])
                out.setdefault(table, {})[key] = v
            elif unit == "bool":
                if not isinstance(v, bool):
                    raise ConfigError(source, field, f"must be true or false (got {v!r})"[:200])
                out.setdefault(table, {})[key] = v
            else:
                out.setdefault(table, {})[key] = _number(source, field, v, lo, hi, unit)
    eddy = out.get("eddy", {})
    if ("north_m" in eddy) != ("east_m" in eddy):
        given, other = ("north_m", "east_m") if "north_m" in eddy else ("east_m", "north_m")
        raise ConfigError(source, f"{prefix}eddy.{given}", f"must be given with eddy.{other} (the centre)")
    cur = out.get("current", {})
    if "speed_mps" in cur and ({"surface_mps", "deep_mps", "decay_depth_m"} & set(cur)):
        raise ConfigError(
            source, f"{prefix}current.speed_mps", "give speed_mps (uniform) or the depth profile, not both"
        )
    return out


def _merge(*docs: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for doc in docs:
        for table, values in doc.items():
            out.setdefault(table, {}).update(values)
    return out


@dataclass(frozen=True)
class Variation:
    """A validated plant + ocean variation (only the keys that were set; the rest take their defaults)."""

    plant: Mapping[str, Mapping[str, float]]
    ocean: Mapping[str, Mapping[str, float | bool | str]]

    @classmethod
    def none(cls) -> Variation:
        """The nominal plant in the default ocean."""
        return cls(plant={}, ocean={})

    @classmethod
    def combine(cls, *layers: Variation) -> Variation:
        """Later layers override earlier ones key by key (mission tables, then files, then campaign)."""
        return cls(
            plant=_merge(*(v.plant for v in layers)),
            ocean=_merge(*(v.ocean for v in layers)),
        )

    def plant_value(self, table: str, key: str) -> float:
        """One plant knob, its default when not set."""
        return float(self.plant.get(table, {}).get(key, PLANT_SCHEMA[table][key][0]))

    def resolved(self) -> dict[str, Any]:
        """Every plant knob with its value, and the ocean keys that were set (for summary.json)."""
        plant = {t: {k: self.plant_value(t, k) for k in keys} for t, keys in PLANT_SCHEMA.items()}
        return {"plant": plant, "ocean": {t: dict(v) for t, v in self.ocean.items()}}

    # ------------------------------------------------------------------ applied to the simulation
    def vehicle(self, base: VehicleParams) -> VehicleParams:
        """``base`` with the scales and offsets applied (the base is returned as is when nothing is set)."""
        if not self.plant:
            return base
        s = self.plant_value
        lon, lat = s("scale", "hydro_longitudinal"), s("scale", "hydro_lateral")
        am, inertia = s("scale", "added_mass"), s("scale", "inertia")
        rate, lag = s("scale", "actuator_rate"), s("scale", "actuator_lag")
        h = base.hydro
        hydro = replace(
            h,
            K_D0=h.K_D0 * lon,
            K_D=h.K_D * lon,
            K_L0=h.K_L0 * lon,
            K_L=h.K_L * lon,
            K_M0=h.K_M0 * lon,
            K_M=h.K_M * lon,
            K_q=h.K_q * lon,
            K_beta=h.K_beta * lat,
            K_MR=h.K_MR * lat,
            K_p=h.K_p * lat,
            K_MY=h.K_MY * lat,
            K_r=h.K_r * lat,
        )
        a = base.added_mass
        added = replace(
            a,
            M_f=_scaled(a.M_f, am),
            I_f=_scaled(a.I_f, am),
            N_vdot=a.N_vdot * am,
            Z_qdot=a.Z_qdot * am,
        )
        m = base.mass
        mass = replace(
            m,
            m_rb=m.m_rb + s("offset", "mass_kg"),
            I_rb=_scaled(m.I_rb, inertia),
            I_mr0=_scaled(m.I_mr0, inertia),
        )
        hull = replace(base.hull, volume_ref=base.hull.volume_ref - s("offset", "buoyancy_kg") / RHO_REF)
        e = base.buoyancy_engine
        engine = replace(
            e,
            pump_rate_surface=e.pump_rate_surface * rate,
            pump_rate_rated=e.pump_rate_rated * rate,
            bleed_rate=e.bleed_rate * rate,
            time_constant=e.time_constant * lag,
        )
        shifter = replace(
            base.shifter,
            speed_max=base.shifter.speed_max * rate,
            time_constant=base.shifter.time_constant * lag,
        )
        rotator = replace(
            base.rotator,
            rate_max=base.rotator.rate_max * rate,
            time_constant=base.rotator.time_constant * lag,
        )
        return replace(
            base,
            source=f"{base.source} (varied)",
            hydro=hydro,
            added_mass=added,
            mass=mass,
            hull=hull,
            buoyancy_engine=engine,
            shifter=shifter,
            rotator=rotator,
        )

    def sensor_config(self, base: SensorConfig | None = None) -> SensorConfig:
        """Sensor noise scaled and biases added."""
        cfg = base if base is not None else SensorConfig()
        noise = self.plant_value("scale", "sensor_noise")
        changes: dict[str, float] = {
            f.name: getattr(cfg, f.name) * noise for f in fields(cfg) if "_noise" in f.name and noise != 1.0
        }
        heading_bias = self.plant_value("offset", "heading_bias_deg")
        depth_bias = self.plant_value("offset", "depth_bias_m")
        if heading_bias:
            changes["ahrs_heading_bias_rad"] = cfg.ahrs_heading_bias_rad + math.radians(heading_bias)
        if depth_bias:
            changes["pressure_bias_dbar"] = cfg.pressure_bias_dbar + depth_bias
        return replace(cfg, **changes) if changes else cfg

    def ocean_config(self, base: OceanConfig | None = None) -> OceanConfig:
        """The ocean with the current and eddy settings applied."""
        cfg = base if base is not None else OceanConfig()
        cur, eddy = self.ocean.get("current", {}), self.ocean.get("eddy", {})
        changes: dict[str, Any] = {}
        if "speed_mps" in cur:
            speed = float(cur["speed_mps"])
            changes.update(current_surface_mps=speed, current_deep_mps=speed, currents=speed > 0.0)
        for key, name in (
            ("surface_mps", "current_surface_mps"),
            ("deep_mps", "current_deep_mps"),
            ("decay_depth_m", "current_decay_depth_m"),
            ("toward_deg", "current_toward_deg"),
        ):
            if key in cur:
                changes[name] = float(cur[key])
        if {"surface_mps", "deep_mps"} & set(cur):
            changes["currents"] = True
        for key, name in (
            ("currents", "eddy_currents"),
            ("current_max_mps", "eddy_current_max_mps"),
            ("radius_m", "eddy_radius_m"),
        ):
            if key in eddy:
                changes[name] = eddy[key]
        for (table, key), name in _OCEAN_FIELDS.items():
            if key in self.ocean.get(table, {}):
                changes[name] = self.ocean[table][key]
        return replace(cfg, **changes) if changes else cfg


def _scaled(v: tuple[float, float, float], k: float) -> tuple[float, float, float]:
    return (v[0] * k, v[1] * k, v[2] * k)


def load_variation(plant_path: str | None, ocean_path: str | None) -> Variation:
    """The variation in a ``--plant`` and an ``--ocean`` file (either may be None)."""
    from userinput.toml_file import read_toml

    plant = validate_plant(read_toml(plant_path), plant_path) if plant_path else {}
    ocean = validate_ocean(read_toml(ocean_path), ocean_path) if ocean_path else {}
    return Variation(plant=plant, ocean=ocean)


def from_mission_tables(raw: Mapping[str, Any], source: str) -> Variation:
    """The ``[plant]`` / ``[ocean]`` tables of a parsed mission document (fields named ``plant.scale...``)."""
    plant = validate_plant(raw["plant"], source, "plant.") if "plant" in raw else {}
    ocean = validate_ocean(raw["ocean"], source, "ocean.") if "ocean" in raw else {}
    return Variation(plant=plant, ocean=ocean)


def from_overrides(values: Mapping[str, Any], source: str) -> Variation:
    """Dotted keys (``"plant.scale.hydro_lateral" = 0.7``, ``"ocean.current.speed_mps"``) as a variation."""
    plant: dict[str, dict[str, Any]] = {}
    ocean: dict[str, dict[str, Any]] = {}
    for dotted, v in values.items():
        parts = dotted.split(".")
        if len(parts) != 3 or parts[0] not in ("plant", "ocean"):
            raise ConfigError(source, dotted, "must be plant.<table>.<key> or ocean.<table>.<key>")
        (plant if parts[0] == "plant" else ocean).setdefault(parts[1], {})[parts[2]] = v
    return Variation(
        plant=validate_plant(plant, source, "plant.") if plant else {},
        ocean=validate_ocean(ocean, source, "ocean.") if ocean else {},
    )

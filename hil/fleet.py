"""Fleet files and one vehicle of a fleet: N vehicles, each its own lockstep Harness, in one ocean.

A fleet file (TOML) lists the vehicles::

    name = "network_trial"
    seed = 7                       # the ocean (and sensor-noise) seed shared by every vehicle
    max_duration_s = 604800.0      # optional: cut every vehicle's run here
    [rates]                        # optional: MAVLink stream rates [Hz] (StreamRates fields)
    attitude_hz = 0.1
    [ocean.eddy]                   # optional: the one ocean every vehicle flies in (a mission's [ocean]
    radius_m = 20000.0             # tables, sim/variation.py OCEAN_SCHEMA; written to the run's ocean.json)
    [[vehicle]]
    system_id = 1                  # MAVLink system id (1..255, unique)
    name = "DUV1"
    mission = "duv1_week.toml"     # relative to the fleet file
    lat_deg = 18.0                 # start position (the GPS origin is 18 N 116 E)
    lon_deg = 116.0

The vehicles do not interact (no acoustic link, no collision model), and the ocean is a deterministic function
of (seed, position, time), so running them one after another or in parallel processes gives the same data
as a true co-simulation. Each vehicle's sensor noise is seeded with ``seed + system_id`` so that two vehicles
do not draw identical noise. :mod:`tools.run_fleet` runs the vehicles with their ground link and writes the
run directory; this module is the part that needs no ground station.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import RecordType, read_records
from firmware_py.mavlink.endpoint import StreamRates
from hil.geodesy import xy_from_latlon
from hil.harness import Harness, RunConfig
from sim.ocean_config import OceanConfig
from sim.plant import InitialCondition
from sim.sensors import SensorConfig
from sim.variation import Variation, validate_ocean
from userinput.errors import ConfigError
from userinput.keys import unknown_key
from userinput.toml_file import read_toml

#: Columns of ``ctd.csv`` in order (SI units; depth positive down; simulated seconds since the start).
#: The position is what the vehicle reported with the sample (``position_estimated`` 0: a GPS fix at the
#: surface, 1: dead reckoning underwater); ``position_error_m`` is its horizontal distance from the plant's
#: true position at that time, which only a simulation can know.
CTD_COLUMNS: tuple[str, ...] = (
    "system_id",
    "t_s",
    "x_m",
    "y_m",
    "lat_deg",
    "lon_deg",
    "pressure_dbar",
    "temperature_c",
    "conductivity_s_per_m",
    "depth_m",
    "position_estimated",
    "position_error_m",
)
_CTD_FMT = ("%d", "%.1f", "%.2f", "%.2f", "%.7f", "%.7f", "%.3f", "%.5f", "%.6f", "%.3f", "%d", "%.2f")
#: Vehicle names become Rerun entity paths (/fleet/<name>/...) and file names.
_NAME = re.compile(r"[A-Za-z0-9_-]{1,32}")
_VEHICLE_KEYS = ("system_id", "name", "mission", "lat_deg", "lon_deg")
_TOP_KEYS = ("name", "description", "seed", "max_duration_s", "rates", "ocean", "vehicle")
#: MAVLink stream rates of a fleet run unless the fleet file says otherwise: a week at the bench defaults
#: (about 12 messages a second) would be a 300 MB telemetry log per vehicle; CTD samples always go, each one.
FLEET_RATES = StreamRates(
    heartbeat_hz=0.1,
    attitude_hz=0.1,
    global_position_int_hz=0.1,
    scaled_pressure_hz=0.0,
    sys_status_hz=0.02,
    battery_status_hz=0.02,
    mission_current_hz=0.02,
    duv_mode_detail_hz=0.1,
    duv_actuator_state_hz=0.1,
    duv_sched_stats_hz=0.01,
)


@dataclass(frozen=True)
class FleetVehicle:
    """One vehicle of a fleet."""

    system_id: int
    name: str
    mission_path: str
    lat_deg: float
    lon_deg: float


@dataclass(frozen=True)
class FleetConfig:
    """A validated fleet file."""

    name: str
    seed: int
    vehicles: tuple[FleetVehicle, ...]
    max_duration_s: float | None
    source: str
    rates: StreamRates = FLEET_RATES
    origin_lat_deg: float = SensorConfig().gps_origin_lat_deg
    origin_lon_deg: float = SensorConfig().gps_origin_lon_deg
    #: The fleet file's ``[ocean]`` tables (validated; only the keys it sets): one ocean for every vehicle.
    ocean: Mapping[str, Mapping[str, float | bool | str]] = field(default_factory=dict)

    def ocean_config(self) -> OceanConfig:
        """The ocean every vehicle flies in and ``duv fields`` scores against (the seed places it)."""
        return Variation(plant={}, ocean=self.ocean).ocean_config()

    def start_xy_m(self, v: FleetVehicle) -> tuple[float, float]:
        """The vehicle's start position north/east of the GPS origin [m] (local tangent plane)."""
        x, y = xy_from_latlon(v.lat_deg, v.lon_deg, self.origin_lat_deg, self.origin_lon_deg)
        return float(x), float(y)


def position_error_summary(error_m: np.ndarray, dead_reckoned: np.ndarray) -> dict[str, float | int | None]:
    """Median / p95 / max of ctd.csv's ``position_error_m``, apart for GPS fixes and dead reckoning [m]."""

    def pct(x: np.ndarray, q: float) -> float | None:
        return round(float(np.percentile(x, q)), 2) if x.size else None

    return {
        "dead_reckoned_samples": int(dead_reckoned.sum()),
        "gps_median": pct(error_m[~dead_reckoned], 50),
        "dead_reckoned_median": pct(error_m[dead_reckoned], 50),
        "dead_reckoned_p95": pct(error_m[dead_reckoned], 95),
        "max": pct(error_m, 100),
    }


def is_fleet_file(path: str) -> bool:
    """True when ``path`` parses as TOML with ``[[vehicle]]`` tables (a fleet, not a mission)."""
    try:
        return isinstance(read_toml(path).get("vehicle"), list)
    except ConfigError:
        return False


def _number(src: str, field: str, value: object, lo: float, hi: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= float(value) <= hi:
        raise ConfigError(src, field, f"must be a number in [{lo:g}, {hi:g}] {unit} (got {value!r})")
    return float(value)


def load_fleet(path: str) -> FleetConfig:
    """Parse and validate a fleet file (and every vehicle's mission file)."""
    data = read_toml(path)
    for key in data:
        if key not in _TOP_KEYS:
            raise unknown_key(path, key, key, _TOP_KEYS)
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(path, "name", "must be a non-empty string")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
        raise ConfigError(path, "seed", f"must be an integer in [0, 2^31) (got {seed!r})")
    max_dur = data.get("max_duration_s")
    if max_dur is not None:
        max_dur = _number(path, "max_duration_s", max_dur, 1.0, 1e8, "s")
    raw_rates = data.get("rates", {})
    if not isinstance(raw_rates, dict):
        raise ConfigError(path, "rates", "must be a table of stream rates [Hz]")
    rates = StreamRates.from_mapping({**asdict(FLEET_RATES), **raw_rates}, f"{path} [rates]")
    ocean = validate_ocean(data["ocean"], path, "ocean.") if "ocean" in data else {}
    raw = data.get("vehicle")
    if not isinstance(raw, list) or not raw:
        raise ConfigError(path, "vehicle", "must list at least one [[vehicle]]")
    base = Path(path).parent
    vehicles: list[FleetVehicle] = []
    for i, v in enumerate(raw):
        f = f"vehicle[{i}]"
        if not isinstance(v, dict):
            raise ConfigError(path, f, "must be a table")
        for key in v:
            if key not in _VEHICLE_KEYS:
                raise unknown_key(path, f"{f}.{key}", key, _VEHICLE_KEYS)
        for key in _VEHICLE_KEYS:
            if key not in v:
                raise ConfigError(path, f"{f}.{key}", "is required")
        sid = v["system_id"]
        if isinstance(sid, bool) or not isinstance(sid, int) or not 1 <= sid <= 255:
            raise ConfigError(path, f"{f}.system_id", f"must be an integer in [1, 255] (got {sid!r})")
        if any(o.system_id == sid for o in vehicles):
            raise ConfigError(path, f"{f}.system_id", f"must be unique ({sid} is used twice)")
        if not isinstance(v["name"], str) or not _NAME.fullmatch(v["name"]):
            raise ConfigError(path, f"{f}.name", f"must be 1-32 letters, digits, _ or - (got {v['name']!r})")
        if any(o.name == v["name"] for o in vehicles):
            raise ConfigError(path, f"{f}.name", f"must be unique ({v['name']} is used twice)")
        if not isinstance(v["mission"], str):
            raise ConfigError(path, f"{f}.mission", "must be a path (string) to a mission file")
        mission_path = (
            str((base / v["mission"]).resolve()) if not Path(v["mission"]).is_absolute() else v["mission"]
        )
        load_mission(mission_path)  # validate now: one clear error before anything runs
        if "ocean" in read_toml(mission_path):
            # the vehicles share one ocean (and duv fields scores one truth): it is the fleet's to set
            raise ConfigError(
                mission_path, "ocean", f"a fleet's vehicles share one ocean: set it in {path} [ocean]"
            )
        lat = _number(path, f"{f}.lat_deg", v["lat_deg"], -80.0, 80.0, "deg")
        lon = _number(path, f"{f}.lon_deg", v["lon_deg"], -180.0, 360.0, "deg")
        vehicles.append(FleetVehicle(sid, v["name"], mission_path, lat, lon))
    cfg = FleetConfig(name, seed, tuple(vehicles), max_dur, path, rates, ocean=ocean)
    cfg.ocean_config()  # the combination is checked too (OceanConfig's own ranges)
    for v in vehicles:
        x, y = cfg.start_xy_m(v)
        if math.hypot(x, y) > 500_000.0:
            raise ConfigError(
                path, f"vehicle {v.name}", "must start within 500 km of the origin (18 N 116 E)"
            )
    return cfg


def onboard_ctd_times(h: Harness) -> np.ndarray:
    """Times [s] of the CTD samples the finished run's firmware wrote to its onboard log (in-process only)."""
    assert h.onboard_log is not None, "in-process topology only"
    records, _ = read_records(h.onboard_log.getvalue())
    return np.array([r.fields[0] for r in records if r.type is RecordType.CTD], dtype=float)


def write_ctd_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Write ``ctd.csv`` from column arrays keyed by :data:`CTD_COLUMNS`."""
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in CTD_COLUMNS])
    np.savetxt(path, data, delimiter=",", header=",".join(CTD_COLUMNS), comments="", fmt=list(_CTD_FMT))


def vehicle_harness(
    cfg: FleetConfig,
    v: FleetVehicle,
    *,
    max_duration_s: float | None = None,
    quiet: bool = False,
    step_hooks: Sequence[Callable[[Harness], None]] = (),
    bus: str = "lockstep",
) -> Harness:
    """The lockstep harness of one vehicle: its mission, start position, own sensor noise, shared ocean."""
    x0, y0 = cfg.start_xy_m(v)

    def progress(t_s: float, mode: str) -> None:
        if t_s % 3600.0 < 1.0:  # once an hour of simulated time
            print(f"[fleet] {v.name} t = {t_s / 3600.0:6.1f} h  mode {mode}", file=sys.stderr, flush=True)

    limit = max_duration_s if max_duration_s is not None else cfg.max_duration_s
    h = Harness(
        RunConfig(
            mission=load_mission(v.mission_path),
            seed=cfg.seed,
            initial=InitialCondition(x_m=x0, y_m=y0),
            max_duration_s=limit,
            can_log=None,
            progress=None if quiet else progress,
            step_hooks=list(step_hooks),
            bus=bus,
            variation=Variation(plant={}, ocean=cfg.ocean),
        )
    )
    # the ocean is shared (cfg.seed, cfg.ocean); the sensor noise is the vehicle's own
    h.sensors = type(h.sensors)(seed=cfg.seed + v.system_id)
    h.plant.sensors = h.sensors
    h.plant_node.sensors = h.sensors
    return h


def vehicle_summary(h: Harness, v: FleetVehicle, wall_s: float) -> dict[str, Any]:
    """What fleet.json says about one finished vehicle run."""
    depth = h.trace.col("depth_m")
    return {
        "system_id": v.system_id,
        "name": v.name,
        "mission": v.mission_path,
        "start_lat_deg": v.lat_deg,
        "start_lon_deg": v.lon_deg,
        "sim_time_s": h.plant.t_s,
        "wall_time_s": wall_s,
        "rtf": h.plant.t_s / wall_s if wall_s > 0.0 else math.inf,
        "end_reason": h.end_reason,
        "onboard_ctd_samples": int(onboard_ctd_times(h).size),
        "max_depth_m": float(depth.max()) if depth.size else 0.0,
        "modes": h.modes,
        "events": [e for e in h.events if e["severity"] not in ("info", "debug")][:200],
    }

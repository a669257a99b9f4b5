"""Fleet runs: N vehicles, each its own lockstep Harness (own virtual CAN bus and firmware), in one ocean.

A fleet file (TOML) lists the vehicles::

    name = "network_trial"
    seed = 7                       # the ocean (and sensor-noise) seed shared by every vehicle
    max_duration_s = 604800.0      # optional: cut every vehicle's run here
    [[vehicle]]
    system_id = 1                  # MAVLink system id (1..255, unique)
    name = "DUV1"
    mission = "duv1_week.toml"     # relative to the fleet file
    lat_deg = 18.0                 # start position (the GPS origin is 18 N 116 E)
    lon_deg = 116.0

The vehicles do not interact (no acoustic link, no collision model), and the ocean is a deterministic function
of (seed, position, time), so running them one after another or in parallel processes gives the same data
as a true co-simulation. Each vehicle's sensor noise is seeded with ``seed + system_id`` so that two vehicles
do not draw identical noise.

Outputs in the run directory (written to a temporary directory, moved into place when complete):
``ctd.csv`` (every vehicle's CTD samples, :data:`CTD_COLUMNS`), ``fleet.json`` (seed, origin, per-vehicle
summary: samples, simulated and wall time, real-time factor, end reason, events), ``trace_<id>.csv`` (the
1 Hz truth track). CTD positions are the plant's true track interpolated at the sample time.
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import tempfile
import time
import tomllib
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from firmware_py.mission import load_mission
from firmware_py.onboard_log import RecordType, read_records
from hil.harness import Harness, RunConfig
from protocol.errors import ConfigError
from sim.plant import InitialCondition
from sim.sensors import EARTH_RADIUS_M, SensorConfig

#: Columns of ``ctd.csv`` in order (SI units; depth positive down; simulated seconds since the start).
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
)
_CTD_FMT = ("%d", "%.1f", "%.2f", "%.2f", "%.7f", "%.7f", "%.3f", "%.5f", "%.6f", "%.3f")
_VEHICLE_KEYS = ("system_id", "name", "mission", "lat_deg", "lon_deg")
_TOP_KEYS = ("name", "description", "seed", "max_duration_s", "vehicle")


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
    origin_lat_deg: float = SensorConfig().gps_origin_lat_deg
    origin_lon_deg: float = SensorConfig().gps_origin_lon_deg

    def start_xy_m(self, v: FleetVehicle) -> tuple[float, float]:
        """The vehicle's start position north/east of the GPS origin [m] (local tangent plane)."""
        x = math.radians(v.lat_deg - self.origin_lat_deg) * EARTH_RADIUS_M
        y = (
            math.radians(v.lon_deg - self.origin_lon_deg)
            * EARTH_RADIUS_M
            * math.cos(math.radians(self.origin_lat_deg))
        )
        return x, y


def is_fleet_file(path: str) -> bool:
    """True when ``path`` parses as TOML with ``[[vehicle]]`` tables (a fleet, not a mission)."""
    try:
        with open(path, "rb") as fh:
            return isinstance(tomllib.load(fh).get("vehicle"), list)
    except (OSError, tomllib.TOMLDecodeError):
        return False


def _number(src: str, field: str, value: object, lo: float, hi: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= float(value) <= hi:
        raise ConfigError(src, field, f"must be a number in [{lo:g}, {hi:g}] {unit} (got {value!r})")
    return float(value)


def load_fleet(path: str) -> FleetConfig:
    """Parse and validate a fleet file (and every vehicle's mission file)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ConfigError(path, "file", f"cannot be read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(path, "toml", f"must be valid TOML ({exc})") from None
    for key in data:
        if key not in _TOP_KEYS:
            raise ConfigError(path, key, f"unknown key; allowed: {', '.join(_TOP_KEYS)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(path, "name", "must be a non-empty string")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
        raise ConfigError(path, "seed", f"must be an integer in [0, 2^31) (got {seed!r})")
    max_dur = data.get("max_duration_s")
    if max_dur is not None:
        max_dur = _number(path, "max_duration_s", max_dur, 1.0, 1e8, "s")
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
                raise ConfigError(path, f"{f}.{key}", f"unknown key; allowed: {', '.join(_VEHICLE_KEYS)}")
        for key in _VEHICLE_KEYS:
            if key not in v:
                raise ConfigError(path, f"{f}.{key}", "is required")
        sid = v["system_id"]
        if isinstance(sid, bool) or not isinstance(sid, int) or not 1 <= sid <= 255:
            raise ConfigError(path, f"{f}.system_id", f"must be an integer in [1, 255] (got {sid!r})")
        if any(o.system_id == sid for o in vehicles):
            raise ConfigError(path, f"{f}.system_id", f"must be unique ({sid} is used twice)")
        if not isinstance(v["name"], str) or not isinstance(v["mission"], str):
            raise ConfigError(path, f"{f}.name", "name and mission must be strings")
        mission_path = (
            str((base / v["mission"]).resolve()) if not Path(v["mission"]).is_absolute() else v["mission"]
        )
        load_mission(mission_path)  # validate now: one clear error before anything runs
        lat = _number(path, f"{f}.lat_deg", v["lat_deg"], -80.0, 80.0, "deg")
        lon = _number(path, f"{f}.lon_deg", v["lon_deg"], -180.0, 360.0, "deg")
        vehicles.append(FleetVehicle(sid, v["name"], mission_path, lat, lon))
    cfg = FleetConfig(name, seed, tuple(vehicles), max_dur, path)
    for v in vehicles:
        x, y = cfg.start_xy_m(v)
        if math.hypot(x, y) > 500_000.0:
            raise ConfigError(
                path, f"vehicle {v.name}", "must start within 500 km of the origin (18 N 116 E)"
            )
    return cfg


def harness_ctd(h: Harness, system_id: int, lat0_deg: float, lon0_deg: float) -> dict[str, np.ndarray]:
    """The CTD samples of a finished in-process run as :data:`CTD_COLUMNS` arrays (positions: the trace)."""
    assert h.onboard_log is not None, "in-process topology only"
    records, _ = read_records(h.onboard_log.getvalue())
    rows = np.array([r.fields for r in records if r.type is RecordType.CTD], dtype=float).reshape(-1, 5)
    t = rows[:, 0]
    tt = h.trace.col("t_s")
    x = np.interp(t, tt, h.trace.col("x_m"))
    y = np.interp(t, tt, h.trace.col("y_m"))
    return {
        "system_id": np.full(t.size, float(system_id)),
        "t_s": t,
        "x_m": x,
        "y_m": y,
        "lat_deg": lat0_deg + np.degrees(x / EARTH_RADIUS_M),
        "lon_deg": lon0_deg + np.degrees(y / (EARTH_RADIUS_M * math.cos(math.radians(lat0_deg)))),
        "pressure_dbar": rows[:, 3],
        "temperature_c": rows[:, 2],
        "conductivity_s_per_m": rows[:, 1],
        "depth_m": rows[:, 4],
    }


def write_ctd_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Write ``ctd.csv`` from column arrays keyed by :data:`CTD_COLUMNS`."""
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in CTD_COLUMNS])
    np.savetxt(path, data, delimiter=",", header=",".join(CTD_COLUMNS), comments="", fmt=list(_CTD_FMT))


def run_vehicle(
    cfg: FleetConfig, v: FleetVehicle, max_duration_s: float | None = None, quiet: bool = False
) -> dict[str, Any]:
    """Run one vehicle of the fleet; returns its CTD columns, trace and summary."""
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
        )
    )
    # the ocean is shared (cfg.seed); the sensor noise is the vehicle's own
    h.sensors = type(h.sensors)(seed=cfg.seed + v.system_id)
    h.plant.sensors = h.sensors
    h.plant_node.sensors = h.sensors
    t0 = time.perf_counter()
    try:
        h.run()
    finally:
        h.close()
    wall = time.perf_counter() - t0
    ctd = harness_ctd(h, v.system_id, cfg.origin_lat_deg, cfg.origin_lon_deg)
    depth = h.trace.col("depth_m")
    summary = {
        "system_id": v.system_id,
        "name": v.name,
        "mission": v.mission_path,
        "start_lat_deg": v.lat_deg,
        "start_lon_deg": v.lon_deg,
        "sim_time_s": h.plant.t_s,
        "wall_time_s": wall,
        "rtf": h.plant.t_s / wall if wall > 0.0 else math.inf,
        "end_reason": h.end_reason,
        "ctd_samples": int(ctd["t_s"].size),
        "max_depth_m": float(depth.max()) if depth.size else 0.0,
        "modes": h.modes,
        "events": [e for e in h.events if e["severity"] not in ("info", "debug")][:200],
    }
    trace = {k: h.trace.col(k).copy() for k in ("t_s", "x_m", "y_m", "depth_m", "mode")}
    return {"ctd": ctd, "trace": trace, "summary": summary}


def _run_vehicle_job(args: tuple[FleetConfig, FleetVehicle, float | None, bool]) -> dict[str, Any]:
    return run_vehicle(*args)


def run_fleet(
    cfg: FleetConfig,
    out_dir: Path,
    *,
    max_duration_s: float | None = None,
    workers: int = 1,
    quiet: bool = False,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run every vehicle (``workers`` processes at a time) and write the run directory; returns fleet.json."""
    t0 = time.perf_counter()
    jobs = [(cfg, v, max_duration_s, quiet) for v in cfg.vehicles]
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
            results = list(pool.map(_run_vehicle_job, jobs))
    else:
        results = [_run_vehicle_job(j) for j in jobs]
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        ctd = {c: np.concatenate([r["ctd"][c] for r in results]) for c in CTD_COLUMNS}
        write_ctd_csv(tmp / "ctd.csv", ctd)
        for r in results:
            tr = r["trace"]
            np.savetxt(
                tmp / f"trace_{r['summary']['system_id']}.csv",
                np.column_stack([tr[k] for k in tr]),
                delimiter=",",
                header=",".join(tr),
                comments="",
                fmt="%.3f",
            )
        sim_total = sum(r["summary"]["sim_time_s"] for r in results)
        wall = time.perf_counter() - t0
        meta = {
            "name": cfg.name,
            "fleet_file": cfg.source,
            "seed": cfg.seed,
            "origin_lat_deg": cfg.origin_lat_deg,
            "origin_lon_deg": cfg.origin_lon_deg,
            "position_source": "plant truth track (1 Hz) interpolated at each CTD sample time",
            "workers": workers,
            "wall_time_s": wall,
            "vehicle_sim_time_s": sim_total,
            "fleet_rtf": max(r["summary"]["sim_time_s"] for r in results) / wall if wall > 0 else math.inf,
            "ctd_samples": int(ctd["t_s"].size),
            "vehicles": [r["summary"] for r in results],
        }
        (tmp / "fleet.json").write_text(json.dumps(meta, indent=2) + "\n")
        if out_dir.exists():
            shutil.rmtree(out_dir)
        tmp.rename(out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    if log is not None:
        log(f"fleet {cfg.name}: {meta['ctd_samples']} CTD samples in {wall:.1f} s wall")
    return meta

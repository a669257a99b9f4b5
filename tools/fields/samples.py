"""CTD samples of a run directory: the file format, loading with validation, and TEOS-10 derived variables.

The fleet runner (:mod:`tools.run_fleet`) writes ``RUN_DIR/ctd.csv``, one row per CTD sample (0.5 Hz) with the
columns of :data:`CTD_COLUMNS`, from what its ground station received. ``lat_deg``/``lon_deg`` are the
position the vehicle sent with the sample (a GPS fix at the surface, its dead reckoning underwater), and
``x_m``/``y_m`` the same north/east of the GPS origin; ``position_error_m`` is that position's distance from
the plant's true one (the reconstruction does not use it). ``RUN_DIR/fleet.json`` carries the ocean seed and
the origin, so the truth can be rebuilt for scoring.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gsw
import numpy as np

from hil.fleet import CTD_COLUMNS as CTD_COLUMNS  # re-exported: the file format lives with its writer
from hil.fleet import write_ctd_csv as write_ctd_csv  # re-exported
from hil.geodesy import latlon_from_xy
from userinput.errors import ConfigError

#: Plausible ranges per column: a value outside is a corrupt file, not data.
_RANGES: dict[str, tuple[float, float, str]] = {
    "system_id": (1.0, 255.0, ""),
    "t_s": (-1.0, 1e8, "s"),
    "x_m": (-2e6, 2e6, "m"),
    "y_m": (-2e6, 2e6, "m"),
    "lat_deg": (-90.0, 90.0, "deg"),
    "lon_deg": (-180.0, 360.0, "deg"),
    "pressure_dbar": (-5.0, 12_000.0, "dbar"),
    "temperature_c": (-3.0, 40.0, "deg C"),
    "conductivity_s_per_m": (0.0, 10.0, "S/m"),
    "depth_m": (-5.0, 12_000.0, "m"),
    "position_estimated": (0.0, 1.0, ""),
    "position_error_m": (0.0, 1e7, "m"),
}


@dataclass
class CtdSamples:
    """Column arrays of CTD samples (all the same length), plus TEOS-10 variables from :func:`add_teos10`."""

    system_id: np.ndarray
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    pressure_dbar: np.ndarray
    temperature_c: np.ndarray
    conductivity_s_per_m: np.ndarray
    depth_m: np.ndarray
    position_estimated: np.ndarray  # 0: GPS fix, 1: dead reckoning
    position_error_m: np.ndarray  # distance of the reported position from the truth
    salinity_psu: np.ndarray | None = None  # practical salinity SP (gsw.SP_from_C)
    absolute_salinity_g_kg: np.ndarray | None = None  # SA
    conservative_temperature_c: np.ndarray | None = None  # CT

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t_s.size)

    def subset(self, mask: np.ndarray) -> CtdSamples:
        """The samples where ``mask`` is true (a copy)."""
        kw: dict[str, Any] = {}
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            kw[name] = None if v is None else v[mask]
        return CtdSamples(**kw)


@dataclass(frozen=True)
class RunMeta:
    """What the reconstruction needs to know about the run beyond the samples."""

    seed: int | None  # ocean seed (None: unknown, no truth scoring)
    origin_lat_deg: float
    origin_lon_deg: float
    vehicles: dict[int, str]  # system id -> name
    recording_id: str | None = None  # the run's Rerun recording (fleet.json), which fields.rrd joins


def add_teos10(s: CtdSamples) -> CtdSamples:
    """Fill practical salinity, absolute salinity and conservative temperature from C, T, p (TEOS-10)."""
    # gsw wants conductivity in mS/cm: 1 S/m = 10 mS/cm
    p = np.maximum(s.pressure_dbar, 0.0)
    sp = gsw.SP_from_C(s.conductivity_s_per_m * 10.0, s.temperature_c, p)
    sa = gsw.SA_from_SP(sp, p, s.lon_deg, s.lat_deg)
    ct = gsw.CT_from_t(sa, s.temperature_c, p)
    s.salinity_psu = np.asarray(sp, dtype=float)
    s.absolute_salinity_g_kg = np.asarray(sa, dtype=float)
    s.conservative_temperature_c = np.asarray(ct, dtype=float)
    return s


def load_ctd_csv(path: Path) -> CtdSamples:
    """Read and validate ``ctd.csv``; any problem is a :class:`ConfigError` naming the file and field."""
    src = str(path)
    if not path.is_file():
        raise ConfigError(src, "ctd.csv", "file not found: the run directory holds no CTD samples")
    with open(path, encoding="ascii", errors="replace") as fh:
        header = fh.readline().strip()
        body = fh.read()
    cols = [c.strip() for c in header.split(",")] if header else []
    if cols != list(CTD_COLUMNS):
        raise ConfigError(src, "header", f"must be {','.join(CTD_COLUMNS)} (got {header[:80]!r})")
    if not body.strip():
        raise ConfigError(src, "rows", "no CTD samples (the run recorded none)")
    try:
        data = np.loadtxt(body.splitlines(), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise ConfigError(src, "rows", f"must be {len(CTD_COLUMNS)} numbers per row ({exc})") from None
    if data.shape[1] != len(CTD_COLUMNS):
        raise ConfigError(src, "rows", f"must have {len(CTD_COLUMNS)} columns (got {data.shape[1]})")
    arrays: dict[str, np.ndarray] = {}
    for i, name in enumerate(CTD_COLUMNS):
        col = data[:, i]
        lo, hi, unit = _RANGES[name]
        bad = ~np.isfinite(col) | (col < lo) | (col > hi)
        if bad.any():
            row = int(np.argmax(bad)) + 2  # 1-based, after the header
            raise ConfigError(src, name, f"must be in [{lo:g}, {hi:g}] {unit} (row {row}: {col[bad][0]!r})")
        arrays[name] = col.copy()
    order = np.lexsort((arrays["t_s"], arrays["system_id"]))
    return CtdSamples(**{k: v[order] for k, v in arrays.items()})


#: Where ``duv fields`` takes the sample positions from.
POSITION_SOURCES = ("reported", "true")


def true_positions(run_dir: Path, s: CtdSamples, lat0_deg: float, lon0_deg: float) -> CtdSamples:
    """The samples moved to the plant's true positions, interpolated from ``trace_<id>.csv`` (1 Hz).

    Only a simulation has these; comparing a reconstruction from them with one from the reported positions
    measures what the vehicles' navigation error costs the fields.
    """
    x = s.x_m.copy()
    y = s.y_m.copy()
    for sid in np.unique(s.system_id).astype(int):
        path = run_dir / f"trace_{sid}.csv"
        if not path.is_file():
            raise ConfigError(
                str(path), "--positions true", "needs the run's truth track (a fleet run writes it)"
            )
        try:
            tr = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        except ValueError as exc:
            raise ConfigError(str(path), "rows", f"must be numbers ({exc})") from None
        if tr.shape[1] < 3 or tr.shape[0] < 2:
            raise ConfigError(str(path), "rows", "must hold t_s,x_m,y_m,... rows (at least two)")
        mine = s.system_id == sid
        x[mine] = np.interp(s.t_s[mine], tr[:, 0], tr[:, 1])
        y[mine] = np.interp(s.t_s[mine], tr[:, 0], tr[:, 2])
    out = s.subset(np.ones(s.n, dtype=bool))
    out.x_m, out.y_m = x, y
    out.lat_deg, out.lon_deg = latlon_from_xy(x, y, lat0_deg, lon0_deg)
    out.position_error_m = np.zeros(s.n)
    return out


def load_run(run_dir: Path, positions: str = "reported") -> tuple[CtdSamples, RunMeta]:
    """Load ``RUN_DIR/ctd.csv`` (required) and ``RUN_DIR/fleet.json`` (optional metadata).

    ``positions="true"`` replaces the reported positions with the truth track's (:func:`true_positions`).
    """
    if positions not in POSITION_SOURCES:
        raise ConfigError("--positions", positions, f"must be one of {', '.join(POSITION_SOURCES)}")
    if not run_dir.is_dir():
        raise ConfigError(str(run_dir), "RUN_DIR", "must be an existing run directory")
    samples = load_ctd_csv(run_dir / "ctd.csv")
    meta_path = run_dir / "fleet.json"
    seed: int | None = None
    lat0, lon0 = 18.0, 116.0
    vehicles: dict[int, str] = {}
    rec_id: str | None = None
    if meta_path.is_file():
        try:
            meta = json.loads(meta_path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(str(meta_path), "json", f"must be valid JSON ({exc})") from None
        raw_seed = meta.get("seed")
        if raw_seed is not None and (not isinstance(raw_seed, int) or isinstance(raw_seed, bool)):
            raise ConfigError(str(meta_path), "seed", f"must be an integer (got {raw_seed!r})")
        seed = raw_seed
        rec_id = meta.get("recording_id") if isinstance(meta.get("recording_id"), str) else None
        lat0 = float(meta.get("origin_lat_deg", lat0))
        lon0 = float(meta.get("origin_lon_deg", lon0))
        for v in meta.get("vehicles", []):
            vehicles[int(v["system_id"])] = str(v.get("name", f"duv{v['system_id']}"))
    for sid in np.unique(samples.system_id).astype(int):
        vehicles.setdefault(int(sid), f"duv{sid}")
    if not math.isfinite(lat0) or not math.isfinite(lon0):
        raise ConfigError(str(meta_path), "origin", "must be finite degrees")
    if positions == "true":
        samples = true_positions(run_dir, samples, lat0, lon0)
    return add_teos10(samples), RunMeta(seed, lat0, lon0, vehicles, rec_id)

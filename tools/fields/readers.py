"""Readers for CTD data that nobody here made: IOOS Glider DAC, OceanGliders OG1, Argo profile files, ctd.csv.

``duv fields`` takes a run directory (``ctd.csv`` + ``fleet.json``, :func:`tools.fields.samples.load_run`) or
data files; :func:`load_files` reads the files into the same :class:`~tools.fields.samples.CtdSamples` a
run gives, so binning, fitting, kriging and cross-validation run unchanged. Each file is one platform (its
name from the file's own metadata, else the file name); several files of the same platform are merged.

Formats (detected from the variables, not the file name):

* **IOOS Glider DAC 2.0** (NGDAC): ``time, lat, lon, pressure and/or depth, temperature, conductivity
  and/or salinity`` on the ``time`` dimension, each with an optional ``<name>_qc``; ``profile_id`` (one per
  file in a DAC profile file, or one per sample in an ERDDAP trajectory download) gives the casts. The
  ``latitude``/``longitude`` spellings of ERDDAP and pyglider are accepted too.
* **OceanGliders OG1** (OG 1.0): ``TIME, LATITUDE, LONGITUDE, PRES and/or DEPTH, TEMP, CNDC and/or PSAL``
  with ``<NAME>_QC``; casts from the turning points of the depth record (:mod:`tools.fields.profiles`).
* **Argo profile files** (GDAC ``<wmo>_prof.nc``): ``N_PROF x N_LEVELS`` ``PRES, TEMP, PSAL`` with ``_QC``
  and ``_ADJUSTED`` variants; a profile in ``DATA_MODE`` ``A`` or ``D`` is read from the adjusted values
  and their flags, one in ``R`` from the raw ones; ``JULD_QC`` and ``POSITION_QC`` must be good. Argo
  has no conductivity: it is derived from PSAL (TEOS-10).
* **ctd.csv** (this project's, :data:`tools.fields.samples.CTD_COLUMNS`), read as data: no truth scoring.

QC: a sample is kept when every flag it depends on is good: 1 or 2 (good, probably good) in every
format, and 0 (no QC performed) in the glider formats, whose real-time files are mostly unflagged; Argo's
real-time processing flags every value, so 0 is not good there. Samples above :data:`MIN_PRESSURE_DBAR`
(out of the water) and samples with a missing value are dropped. Units come from the CF ``units``
attribute (:func:`convert`): conductivity in S/m or mS/cm, pressure in dbar, bar or Pa, temperature in
degC or K, salinity in PSS-78 (``1``, ``1e-3``, ``psu``); depth without pressure becomes pressure by
TEOS-10 (``gsw.p_from_z``) and the other way round. Times are converted from their CF units to seconds
since :data:`EPOCH`, the epoch of every time this package writes (fields.nc, profiles.nc).

Any bad file (unreadable, unknown layout, a required variable missing, units not understood, no valid
sample left) is one :class:`~userinput.errors.ConfigError` naming the file and what is missing; nothing is
read from the others then, and the caller writes nothing.
"""

from __future__ import annotations

import datetime as dt
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gsw
import numpy as np

from hil.geodesy import xy_from_latlon
from tools.fields.profiles import split_casts
from tools.fields.samples import CTD_COLUMNS, CtdSamples, RunMeta, load_ctd_csv
from userinput.errors import ConfigError

#: Seconds since this instant are the ``t_s`` of every sample (the exports' epoch: a run's t = 0).
EPOCH = dt.datetime(2021, 4, 24, tzinfo=dt.UTC)
#: Samples at a lower pressure than this are out of the water (or at the surface, bobbing) and dropped.
MIN_PRESSURE_DBAR = 0.5
#: Flags counted good: Argo reference table 2 (and the NGDAC 2.0 template's, which copies it).
GOOD_FLAGS_ARGO = frozenset({1, 2})
GOOD_FLAGS_GLIDER = frozenset({0, 1, 2})  # 0 no QC performed: real-time glider files are mostly unflagged
FORMATS = ("ngdac", "og1", "argo", "ctd.csv")


@dataclass
class PlatformData:
    """One file's valid samples in physical units (before merging)."""

    path: Path
    fmt: str
    platform: str
    unix_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    pressure_dbar: np.ndarray
    temperature_c: np.ndarray
    salinity_psu: np.ndarray | None
    conductivity_s_per_m: np.ndarray | None
    profile: np.ndarray | None  # a cast key per sample (None: cast from the depth record's turning points)
    dropped: dict[str, int] = field(default_factory=dict)  # why samples went: count per reason


@dataclass
class DataInput:
    """What :func:`load_files` returns: the merged samples, their metadata and the casts if the files say."""

    samples: CtdSamples
    meta: RunMeta
    cast: np.ndarray  # cast number per sample (-1: none), numbered in (platform, time) order
    files: list[dict[str, Any]]  # per file: path, format, platform, samples kept, dropped by reason
    epoch: str = EPOCH.isoformat()


# --- units ----------------------------------------------------------------------------------------

_UNIT_FACTORS: dict[str, dict[str, float]] = {
    # to S/m
    "conductivity": {"s m-1": 1.0, "s/m": 1.0, "s.m-1": 1.0, "ms cm-1": 0.1, "ms/cm": 0.1, "mmho/cm": 0.1},
    # to dbar
    "pressure": {"dbar": 1.0, "decibar": 1.0, "db": 1.0, "bar": 10.0, "pa": 1e-4, "kpa": 0.1, "hpa": 0.01},
    "depth": {"m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0},
    "salinity": {"1": 1.0, "1e-3": 1.0, "0.001": 1.0, "psu": 1.0, "pss-78": 1.0, "pss78": 1.0, "": 1.0},
    "latitude": {"degrees_north": 1.0, "degree_north": 1.0, "degrees": 1.0, "degree_n": 1.0},
    "longitude": {"degrees_east": 1.0, "degree_east": 1.0, "degrees": 1.0, "degree_e": 1.0},
}
_CELSIUS = {"celsius", "degree_celsius", "degrees_celsius", "degc", "deg_c", "degrees_c", "degree_c", "°c"}
_KELVIN = {"k", "kelvin"}


def convert(values: np.ndarray, units: str | None, quantity: str, src: str, var: str) -> np.ndarray:
    """``values`` in the package's unit for ``quantity`` (S/m, dbar, m, PSS-78, degC, degrees)."""
    u = (units or "").strip().lower()
    if quantity == "temperature":
        if u in _CELSIUS:
            return values
        if u in _KELVIN:
            return values - 273.15
        raise ConfigError(src, f"{var}:units", f"must be a temperature unit (degC, K), got {units!r}")
    table = _UNIT_FACTORS[quantity]
    if u not in table:
        if quantity in ("latitude", "longitude") and u == "":
            return values
        allowed = ", ".join(sorted(k for k in table if k))
        raise ConfigError(src, f"{var}:units", f"must be one of {allowed} for {quantity}, got {units!r}")
    f = table[u]
    return values * f if f != 1.0 else values


_TIME_UNITS = re.compile(r"^\s*(\w+)\s+since\s+(.+?)\s*$", re.IGNORECASE)
_SECONDS_PER = {
    "second": 1.0,
    "seconds": 1.0,
    "sec": 1.0,
    "secs": 1.0,
    "s": 1.0,
    "minute": 60.0,
    "minutes": 60.0,
    "min": 60.0,
    "mins": 60.0,
    "hour": 3600.0,
    "hours": 3600.0,
    "hr": 3600.0,
    "hrs": 3600.0,
    "h": 3600.0,
    "day": 86400.0,
    "days": 86400.0,
    "d": 86400.0,
}
_GREGORIAN = {"", "standard", "gregorian", "proleptic_gregorian"}


def _parse_reference(text: str) -> dt.datetime | None:
    t = text.strip().upper().replace("UTC", "").replace("Z", "").strip()
    t = re.sub(r"\s*[+]00:?00$", "", t).strip()
    t = t.replace("T", " ")
    for fmt in ("%Y-%m-%d %H:%M:%S.%f", "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M", "%Y-%m-%d"):
        try:
            return dt.datetime.strptime(t, fmt).replace(tzinfo=dt.UTC)
        except ValueError:
            continue
    return None


def unix_seconds(
    values: np.ndarray, units: str | None, calendar: str | None, src: str, var: str
) -> np.ndarray:
    """CF time values (``<unit> since <date>``, a Gregorian calendar) as seconds since 1970-01-01 UTC.

    The reference date is parsed here (ISO 8601, UTC); only Gregorian calendars are accepted, since the
    others (360_day, noleap) are model calendars, not an instrument's.
    """
    m = _TIME_UNITS.match(units or "")
    if m is None or m.group(1).lower() not in _SECONDS_PER:
        raise ConfigError(src, f"{var}:units", f"must be CF time units '<unit> since <date>', got {units!r}")
    if (calendar or "").strip().lower() not in _GREGORIAN:
        raise ConfigError(src, f"{var}:calendar", f"must be a Gregorian calendar, got {calendar!r}")
    ref = _parse_reference(m.group(2))
    if ref is None:
        raise ConfigError(src, f"{var}:units", f"reference date must be ISO 8601, got {m.group(2)!r}")
    return values * _SECONDS_PER[m.group(1).lower()] + ref.timestamp()


# --- helpers over an open dataset -----------------------------------------------------------------


def _flags(raw: Any, missing: int = -1) -> np.ndarray:
    """QC flags as integers, from numeric or Argo's character flags; ``missing`` where none is given (a
    fill value, a blank)."""
    a = np.asarray(raw)
    if a.dtype.kind in ("S", "U", "O"):
        flat = a.ravel()
        out = np.full(flat.size, missing, dtype=int)
        for i, v in enumerate(flat.tolist()):
            t = v.decode("ascii", "replace") if isinstance(v, bytes) else v if isinstance(v, str) else ""
            t = t.strip()
            if len(t) == 1 and t.isdigit():
                out[i] = int(t)
        return out.reshape(a.shape)
    f = a.astype(float)
    return np.where(np.isfinite(f), f, missing).astype(int)


def _values(ds: Any, name: str) -> np.ndarray:
    return np.asarray(ds[name].values, dtype=float)


def _first(ds: Any, names: Sequence[str]) -> str | None:
    for n in names:
        if n in ds.variables:
            return n
    return None


def _need(ds: Any, src: str, names: Sequence[str], what: str) -> str:
    n = _first(ds, names)
    if n is None:
        raise ConfigError(src, what, f"missing: needs one of the variables {', '.join(names)}")
    return n


def _text(value: Any) -> str:
    a = np.asarray(value)
    if a.dtype.kind == "S":
        return b"".join(a.ravel().tolist()).decode("ascii", "replace").strip()
    if a.dtype.kind == "U":
        return "".join(a.ravel().tolist()).strip()
    return str(value).strip()


def _platform_name(ds: Any, path: Path) -> str:
    v = ds.attrs.get("glider_name")
    if isinstance(v, str) and v.strip():
        return v.strip()
    for var in ("PLATFORM_NUMBER", "trajectory", "PLATFORM_SERIAL_NUMBER"):
        if var in ds.variables:
            vals = np.asarray(ds[var].values)
            # one name per profile (Argo: N_PROF strings) or a character array (NGDAC trajectory)
            t = (
                _text(vals.ravel()[0])
                if vals.dtype.kind == "O" or (vals.ndim == 1 and vals.dtype.itemsize > 1)
                else _text(vals)
            )
            if t:
                return t
    for attr in ("platform_id", "platform_name", "wmo_id", "id"):
        v = ds.attrs.get(attr)
        if isinstance(v, str) and v.strip() and v.strip() != "999999":  # 999999: pyglider's "no WMO id"
            return v.strip()
    return path.stem


# --- the formats ----------------------------------------------------------------------------------


def _detect(ds: Any) -> str | None:
    v = ds.variables
    if "N_PROF" in ds.dims and "JULD" in v and "PRES" in v:
        return "argo"
    if "TIME" in v and "LATITUDE" in v and ("TEMP" in v or "PSAL" in v):
        return "og1"
    if "time" in v and ("temperature" in v) and ("lat" in v or "latitude" in v):
        return "ngdac"
    return None


def _timeseries(
    ds: Any, path: Path, fmt: str, names: dict[str, Sequence[str]], good: frozenset[int], qc_suffix: str
) -> PlatformData:
    """A glider time series (NGDAC or OG1): one sample per ``time``."""
    src = str(path)
    t_name = _need(ds, src, names["time"], "time")
    lat_name = _need(ds, src, names["lat"], "latitude")
    lon_name = _need(ds, src, names["lon"], "longitude")
    temp_name = _need(ds, src, names["temperature"], "temperature")
    p_name = _first(ds, names["pressure"])
    z_name = _first(ds, names["depth"])
    if p_name is None and z_name is None:
        raise ConfigError(
            src, "pressure", f"missing: needs one of {', '.join([*names['pressure'], *names['depth']])}"
        )
    s_name = _first(ds, names["salinity"])
    c_name = _first(ds, names["conductivity"])
    if s_name is None and c_name is None:
        raise ConfigError(
            src,
            "salinity",
            f"missing: needs one of {', '.join([*names['salinity'], *names['conductivity']])}",
        )
    n = ds[t_name].size
    for var in (lat_name, lon_name, temp_name, p_name, z_name, s_name, c_name):
        if var is not None and ds[var].size != n:
            raise ConfigError(src, var, f"must have one value per {t_name} ({n}), has {ds[var].size}")
    t = unix_seconds(
        _values(ds, t_name), ds[t_name].attrs.get("units"), ds[t_name].attrs.get("calendar"), src, t_name
    )
    lat = convert(_values(ds, lat_name), ds[lat_name].attrs.get("units"), "latitude", src, lat_name)
    lon = convert(_values(ds, lon_name), ds[lon_name].attrs.get("units"), "longitude", src, lon_name)
    temp = convert(_values(ds, temp_name), ds[temp_name].attrs.get("units"), "temperature", src, temp_name)
    p = (
        convert(_values(ds, p_name), ds[p_name].attrs.get("units"), "pressure", src, p_name)
        if p_name
        else None
    )
    z = convert(_values(ds, z_name), ds[z_name].attrs.get("units"), "depth", src, z_name) if z_name else None
    sal = (
        convert(_values(ds, s_name), ds[s_name].attrs.get("units"), "salinity", src, s_name)
        if s_name
        else None
    )
    cond = (
        convert(_values(ds, c_name), ds[c_name].attrs.get("units"), "conductivity", src, c_name)
        if c_name
        else None
    )
    # the QC rule: every flag the sample depends on must be good (absent flags count good)
    dropped: dict[str, int] = {}
    ok = np.ones(n, dtype=bool)
    for var in (t_name, lat_name, lon_name, temp_name, p_name, z_name, s_name, c_name):
        if var is None:
            continue
        qc = f"{var}{qc_suffix}"
        if qc in ds.variables and ds[qc].size == n:
            # a fill value in a glider QC variable: no flag assigned, i.e. no QC performed (0)
            bad = ~np.isin(_flags(ds[qc].values, missing=0).ravel(), list(good))
            dropped[f"{qc} not good"] = int((bad & ok).sum())
            ok &= ~bad
    profile = None
    pid = _first(ds, ("profile_id", "PROFILE_NUMBER"))
    if pid is not None:
        raw = np.asarray(ds[pid].values, dtype=float).ravel()
        if raw.size == 1:
            profile = np.full(n, raw[0])
        elif raw.size == n:
            profile = raw
    return _finish(
        path, fmt, _platform_name(ds, path), t, lat, lon, p, z, temp, sal, cond, profile, ok, dropped
    )


def _argo(ds: Any, path: Path) -> PlatformData:
    src = str(path)
    for var in ("JULD", "LATITUDE", "LONGITUDE", "PRES", "TEMP", "PSAL"):
        if var not in ds.variables:
            raise ConfigError(
                src, var, "missing: an Argo profile file needs JULD, LATITUDE, LONGITUDE, PRES, TEMP, PSAL"
            )
    n_prof = ds.sizes["N_PROF"]
    n_lev = ds.sizes.get("N_LEVELS", 0)
    mode = (
        np.char.strip(np.asarray(ds["DATA_MODE"].values).astype("U1"))
        if "DATA_MODE" in ds.variables
        else np.full(n_prof, "R")
    )
    adjusted = np.isin(mode, ["A", "D"])[:, None]
    good = list(GOOD_FLAGS_ARGO)
    dropped: dict[str, int] = {}
    ok = np.ones((n_prof, n_lev), dtype=bool)

    def param(name: str, quantity: str) -> np.ndarray:
        raw = _values(ds, name)
        adj_name = f"{name}_ADJUSTED"
        adj = _values(ds, adj_name) if adj_name in ds.variables else np.full_like(raw, np.nan)
        units = ds[name].attrs.get("units")
        v = np.where(adjusted, adj, raw)
        qc_raw = _flags(ds[f"{name}_QC"].values) if f"{name}_QC" in ds.variables else np.ones(raw.shape, int)
        qc_adj = (
            _flags(ds[f"{adj_name}_QC"].values)
            if f"{adj_name}_QC" in ds.variables
            else np.full(raw.shape, -1)
        )
        qc = np.where(adjusted, qc_adj, qc_raw)
        bad = ~np.isin(qc, good)
        nonlocal ok
        dropped[f"{name} (adjusted in A/D mode) QC not good"] = int((bad & ok & np.isfinite(v)).sum())
        ok &= ~bad
        return convert(v, units, quantity, src, name)

    p = param("PRES", "pressure")
    temp = param("TEMP", "temperature")
    sal = param("PSAL", "salinity")
    juld = unix_seconds(
        _values(ds, "JULD"),
        ds["JULD"].attrs.get("units", "days since 1950-01-01 00:00:00"),
        ds["JULD"].attrs.get("calendar"),
        src,
        "JULD",
    )
    prof_ok = np.ones(n_prof, dtype=bool)
    for var in ("JULD_QC", "POSITION_QC"):
        if var in ds.variables:
            bad = ~np.isin(_flags(ds[var].values).ravel(), good)
            dropped[f"{var} not good (whole profile)"] = int((ok[bad] & np.isfinite(p[bad])).sum())
            prof_ok &= ~bad
    ok &= prof_ok[:, None]
    lat = np.repeat(_values(ds, "LATITUDE")[:, None], n_lev, axis=1)
    lon = np.repeat(_values(ds, "LONGITUDE")[:, None], n_lev, axis=1)
    t = np.repeat(juld[:, None], n_lev, axis=1)
    prof = np.repeat(np.arange(n_prof, dtype=float)[:, None], n_lev, axis=1)
    return _finish(
        path,
        "argo",
        _platform_name(ds, path),
        t.ravel(),
        lat.ravel(),
        lon.ravel(),
        p.ravel(),
        None,
        temp.ravel(),
        sal.ravel(),
        None,
        prof.ravel(),
        ok.ravel(),
        dropped,
    )


def _finish(
    path: Path,
    fmt: str,
    platform: str,
    t: np.ndarray,
    lat: np.ndarray,
    lon: np.ndarray,
    p: np.ndarray | None,
    z: np.ndarray | None,
    temp: np.ndarray,
    sal: np.ndarray | None,
    cond: np.ndarray | None,
    profile: np.ndarray | None,
    ok: np.ndarray,
    dropped: dict[str, int],
) -> PlatformData:
    """Drop missing values and samples out of the water; pressure from depth if the file has none."""
    src = str(path)
    if p is None:
        assert z is not None
        with np.errstate(invalid="ignore"):
            p = np.asarray(gsw.p_from_z(-z, lat), dtype=float)
    finite = np.isfinite(t) & np.isfinite(lat) & np.isfinite(lon) & np.isfinite(p) & np.isfinite(temp)
    if sal is not None and cond is not None:
        finite &= np.isfinite(sal) | np.isfinite(cond)
    elif sal is not None:
        finite &= np.isfinite(sal)
    elif cond is not None:
        finite &= np.isfinite(cond)
    dropped["missing value"] = int((ok & ~finite).sum())
    ok = ok & finite
    with np.errstate(invalid="ignore"):
        dry = p < MIN_PRESSURE_DBAR
        wild = (np.abs(lat) > 90.0) | (np.abs(lon) > 360.0) | (temp < -3.0) | (temp > 40.0)
    dropped[f"out of the water (pressure < {MIN_PRESSURE_DBAR:g} dbar)"] = int((ok & dry).sum())
    dropped["outside physical ranges"] = int((ok & ~dry & wild).sum())
    ok = ok & ~dry & ~wild
    if not ok.any():
        why = ", ".join(f"{k}: {v}" for k, v in dropped.items() if v) or "the file holds no samples"
        raise ConfigError(src, "samples", f"no valid sample left ({why})")
    return PlatformData(
        path,
        fmt,
        platform,
        t[ok],
        lat[ok],
        ((lon[ok] + 180.0) % 360.0) - 180.0,
        p[ok],
        temp[ok],
        sal[ok] if sal is not None else None,
        cond[ok] if cond is not None else None,
        profile[ok] if profile is not None else None,
        {k: v for k, v in dropped.items() if v},
    )


_NGDAC_NAMES: dict[str, Sequence[str]] = {
    "time": ("time",),
    "lat": ("lat", "latitude"),
    "lon": ("lon", "longitude"),
    "pressure": ("pressure",),
    "depth": ("depth",),
    "temperature": ("temperature",),
    "salinity": ("salinity",),
    "conductivity": ("conductivity",),
}
_OG1_NAMES: dict[str, Sequence[str]] = {
    "time": ("TIME",),
    "lat": ("LATITUDE",),
    "lon": ("LONGITUDE",),
    "pressure": ("PRES",),
    "depth": ("DEPTH",),
    "temperature": ("TEMP",),
    "salinity": ("PSAL",),
    "conductivity": ("CNDC",),
}


def read_netcdf(path: Path) -> PlatformData:
    """One NetCDF file of any of the three formats (detected from its variables)."""
    import xarray as xr

    src = str(path)
    try:
        ds = xr.open_dataset(path, decode_times=False, decode_timedelta=False, mask_and_scale=True)
    except Exception as exc:  # any reason the file is not NetCDF: one line, the file named
        raise ConfigError(
            src, "file", f"cannot be read as NetCDF ({type(exc).__name__}: {exc})"[:300]
        ) from None
    with ds:
        fmt = _detect(ds)
        if fmt == "argo":
            return _argo(ds, path)
        if fmt == "og1":
            return _timeseries(ds, path, "og1", _OG1_NAMES, GOOD_FLAGS_GLIDER, "_QC")
        if fmt == "ngdac":
            return _timeseries(ds, path, "ngdac", _NGDAC_NAMES, GOOD_FLAGS_GLIDER, "_qc")
        raise ConfigError(
            src,
            "format",
            "not recognised: needs the variables of an IOOS Glider DAC file (time, lat, lon, temperature, "
            "...), an OG1 file (TIME, LATITUDE, LONGITUDE, TEMP, ...) or an Argo profile file (N_PROF, JULD, "
            "PRES)",
        )


def read_ctd_csv(path: Path) -> list[PlatformData]:
    """This project's ``ctd.csv`` as data (one platform per system id; the truth is not looked for)."""
    s = load_ctd_csv(path)
    from tools.fields.samples import add_teos10  # SP from the file's conductivity

    add_teos10(s)
    unix = s.t_s + EPOCH.timestamp()
    out = []
    for sid in np.unique(s.system_id).astype(int):
        m = s.system_id == sid
        ok = s.pressure_dbar[m] >= MIN_PRESSURE_DBAR
        if not ok.any():
            continue
        assert s.salinity_psu is not None
        out.append(
            PlatformData(
                path,
                "ctd.csv",
                f"{path.parent.name}/duv{sid}",
                unix[m][ok],
                s.lat_deg[m][ok],
                s.lon_deg[m][ok],
                s.pressure_dbar[m][ok],
                s.temperature_c[m][ok],
                s.salinity_psu[m][ok],
                s.conductivity_s_per_m[m][ok],
                None,
                {f"out of the water (pressure < {MIN_PRESSURE_DBAR:g} dbar)": int((~ok).sum())},
            )
        )
    if not out:
        raise ConfigError(
            str(path), "samples", f"no valid sample left (all above {MIN_PRESSURE_DBAR:g} dbar)"
        )
    return out


def read_file(path: Path) -> list[PlatformData]:
    """One data file (its platforms: one, or one per system id of a ctd.csv)."""
    src = str(path)
    if not path.is_file():
        raise ConfigError(src, "file", "not found (duv fields takes a run directory or data files)")
    with open(path, "rb") as fh:
        head = fh.read(8)
    if head[:3] == b"CDF" or head[:4] == b"\x89HDF":
        return [read_netcdf(path)]
    if path.suffix.lower() == ".csv" or head.startswith(CTD_COLUMNS[0].encode()):
        return read_ctd_csv(path)
    raise ConfigError(src, "format", "must be a NetCDF file (NGDAC, OG1, Argo *_prof.nc) or a ctd.csv")


def load_files(paths: Sequence[Path]) -> DataInput:
    """Read every file (all or nothing), merge the platforms and convert to the pipeline's samples.

    Positions become metres north/east of the data's centre (:mod:`hil.geodesy`'s local plane); times
    seconds since :data:`EPOCH`. Platforms get system ids 1, 2, ... in order of their names (so the result
    does not depend on the order of the files); a platform's casts are its files' profiles where the
    files give them, else found from its depth record (:func:`_casts`).
    """
    if not paths:
        raise ConfigError("duv fields", "INPUT", "needs a run directory or at least one data file")
    parts: list[PlatformData] = []
    for path in sorted({Path(q) for q in paths}, key=str):
        parts.extend(read_file(path))
    names = sorted({d.platform for d in parts})
    sid_of = {name: i + 1 for i, name in enumerate(names)}
    cat = {
        k: np.concatenate([getattr(d, k) for d in parts])
        for k in ("unix_s", "lat_deg", "lon_deg", "pressure_dbar", "temperature_c")
    }
    sid = np.concatenate([np.full(d.unix_s.size, sid_of[d.platform], dtype=float) for d in parts])
    sal = np.concatenate(
        [d.salinity_psu if d.salinity_psu is not None else np.full(d.unix_s.size, np.nan) for d in parts]
    )
    cond = np.concatenate(
        [
            d.conductivity_s_per_m if d.conductivity_s_per_m is not None else np.full(d.unix_s.size, np.nan)
            for d in parts
        ]
    )
    # a cast key unique over files: (file index, profile) where the file has profiles, NaN where not
    key = np.concatenate(
        [
            i * 1e9 + np.asarray(d.profile) if d.profile is not None else np.full(d.unix_s.size, np.nan)
            for i, d in enumerate(parts)
        ]
    )
    order = np.lexsort((cat["pressure_dbar"], cat["unix_s"], key, sid))
    lat, lon = cat["lat_deg"][order], cat["lon_deg"][order]
    lat0 = 0.5 * (float(lat.min()) + float(lat.max()))
    lon0 = 0.5 * (float(lon.min()) + float(lon.max()))
    x, y = xy_from_latlon(lat, lon, lat0, lon0)
    p = cat["pressure_dbar"][order]
    temp = cat["temperature_c"][order]
    sp, c = sal[order], cond[order]
    # salinity as the file gives it (QC'd archive values); where only one of C and SP exists, the other
    need_c = ~np.isfinite(c)
    c[need_c] = np.asarray(gsw.C_from_SP(sp[need_c], temp[need_c], p[need_c]), dtype=float) / 10.0
    need_s = ~np.isfinite(sp)
    sp[need_s] = np.asarray(gsw.SP_from_C(c[need_s] * 10.0, temp[need_s], p[need_s]), dtype=float)
    sa = np.asarray(gsw.SA_from_SP(sp, p, lon, lat), dtype=float)
    ct = np.asarray(gsw.CT_from_t(sa, temp, p), dtype=float)
    depth = -np.asarray(gsw.z_from_p(p, lat), dtype=float)
    n = p.size
    samples = CtdSamples(
        system_id=sid[order],
        t_s=cat["unix_s"][order] - EPOCH.timestamp(),
        x_m=np.asarray(x, dtype=float),
        y_m=np.asarray(y, dtype=float),
        lat_deg=lat,
        lon_deg=lon,
        pressure_dbar=p,
        temperature_c=temp,
        conductivity_s_per_m=c,
        depth_m=depth,
        position_estimated=np.zeros(n),
        position_error_m=np.zeros(n),
        salinity_psu=sp,
        absolute_salinity_g_kg=sa,
        conservative_temperature_c=ct,
    )
    cast = _casts(samples, key[order])
    meta = RunMeta(
        seed=None, origin_lat_deg=lat0, origin_lon_deg=lon0, vehicles={v: k for k, v in sid_of.items()}
    )
    files = [
        {
            "path": str(d.path),
            "format": d.fmt,
            "platform": d.platform,
            "system_id": sid_of[d.platform],
            "samples_kept": int(d.unix_s.size),
            "dropped": d.dropped,
        }
        for d in parts
    ]
    return DataInput(samples, meta, cast, files)


def _casts(s: CtdSamples, key: np.ndarray, min_span_m: float = 50.0) -> np.ndarray:
    """Cast number of every sample (-1: none), numbered in (platform, time) order.

    Where the files give profiles (``key`` finite), one cast per profile; profiles spanning less than
    ``min_span_m`` are dropped, as :func:`tools.fields.profiles.split_casts` drops surface drifting. Where
    they do not, the casts are split at the depth record's turning points by that same function.
    """
    cast = np.full(key.size, -1, dtype=int)
    given = np.isfinite(key)
    found = split_casts(s.subset(~given), min_span_m=min_span_m) if (~given).any() else np.zeros(0, int)
    found_full = np.full(key.size, -1, dtype=int)
    found_full[~given] = found
    # one label per cast from either source, then renumbered by (platform, first sample)
    label = np.where(given, key, np.where(found_full >= 0, -1.0 - found_full, np.nan))
    starts: list[tuple[float, int, float]] = []
    for k in np.unique(label[np.isfinite(label)]):
        m = label == k
        if given[m][0] and np.ptp(s.depth_m[m]) < min_span_m:
            continue
        first = int(np.argmax(m))
        starts.append((float(s.system_id[first]), first, float(k)))
    for j, (_, _, k) in enumerate(sorted(starts)):
        cast[label == k] = j
    return cast

"""A run's casts as IOOS Glider DAC profile files (NGDAC NetCDF format version 2.0), one file per cast.

The DAC ingests exactly this file: one profile per file, the ``time`` dimension with the samples, the
deployment in a ``trajectory`` character variable (the DAC aggregates the files of one trajectory into a
deployment data set), ``profile_id/_time/_lat/_lon`` scalars, the depth-averaged current
(``time_uv, lat_uv, lon_uv, u, v``), the ``platform`` and ``instrument_ctd`` container variables, a
``<name>_qc`` byte variable beside every measured one, and the ACDD/IOOS global attributes. The layout,
attributes and flag table follow the format's template (``IOOS_Glider_NetCDF_v2.0.cdl`` of the ioos/ioosngdac
repository); ``tests/test_fields_archive.py`` checks the files against the rules of the DAC's compliance
checker (cc-plugin-glider ``gliderdac``), see docs/fields.md.

What we cannot honestly fill is said, not faked: no QC is performed on board, so the measured values are
flagged 0 (``no_qc_performed``); the depth-averaged current is not estimated here, so ``u, v`` and their
time and position are the fill value, flagged 9 (``missing_value``); ``platform_type`` names the DUV,
which is not one of the four glider types NCEI accepts for archiving (so the checker marks that one rule
failed); the simulated CTD has no serial number or calibration.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import gsw
import netCDF4
import numpy as np

from tools.fields.readers import EPOCH
from tools.fields.samples import CtdSamples, RunMeta

FORMAT_VERSION = "IOOS_Glider_NetCDF_v2.0.nc"
FILL = -999.0
QC_FILL = -127
QC_MEANINGS = (
    "no_qc_performed good_data probably_good_data bad_data_that_are_potentially_correctable bad_data "
    "value_changed not_used not_used interpolated_value missing_value"
)
TIME_UNITS = "seconds since 1970-01-01T00:00:00Z"
TRAJ_STRLEN = 32
#: The NODC sea name of the trial area (the checker takes sea_name from NODC's list).
DEFAULT_SEA_NAME = "South China Sea (Nan Hai)"
#: Our vehicle's type; NCEI's archive accepts Seaglider, Spray Glider, Slocum Glider, SeaExplorer only.
PLATFORM_TYPE = "DUV (dual-modal underwater vehicle: Argo float / glider)"

#: The format wants a WMO id (non-empty); a simulated vehicle has none.
NO_WMO_ID = "none (no WMO id assigned)"
_DEPTH_AVG = (
    "not estimated: duv fields does not compute the depth-averaged current; fill value, flagged missing"
)


def _qc(nc: netCDF4.Dataset, name: str, std: str, dims: tuple[str, ...], value: int | np.ndarray) -> None:
    v = nc.createVariable(f"{name}_qc", "i1", dims, fill_value=np.int8(QC_FILL))
    v.flag_meanings = QC_MEANINGS
    v.flag_values = np.arange(10, dtype=np.int8)
    v.long_name = f"{name} Quality Flag"
    v.standard_name = f"{std} status_flag"
    v.valid_min = np.int8(0)
    v.valid_max = np.int8(9)
    v[...] = value


def _measured(
    nc: netCDF4.Dataset,
    name: str,
    std: str,
    units: str,
    long_name: str,
    values: np.ndarray,
    valid: tuple[float, float],
    observation_type: str = "measured",
    extra: dict[str, str] | None = None,
) -> None:
    v = nc.createVariable(name, "f8", ("time",), fill_value=FILL)
    attrs: dict[str, object] = {
        "accuracy": " ",
        "ancillary_variables": f"{name}_qc",
        "comment": " ",
        "instrument": "instrument_ctd",
        "long_name": long_name,
        "observation_type": observation_type,
        "platform": "platform",
        "precision": " ",
        "resolution": " ",
        "standard_name": std,
        "units": units,
        "valid_min": valid[0],
        "valid_max": valid[1],
    }
    attrs.update(extra or {})
    v.setncatts(attrs)
    v[:] = np.where(np.isfinite(values), values, FILL)
    _qc(nc, name, std, ("time",), np.where(np.isfinite(values), 0, 9).astype(np.int8))


def _scalar(
    nc: netCDF4.Dataset,
    name: str,
    std: str,
    units: str,
    long_name: str,
    value: float,
    comment: str,
    valid: tuple[float, float] | None = None,
    calendar: bool = False,
    qc: int = 0,
) -> None:
    v = nc.createVariable(name, "f8", (), fill_value=FILL)
    attrs: dict[str, object] = {
        "comment": comment,
        "long_name": long_name,
        "observation_type": "calculated",
        "platform": "platform",
        "standard_name": std,
        "units": units,
    }
    if calendar:
        attrs["calendar"] = "gregorian"
    if valid is not None:
        attrs["valid_min"], attrs["valid_max"] = valid
    v.setncatts(attrs)
    v.assignValue(value if np.isfinite(value) else FILL)
    _qc(nc, name, std, (), int(qc))


def write_profile_file(
    path: Path,
    s: CtdSamples,
    idx: np.ndarray,
    profile_id: int,
    trajectory: str,
    vehicle: str,
    wmo_id: str,
    title: str,
    sea_name: str = DEFAULT_SEA_NAME,
    created: str | None = None,
) -> None:
    """One cast (the samples ``idx`` of ``s``, in time order) as an NGDAC 2.0 profile file."""
    unix = s.t_s[idx] + EPOCH.timestamp()
    p = s.pressure_dbar[idx]
    lat, lon = s.lat_deg[idx], s.lon_deg[idx]
    temp = s.temperature_c[idx]
    cond = s.conductivity_s_per_m[idx]
    sp = s.salinity_psu[idx] if s.salinity_psu is not None else np.full(idx.size, np.nan)
    sa = np.asarray(gsw.SA_from_SP(sp, p, lon, lat), dtype=float)
    rho = np.asarray(gsw.rho_t_exact(sa, temp, p), dtype=float)
    mid = idx.size // 2
    stamp = created or dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    with netCDF4.Dataset(path, "w", format="NETCDF4_CLASSIC") as nc:
        nc.createDimension("time", None)
        nc.createDimension("traj_strlen", TRAJ_STRLEN)
        tr = nc.createVariable("trajectory", "S1", ("traj_strlen",))
        tr.cf_role = "trajectory_id"
        tr.comment = "A trajectory is a single deployment of a vehicle and may span multiple data files."
        tr.long_name = "Trajectory/Deployment Name"
        tr[:] = netCDF4.stringtochar(np.array([trajectory[:TRAJ_STRLEN]], dtype=f"S{TRAJ_STRLEN}"))
        t = nc.createVariable("time", "f8", ("time",))
        t.setncatts(
            {
                "ancillary_variables": "time_qc",
                "calendar": "gregorian",
                "comment": "time of each CTD sample (the simulation's clock: t = 0 at 2021-04-24T00:00Z)",
                "long_name": "Time",
                "observation_type": "measured",
                "standard_name": "time",
                "units": TIME_UNITS,
            }
        )
        t[:] = unix
        _qc(nc, "time", "time", ("time",), np.zeros(idx.size, np.int8))
        for name, std, units, vals, valid in (
            ("lat", "latitude", "degrees_north", lat, (-90.0, 90.0)),
            ("lon", "longitude", "degrees_east", lon, (-180.0, 180.0)),
        ):
            v = nc.createVariable(name, "f8", ("time",), fill_value=FILL)
            v.setncatts(
                {
                    "ancillary_variables": f"{name}_qc",
                    "comment": "position sent with the sample: GPS at the surface, dead reckoning underwater",
                    "coordinate_reference_frame": "urn:ogc:crs:EPSG::4326",
                    "long_name": std.capitalize(),
                    "observation_type": "measured",
                    "platform": "platform",
                    "reference": "WGS84",
                    "standard_name": std,
                    "units": units,
                    "valid_min": valid[0],
                    "valid_max": valid[1],
                }
            )
            v[:] = vals
            _qc(nc, name, std, ("time",), np.zeros(idx.size, np.int8))
        zextra = {"positive": "down", "reference_datum": "sea-surface"}
        _measured(nc, "pressure", "sea_water_pressure", "dbar", "Pressure", p, (0.0, 12000.0), extra=zextra)
        _measured(nc, "depth", "depth", "m", "Depth", s.depth_m[idx], (0.0, 12000.0), "calculated", zextra)
        _measured(nc, "temperature", "sea_water_temperature", "Celsius", "Temperature", temp, (-5.0, 40.0))
        _measured(
            nc,
            "conductivity",
            "sea_water_electrical_conductivity",
            "S m-1",
            "Conductivity",
            cond,
            (0.0, 10.0),
        )
        _measured(
            nc, "salinity", "sea_water_practical_salinity", "1", "Salinity", sp, (0.0, 40.0), "calculated"
        )
        _measured(
            nc, "density", "sea_water_density", "kg m-3", "Density", rho, (1000.0, 1100.0), "calculated"
        )
        pid = nc.createVariable("profile_id", "i4", (), fill_value=np.int32(-999))
        pid.setncatts(
            {
                "comment": "Sequential profile number within the trajectory (the vehicle's casts from 1)",
                "long_name": "Profile ID",
                "valid_min": np.int32(1),
                "valid_max": np.int32(2147483647),
            }
        )
        pid.assignValue(profile_id)
        _scalar(
            nc,
            "profile_time",
            "time",
            TIME_UNITS,
            "Profile Center Time",
            float(unix[mid]),
            "time of the cast's middle sample",
            calendar=True,
        )
        _scalar(
            nc,
            "profile_lat",
            "latitude",
            "degrees_north",
            "Profile Center Latitude",
            float(lat[mid]),
            "latitude of the cast's middle sample",
            (-90.0, 90.0),
        )
        _scalar(
            nc,
            "profile_lon",
            "longitude",
            "degrees_east",
            "Profile Center Longitude",
            float(lon[mid]),
            "longitude of the cast's middle sample",
            (-180.0, 180.0),
        )
        _scalar(
            nc, "time_uv", "time", TIME_UNITS, "Depth-Averaged Time", FILL, _DEPTH_AVG, calendar=True, qc=9
        )
        _scalar(
            nc,
            "lat_uv",
            "latitude",
            "degrees_north",
            "Depth-Averaged Latitude",
            FILL,
            _DEPTH_AVG,
            (-90.0, 90.0),
            qc=9,
        )
        _scalar(
            nc,
            "lon_uv",
            "longitude",
            "degrees_east",
            "Depth-Averaged Longitude",
            FILL,
            _DEPTH_AVG,
            (-180.0, 180.0),
            qc=9,
        )
        _scalar(
            nc,
            "u",
            "eastward_sea_water_velocity",
            "m s-1",
            "Depth-Averaged Eastward Sea Water Velocity",
            FILL,
            _DEPTH_AVG,
            (-10.0, 10.0),
            qc=9,
        )
        _scalar(
            nc,
            "v",
            "northward_sea_water_velocity",
            "m s-1",
            "Depth-Averaged Northward Sea Water Velocity",
            FILL,
            _DEPTH_AVG,
            (-10.0, 10.0),
            qc=9,
        )
        plat = nc.createVariable("platform", "i4", (), fill_value=np.int32(-999))
        plat.setncatts(
            {
                "comment": f"{vehicle}: a simulated dual-modal underwater vehicle of the DUV project",
                "id": vehicle,
                "instrument": "instrument_ctd",
                "long_name": vehicle,
                "type": "platform",
                "wmo_id": wmo_id,
            }
        )
        ctd = nc.createVariable("instrument_ctd", "i4", (), fill_value=np.int32(-999))
        ctd.setncatts(
            {
                "calibration_date": "none (simulated sensor)",
                "calibration_report": "none (simulated sensor)",
                "comment": "simulated SBE 49 FastCAT-like CTD, 0.5 Hz",
                "factory_calibrated": "none (simulated sensor)",
                "long_name": "DUV CTD",
                "make_model": "SBE 49 FastCAT-like (simulated)",
                "platform": "platform",
                "serial_number": "none (simulated sensor)",
                "type": "platform",
            }
        )
        nc.setncatts(
            {
                "Conventions": "CF-1.6, Unidata Dataset Discovery v1.0",
                "Metadata_Conventions": "CF-1.6, Unidata Dataset Discovery v1.0",
                "acknowledgement": "DUV flight software project",
                "cdm_data_type": "Trajectory",
                "comment": "a simulated run of the DUV flight software; no QC performed (flags 0)",
                "contributor_name": "DUV flight software project",
                "contributor_role": "software",
                "creator_email": "none@duv.invalid",
                "creator_name": "DUV flight software project",
                "creator_url": "https://duv.invalid",
                "date_created": stamp,
                "date_issued": stamp,
                "date_modified": stamp,
                "featureType": "trajectory",
                "format_version": FORMAT_VERSION,
                "history": "duv fields (tools.fields.archive_export)",
                "id": path.stem,
                "institution": "DUV flight software project (synthetic ocean)",
                "keywords": "AUVS > Autonomous Underwater Vehicles, "
                "Oceans > Ocean Pressure > Water Pressure, "
                "Oceans > Ocean Temperature > Water Temperature, Oceans > Salinity/Density > Conductivity, "
                "Oceans > Salinity/Density > Density, Oceans > Salinity/Density > Salinity",
                "keywords_vocabulary": "GCMD Science Keywords",
                "license": "This data may be redistributed and used without restriction. Simulated data.",
                "metadata_link": "https://duv.invalid",
                "naming_authority": "invalid.duv",
                "platform_type": PLATFORM_TYPE,
                "processing_level": "simulated CTD samples as received by the ground station; no QC",
                "project": "DUV network trial",
                "publisher_email": "none@duv.invalid",
                "publisher_name": "DUV flight software project",
                "publisher_url": "https://duv.invalid",
                "references": "Cao et al. 2022, J. Mar. Sci. Eng. 10, 921",
                "sea_name": sea_name,
                "source": "Observational data from a simulated profiling vehicle",
                "standard_name_vocabulary": "CF-v25",
                "summary": title,
                "title": path.stem,
                "wmo_id": wmo_id,
            }
        )


def write_ngdac_profiles(
    s: CtdSamples,
    cast: np.ndarray,
    meta: RunMeta,
    out_dir: Path,
    title: str,
    *,
    created: str | None = None,
) -> list[Path]:
    """Every cast (``cast >= 0``) as ``out_dir/<vehicle>-<YYYYmmddTHHMMSS>.nc``; returns the paths.

    The trajectory of a vehicle is ``<vehicle>-<first sample's date>``; profile ids count that vehicle's
    casts from 1. Times whose sample repeats the previous one are dropped (the format wants time strictly
    increasing). ``created``: the date attributes (default now; the tests pin it).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for sid in np.unique(s.system_id[cast >= 0]):
        vehicle = meta.vehicles.get(int(sid), f"duv{int(sid)}")
        mine = (s.system_id == sid) & (cast >= 0)
        t0 = EPOCH + dt.timedelta(seconds=float(s.t_s[mine].min()))
        trajectory = f"{vehicle}-{t0:%Y%m%dT%H%M}"
        for k, c in enumerate(np.unique(cast[mine])):
            idx = np.flatnonzero(cast == c)
            idx = idx[np.argsort(s.t_s[idx], kind="stable")]
            keep = np.concatenate(([True], np.diff(s.t_s[idx]) > 0))
            idx = idx[keep]
            if idx.size < 2:
                continue
            start = EPOCH + dt.timedelta(seconds=float(s.t_s[idx[0]]))
            path = out_dir / f"{vehicle}-{start:%Y%m%dT%H%M%S}.nc"
            write_profile_file(path, s, idx, k + 1, trajectory, vehicle, NO_WMO_ID, title, created=created)
            written.append(path)
    return written

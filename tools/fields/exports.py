"""Files: the gridded fields (CF NetCDF via xarray) and the CTD profiles (CF/IOOS-Argo-like NetCDF and CSV).

``fields.nc``: dims (time=1, depth, x, y); x north and y east of the origin in metres (projection
coordinates), latitude(x) and longitude(y) as auxiliary coordinates (a local tangent plane), depth positive
down. Each field has its kriging standard deviation (CF ``standard_error``) and variance as ancillary
variables. Conductivity is derived from the kriged temperature and salinity (:mod:`tools.fields.derived`);
its comment says so.

``profiles.nc``: one CF ``featureType = "profile"`` file in the contiguous ragged-array representation (CF 1.8
H.3.4): a ``profile`` dimension (one per cast) with ``time``, ``latitude``, ``longitude``, ``profile_id``,
``platform_id`` (MAVLink system id) and ``direction``; an ``obs`` dimension with the samples and
``row_size`` linking the two. Variable names and attributes follow the IOOS Glider DAC 3.0 profile files
(temperature, salinity, conductivity, pressure, depth with standard names and units) and Argo's
PRES/TEMP/PSAL meaning; QC flags and the full Argo metadata set are not written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from hil.geodesy import latlon_from_xy
from tools.fields.derived import DERIVED_FROM
from tools.fields.estimator import Reconstruction
from tools.fields.profiles import split_casts
from tools.fields.samples import CtdSamples

_EPOCH = "seconds since 2021-04-24 00:00:00"  # the paper's trial started 24 Apr 2021; simulated t = 0 there

#: The ``comment`` of a derived variable in fields.nc (a kriged one's is its estimator's description).
DERIVED_COMMENTS: dict[str, str] = {
    "conductivity_s_per_m": (
        "derived from the kriged temperature and practical salinity by TEOS-10 (gsw.C_from_SP at "
        "gsw.p_from_z of each depth); its kriging std is the bound |dC/dT| sT + |dC/dS| sS, which holds "
        "whatever the correlation of the T and S errors"
    )
}
assert set(DERIVED_COMMENTS) == set(DERIVED_FROM)

_ATTRS: dict[str, dict[str, str]] = {
    "temperature_c": {
        "standard_name": "sea_water_temperature",
        "long_name": "in-situ sea water temperature (ITS-90)",
        "units": "degree_Celsius",
    },
    "salinity_psu": {
        "standard_name": "sea_water_practical_salinity",
        "long_name": "practical salinity (PSS-78)",
        "units": "1",
    },
    "conductivity_s_per_m": {
        "standard_name": "sea_water_electrical_conductivity",
        "long_name": "sea water electrical conductivity",
        "units": "S m-1",
    },
}
_NC_NAMES = {
    "temperature_c": "temperature",
    "salinity_psu": "salinity",
    "conductivity_s_per_m": "conductivity",
}


def write_fields_nc(rec: Reconstruction, path: Path, lat0_deg: float, lon0_deg: float, title: str) -> None:
    """The kriged fields and their variances as a CF-1.8 NetCDF file."""
    g = rec.grid
    lat, lon = latlon_from_xy(g.x_m, g.y_m, lat0_deg, lon0_deg)
    data_vars = {}
    for name, fe in rec.fields.items():
        nc = _NC_NAMES[name]
        attrs = dict(_ATTRS[name])
        attrs["ancillary_variables"] = f"{nc}_kriging_std {nc}_kriging_variance"
        attrs["comment"] = rec.fits[name].describe() if name in rec.fits else DERIVED_COMMENTS[name]
        # (nx, ny, nz) -> (time, depth, x, y)
        data_vars[nc] = (("time", "depth", "x", "y"), np.transpose(fe.value, (2, 0, 1))[None], attrs)
        u = attrs["units"]
        sd = np.sqrt(fe.variance)
        data_vars[f"{nc}_kriging_std"] = (
            ("time", "depth", "x", "y"),
            np.transpose(sd, (2, 0, 1))[None],
            {
                "standard_name": f"{attrs['standard_name']} standard_error",
                "long_name": f"kriging standard deviation of {nc} (square root of Eq. 66)",
                "units": u,
                "comment": "the 95 % interval is the field +- 1.96 x this (coverage in metrics.json)",
            },
        )
        data_vars[f"{nc}_kriging_variance"] = (
            ("time", "depth", "x", "y"),
            np.transpose(fe.variance, (2, 0, 1))[None],
            {
                "long_name": f"kriging estimation variance of {nc} (paper Eq. 66)",
                "units": f"({u})2" if u != "1" else "1",
            },
        )
    ds = xr.Dataset(
        data_vars,
        coords={
            "time": ("time", [g.t_s], {"standard_name": "time", "units": _EPOCH, "axis": "T"}),
            "depth": (
                "depth",
                g.z_m,
                {"standard_name": "depth", "units": "m", "positive": "down", "axis": "Z"},
            ),
            "x": (
                "x",
                g.x_m,
                {"standard_name": "projection_y_coordinate", "long_name": "north of origin", "units": "m"},
            ),
            "y": (
                "y",
                g.y_m,
                {"standard_name": "projection_x_coordinate", "long_name": "east of origin", "units": "m"},
            ),
            "latitude": ("x", lat, {"standard_name": "latitude", "units": "degrees_north"}),
            "longitude": ("y", lon, {"standard_name": "longitude", "units": "degrees_east"}),
        },
        attrs={
            "Conventions": "CF-1.8",
            "title": title,
            "institution": "DUV flight software project (synthetic ocean)",
            "source": "DUV CTD (SBE 49-like, 0.5 Hz), spatio-temporal kriging (GSTools covariance model)",
            "history": "duv fields",
            "references": "Cao et al. 2022, J. Mar. Sci. Eng. 10, 921, Sec. 5.2",
        },
    )
    encoding = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars}
    ds.to_netcdf(path, encoding=encoding)


def write_profiles(
    samples: CtdSamples, nc_path: Path, csv_path: Path, title: str, cast: np.ndarray | None = None
) -> int:
    """The CTD casts as a CF ragged-array profile NetCDF and a CSV; returns the number of profiles.

    ``cast``: each sample's cast when the data give it (:mod:`tools.fields.readers`), else split here.
    """
    cast = split_casts(samples) if cast is None else cast
    keep = cast >= 0
    order = np.lexsort((samples.t_s[keep], cast[keep]))
    idx = np.flatnonzero(keep)[order]
    c = cast[idx]
    ids, row_size = np.unique(c, return_counts=True)
    first = np.concatenate(([0], np.cumsum(row_size)[:-1]))
    sp = samples.salinity_psu if samples.salinity_psu is not None else np.full(samples.n, np.nan)
    obs = {
        "time": (samples.t_s[idx], {"standard_name": "time", "units": _EPOCH}),
        "pressure": (samples.pressure_dbar[idx], {"standard_name": "sea_water_pressure", "units": "dbar"}),
        "depth": (samples.depth_m[idx], {"standard_name": "depth", "units": "m", "positive": "down"}),
        "temperature": (samples.temperature_c[idx], _ATTRS["temperature_c"]),
        "conductivity": (samples.conductivity_s_per_m[idx], _ATTRS["conductivity_s_per_m"]),
        "salinity": (sp[idx], _ATTRS["salinity_psu"]),
        "lat": (samples.lat_deg[idx], {"standard_name": "latitude", "units": "degrees_north"}),
        "lon": (samples.lon_deg[idx], {"standard_name": "longitude", "units": "degrees_east"}),
    }
    for extra, arr, attrs in (
        (
            "absolute_salinity",
            samples.absolute_salinity_g_kg,
            {"standard_name": "sea_water_absolute_salinity", "units": "g kg-1"},
        ),
        (
            "conservative_temperature",
            samples.conservative_temperature_c,
            {"standard_name": "sea_water_conservative_temperature", "units": "degree_Celsius"},
        ),
    ):
        if arr is not None:
            obs[extra] = (arr[idx], attrs)
    dirn = np.where(samples.depth_m[idx][first + row_size - 1] >= samples.depth_m[idx][first], "D", "A")
    ds = xr.Dataset(
        {
            **{k: ("obs", v, a) for k, v, a in ((k, v[0], v[1]) for k, v in obs.items())},
            "row_size": (
                "profile",
                row_size.astype(np.int32),
                {"long_name": "number of obs in this profile", "sample_dimension": "obs"},
            ),
            "profile_id": (
                "profile",
                ids.astype(np.int32),
                {"cf_role": "profile_id", "long_name": "cast number"},
            ),
            "platform_id": (
                "profile",
                samples.system_id[idx][first].astype(np.int32),
                {"long_name": "MAVLink system id of the DUV"},
            ),
            "direction": (
                "profile",
                dirn.astype("S1"),
                {"long_name": "D descending, A ascending (Argo DIRECTION)"},
            ),
            "profile_time": (
                "profile",
                samples.t_s[idx][first],
                {"standard_name": "time", "units": _EPOCH, "long_name": "time of the profile's first sample"},
            ),
            "profile_lat": (
                "profile",
                samples.lat_deg[idx][first],
                {"standard_name": "latitude", "units": "degrees_north"},
            ),
            "profile_lon": (
                "profile",
                samples.lon_deg[idx][first],
                {"standard_name": "longitude", "units": "degrees_east"},
            ),
        },
        attrs={
            "Conventions": "CF-1.8, ACDD-1.3",
            "featureType": "profile",
            "title": title,
            "platform_type": "dual-modal underwater vehicle (Argo float / glider)",
            "instrument": "CTD (SBE 49 FastCAT-like, 0.5 Hz)",
            "comment": "positions are the plant's true track interpolated at the sample time",
        },
    )
    ds.to_netcdf(nc_path)
    cols = np.column_stack(
        (
            c,
            samples.system_id[idx],
            samples.t_s[idx],
            samples.lat_deg[idx],
            samples.lon_deg[idx],
            samples.x_m[idx],
            samples.y_m[idx],
            samples.pressure_dbar[idx],
            samples.depth_m[idx],
            samples.temperature_c[idx],
            samples.conductivity_s_per_m[idx],
            sp[idx],
        )
    )
    header = (
        "profile_id,system_id,t_s,lat_deg,lon_deg,x_m,y_m,pressure_dbar,depth_m,"
        "temperature_c,conductivity_s_per_m,salinity_psu"
    )
    fmt = ["%d", "%d", "%.1f", "%.7f", "%.7f", "%.2f", "%.2f", "%.3f", "%.3f", "%.5f", "%.6f", "%.5f"]
    np.savetxt(csv_path, cols, delimiter=",", header=header, comments="", fmt=fmt)
    return int(ids.size)

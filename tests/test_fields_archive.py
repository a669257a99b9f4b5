"""A run's casts as IOOS Glider DAC 2.0 profile files, checked against the DAC's published rules.

The rules are those of the DAC's compliance checker (ioos/cc-plugin-glider, ``gliderdac``: required
variables and dimensions, the attributes each variable must carry and their fixed values, the required
global attributes non-empty, QC variables with their flag attributes, the trajectory and container
variables, time strictly increasing, a depth range) and of the format's template
(IOOS_Glider_NetCDF_v2.0.cdl); docs/fields.md cites both. The one rule the files knowingly break
(``platform_type`` outside NCEI's four glider types) is asserted as such.
"""

from __future__ import annotations

from pathlib import Path

import netCDF4
import numpy as np
import pytest

from tools.fields.archive_export import PLATFORM_TYPE, write_ngdac_profiles
from tools.fields.profiles import split_casts
from tools.fields.readers import load_files
from tools.fields.samples import RunMeta
from tools.fields.synthetic import synthetic_samples

REQUIRED_VARIABLES = (
    "trajectory", "time", "lat", "lon", "pressure", "depth", "temperature", "conductivity", "density",
    "profile_id", "profile_time", "profile_lat", "profile_lon", "time_uv", "lat_uv", "lon_uv", "u", "v",
    "platform", "instrument_ctd",
)  # fmt: skip
REQUIRED_DIMENSIONS = ("time", "traj_strlen")
QC_OF = (
    "time", "lat", "lon", "pressure", "depth", "temperature", "conductivity", "density", "profile_time",
    "profile_lat", "profile_lon", "time_uv", "lat_uv", "lon_uv", "u", "v",
)  # fmt: skip
QC_ATTRS = ("flag_meanings", "flag_values", "long_name", "standard_name", "valid_max", "valid_min")
GLOBAL_ATTRS = (
    "Conventions", "Metadata_Conventions", "comment", "contributor_name", "contributor_role", "creator_email",
    "creator_name", "creator_url", "date_created", "date_issued", "date_modified", "format_version",
    "history",
    "id", "institution", "keywords", "keywords_vocabulary", "license", "metadata_link", "naming_authority",
    "processing_level", "project", "publisher_email", "publisher_name", "publisher_url", "references",
    "source", "standard_name_vocabulary", "summary", "title", "wmo_id",
)  # fmt: skip
#: Attribute -> fixed value (None: must exist) per variable; the checker's table, dtypes beside.
_SENSOR = ("_FillValue", "accuracy", "ancillary_variables", "instrument", "long_name", "observation_type",
           "platform", "precision", "resolution", "valid_max", "valid_min")  # fmt: skip
_POS = ("_FillValue", "ancillary_variables", "comment", "coordinate_reference_frame", "long_name",
        "observation_type", "platform", "reference", "valid_max", "valid_min")  # fmt: skip
_Z = (*_SENSOR, "comment", "positive", "reference_datum")
_PROF = ("_FillValue", "comment", "long_name", "observation_type", "platform")
VAR_ATTRS: dict[str, tuple[str | None, dict[str, str | None]]] = {
    "time": ("f8", {"standard_name": "time", "units": "seconds since 1970-01-01T00:00:00Z",
                    "calendar": "gregorian", "long_name": "Time", "observation_type": "measured"}),
    "lat": (None, {"standard_name": "latitude", "units": "degrees_north", **dict.fromkeys(_POS)}),
    "lon": (None, {"standard_name": "longitude", "units": "degrees_east", **dict.fromkeys(_POS)}),
    "trajectory": (None, dict.fromkeys(("cf_role", "comment", "long_name"))),
    "profile_id": ("i4", dict.fromkeys(("_FillValue", "comment", "long_name", "valid_min", "valid_max"))),
    "profile_time": ("f8", {"standard_name": "time", "units": "seconds since 1970-01-01T00:00:00Z",
                            **dict.fromkeys(_PROF)}),
    "profile_lat": ("f8", {"standard_name": "latitude", "units": "degrees_north",
                           **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "profile_lon": ("f8", {"standard_name": "longitude", "units": "degrees_east",
                           **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "depth": (None, {"standard_name": "depth", "units": None, **dict.fromkeys(_Z)}),
    "pressure": (None, {"standard_name": "sea_water_pressure", "units": None, **dict.fromkeys(_Z)}),
    "temperature": ("f8", {"standard_name": "sea_water_temperature", "units": None,
                           **dict.fromkeys(_SENSOR)}),
    "conductivity": ("f8", {"standard_name": "sea_water_electrical_conductivity", "units": None,
                            **dict.fromkeys(_SENSOR)}),
    "salinity": ("f8", {"standard_name": "sea_water_practical_salinity", "units": None,
                        **dict.fromkeys(_SENSOR)}),
    "density": ("f8", {"standard_name": "sea_water_density", "units": None, **dict.fromkeys(_SENSOR)}),
    "time_uv": (None, {"standard_name": "time", "units": "seconds since 1970-01-01T00:00:00Z",
                       "_FillValue": None, "observation_type": None}),
    "lat_uv": ("f8", {"standard_name": "latitude", "units": "degrees_north",
                      **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "lon_uv": ("f8", {"standard_name": "longitude", "units": "degrees_east",
                      **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "u": ("f8", {"standard_name": "eastward_sea_water_velocity", "units": "m s-1",
                 **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "v": ("f8", {"standard_name": "northward_sea_water_velocity", "units": "m s-1",
                 **dict.fromkeys((*_PROF, "valid_min", "valid_max"))}),
    "platform": ("i4", dict.fromkeys(("_FillValue", "comment", "id", "instrument", "long_name", "type",
                                      "wmo_id"))),
    "instrument_ctd": ("i4", dict.fromkeys(("_FillValue", "calibration_date", "calibration_report", "comment",
                                            "factory_calibrated", "long_name", "make_model", "platform",
                                            "serial_number", "type"))),
}  # fmt: skip
#: The checker converts units with cf_units; the units here are the template's, so equality suffices.
UNITS = {"temperature": "Celsius", "conductivity": "S m-1", "salinity": "1", "density": "kg m-3",
         "pressure": "dbar", "depth": "m"}  # fmt: skip
#: NCEI archives these platform types only (the checker's ``acceptable_platform_types``).
NCEI_PLATFORM_TYPES = {"Seaglider", "Spray Glider", "Slocum Glider", "SeaExplorer"}


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    s = synthetic_samples(seed=4, days=0.5, profiles=(4, 4), depths_m=(300.0, 200.0), side_m=5_000.0)
    meta = RunMeta(seed=4, origin_lat_deg=18.0, origin_lon_deg=116.0, vehicles={1: "DUV1", 2: "DUV2"})
    out = tmp_path_factory.mktemp("ngdac")
    return write_ngdac_profiles(s, split_casts(s), meta, out, "test run", created="2026-01-01T00:00:00Z")


def test_one_file_per_cast_named_after_the_vehicle_and_start_time(files: list[Path]) -> None:
    s = synthetic_samples(seed=4, days=0.5, profiles=(4, 4), depths_m=(300.0, 200.0), side_m=5_000.0)
    assert len(files) == int(split_casts(s).max()) + 1
    assert {f.name.split("-")[0] for f in files} == {"DUV1", "DUV2"}
    assert all(len(f.stem.split("-")[1]) == len("20210424T000000") for f in files)


def test_required_variables_dimensions_and_attributes(files: list[Path]) -> None:
    for f in files:
        with netCDF4.Dataset(f) as nc:
            missing = [v for v in REQUIRED_VARIABLES if v not in nc.variables]
            assert not missing, (f.name, missing)
            assert all(d in nc.dimensions for d in REQUIRED_DIMENSIONS)
            assert nc.variables["trajectory"].dimensions == ("traj_strlen",)
            for name, (dtype, attrs) in VAR_ATTRS.items():
                var = nc.variables[name]
                if dtype is not None:
                    assert var.dtype == np.dtype(dtype), (name, var.dtype)
                have = set(var.ncattrs())
                for attr, value in attrs.items():
                    assert attr in have, f"{f.name}: {name} lacks {attr}"
                    if value is not None:
                        assert getattr(var, attr) == value, (name, attr)
            for name, unit in UNITS.items():
                assert nc.variables[name].units == unit


def test_qc_variables_carry_the_flag_table(files: list[Path]) -> None:
    for f in files:
        with netCDF4.Dataset(f) as nc:
            for base in QC_OF:
                qc = nc.variables[f"{base}_qc"]
                assert all(a in qc.ncattrs() for a in QC_ATTRS), (f.name, base)
                assert qc.dtype == np.int8 and list(qc.flag_values) == list(range(10))
                assert len(qc.flag_meanings.split()) == 10
            # measured values: no QC performed (0); the depth-averaged current is not estimated (9)
            assert set(np.asarray(nc.variables["temperature_qc"][:]).tolist()) == {0}
            assert int(nc.variables["u_qc"][...]) == 9 and np.ma.is_masked(nc.variables["u"][...])


def test_global_attributes_present_and_not_empty(files: list[Path]) -> None:
    for f in files:
        with netCDF4.Dataset(f) as nc:
            for attr in GLOBAL_ATTRS:
                assert attr in nc.ncattrs(), (f.name, attr)
                v = getattr(nc, attr)
                assert not isinstance(v, str) or v.strip(), (f.name, attr)
            assert nc.format_version == "IOOS_Glider_NetCDF_v2.0.nc"
            assert nc.sea_name == "South China Sea (Nan Hai)"  # NODC sea names list spelling
            # the one rule knowingly broken: a DUV is none of NCEI's four glider types (docs/fields.md)
            assert nc.platform_type == PLATFORM_TYPE and nc.platform_type not in NCEI_PLATFORM_TYPES


def test_profile_data_are_valid(files: list[Path]) -> None:
    for f in files:
        with netCDF4.Dataset(f) as nc:
            t = nc.variables["time"][:]
            assert np.all(np.diff(t) > 0)  # check_monotonically_increasing_time
            z = nc.variables["depth"][:]
            assert t.count() * z.count() >= 2  # check_dim_no_data
            assert abs(np.diff(z[~np.ma.getmaskarray(z)]).sum()) > 1e-4  # check_depth_array
            assert nc.variables["profile_id"][...] >= 1
            assert t.min() <= nc.variables["profile_time"][...] <= t.max()


def test_the_files_read_back_as_the_same_casts(files: list[Path]) -> None:
    s = synthetic_samples(seed=4, days=0.5, profiles=(4, 4), depths_m=(300.0, 200.0), side_m=5_000.0)
    d = load_files(files)
    # the platform is the file's trajectory (deployment) name: vehicle and start time
    assert [v.split("-")[0] for v in d.meta.vehicles.values()] == ["DUV1", "DUV2"]
    cast = split_casts(s)
    assert int(d.cast.max()) == int(cast.max())  # every file a profile (profile_id scalar)
    kept = (cast >= 0) & (s.pressure_dbar >= 0.5)
    assert d.samples.n == int(kept.sum())
    assert np.allclose(np.sort(d.samples.temperature_c), np.sort(s.temperature_c[kept]))

"""The ocean's parameters (:class:`OceanConfig`), validated on construction.

User input, off the per-step path: this module stays Python while :mod:`sim.ocean` is compiled (a compiled
constructor would raise TypeError before the ConfigError; docs/architecture.md).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError

_SOURCE = "OceanConfig"
_POLARITIES = ("warm", "cold", "random")
#: The stratifications (sim.ocean_profiles.PROFILES; repeated here so this module imports no gsw/scipy).
_PROFILES = ("south_china_sea", "sargasso_sea")
#: The file a run directory keeps its ocean in (written by ``duv fleet``, read by ``duv fields``).
OCEAN_JSON = "ocean.json"


def _check(name: str, value: float, lo: float, hi: float, unit: str) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not (lo <= value <= hi):
        raise ConfigError(_SOURCE, name, f"must be a number in [{lo:g}, {hi:g}] {unit} (got {value!r})")


def _check_flag(name: str, value: object) -> None:
    if not isinstance(value, bool):
        raise ConfigError(_SOURCE, name, f"must be true or false (got {value!r})")


@dataclass(frozen=True)
class OceanConfig:
    """Ocean parameters (SI units; angles in degrees). Validated on construction.

    The defaults describe the South China Sea near the paper's trial area: a 50 km warm eddy placed by the
    seed within ``eddy_placement_radius_m`` of the origin and drifting at 0.07 m/s, an M2-like internal tide
    (8 m, 12.42 h, 40 km) plus a shorter wave (4 m, 3 h, 15 km), and a 0.15 m/s surface current decaying to
    0.02 m/s at depth.
    """

    profile: str = "south_china_sea"
    latitude_deg: float = 18.0
    longitude_deg: float = 116.0
    max_depth_m: float = 6000.0
    table_step_m: float = 1.0
    # the 3-D, time-varying perturbation
    perturbations: bool = True
    eddy_polarity: str = "warm"  # warm (anticyclonic, isotherms down), cold (cyclonic) or random (seeded)
    eddy_radius_m: float = 50_000.0  # e-folding radius of the Gaussian, exp(-r^2 / (2 R^2))
    eddy_displacement_m: float = 20.0  # isotherm displacement at the centre, at the structure's peak
    eddy_decay_depth_m: float = 800.0  # e-folding depth of the eddy's vertical structure
    eddy_placement_radius_m: float = 60_000.0  # initial centre uniform in a disc of this radius (seeded)
    # the initial centre given instead (x north, y east of the origin) [m]; None: placed by the seed
    eddy_north_m: float | None = None
    eddy_east_m: float | None = None
    eddy_drift_speed_mps: float = 0.07  # drift direction is seeded
    eddy_surface_temperature_anomaly_c: float = 0.5  # mixed-layer anomaly at the centre (sign of polarity)
    eddy_surface_salinity_anomaly_psu: float = 0.05
    internal_wave_amplitude_m: float = 8.0
    internal_wave_period_s: float = 44_712.0  # M2, 12.42 h
    internal_wave_wavelength_m: float = 40_000.0
    internal_wave2_amplitude_m: float = 4.0
    internal_wave2_period_s: float = 10_800.0
    internal_wave2_wavelength_m: float = 15_000.0
    internal_wave_peak_depth_m: float = 150.0  # mode-1-like shape (z/zp) exp(1 - z/zp)
    # currents
    currents: bool = True
    current_surface_mps: float = 0.15
    current_deep_mps: float = 0.02
    current_decay_depth_m: float = 200.0
    current_toward_deg: float = 45.0  # direction the background current flows toward, clockwise from north
    eddy_currents: bool = False  # geostrophic swirl of the eddy (needs perturbations)
    eddy_current_max_mps: float = 0.3  # peak swirl speed, at r = R

    def __post_init__(self) -> None:
        if self.profile not in _PROFILES:
            raise ConfigError(
                _SOURCE, "profile", f"must be one of {', '.join(_PROFILES)} (got {self.profile!r})"
            )
        if self.eddy_polarity not in _POLARITIES:
            raise ConfigError(
                _SOURCE,
                "eddy_polarity",
                f"must be one of {', '.join(_POLARITIES)} (got {self.eddy_polarity!r})",
            )
        for flag in ("perturbations", "currents", "eddy_currents"):
            _check_flag(flag, getattr(self, flag))
        _check("latitude_deg", self.latitude_deg, -80.0, 80.0, "deg")
        _check("longitude_deg", self.longitude_deg, -180.0, 360.0, "deg")
        _check("max_depth_m", self.max_depth_m, 100.0, 11_000.0, "m")
        _check("table_step_m", self.table_step_m, 0.1, 10.0, "m")
        _check("eddy_radius_m", self.eddy_radius_m, 1_000.0, 500_000.0, "m")
        _check("eddy_displacement_m", self.eddy_displacement_m, 0.0, 100.0, "m")
        _check("eddy_decay_depth_m", self.eddy_decay_depth_m, 50.0, 10_000.0, "m")
        _check("eddy_placement_radius_m", self.eddy_placement_radius_m, 0.0, 1_000_000.0, "m")
        if (self.eddy_north_m is None) != (self.eddy_east_m is None):
            missing = "eddy_east_m" if self.eddy_east_m is None else "eddy_north_m"
            raise ConfigError(_SOURCE, missing, "must be given with the other eddy centre coordinate")
        for name in ("eddy_north_m", "eddy_east_m"):
            value = getattr(self, name)
            if value is not None:
                _check(name, value, -1_000_000.0, 1_000_000.0, "m")
        _check("eddy_drift_speed_mps", self.eddy_drift_speed_mps, 0.0, 1.0, "m/s")
        # The fast path linearises in the surface anomaly: larger anomalies would exceed its error budget.
        _check(
            "eddy_surface_temperature_anomaly_c", self.eddy_surface_temperature_anomaly_c, 0.0, 1.0, "deg C"
        )
        _check("eddy_surface_salinity_anomaly_psu", self.eddy_surface_salinity_anomaly_psu, 0.0, 0.3, "psu")
        _check("internal_wave_amplitude_m", self.internal_wave_amplitude_m, 0.0, 50.0, "m")
        _check("internal_wave_period_s", self.internal_wave_period_s, 600.0, 1e6, "s")
        _check("internal_wave_wavelength_m", self.internal_wave_wavelength_m, 500.0, 1e6, "m")
        _check("internal_wave2_amplitude_m", self.internal_wave2_amplitude_m, 0.0, 50.0, "m")
        _check("internal_wave2_period_s", self.internal_wave2_period_s, 600.0, 1e6, "s")
        _check("internal_wave2_wavelength_m", self.internal_wave2_wavelength_m, 500.0, 1e6, "m")
        _check("internal_wave_peak_depth_m", self.internal_wave_peak_depth_m, 10.0, 2_000.0, "m")
        _check("current_surface_mps", self.current_surface_mps, 0.0, 3.0, "m/s")
        _check("current_deep_mps", self.current_deep_mps, 0.0, 3.0, "m/s")
        _check("current_decay_depth_m", self.current_decay_depth_m, 1.0, 10_000.0, "m")
        _check("current_toward_deg", self.current_toward_deg, -360.0, 360.0, "deg")
        _check("eddy_current_max_mps", self.eddy_current_max_mps, 0.0, 3.0, "m/s")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = _SOURCE) -> OceanConfig:
        """Build from a parsed file section (e.g. a mission's ``[ocean]`` table); unknown keys are errors."""
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise ConfigError(source, str(key), f"unknown ocean key; allowed: {', '.join(sorted(known))}")
        try:
            return cls(**dict(data))
        except ConfigError as err:
            raise ConfigError(source, err.field, err.allowed) from None

    def as_dict(self) -> dict[str, Any]:
        """Every field by name (JSON-ready): what a run directory's ``ocean.json`` holds."""
        return asdict(self)


def write_ocean_json(path: Path, config: OceanConfig, seed: int) -> None:
    """Write the ocean a run flew in (its seed and every :class:`OceanConfig` field) to ``path``."""
    path.write_text(json.dumps({"seed": seed, "config": config.as_dict()}, indent=2) + "\n")


def load_run_ocean(run_dir: Path | str | Sequence[Path | str]) -> OceanConfig:
    """The ocean a run directory was flown in: its ``ocean.json``, else the default ocean.

    Runs made before ``ocean.json`` existed flew the default ocean (a fleet ignored ``[ocean]`` then), so the
    default is the right truth for them. Data files (not a directory) have no ocean: the default is returned
    and the caller scores no truth for them anyway.
    """
    if not isinstance(run_dir, (str, Path)):
        dirs = [Path(p) for p in run_dir if Path(p).is_dir()]
        if len(dirs) != 1:
            return OceanConfig()
        run_dir = dirs[0]
    path = Path(run_dir) / OCEAN_JSON
    if not path.is_file():
        return OceanConfig()
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError(str(path), "-", f"must be JSON written by duv fleet ({exc})"[:200]) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("config"), dict):
        raise ConfigError(str(path), "config", "must be a table of OceanConfig fields")
    return OceanConfig.from_mapping(doc["config"], str(path))

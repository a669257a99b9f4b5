"""Background ocean profiles (stratifications) and the depth tables the fast ocean path reads.

The background is analytic in depth only; :class:`DepthTables` evaluates it once, with TEOS-10 (``gsw``), on
a uniform depth grid, together with the partial derivatives the fast path needs to linearise density and
conductivity about a table row. Every table is a plain Python list of floats (indexing a list returns an
existing float object, so the hot path allocates nothing and avoids numpy scalar overhead).

Shapes (chosen to resemble South China Sea climatology near 18 N, 116 E; see docs/ocean.md):

- temperature: a ~40 m mixed layer at ~28.4 deg C, a two-scale exponential thermocline (12.3 deg C at
  300 m) and a slow decay to ~2.2 deg C at 3500 m and ~2.0 deg C at 6000 m;
- practical salinity: ~33.55 at the surface, a subsurface maximum ~34.6 near 150 m, an intermediate minimum
  ~34.39 near 450 m, and 34.62 below ~1000 m.

A second stratification, ``sargasso_sea`` (subtropical North Atlantic near Bermuda), is read from knots in
``sim/data/stratification_sargasso_sea.toml`` (the file says where its numbers come from) and interpolated
by a monotone cubic (PCHIP), so it has no kinks for the displacement to turn into steps.
"""

from __future__ import annotations

import tomllib
from functools import lru_cache
from pathlib import Path

import gsw
import numpy as np
from scipy.interpolate import PchipInterpolator

#: The stratifications :class:`DepthTables` knows (``OceanConfig.profile``); the first is the default.
PROFILES = ("south_china_sea", "sargasso_sea")
_DATA = Path(__file__).resolve().parent / "data"

#: Temperature profile constants [deg C, m].
T_SURFACE_C = 28.4
T_DEEP_C = 2.0
T_SHALLOW_WEIGHT = 0.568  # share of the shallow exponential; sets T(300 m) ~ 12.3 deg C
T_SHALLOW_SCALE_M = 120.0
T_DEEP_SCALE_M = 900.0
MIXED_LAYER_DEPTH_M = 40.0
MIXED_LAYER_SMOOTH_M = 10.0  # softplus width of the mixed-layer base

#: Salinity profile constants [psu, m].
S_SURFACE_PSU = 33.55
S_DEEP_PSU = 34.62
S_SURFACE_SCALE_M = 80.0
S_MAX_ANOMALY_PSU = 0.25  # subsurface (Kuroshio-origin) salinity maximum
S_MAX_DEPTH_M = 150.0
S_MAX_WIDTH_M = 60.0
S_MIN_ANOMALY_PSU = -0.25  # intermediate-water salinity minimum
S_MIN_DEPTH_M = 450.0
S_MIN_WIDTH_M = 150.0

# Finite-difference steps for the table derivatives (central differences through gsw).
_DT_C = 0.01
_DS_PSU = 0.01
_DP_DBAR = 1.0


def _below_mixed_layer_m(z_m: np.ndarray) -> np.ndarray:
    """Depth below the mixed-layer base, smoothed (softplus) so the profile has no kink."""
    s = MIXED_LAYER_SMOOTH_M
    return s * np.log1p(np.exp((np.asarray(z_m, dtype=float) - MIXED_LAYER_DEPTH_M) / s))


def background_temperature_c(z_m: np.ndarray) -> np.ndarray:
    """In-situ temperature of the unperturbed background at depth ``z_m`` (m, down positive)."""
    zt = _below_mixed_layer_m(z_m)
    w = T_SHALLOW_WEIGHT
    shape = w * np.exp(-zt / T_SHALLOW_SCALE_M) + (1.0 - w) * np.exp(-zt / T_DEEP_SCALE_M)
    return T_DEEP_C + (T_SURFACE_C - T_DEEP_C) * shape


def background_salinity_psu(z_m: np.ndarray) -> np.ndarray:
    """Practical salinity of the unperturbed background at depth ``z_m``."""
    z = np.asarray(z_m, dtype=float)
    zt = _below_mixed_layer_m(z)
    s = S_DEEP_PSU - (S_DEEP_PSU - S_SURFACE_PSU) * np.exp(-zt / S_SURFACE_SCALE_M)
    s = s + S_MAX_ANOMALY_PSU * np.exp(-(((z - S_MAX_DEPTH_M) / S_MAX_WIDTH_M) ** 2))
    return s + S_MIN_ANOMALY_PSU * np.exp(-(((z - S_MIN_DEPTH_M) / S_MIN_WIDTH_M) ** 2))


@lru_cache(maxsize=4)
def _knots(profile: str) -> tuple[PchipInterpolator, PchipInterpolator]:
    """The (temperature, salinity) interpolants of a stratification read from its knots file."""
    with open(_DATA / f"stratification_{profile}.toml", "rb") as f:
        data = tomllib.load(f)
    z = np.asarray(data["depth_m"], dtype=float)
    t = np.asarray(data["temperature_c"], dtype=float)
    s = np.asarray(data["salinity_psu"], dtype=float)
    return PchipInterpolator(z, t), PchipInterpolator(z, s)


def profile_temperature_c(profile: str, z_m: np.ndarray) -> np.ndarray:
    """Background in-situ temperature of stratification ``profile`` (one of :data:`PROFILES`)."""
    if profile == PROFILES[0]:
        return background_temperature_c(z_m)
    return np.asarray(_knots(profile)[0](np.asarray(z_m, dtype=float)), dtype=float)


def profile_salinity_psu(profile: str, z_m: np.ndarray) -> np.ndarray:
    """Background practical salinity of stratification ``profile`` (one of :data:`PROFILES`)."""
    if profile == PROFILES[0]:
        return background_salinity_psu(z_m)
    return np.asarray(_knots(profile)[1](np.asarray(z_m, dtype=float)), dtype=float)


def teos10_state(
    temperature_c: np.ndarray,
    salinity_psu: np.ndarray,
    pressure_dbar: np.ndarray,
    longitude_deg: float,
    latitude_deg: float,
) -> dict[str, np.ndarray]:
    """TEOS-10 straight from gsw: SA, CT, in-situ density [kg/m3] and conductivity [S/m].

    This is the reference the fast path is tested against and what :meth:`sim.ocean.Ocean.truth_fields`
    returns. ``gsw.C_from_SP`` returns mS/cm; S/m = mS/cm / 10.
    """
    sa = gsw.SA_from_SP(salinity_psu, pressure_dbar, longitude_deg, latitude_deg)
    ct = gsw.CT_from_t(sa, temperature_c, pressure_dbar)
    return {
        "absolute_salinity_g_kg": np.asarray(sa, dtype=float),
        "conservative_temperature_c": np.asarray(ct, dtype=float),
        "density_kg_m3": np.asarray(gsw.rho(sa, ct, pressure_dbar), dtype=float),
        "conductivity_s_per_m": np.asarray(gsw.C_from_SP(salinity_psu, temperature_c, pressure_dbar), float)
        / 10.0,
    }


class DepthTables:
    """The background and its TEOS-10 derivatives on a uniform depth grid ``z = k * dz_m``, k = 0..n-1.

    Each list has one extra trailing copy of its last row so that linear interpolation may read ``[k + 1]``
    at the bottom row without a branch. Attributes (all ``list[float]``):
    ``z_m, temperature_c, salinity_psu, pressure_dbar, density_kg_m3, conductivity_s_per_m`` and the partial
    derivatives ``drho_dt, drho_ds, drho_dp`` [kg/m3 per deg C, psu, dbar] and ``dc_dt, dc_ds, dc_dp`` [S/m
    per deg C, psu, dbar], taken with respect to in-situ temperature, practical salinity and pressure.
    The numpy arrays (without the pad) are kept as ``*_np`` for vectorised use.
    """

    def __init__(
        self,
        max_depth_m: float,
        dz_m: float,
        longitude_deg: float,
        latitude_deg: float,
        profile: str = PROFILES[0],
    ) -> None:
        n = round(max_depth_m / dz_m) + 1
        z = np.arange(n, dtype=float) * dz_m
        t = profile_temperature_c(profile, z)
        s = profile_salinity_psu(profile, z)
        p = np.asarray(gsw.p_from_z(-z, latitude_deg), dtype=float)
        lon, lat = longitude_deg, latitude_deg

        def rho(tt: np.ndarray, ss: np.ndarray, pp: np.ndarray) -> np.ndarray:
            return teos10_state(tt, ss, pp, lon, lat)["density_kg_m3"]

        def cond(tt: np.ndarray, ss: np.ndarray, pp: np.ndarray) -> np.ndarray:
            return np.asarray(gsw.C_from_SP(ss, tt, pp), dtype=float) / 10.0

        pm = np.maximum(p - _DP_DBAR, 0.0)  # one-sided at the surface: pressure cannot go below 0
        dp = p + _DP_DBAR - pm
        self.dz_m = dz_m
        self.n = n
        self.z_np = z
        self.temperature_np = t
        self.salinity_np = s
        self.pressure_np = p
        self.density_np = rho(t, s, p)
        self.conductivity_np = cond(t, s, p)
        drho_dt = (rho(t + _DT_C, s, p) - rho(t - _DT_C, s, p)) / (2 * _DT_C)
        drho_ds = (rho(t, s + _DS_PSU, p) - rho(t, s - _DS_PSU, p)) / (2 * _DS_PSU)
        drho_dp = (rho(t, s, p + _DP_DBAR) - rho(t, s, pm)) / dp
        dc_dt = (cond(t + _DT_C, s, p) - cond(t - _DT_C, s, p)) / (2 * _DT_C)
        dc_ds = (cond(t, s + _DS_PSU, p) - cond(t, s - _DS_PSU, p)) / (2 * _DS_PSU)
        dc_dp = (cond(t, s, p + _DP_DBAR) - cond(t, s, pm)) / dp

        def padded(a: np.ndarray) -> list[float]:
            out: list[float] = np.append(a, a[-1]).tolist()
            return out

        self.z_m = padded(z)
        self.temperature_c = padded(t)
        self.salinity_psu = padded(s)
        self.pressure_dbar = padded(p)
        self.density_kg_m3 = padded(self.density_np)
        self.conductivity_s_per_m = padded(self.conductivity_np)
        self.drho_dt = padded(drho_dt)
        self.drho_ds = padded(drho_ds)
        self.drho_dp = padded(drho_dp)
        self.dc_dt = padded(dc_dt)
        self.dc_ds = padded(dc_ds)
        self.dc_dp = padded(dc_dp)

"""Conductivity on the grid, derived from the kriged temperature and salinity by TEOS-10 (not kriged itself).

A CTD measures conductivity, but practical salinity is computed from it (``gsw.SP_from_C``) sample by sample
(:func:`tools.fields.samples.add_teos10`), so the conductivity field carries no information that the
temperature and salinity fields do not. Kriging it as a third variable cost a third of ``duv fields``' fit
and kriging time and could give a field inconsistent with the other two (docs/fields.md, round 7). Here it
is ``gsw.C_from_SP`` of the kriged salinity and temperature at each depth's pressure (``gsw.p_from_z``).

Its kriging standard deviation is the bound ``|dC/dT| sT + |dC/dS| sS`` (Cauchy-Schwarz): the errors of T
and S are correlated (an error in the heave moves both along the column's T-S relation) by an amount the
kriging does not estimate, and the bound holds whatever that correlation is.
"""

from __future__ import annotations

import gsw
import numpy as np

#: Each derived variable and the kriged variables it comes from (temperature, salinity).
DERIVED_FROM: dict[str, tuple[str, str]] = {"conductivity_s_per_m": ("temperature_c", "salinity_psu")}
#: Variables ``duv fields`` kriges: the rest of :data:`tools.fields.profiles.VARIABLES` is derived.
KRIGED: tuple[str, ...] = ("temperature_c", "salinity_psu")
#: Steps of the central differences that give the sensitivities [degC], [psu].
_DT_C = 1e-3
_DS_PSU = 1e-4


def grid_pressure_dbar(z_m: np.ndarray, latitude_deg: float) -> np.ndarray:
    """Sea pressure at depths ``z_m`` [m, positive down] at ``latitude_deg`` (TEOS-10 ``gsw.p_from_z``;
    within the CTD's noise of what the casts measured)."""
    out: np.ndarray = np.asarray(gsw.p_from_z(-np.asarray(z_m, dtype=float), latitude_deg), dtype=float)
    return out


def _c_s_per_m(sp: np.ndarray, t_c: np.ndarray, p_dbar: np.ndarray) -> np.ndarray:
    # gsw returns mS/cm: 1 S/m = 10 mS/cm
    return np.asarray(gsw.C_from_SP(sp, t_c, p_dbar), dtype=float) / 10.0


def conductivity(
    t_c: np.ndarray, sp: np.ndarray, p_dbar: np.ndarray, var_t: np.ndarray, var_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(conductivity [S/m], its variance) from temperature, practical salinity and pressure (broadcast) and
    the variances of T and S; the variance is the square of the bound in the module's docstring."""
    c = _c_s_per_m(sp, t_c, p_dbar)
    dc_dt = (_c_s_per_m(sp, t_c + _DT_C, p_dbar) - _c_s_per_m(sp, t_c - _DT_C, p_dbar)) / (2 * _DT_C)
    dc_ds = (_c_s_per_m(sp + _DS_PSU, t_c, p_dbar) - _c_s_per_m(sp - _DS_PSU, t_c, p_dbar)) / (2 * _DS_PSU)
    sd = np.abs(dc_dt) * np.sqrt(np.maximum(var_t, 0.0)) + np.abs(dc_ds) * np.sqrt(np.maximum(var_s, 0.0))
    return c, sd**2

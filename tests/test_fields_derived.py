"""Conductivity derived from temperature and salinity (TEOS-10), its error bound; the compiled covariance."""

from __future__ import annotations

from dataclasses import replace

import gsw
import numpy as np
import pytest

from tools.fields.derived import conductivity, grid_pressure_dbar
from tools.fields.variogram import MetricModel, with_long_component, with_tidal_component


def test_conductivity_is_gsw_of_temperature_salinity_and_pressure() -> None:
    t = np.array([2.0, 10.0, 25.0])
    sp = np.array([34.9, 35.2, 36.1])
    p = np.array([1000.0, 200.0, 5.0])
    c, var = conductivity(t, sp, p, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(c, gsw.C_from_SP(sp, t, p) / 10.0, rtol=1e-12)
    np.testing.assert_array_equal(var, 0.0)


@pytest.mark.parametrize("rho", [-1.0, -0.5, 0.0, 0.5, 1.0])
def test_the_std_bounds_the_conductivity_error_whatever_the_correlation(rho: float) -> None:
    """Errors of T and S drawn with correlation ``rho``: the spread of the resulting conductivity error never
    exceeds the derived std, and reaches it when the errors are fully correlated (both partials > 0)."""
    rng = np.random.default_rng(1)
    n = 200_000
    t0, s0, p0, st, ss = 12.0, 35.0, 300.0, 0.3, 0.03
    z1, z2 = rng.standard_normal(n), rng.standard_normal(n)
    dt = st * z1
    ds = ss * (rho * z1 + np.sqrt(1.0 - rho**2) * z2)
    c_true = gsw.C_from_SP(s0, t0, p0) / 10.0
    err = gsw.C_from_SP(s0 + ds, t0 + dt, p0) / 10.0 - c_true
    _c, var = conductivity(np.array(t0), np.array(s0), np.array(p0), np.array(st**2), np.array(ss**2))
    sd = float(np.sqrt(var))
    assert np.std(err) <= sd * 1.005
    if rho == 1.0:
        assert np.std(err) == pytest.approx(sd, rel=0.01)
    if rho == -1.0:  # the two effects then partly cancel: the bound is loose there
        assert np.std(err) < 0.9 * sd


def test_grid_pressure_is_teos10s_of_depth_and_latitude() -> None:
    z = np.array([0.0, 100.0, 1000.0])
    np.testing.assert_allclose(grid_pressure_dbar(z, 18.0), gsw.p_from_z(-z, 18.0), rtol=1e-12)
    assert grid_pressure_dbar(z, 60.0)[2] > grid_pressure_dbar(z, 0.0)[2]  # gravity grows to the poles


def _models() -> list[MetricModel]:
    base = MetricModel("Gaussian", 1.3, 0.1, 5_000.0, 100.0, 3_600.0)
    nested = with_long_component(base, 0.3, 50_000.0, 1_000.0, 4 * 86_400.0)
    tidal = with_tidal_component(nested, 0.6, 10_000.0, 1_000.0, 4 * 86_400.0, 12.42 * 3600.0)
    out = []
    for family in ("Exponential", "Gaussian"):
        out += [replace(m, family=family) for m in (base, nested, tidal)]
    return out


@pytest.mark.parametrize("model", _models(), ids=lambda m: f"{m.family}-{m.nested}-{m.tidal}")
def test_a_systems_own_covariance_is_symmetric_and_positive_semidefinite(model: MetricModel) -> None:
    """What the kriging solve needs of the matrix (the numba kernel that filled one triangle is gone)."""
    rng = np.random.default_rng(2)
    a = rng.normal(size=(80, 4)) * 2.0
    c = model.covariance_between(a, a)
    np.testing.assert_array_equal(c, c.T)
    assert np.linalg.eigvalsh(c).min() > -1e-9 * np.abs(c).max()
    np.testing.assert_allclose(np.diag(c), np.full(80, c[0, 0]), rtol=0, atol=1e-12)  # stationary

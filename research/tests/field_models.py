"""For the kriging-model tests: random points in a trial-sized box, the covariance from the variogram."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from research.fields.reconstruct import coverage
from tools.fields.kriging import krige
from tools.fields.profiles import BinnedProfiles
from tools.fields.variogram import MetricModel


def physical_points(rng: np.random.Generator, n: int, t_lo: float, t_hi: float) -> np.ndarray:
    """``n`` points (x, y [m] in 20 km, depth [m] in 400 m, time [s] in [t_lo, t_hi]), shape (n, 4)."""
    return np.column_stack(
        (
            rng.uniform(0, 20000, n),
            rng.uniform(0, 20000, n),
            rng.uniform(0, 400, n),
            rng.uniform(t_lo, t_hi, n),
        )
    )


def reference_covariance(m: MetricModel, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The covariance from the variogram in physical lags (metres, seconds): C = sill + nugget - gamma;
    independent of the scaled-space code the kriging uses."""
    h = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    dz = np.abs(a[:, None, 2] - b[None, :, 2])
    dt = np.abs(a[:, None, 3] - b[None, :, 3])
    out: np.ndarray = m.total_sill + m.nugget - m.gamma(h, dz, dt)
    return out


def wave_covariance(m: MetricModel, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The covariance of a model with a propagating tidal component, written out in physical lags: the
    components without the tide (:func:`reference_covariance`) plus sill3 x the Gaussian envelope x
    (1 - share3b) cos(k . d - 2 pi dt / period3) + share3b cos(k3b . d - 2 pi dt / period3b), from the
    model's fields (not its own ``waves()``)."""
    d = a[:, None, :] - b[None, :, :]
    env = (d[..., 0] ** 2 + d[..., 1] ** 2) / m.range3_h_m**2 + (d[..., 2] / m.range3_z_m) ** 2
    env = env + (d[..., 3] / m.range3_t_s) ** 2
    one = np.cos(
        m.wave3_kx_per_m * d[..., 0] + m.wave3_ky_per_m * d[..., 1] - 2 * np.pi * d[..., 3] / m.period3_s
    )
    phase = (1.0 - m.share3b) * one
    if m.share3b > 0.0:
        lag = (
            m.wave3b_kx_per_m * d[..., 0]
            + m.wave3b_ky_per_m * d[..., 1]
            - 2 * np.pi * d[..., 3] / m.period3b_s
        )
        phase = phase + m.share3b * np.cos(lag)
    out: np.ndarray = reference_covariance(replace(m, sill3=0.0), a, b) + m.sill3 * np.exp(-env) * phase
    return out


def assert_every_covariance_path_matches(
    m: MetricModel, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wave_covariance` equals the model's three covariance paths (numpy between two point sets, the
    lag form, and a system's own matrix, compiled for Exponential and Gaussian) on random points, and that
    own matrix is positive semi-definite; returns the scaled points and the matrix."""
    a, b = physical_points(rng, 60, 0.0, 5e5), physical_points(rng, 40, 0.0, 5e5)
    sa, sb = m.scale(*a.T), m.scale(*b.T)
    ref = wave_covariance(m, a, b)
    np.testing.assert_allclose(m.covariance_between(sa, sb), ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(m.covariance(sa[:, None, :] - sb[None, :, :]), ref, rtol=1e-9, atol=1e-12)
    full = m.covariance_between(sa, sa)
    np.testing.assert_allclose(full, wave_covariance(m, a, a), rtol=1e-9, atol=1e-12)
    assert np.linalg.eigvalsh(full).min() > -1e-9
    return sa, full


def krige_drawn_fields(
    truth: MetricModel,
    models: dict[str, MetricModel],
    draw_points: Callable[[np.random.Generator], tuple[np.ndarray, int]],
    seeds: range,
    covariance: Callable[[MetricModel, np.ndarray, np.ndarray], np.ndarray] = reference_covariance,
) -> tuple[dict[str, float], float]:
    """For each seed: a field drawn from ``truth`` (its ``covariance`` of physical points) at the points
    ``draw_points`` gives (data first, then targets; and the number of data), observed with the nugget's
    noise at the data, simple-kriged by each of ``models`` at the targets. Returns each model's RMSE over
    every draw and the 95 % coverage of the first model's intervals."""
    errs: dict[str, list[np.ndarray]] = {k: [] for k in models}
    first = next(iter(models))
    var_first: list[np.ndarray] = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        pts, n_data = draw_points(rng)
        c = covariance(truth, pts, pts) - truth.nugget + 1e-9 * np.eye(pts.shape[0])
        f = np.linalg.cholesky(c) @ rng.standard_normal(pts.shape[0])
        obs = f[:n_data] + rng.normal(0.0, np.sqrt(truth.nugget), n_data)
        for name, model in models.items():
            r = krige(
                model, model.scale(*pts[:n_data].T), obs, model.scale(*pts[n_data:].T),
                n_neighbours=n_data, simple=True,
            )  # fmt: skip
            errs[name].append(r.estimate - f[n_data:])
            if name == first:
                var_first.append(r.variance)
    rmse = {k: float(np.sqrt(np.mean(np.concatenate(v) ** 2))) for k, v in errs.items()}
    return rmse, coverage(np.concatenate(errs[first]), np.concatenate(var_first))


def heaved_casts(cast_t: np.ndarray, sid: np.ndarray, cx: np.ndarray, eta: np.ndarray) -> BinnedProfiles:
    """Casts binned every 10 m to 400 m of a column of 0.04 degC/m heaved by ``eta`` [m] per cast (at times
    ``cast_t``, by vehicles ``sid``, at x = ``cx``, y = 0); salinity uniform, conductivity 0.1 x T."""
    z = np.arange(5.0, 400.0, 10.0)
    cast = np.repeat(np.arange(sid.size), z.size)
    zz = np.tile(z, sid.size)
    t_c = 28.0 - 0.04 * (zz - eta[cast])
    values = {"temperature_c": t_c, "salinity_psu": 34.6 + 0.0 * zz, "conductivity_s_per_m": 0.1 * t_c}
    return BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), cast_t[cast], zz, values,
        sid, np.ones(sid.size), cast_t, cx, np.zeros(sid.size),
    )  # fmt: skip

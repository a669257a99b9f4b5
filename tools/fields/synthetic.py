"""Synthetic CTD casts sampled from the ocean's ground truth along a network-trial-like plan.

For benchmarks and tests that must not wait for a week of lockstep simulation: two vehicles work triangular
paths for ``days`` (DUV1 to 1000 m, DUV2 to 600 m, the paper's 23 + 32 = 55 profiles), each an Argo-like
descent at 0.4 m/s and ascent at 0.6 m/s sampled at 0.5 Hz, the position moving along the triangle during the
dive. Values are :meth:`sim.ocean.Ocean.truth_fields` plus SBE 49-like noise, so the reconstruction sees
what the lockstep run's CTD would give, minus the vehicle dynamics.
"""

from __future__ import annotations

import math

import numpy as np

from hil.geodesy import latlon_from_xy
from sim.ocean import Ocean
from tools.fields.samples import CtdSamples, add_teos10


def _triangle(
    n: int, centre: tuple[float, float], side_m: float, phase: float
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` stations spread evenly around an equilateral triangle (x north, y east)."""
    r = side_m / math.sqrt(3.0)
    ang = phase + np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0, 2.0 * math.pi])
    vx = centre[0] + r * np.cos(ang)
    vy = centre[1] + r * np.sin(ang)
    s = np.linspace(0.0, 3.0, n, endpoint=False)
    k = np.floor(s).astype(int)
    f = s - k
    return vx[k] + f * (vx[k + 1] - vx[k]), vy[k] + f * (vy[k + 1] - vy[k])


def synthetic_samples(
    seed: int = 0,
    *,
    days: float = 6.0,
    profiles: tuple[int, int] = (23, 32),
    depths_m: tuple[float, float] = (1000.0, 600.0),
    side_m: float = 30_000.0,
    noise: bool = True,
    lat0_deg: float = 18.0,
    lon0_deg: float = 116.0,
) -> CtdSamples:
    """CTD samples of two vehicles (system ids 1 and 2) from ``Ocean(seed=seed)``'s truth."""
    ocean = Ocean(seed=seed)
    rng = np.random.default_rng(seed + 1000)
    cols: dict[str, list[np.ndarray]] = {k: [] for k in ("sid", "t", "x", "y", "z")}
    centres = ((-8_000.0, -8_000.0), (8_000.0, 8_000.0))
    for v, (n_prof, depth) in enumerate(zip(profiles, depths_m, strict=True)):
        px, py = _triangle(n_prof, centres[v], side_m, phase=0.5 * v)
        start = 86_400.0 * v * 0.8  # DUV2 starts a day later, as in the paper
        period = (days * 86_400.0 - start) / n_prof
        for k in range(n_prof):
            t0 = start + k * period
            t_down = depth / 0.4
            t_up = depth / 0.6
            t = np.arange(0.0, t_down + t_up, 2.0)
            z = np.where(t < t_down, 0.4 * t, depth - 0.6 * (t - t_down))
            # the next station lies ~period * 0.1 m/s away: move a fifth of the way during the dive
            f = 0.2 * t / t[-1]
            k1 = (k + 1) % n_prof
            cols["x"].append(px[k] + f * (px[k1] - px[k]))
            cols["y"].append(py[k] + f * (py[k1] - py[k]))
            cols["t"].append(t0 + t)
            cols["z"].append(np.maximum(z, 0.5))
            cols["sid"].append(np.full(t.size, v + 1.0))
    sid, t, x, y, z = (np.concatenate(cols[k]) for k in ("sid", "t", "x", "y", "z"))
    tr = ocean.truth_fields(x, y, z, t)
    temp = tr["temperature_c"].copy()
    cond = tr["conductivity_s_per_m"].copy()
    pres = tr["pressure_dbar"].copy()
    if noise:
        temp += rng.normal(0.0, 0.002, temp.size)
        cond += rng.normal(0.0, 0.0003, cond.size)
        pres += rng.normal(0.0, 0.1, pres.size)
    lat, lon = latlon_from_xy(x, y, lat0_deg, lon0_deg)
    zero = np.zeros(t.size)  # synthetic casts: true positions, reported as GPS fixes
    s = CtdSamples(sid, t, x, y, lat, lon, pres, temp, cond, z, zero, zero)
    return add_teos10(s)

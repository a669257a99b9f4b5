"""The baselines kriging must beat: inverse-distance weighting and the nearest profile.

Both work the way a conventional analysis does: each cast is interpolated linearly in depth to the target's
depth, then the casts are combined horizontally. Distance is space-time, with the same time-to-space scale as
the fitted kriging model (range_h / range_t), so a week-old profile counts as far away: the comparison then
isolates what kriging's weights add, not a better notion of distance.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from tools.fields.profiles import BinnedProfiles


class ProfileMatrix:
    """Casts x depth bins of one variable and of the bins' positions (NaN where a cast has no data)."""

    def __init__(self, b: BinnedProfiles, name: str) -> None:
        k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
        self.bin_m = b.bin_m
        self.n_bins = int(k.max()) + 2
        shape = (b.n_casts, self.n_bins)
        self.value = np.full(shape, np.nan)
        self.x = np.full(shape, np.nan)
        self.y = np.full(shape, np.nan)
        self.t = np.full(shape, np.nan)
        self.value[b.cast, k] = b.values[name]
        self.x[b.cast, k] = b.x_m
        self.y[b.cast, k] = b.y_m
        self.t[b.cast, k] = b.t_s

    def at_depth(self, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(value, x, y, t) of every cast at each depth: arrays (len(z), n_casts), NaN where not covered."""
        f = np.clip(z_m / self.bin_m - 0.5, 0.0, self.n_bins - 1.000001)
        i0 = np.floor(f).astype(int)
        w = (f - i0)[:, None]
        out = []
        for m in (self.value, self.x, self.y, self.t):
            a = m[:, i0].T
            b = m[:, i0 + 1].T
            # at exactly a bin centre the neighbour may be missing: do not let NaN * 0 poison it
            v = np.where(w == 0.0, a, (1.0 - w) * a + w * b)
            out.append(v)
        return out[0], out[1], out[2], out[3]


def _distances(
    pm: ProfileMatrix, x: np.ndarray, y: np.ndarray, z: np.ndarray, t: np.ndarray, time_scale_m_per_s: float
) -> tuple[np.ndarray, np.ndarray]:
    v, px, py, pt = pm.at_depth(z)
    d = np.sqrt(
        (px - x[:, None]) ** 2 + (py - y[:, None]) ** 2 + (time_scale_m_per_s * (pt - t[:, None])) ** 2
    )
    d[np.isnan(v)] = np.inf
    return v, d


def _chunked_distances(
    pm: ProfileMatrix, x: np.ndarray, y: np.ndarray, z: np.ndarray, t: np.ndarray,
    time_scale_m_per_s: float, exclude_cast: int | np.ndarray | None, chunk: int,
) -> Iterator[tuple[slice, np.ndarray, np.ndarray]]:  # fmt: skip
    """(slice, values, distances) per chunk of points, the casts ``exclude_cast`` at infinite distance."""
    for a in range(0, x.size, chunk):
        s = slice(a, a + chunk)
        v, d = _distances(pm, x[s], y[s], z[s], t[s], time_scale_m_per_s)
        if exclude_cast is not None:
            d[:, exclude_cast] = np.inf
        yield s, v, d


def _raw_weights(d: np.ndarray, power: float) -> tuple[np.ndarray, np.ndarray]:
    """IDW's weights 1 / d^power (d floored at 1 m; 0 for casts not covering the depth) and their sum."""
    w = 1.0 / np.maximum(d, 1.0) ** power
    w[~np.isfinite(d)] = 0.0
    return w, w.sum(axis=1)


def _idw_of(v: np.ndarray, d: np.ndarray, power: float) -> np.ndarray:
    w, tot = _raw_weights(d, power)
    out: np.ndarray = np.where(
        tot > 0.0, (w * np.nan_to_num(v)).sum(axis=1) / np.where(tot > 0.0, tot, 1.0), np.nan
    )
    return out


def _nearest_of(v: np.ndarray, d: np.ndarray) -> np.ndarray:
    j = np.argmin(d, axis=1)
    rows = np.arange(j.size)
    est: np.ndarray = v[rows, j]
    est[~np.isfinite(d[rows, j])] = np.nan
    return est


def idw_and_nearest(
    pm: ProfileMatrix,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    t: np.ndarray,
    *,
    time_scale_m_per_s: float,
    power: float = 2.0,
    exclude_cast: int | np.ndarray | None = None,
    chunk: int = 4096,
) -> tuple[np.ndarray, np.ndarray]:
    """(IDW, nearest profile) at the points, from one computation of the distances (most of the cost).

    IDW: weights 1 / d^power over every cast covering the target's depth. Nearest profile: the value of
    the nearest cast (space-time distance) covering it. The cast or casts ``exclude_cast`` are left out of
    both."""
    out_idw = np.empty(x.size)
    out_near = np.empty(x.size)
    for s, v, d in _chunked_distances(pm, x, y, z, t, time_scale_m_per_s, exclude_cast, chunk):
        out_idw[s] = _idw_of(v, d, power)
        out_near[s] = _nearest_of(v, d)
    return out_idw, out_near


def idw_concentration(
    pm: ProfileMatrix,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    t: np.ndarray,
    corr: np.ndarray,
    *,
    time_scale_m_per_s: float,
    power: float = 2.0,
    exclude_cast: int | np.ndarray | None = None,
    chunk: int = 4096,
) -> np.ndarray:
    """w^T R w of IDW's weights w at each point (the weights :func:`idw_and_nearest` gives, over the casts
    covering the point's depth), ``corr`` = R the casts' correlation matrix (casts x casts, 1 on the
    diagonal): the variance of IDW's weighted mean, in units of one cast's, were every cast as far from
    the point as to tell it nothing. 1 where one cast takes all the weight (IDW is then the nearest
    profile), about 1 / n_eff where the weights are spread evenly; NaN where no cast covers the point."""
    out = np.empty(x.size)
    for s, _v, d in _chunked_distances(pm, x, y, z, t, time_scale_m_per_s, exclude_cast, chunk):
        w, tot = _raw_weights(d, power)
        w = w / np.where(tot > 0.0, tot, 1.0)[:, None]
        out[s] = np.where(tot > 0.0, np.einsum("ij,ij->i", w @ corr, w), np.nan)
    return out

"""The trend kriging works around: the mean profile of all casts, or a time-local mean profile.

The mean profile of all casts is one column for the whole run. Over a week the eddy drifts and the
internal tide heaves the column, so the column at a grid's instant departs from that mean, and simple
kriging, whose weights do not sum to one, returns to the mean wherever the data are hours away. A
*time-local* trend of window W is, at each time t, the mean of the casts' profiles weighted by
exp(-((t - t_cast) / W)^2 / 2) per depth bin, so the trend moves with the column; W = inf is the mean
profile. The window is chosen per variable by cross-validation (:mod:`tools.fields.reconstruct`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tools.fields.profiles import BinnedProfiles, mean_profile

#: Weight of the mean profile of all casts in a time-local trend, in casts: where no cast lies within a
#: few windows of t at a depth (the deep bins only one vehicle reaches), the trend falls back to the mean
#: profile instead of dividing by a vanishing weight. Small against the sqrt(2 pi) W x ~1.5 casts per
#: hour a continuously profiling pair gives (~8 for W = 2 h), so it pulls a trend near casts by ~1 %.
PRIOR_CASTS = 0.1


@dataclass(frozen=True)
class Trend:
    """The trend of one variable: the mean profile at ``z_m`` and, for a finite ``window_s``, the casts'
    profiles on the same depths (``cast_values`` (n_casts, n_z), ``cast_mask`` 1 where a cast has the bin)
    and their mean times, from which :meth:`at` forms the time-local mean."""

    z_m: np.ndarray
    mean: np.ndarray
    window_s: float
    cast_t_s: np.ndarray
    cast_values: np.ndarray
    cast_mask: np.ndarray

    def profiles(self, t_s: np.ndarray) -> np.ndarray:
        """The trend's profile at each time of ``t_s``: (len(t_s), n_z)."""
        if not math.isfinite(self.window_s):
            return np.broadcast_to(self.mean, (t_s.size, self.mean.size))
        w = np.exp(-0.5 * ((t_s[:, None] - self.cast_t_s[None, :]) / self.window_s) ** 2)
        num = w @ self.cast_values + PRIOR_CASTS * self.mean
        den = w @ self.cast_mask + PRIOR_CASTS
        out: np.ndarray = num / den
        return out

    def at(self, z_m: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        """The trend at points (depth, time), linear between the depth bins as :func:`numpy.interp`."""
        if not math.isfinite(self.window_s):
            out: np.ndarray = np.interp(z_m, self.z_m, self.mean)
            return out
        times, inv = np.unique(t_s, return_inverse=True)
        prof = self.profiles(times)
        f = np.interp(z_m, self.z_m, np.arange(self.z_m.size, dtype=float))
        i0 = np.minimum(np.floor(f).astype(np.int64), self.z_m.size - 1)
        i1 = np.minimum(i0 + 1, self.z_m.size - 1)
        w = f - i0
        rows = inv.ravel()
        out = (1.0 - w) * prof[rows, i0] + w * prof[rows, i1]
        return out

    def at_bins(self, b: BinnedProfiles) -> np.ndarray:
        """The trend at every bin of ``b``, at its cast's mean time (one profile per cast, not per bin: the
        window is hours, a cast's bins are minutes apart)."""
        return self.at(b.depth_m, b.cast_t_s[b.cast])


def fit_trend(b: BinnedProfiles, name: str, window_s: float = math.inf) -> Trend:
    """The trend of ``name`` from the bins of ``b`` (only the casts that have bins in ``b`` count)."""
    zc, mean = mean_profile(b, name)
    if not math.isfinite(window_s):
        empty = np.empty((0, zc.size))
        return Trend(zc, mean, window_s, np.empty(0), empty, empty)
    k = np.searchsorted(zc, b.depth_m - 1e-9)
    total = np.zeros((b.n_casts, zc.size))
    count = np.zeros((b.n_casts, zc.size))
    np.add.at(total, (b.cast, k), b.values[name])
    np.add.at(count, (b.cast, k), 1.0)
    mask = (count > 0.0).astype(float)
    values = np.where(mask > 0.0, total / np.maximum(count, 1.0), 0.0)
    return Trend(zc, mean, window_s, b.cast_t_s, values, mask)


def held_out_casts(b: BinnedProfiles, c: int, buffer_s: float) -> np.ndarray:
    """Cast ``c`` and, with ``buffer_s`` > 0, the same vehicle's casts within ``buffer_s`` of it in time: the
    casts a (buffered) leave-one-profile-out run leaves out to predict ``c``."""
    if buffer_s <= 0.0:
        return np.array([c])
    same = b.cast_system_id == b.cast_system_id[c]
    return np.flatnonzero(same & (np.abs(b.cast_t_s - b.cast_t_s[c]) <= buffer_s))


def trend_cv_rmse(b: BinnedProfiles, name: str, window_s: float, buffer_s: float = 0.0) -> float:
    """Leave-one-profile-out RMSE of the trend alone (no kriged residual): each cast predicted by the trend
    of the others (without :func:`held_out_casts`), at its bins' depths and times."""
    errs = []
    for c in range(b.n_casts):
        here = b.cast == c
        if not here.any():
            continue
        rest = b.subset(~np.isin(b.cast, held_out_casts(b, c, buffer_s)))
        if rest.n == 0:
            continue
        errs.append(fit_trend(rest, name, window_s).at(b.depth_m[here], b.t_s[here]) - b.values[name][here])
    e = np.concatenate(errs) if errs else np.array([np.nan])
    return float(np.sqrt(np.mean(e**2)))

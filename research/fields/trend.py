"""The trend kriging works around: the mean profile of all casts, or a time-local mean profile.

The mean profile of all casts is one column for the whole run. Over a week the eddy drifts and the
internal tide heaves the column, so the column at a grid's instant departs from that mean, and simple
kriging, whose weights do not sum to one, returns to the mean wherever the data are hours away. A
*time-local* trend of window W is, at each time t, the mean of the casts' profiles weighted by
exp(-((t - t_cast) / W)^2 / 2) per depth bin, so the trend moves with the column; W = inf is the mean
profile. The window is chosen per variable by cross-validation (:mod:`tools.fields.reconstruct`).

A *harmonic* trend (issue 16, round 6) is the mean profile plus, per depth, a least-squares regression of
the residual on the tide: cos and sin of 2 pi t / P for each tidal period P, each also times the position
(x, y) relative to the casts' centre, plus x and y themselves. A low-mode internal tide heaves the whole
column with one phase that changes slowly across the box (a plane wave of tens of km: to first order a
phase gradient, hence the terms times x and y), and the eddy's slope across the box is the linear term.
Fitted from all casts of the run, it carries the tide's phase to every instant, where the mean profile and
the kriging of a short-range residual know nothing hours away from a cast.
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

#: Length [m] that scales the positions in the harmonic regression (keeps its normal equations balanced).
HARMONIC_LENGTH_M = 10_000.0
#: Ridge of the harmonic regression, relative to the data count: small; it keeps a depth whose casts
#: sample the tide's phase poorly from a singular solve.
HARMONIC_RIDGE = 1e-3


@dataclass(frozen=True)
class Harmonic:
    """A harmonic regression of a variable's residual: coefficients per trend depth, (n_z, n_features)."""

    periods_s: tuple[float, ...]
    x0_m: float
    y0_m: float
    coef: np.ndarray

    def features(self, x_m: np.ndarray, y_m: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        """The regressors at points: (n, n_features)."""
        return harmonic_features(x_m, y_m, t_s, self.x0_m, self.y0_m, self.periods_s)


def harmonic_features(
    x_m: np.ndarray, y_m: np.ndarray, t_s: np.ndarray, x0_m: float, y0_m: float, periods_s: tuple[float, ...]
) -> np.ndarray:
    """1, x, y and, per period, cos, sin, x cos, x sin, y cos, y sin (positions about the centre, in
    :data:`HARMONIC_LENGTH_M`)."""
    xs = (np.asarray(x_m, dtype=float) - x0_m) / HARMONIC_LENGTH_M
    ys = (np.asarray(y_m, dtype=float) - y0_m) / HARMONIC_LENGTH_M
    cols = [np.ones_like(xs), xs, ys]
    for period in periods_s:
        w = 2.0 * math.pi / period
        c, s = np.cos(w * t_s), np.sin(w * t_s)
        cols += [c, s, xs * c, xs * s, ys * c, ys * s]
    return np.stack(cols, axis=-1)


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
    harmonic: Harmonic | None = None

    def profiles(self, t_s: np.ndarray) -> np.ndarray:
        """The trend's profile at each time of ``t_s``: (len(t_s), n_z)."""
        if not math.isfinite(self.window_s):
            return np.broadcast_to(self.mean, (t_s.size, self.mean.size))
        w = np.exp(-0.5 * ((t_s[:, None] - self.cast_t_s[None, :]) / self.window_s) ** 2)
        num = w @ self.cast_values + PRIOR_CASTS * self.mean
        den = w @ self.cast_mask + PRIOR_CASTS
        out: np.ndarray = num / den
        return out

    def at(
        self, z_m: np.ndarray, t_s: np.ndarray, x_m: np.ndarray | None = None, y_m: np.ndarray | None = None
    ) -> np.ndarray:
        """The trend at points (depth, time; and position for a harmonic trend), linear between the depth
        bins as :func:`numpy.interp`."""
        base = self._at(z_m, t_s)
        if self.harmonic is None:
            return base
        if x_m is None or y_m is None:
            raise ValueError("a harmonic trend needs the points' positions")
        coef = _interp_rows(self.z_m, self.harmonic.coef, z_m)
        out: np.ndarray = base + np.einsum("ij,ij->i", self.harmonic.features(x_m, y_m, t_s), coef)
        return out

    def _at(self, z_m: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        if not math.isfinite(self.window_s):
            out: np.ndarray = np.interp(z_m, self.z_m, self.mean)
            return out
        times, inv = np.unique(t_s, return_inverse=True)
        prof = self.profiles(times)
        i0, i1, w = _depth_weights(self.z_m, z_m)
        rows = inv.ravel()
        out = (1.0 - w) * prof[rows, i0] + w * prof[rows, i1]
        return out

    def at_bins(self, b: BinnedProfiles) -> np.ndarray:
        """The trend at every bin of ``b``, at its cast's mean time (one profile per cast, not per bin: the
        window is hours, a cast's bins are minutes apart)."""
        if self.harmonic is None:
            return self.at(b.depth_m, b.cast_t_s[b.cast])
        return self.at(b.depth_m, b.t_s, b.x_m, b.y_m)


def _depth_weights(zc: np.ndarray, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two trend depths around each of ``z_m`` and the weight of the lower one's neighbour, as
    :func:`numpy.interp` (clamped at the ends)."""
    f = np.interp(z_m, zc, np.arange(zc.size, dtype=float))
    i0 = np.minimum(np.floor(f).astype(np.int64), zc.size - 1)
    i1 = np.minimum(i0 + 1, zc.size - 1)
    return i0, i1, f - i0


def _interp_rows(zc: np.ndarray, rows: np.ndarray, z_m: np.ndarray) -> np.ndarray:
    """Rows of ``rows`` (one per depth of ``zc``) interpolated linearly to the depths ``z_m``."""
    i0, i1, w = _depth_weights(zc, z_m)
    out: np.ndarray = (1.0 - w[:, None]) * rows[i0] + w[:, None] * rows[i1]
    return out


def fit_harmonic(
    b: BinnedProfiles, name: str, zc: np.ndarray, mean: np.ndarray, periods_s: tuple[float, ...]
) -> Harmonic:
    """The harmonic regression (module docstring) of ``name``'s residual from ``mean`` at the depths ``zc``:
    per depth, ridge least squares over the bins of that depth and its two neighbours (a depth with fewer
    than three data per coefficient keeps none: the trend there is the mean profile)."""
    x0, y0 = float(np.mean(b.x_m)), float(np.mean(b.y_m))
    k = np.clip(np.searchsorted(zc, b.depth_m - 1e-9), 0, zc.size - 1)
    r = b.values[name] - mean[k]
    feats = harmonic_features(b.x_m, b.y_m, b.t_s, x0, y0, periods_s)
    nf = feats.shape[1]
    coef = np.zeros((zc.size, nf))
    for j in range(zc.size):
        m = np.abs(k - j) <= 1
        n = int(m.sum())
        if n < 3 * nf:
            continue
        a = feats[m]
        coef[j] = np.linalg.solve(a.T @ a + HARMONIC_RIDGE * n * np.eye(nf), a.T @ r[m])
    return Harmonic(tuple(periods_s), x0, y0, coef)


def fit_trend(
    b: BinnedProfiles, name: str, window_s: float = math.inf, harmonic_periods_s: tuple[float, ...] = ()
) -> Trend:
    """The trend of ``name`` from the bins of ``b`` (only the casts that have bins in ``b`` count); with
    ``harmonic_periods_s``, the mean profile plus the harmonic regression of those tidal periods."""
    zc, mean = mean_profile(b, name)
    if harmonic_periods_s:
        if math.isfinite(window_s):
            raise ValueError("a harmonic trend is built on the mean profile (window inf)")
        empty = np.empty((0, zc.size))
        return Trend(
            zc, mean, window_s, np.empty(0), empty, empty, fit_harmonic(b, name, zc, mean, harmonic_periods_s)
        )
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

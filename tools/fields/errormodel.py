"""Each method's error model, fitted to its blocked cross-validation residuals (issue 32, item 2).

The 95 % interval a field ships with must be honest for the method that made it (kriging, IDW or the
nearest profile) and at grid nodes farther from the casts than any held-out datum of the cross-validation
(the trial's 14 casts in a box of 10 km: a variogram fitted to them has its horizontal range at the fit's
upper bound, 500 km, so the kriging variance says the whole box is known). So the variance is not the
kriging variance scaled, but one model per method in the two things the data can test, distance to the
casts and depth, with a physically bounded form:

    var(z, node) = scale(z)^2 * c(z) * G(z, D),  G = g_inf(z) - (g_inf(z) - g_0) exp(-D),
    D = min over the casts covering depth z of sqrt((dh / L_h)^2 + (dt / L_t)^2)

- ``scale(z)``: the box's spread about the mean profile (``Trend.error_scale``: where casts stop short,
  Anderson's moments from a shallower bin no cast turns in, :func:`tools.fields.profiles.profile_moments`);
- the distance is to the casts that cover the depth (a cast that stops at 600 m tells a node at 900 m
  nothing; the baselines use only those casts too);
- ``g_inf(z)``, the far limit, is not fitted: the field's share of the data's variance at that depth (less
  the bins' measurement noise; ``estimator.far_variance``) times what the method's far-field estimate is
  uncertain by besides. Kriging reverts to trend and tide: the share they leave, times 1 + 1 / n_eff (the
  mean profile's uncertainty; n_eff the effective number of independent casts under the fitted
  covariance). The baselines interpolate the values themselves, so their share is the trend's alone (the
  tide's variance is in their error); the nearest profile's times 2 (one cast, as uncertain as the truth),
  IDW's times 1 + w^T R w of its own weights at each point (:attr:`ErrorModel.far_by_weights`: ~2 where it
  copies the one cast near a track, ~1 + 1 / n_eff amid many);
- ``g_0`` (at a cast) and the scales ``L_h``, ``L_t`` are fitted by least squares to the squared
  standardised held-out errors less their noise, the scales no longer than the largest distance (time
  gap) the cross-validation tested: beyond that the data cannot say the field stays correlated, so the
  variance rises towards the far limit rather than staying at the tested level; and no longer than the
  covariance model's ranges, fitted on every pair of data (held-out data along a track cannot tell a long
  spatial scale from a long temporal one);
- ``c(z)``: the tail calibration in depth bands of equal counts (interpolated in depth): the smallest c
  that puts 95 % of the held-out observations inside +-Z95 sqrt(c G + noise), the noise being each bin's
  measurement-noise variance (the model is the field's error; an observation adds its noise). It is
  floored at 1 at points farther from the casts than that band's held-out data were (the tested
  distances per band), so that the held-out data's luck within their distances does not shrink the bound
  beyond them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: The two-sided 95 % normal quantile.
Z95 = 1.959964
#: Depth bands of the tail calibration c(z) (equal counts of held-out data).
DEPTH_BANDS = 5
#: Candidate scales per dimension of the least-squares search (geometric, up to the tested distance).
N_SCALES = 12
#: Held-out data used for the scales' search (every this many; the tail calibration uses all).
FIT_STRIDE = 3
#: Bins (equal held-out counts) of the covariate-shift weights' distance.
SHIFT_BINS = 10


@dataclass(frozen=True)
class ErrorModel:
    """One method's error variance in units of spread(z)^2 (see the module docstring)."""

    g0: float
    g_inf: float
    lh_m: float
    lt_s: float
    z_m: np.ndarray
    factor: np.ndarray
    #: The largest horizontal distance and time gap from a held-out datum to its nearest training cast:
    #: the distances the cross-validation tested.
    tested_h_m: float = math.inf
    tested_t_s: float = math.inf
    #: The same per depth band of :attr:`z_m` (empty: the whole model's): a band's tail factor was
    #: calibrated at its own held-out data's distances, which on a short record are much nearer the casts
    #: near the surface than at the bottom, where few casts reach.
    band_tested_h_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    band_tested_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: The far limit by depth (``far_z_m``, ``far_g``; empty: ``g_inf`` at every depth).
    far_z_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    far_g: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: Whether the far limit is ``far_g`` times a per-point factor (IDW's 1 + w^T R w, its weighted mean's
    #: own variance at that point: :func:`tools.fields.baselines.idw_concentration`), which every
    #: evaluation then passes as ``k``.
    far_by_weights: bool = False

    def far_limit(self, z: np.ndarray | None, n: int, k: np.ndarray | None = None) -> np.ndarray:
        """g_inf at depths ``z`` (None or no profile: the scalar, ``n`` times), times the points' factor
        ``k`` for a model whose far limit is by weights (:attr:`far_by_weights`)."""
        if self.far_by_weights and k is None:
            raise ValueError("this error model's far limit needs each point's weight factor k")
        if z is None or self.far_z_m.size == 0:
            out: np.ndarray = np.full(n, self.g_inf)
        else:
            out = np.interp(z, self.far_z_m, self.far_g)
        return out * k if self.far_by_weights and k is not None else out

    def shape(self, d: np.ndarray, z: np.ndarray | None = None, k: np.ndarray | None = None) -> np.ndarray:
        """G(D) (at depths ``z``: the far limit there; g_0 no higher than it; ``k``: :meth:`far_limit`)."""
        g_inf = self.far_limit(z, d.size, k)
        out: np.ndarray = g_inf - (g_inf - np.minimum(self.g0, g_inf)) * np.exp(-d)
        return out

    def at(
        self, z: np.ndarray, d: np.ndarray, beyond: np.ndarray | None = None, k: np.ndarray | None = None
    ) -> np.ndarray:
        """The standardised variance c(z) G(D) at depths ``z`` and scaled distances ``d``; ``beyond``: the
        points farther from the casts than the cross-validation tested (:meth:`beyond_tested`), where c(z)
        is not allowed below 1 (the held-out data said nothing about them: the physical bound stands);
        ``k``: the points' far-limit factor (:meth:`far_limit`)."""
        g = self.shape(d, z, k)
        c = np.interp(z, self.z_m, self.factor) if self.z_m.size else np.ones(z.size)
        if beyond is not None:
            c = np.where(beyond, np.maximum(c, 1.0), c)
        out: np.ndarray = c * g
        return out

    def beyond_tested(self, x: np.ndarray, y: np.ndarray, t: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                      ct: np.ndarray, *, z: np.ndarray | None = None,
                      reach: Reach | None = None) -> np.ndarray:  # fmt: skip
        """Points whose nearest cast (covering their depth, with ``z`` and ``reach``) is farther than the
        tested distances (scaled by them: > 1)."""
        if z is None or self.band_tested_h_m.size == 0:
            d = nearest_scaled(x, y, t, cx, cy, ct, self.tested_h_m, self.tested_t_s, z=z, reach=reach)
            out: np.ndarray = d > 1.0
            return out
        # each point against its depth band's tested distances (bands split half-way between medians)
        band = np.searchsorted(0.5 * (self.z_m[1:] + self.z_m[:-1]), z)
        out = np.zeros(x.size, dtype=bool)
        for k in np.unique(band):
            s = np.flatnonzero(band == k)
            lh, lt = float(self.band_tested_h_m[k]), float(self.band_tested_t_s[k])
            d = nearest_scaled(x[s], y[s], t[s], cx, cy, ct, lh, lt, z=z[s], reach=reach)
            out[s] = d > 1.0
        return out

    def as_dict(self) -> dict[str, Any]:
        return {
            "tested_h_m": self.tested_h_m,
            "tested_t_s": self.tested_t_s,
            "band_tested_h_m": self.band_tested_h_m.tolist(),
            "band_tested_t_s": self.band_tested_t_s.tolist(),
            "g0": self.g0,
            "g_inf": self.g_inf,
            "far_limit_depth_m": self.far_z_m.tolist(),
            "far_limit": self.far_g.tolist(),
            "far_limit_times_idw_weights": self.far_by_weights,
            "scale_h_m": self.lh_m,
            "scale_t_s": self.lt_s,
            "depth_m": self.z_m.tolist(),
            "tail_factor": self.factor.tolist(),
            "form": "spread(z)^2 c(z) (g_inf - (g_inf - g0) exp(-D)), D: scaled distance to the nearest cast",
        }


#: The depths each cast covers: (top, bottom) per cast, bin centres widened by half a bin.
Reach = tuple[np.ndarray, np.ndarray]


def nearest_scaled(
    x: np.ndarray, y: np.ndarray, t: np.ndarray, cx: np.ndarray, cy: np.ndarray, ct: np.ndarray,
    lh_m: float, lt_s: float, *, z: np.ndarray | None = None, reach: Reach | None = None,
) -> np.ndarray:  # fmt: skip
    """min over casts (``cx``, ``cy``, ``ct``) of sqrt((dh / lh)^2 + (dt / lt)^2) for each point; with
    ``z`` and ``reach``, over the casts that cover the point's depth only (inf where none does): a cast
    that stops at 600 m tells a node at 900 m nothing, and the baselines use only the casts covering the
    depth."""
    out = np.full(x.size, np.inf)
    if cx.size == 0:
        return out
    step = max(1, 2_000_000 // cx.size)
    for i in range(0, x.size, step):
        s = slice(i, i + step)
        dh2 = ((x[s, None] - cx[None]) ** 2 + (y[s, None] - cy[None]) ** 2) / lh_m**2
        dt2 = ((t[s, None] - ct[None]) / lt_s) ** 2
        d2 = dh2 + dt2
        if z is not None and reach is not None:
            covers = (reach[0][None] <= z[s, None]) & (z[s, None] <= reach[1][None])
            d2 = np.where(covers, d2, np.inf)
        out[s] = np.sqrt(np.min(d2, axis=1))
    return out


def correlation_matrix(cx: np.ndarray, cy: np.ndarray, ct: np.ndarray, corr: Any) -> np.ndarray:
    """The casts' correlations (``corr(h_m, dt_s)`` -> correlation at horizontal and time lags), casts x
    casts, clipped to [0, 1], 1 on the diagonal."""
    n = cx.size
    h = np.hypot(cx[:, None] - cx[None], cy[:, None] - cy[None])
    dt = np.abs(ct[:, None] - ct[None])
    rho: np.ndarray = np.clip(np.asarray(corr(h.ravel(), dt.ravel()), dtype=float).reshape(n, n), 0.0, 1.0)
    np.fill_diagonal(rho, 1.0)
    return rho


def effective_casts(cx: np.ndarray, cy: np.ndarray, ct: np.ndarray, corr: Any) -> float:
    """n^2 / sum of the casts' correlations (:func:`correlation_matrix`): how many independent casts the
    data are worth for the mean profile."""
    n = cx.size
    if n == 0:
        return 1.0
    return float(n * n / max(float(correlation_matrix(cx, cy, ct, corr).sum()), 1.0))


def fit_error_model(
    u: np.ndarray,
    z: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    t: np.ndarray,
    rest: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    g_inf: float,
    weight: np.ndarray | None = None,
    reach: list[Reach | None] | None = None,
    noise: np.ndarray | None = None,
    far: tuple[np.ndarray, np.ndarray] | None = None,
    max_scales: tuple[float, float] | None = None,
    far_k: np.ndarray | None = None,
) -> ErrorModel:
    """Fit g_0, L_h, L_t and c(z) to held-out standardised errors ``u`` at (``x``, ``y``, ``z``, ``t``).

    ``rest``: per held-out block, (indices into the arrays of that block's data, and the x, y, t of the
    casts it was predicted from). The scales are searched on a geometric grid up to the largest horizontal
    distance and time gap between a held-out datum and its nearest training cast (the distances the
    cross-validation tested), g_0 by least squares for each pair, clipped to [0, g_inf]. ``weight``: each
    held-out datum's importance weight (:func:`covariate_shift_weights`; None: all equal), used by the
    least squares and the tail quantiles alike. ``reach``: per block, the depths its training casts cover
    (:data:`Reach`; None: every cast covers every depth), so that distances are to casts covering the
    datum's depth. ``noise``: each held-out observation's measurement-noise variance in the same units
    as ``u**2`` (None: none): the model is of the field's error, so an observation's error variance is the
    model's plus its noise (the least squares fit u^2 - noise, the tail factor is the smallest c that puts
    95 % of the observations inside +-Z95 sqrt(c G + noise)). ``far``: the far limit by depth (depths,
    values; None: ``g_inf`` everywhere). ``max_scales``: upper bounds of L_h and L_t besides the tested
    distances (the covariance model's ranges; None: none). ``far_k``: each held-out datum's factor of the
    far limit (a model whose far limit is by weights, :attr:`ErrorModel.far_by_weights`; None: none)."""
    far_z, far_g = far if far is not None else (np.zeros(0), np.zeros(0))
    w_all = np.ones(u.size) if weight is None else np.asarray(weight, dtype=float)
    ok = np.isfinite(u) & (w_all > 0.0)
    by_weights = far_k is not None
    k_all = np.ones(u.size) if far_k is None else np.asarray(far_k, dtype=float)
    if ok.sum() < 20:
        return ErrorModel(
            g_inf,
            g_inf,
            1.0,
            1.0,
            np.zeros(0),
            np.zeros(0),
            far_z_m=far_z,
            far_g=far_g,
            far_by_weights=by_weights,
        )
    reaches: list[Reach | None] = list(reach) if reach is not None else [None] * len(rest)
    # the tested distances: each held-out datum's distance and time gap to its nearest training cast
    dh_max, dt_max = 1.0, 1.0
    dh_each = np.full(u.size, np.nan)
    dt_each = np.full(u.size, np.nan)
    # (to any training cast, whatever it covers: a deep datum far from the few deep casts must not make
    # the whole model's distances "tested")
    for idx, cx, cy, ct in rest:
        if cx.size == 0 or idx.size == 0:
            continue
        dh2 = (x[idx, None] - cx[None]) ** 2 + (y[idx, None] - cy[None]) ** 2
        dt2 = (t[idx, None] - ct[None]) ** 2
        dh, dt = np.sqrt(np.min(dh2, axis=1)), np.sqrt(np.min(dt2, axis=1))
        dh_each[idx] = np.where(np.isfinite(dh), dh, np.nan)
        dt_each[idx] = np.where(np.isfinite(dt), dt, np.nan)
        if np.isfinite(dh).any():
            dh_max = max(dh_max, float(np.max(dh[np.isfinite(dh)])))
        if np.isfinite(dt).any():
            dt_max = max(dt_max, float(np.max(dt[np.isfinite(dt)])))
    # the scales no longer than the covariance model's ranges either (``max_scales``): the held-out data
    # lie along the tracks, where a glider's space and time lags grow together (~1 km an hour), so their
    # errors cannot tell a long spatial scale from a long temporal one; the covariance is fitted on every
    # pair of data, the two tracks' and the revisits' included (the 18 h seed 0's temperature: the CV
    # alone took 6.9 km against the covariance's 1.3 km, and called the nodes between the tracks near)
    cap_h, cap_t = max_scales if max_scales is not None else (math.inf, math.inf)
    top_h, top_t = min(dh_max, max(cap_h, 1.0)), min(dt_max, max(cap_t, 1.0))
    lhs = np.geomspace(max(top_h / 300.0, 1.0), top_h, N_SCALES)
    lts = np.geomspace(max(top_t / 300.0, 1.0), top_t, N_SCALES)
    sub = [(idx[::FIT_STRIDE], cx, cy, ct, rc) for (idx, cx, cy, ct), rc in zip(rest, reaches, strict=True)]
    sel = np.concatenate([s[0] for s in sub]) if sub else np.zeros(0, dtype=int)
    n2_all = np.zeros(u.size) if noise is None else np.asarray(noise, dtype=float)
    u2 = u[sel] ** 2 - n2_all[sel]
    good = np.isfinite(u2)
    wf = w_all[sel][good]
    g_far = ((np.interp(z[sel], far_z, far_g) if far_z.size else np.full(sel.size, g_inf)) * k_all[sel])[good]
    best: tuple[float, float, float, float] = (math.inf, g_inf, lhs[-1], lts[-1])
    for lh in lhs:
        for lt in lts:
            d = np.concatenate(
                [
                    nearest_scaled(x[i], y[i], t[i], cx, cy, ct, lh, lt, z=z[i], reach=rc)
                    for i, cx, cy, ct, rc in sub
                ]
            )
            e = np.exp(-d)[good]
            target = u2[good] - g_far * (1.0 - e)
            g0 = float(np.clip(np.sum(wf * e * target) / max(float(np.sum(wf * e * e)), 1e-30), 0.0, g_inf))
            sse = float(np.sum(wf * (target - g0 * e) ** 2))
            if sse < best[0]:
                best = (sse, g0, float(lh), float(lt))
    _sse, g0, lh, lt = best
    d_all = np.full(u.size, np.inf)
    for (idx, cx, cy, ct), rc in zip(rest, reaches, strict=True):
        d_all[idx] = nearest_scaled(x[idx], y[idx], t[idx], cx, cy, ct, lh, lt, z=z[idx], reach=rc)
    model = ErrorModel(
        g0, g_inf, lh, lt, np.zeros(0), np.zeros(0), far_z_m=far_z, far_g=far_g, far_by_weights=by_weights
    )
    g = model.shape(d_all, z, k_all)
    ok = ok & np.isfinite(g) & (g > 0.0)
    order = np.flatnonzero(ok)[np.argsort(z[ok], kind="stable")]
    zs, fs, th, tt = [], [], [], []
    for band in np.array_split(order, DEPTH_BANDS):
        if band.size == 0:
            continue
        zs.append(float(np.median(z[band])))
        # each observation is inside once c >= (u^2 / Z95^2 - noise) / G: c is that bound's 95 % quantile
        need = (u[band] ** 2 / Z95**2 - n2_all[band]) / g[band]
        fs.append(max(weighted_quantile(need, w_all[band], 0.95), 0.0))
        # the distances this band's held-out data tested (its tail factor says nothing beyond them)
        th.append(float(np.nanmax(dh_each[band], initial=1.0)))
        tt.append(float(np.nanmax(dt_each[band], initial=1.0)))
    return ErrorModel(
        g0,
        g_inf,
        lh,
        lt,
        np.array(zs),
        np.array(fs),
        dh_max,
        dt_max,
        np.array(th),
        np.array(tt),
        far_z,
        far_g,
        by_weights,
    )


def weighted_quantile(v: np.ndarray, w: np.ndarray, q: float) -> float:
    """The ``q`` quantile of ``v`` under weights ``w`` (the smallest value whose cumulative weight reaches
    ``q`` of the total; equal weights: the empirical quantile, not interpolated)."""
    order = np.argsort(v, kind="stable")
    cw = np.cumsum(w[order])
    if cw.size == 0 or cw[-1] <= 0.0:
        return math.nan
    return float(v[order][min(int(np.searchsorted(cw, q * cw[-1])), v.size - 1)])


def covariate_shift_weights(d_cv: np.ndarray, d_target: np.ndarray, n_bins: int = SHIFT_BINS) -> np.ndarray:
    """Importance weights that make the held-out data's distribution of ``d_cv`` (each datum's scaled
    distance to its nearest training cast) that of ``d_target`` (the grid nodes' distance to the nearest
    cast): p_target / p_cv per bin of equal held-out counts. The blocked CV holds out whole tiles and time
    windows, so its data are farther (or nearer) from the casts than the snapshot's nodes; the error model
    is to be calibrated on the nodes it will cover. Target points outside the held-out range fall in the
    end bins (the error model's floor beyond the tested distances covers them); bins no node falls in
    weigh 0; weights have mean 1 over the held-out data."""
    ok = np.isfinite(d_cv)
    w = np.zeros(d_cv.size)
    if not ok.any() or d_target.size == 0:
        return np.where(ok, 1.0, 0.0)
    edges = np.unique(np.quantile(d_cv[ok], np.linspace(0.0, 1.0, n_bins + 1))[1:-1])
    k_cv = np.searchsorted(edges, d_cv[ok], side="right")
    k_t = np.searchsorted(edges, d_target[np.isfinite(d_target)], side="right")
    n_cv = np.bincount(k_cv, minlength=edges.size + 1).astype(float)
    p_t = np.bincount(k_t, minlength=edges.size + 1) / max(k_t.size, 1)
    ratio = np.where(n_cv > 0, p_t / np.maximum(n_cv / k_cv.size, 1e-30), 0.0)
    w[ok] = ratio[k_cv]
    return w

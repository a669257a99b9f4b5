"""The spatio-temporal variogram (paper Eq. 65): empirical estimate and weighted-least-squares fit.

Eq. 65 is gamma(h, u) = 1 / (2 N(h, u)) sum [Z(s, t) - Z(s + h, t + u)]^2 over the N pairs separated by the
spatial lag h and the time lag u. We split the spatial lag into horizontal ``h`` and vertical ``dz`` (the sea
is far more variable vertically) and fit a *metric* model: one covariance family (GSTools) of the scaled
distance r = sqrt((h / a_h)^2 + (dz / a_z)^2 + (u / a_t)^2), with sill, nugget and three ranges. The field is
the residual after the horizontally averaged profile is removed (see :mod:`tools.fields.reconstruct`).

Pairs: every pair of bins of different casts at the same depth (horizontal and temporal lags; two vehicles
and a triangle revisited give both short-h/long-u and long-h/short-u pairs, which separates the two ranges),
plus every pair within a cast up to ``max_dz_m`` apart (vertical lags); a seeded subsample above ``n_pairs``.
Fit: Cressie's weights N / gamma_model^2
(the paper's "weighted regression"), solved on log parameters with scipy's least_squares.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import gstools as gs
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.distance import cdist

#: GSTools covariance families we allow (names as in GSTools).
FAMILIES: tuple[str, ...] = ("Exponential", "Gaussian", "Matern", "Stable", "Spherical")


#: Allowed ranges: horizontal, vertical [m], temporal [s] (500 m .. 500 km, 5 m .. 5 km, 10 min .. 60 days).
RANGE_BOUNDS: tuple[tuple[float, float], ...] = ((500.0, 500_000.0), (5.0, 5_000.0), (600.0, 60 * 86_400.0))
#: A fitted range may not exceed this many times the longest lag of the empirical variogram (issue 32).
RANGE_MAX_LAGS = 1.0


@dataclass(frozen=True)
class MetricModel:
    """A fitted metric spatio-temporal model. Units: sill and nugget in the variable's unit squared."""

    family: str
    sill: float  # partial sill (variance of the correlated part)
    nugget: float
    range_h_m: float
    range_z_m: float
    range_t_s: float
    #: Optional second, long-scale component (a nested model, :func:`fit_nested`): a Gaussian covariance of
    #: partial sill ``sill2`` and its own ranges. 0 = a single component.
    sill2: float = 0.0
    range2_h_m: float = 1.0
    range2_z_m: float = 1.0
    range2_t_s: float = 1.0
    #: Optional third, tidal component (:func:`with_tidal_component`): a Gaussian envelope of partial sill
    #: ``sill3`` and its own ranges times cos(2 pi u / ``period3_s``) in the time lag u, the covariance of a
    #: heave that oscillates at one tidal frequency. 0 = none.
    sill3: float = 0.0
    range3_h_m: float = 1.0
    range3_z_m: float = 1.0
    range3_t_s: float = 1.0
    period3_s: float = 1.0
    #: The tidal component's horizontal wave vector [rad/m] (x north, y east): its phase is
    #: cos(kx dx + ky dy - 2 pi u / ``period3_s``), a plane wave that propagates (round 7); 0, 0: a heave in
    #: phase over the whole envelope (round 6).
    wave3_kx_per_m: float = 0.0
    wave3_ky_per_m: float = 0.0
    #: A second plane wave under the same envelope (round 8, :func:`tools.fields.tide_wave.second_wave`):
    #: the phase factor is (1 - ``share3b``) cos(phase 1) + ``share3b`` cos(phase 2), phase 2 of period
    #: ``period3b_s`` and wave vector (``wave3b_kx_per_m``, ``wave3b_ky_per_m``). A mixture of two plane
    #: waves' covariances, still a covariance. 0 = the tidal wave alone.
    share3b: float = 0.0
    period3b_s: float = 1.0
    wave3b_kx_per_m: float = 0.0
    wave3b_ky_per_m: float = 0.0

    def gstools(self) -> gs.CovModel:
        """The GSTools model in scaled coordinates (len_scale 1, dim 4: x, y, z, t scaled)."""
        return _gstools_model(self.family, self.sill, self.nugget)

    @property
    def nested(self) -> bool:
        """Whether the model has a second, long-scale component."""
        return self.sill2 > 0.0

    @property
    def tidal(self) -> bool:
        """Whether the model has a tidal (periodic in time) component."""
        return self.sill3 > 0.0

    @property
    def total_sill(self) -> float:
        """Variance of the correlated part (every component)."""
        return self.sill + self.sill2 + self.sill3

    def ratio2(self) -> np.ndarray:
        """Per-axis factor from the first component's scaled coordinates to the second's."""
        return self._ratio(self.range2_h_m, self.range2_z_m, self.range2_t_s)

    def ratio3(self) -> np.ndarray:
        """Per-axis factor from the first component's scaled coordinates to the tidal component's."""
        return self._ratio(self.range3_h_m, self.range3_z_m, self.range3_t_s)

    def _ratio(self, h_m: float, z_m: float, t_s: float) -> np.ndarray:
        rh = self.range_h_m / h_m
        return np.array([rh, rh, self.range_z_m / z_m, self.range_t_s / t_s])

    @property
    def propagating(self) -> bool:
        """Whether the tidal component has a propagating wave (a nonzero wave vector)."""
        return self.tidal and any(kx != 0.0 or ky != 0.0 for _w, kx, ky, _p in self.waves())

    def waves(self) -> list[tuple[float, float, float, float]]:
        """The tidal component's plane waves: (weight, kx, ky [rad/m], period [s]), weights summing to 1."""
        first = (1.0 - self.share3b, self.wave3_kx_per_m, self.wave3_ky_per_m, self.period3_s)
        if self.share3b <= 0.0:
            return [first]
        return [first, (self.share3b, self.wave3b_kx_per_m, self.wave3b_ky_per_m, self.period3b_s)]

    def _waves_scaled(self) -> list[tuple[float, float, float, float]]:
        """(weight, kx, ky, omega) per unit of the first component's scaled coordinates: a wave's phase at a
        point p is omega p_t - kx p_x - ky p_y."""
        h, t = self.range_h_m, self.range_t_s
        return [(w, kx * h, ky * h, 2.0 * np.pi * t / per) for w, kx, ky, per in self.waves()]

    def tidal_features(self, p: np.ndarray) -> np.ndarray:
        """(n, 2 per wave) features of points ``p`` (n, 4, scaled): sqrt(weight) (cos, sin) of each wave's
        phase, so that the tidal phase factor of two points is the dot product of their features."""
        cols = []
        for w, kx, ky, om in self._waves_scaled():
            phase = om * p[:, 3] - kx * p[:, 0] - ky * p[:, 1]
            cols += [np.sqrt(w) * np.cos(phase), np.sqrt(w) * np.sin(phase)]
        return np.column_stack(cols)

    def covariance(self, diff: np.ndarray) -> np.ndarray:
        """Covariance (without nugget) of lags ``diff`` (..., 4) given in the first component's scaled
        coordinates (:meth:`scale`)."""
        c: np.ndarray = self.gstools().covariance(np.sqrt((diff**2).sum(axis=-1)))
        if self.nested:
            r2 = np.sqrt(((diff * self.ratio2()) ** 2).sum(axis=-1))
            c = c + self.sill2 * np.exp(-(r2**2))
        if self.tidal:
            r3 = ((diff * self.ratio3()) ** 2).sum(axis=-1)
            phase = sum(
                w * np.cos(om * diff[..., 3] - kx * diff[..., 0] - ky * diff[..., 1])
                for w, kx, ky, om in self._waves_scaled()
            )
            c = c + self.sill3 * np.exp(-r3) * phase
        return c

    def covariance_between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Covariance matrix (without nugget) between points ``a`` (n, 4) and ``b`` (m, 4) in the first
        component's scaled coordinates: :meth:`covariance` of every pair (numpy, vectorised). A numba kernel
        for a system's own matrix was deleted with numba (one accelerator, docs/architecture.md): the whole
        week's ``duv fields`` took 43.8 s without it against 41.4 s with it, the same figures to 1e-16."""
        return self.covariance_between_numpy(a, b)

    def covariance_between_numpy(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """:meth:`covariance_between` through scipy's ``cdist`` (which avoids the (n, m, 4) lag array, the
        kriging's dominant cost before): every family, and the reference of the compiled pass."""
        c: np.ndarray
        # the two families the selection uses, written out (GSTools' covariance call costs as much again as
        # the exponential itself on a 600 x 600 system); tested equal to GSTools' to 1e-12
        if self.family == "Exponential":
            c = np.exp(-cdist(a, b))
            c *= self.sill
        elif self.family == "Gaussian":  # GSTools rescales the Gaussian's length by 2 / sqrt(pi)
            c = np.exp(cdist(a, b, "sqeuclidean") * (-np.pi / 4.0))
            c *= self.sill
        else:
            c = self.gstools().covariance(cdist(a, b))
        if self.nested:
            ratio = self.ratio2()
            c += self.sill2 * np.exp(-cdist(a * ratio, b * ratio, "sqeuclidean"))
        if self.tidal:
            ratio = self.ratio3()
            # cos(pa - pb) = cos pa cos pb + sin pa sin pb: one product of features, no (n, m) cosine
            phase = self.tidal_features(a) @ self.tidal_features(b).T
            c += self.sill3 * np.exp(-cdist(a * ratio, b * ratio, "sqeuclidean")) * phase
        return c

    def scale(self, x_m: np.ndarray, y_m: np.ndarray, z_m: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        """Points (n, 4) in scaled coordinates, where the model is isotropic."""
        return np.column_stack(
            (x_m / self.range_h_m, y_m / self.range_h_m, z_m / self.range_z_m, t_s / self.range_t_s)
        )

    def gamma(self, h_m: np.ndarray, dz_m: np.ndarray, dt_s: np.ndarray) -> np.ndarray:
        """Model variogram at the lags (nugget included for nonzero lags). Not for a propagating tidal
        component, whose phase needs the horizontal lag's direction (:meth:`covariance` takes it)."""
        if self.propagating:
            raise ValueError("gamma() of a propagating tidal component needs the lag's direction")
        r = np.sqrt((h_m / self.range_h_m) ** 2 + (dz_m / self.range_z_m) ** 2 + (dt_s / self.range_t_s) ** 2)
        g = np.asarray(self.gstools().variogram(r))
        if self.nested:
            r2 = np.sqrt(
                (h_m / self.range2_h_m) ** 2 + (dz_m / self.range2_z_m) ** 2 + (dt_s / self.range2_t_s) ** 2
            )
            g = g + self.sill2 * (1.0 - np.exp(-(r2**2)))
        if self.tidal:
            r3 = (h_m / self.range3_h_m) ** 2 + (dz_m / self.range3_z_m) ** 2 + (dt_s / self.range3_t_s) ** 2
            phase = sum(w * np.cos(2.0 * np.pi * dt_s / per) for w, _kx, _ky, per in self.waves())
            g = g + self.sill3 * (1.0 - np.exp(-r3) * phase)
        return g

    def as_dict(self) -> dict[str, float | str]:
        out: dict[str, float | str] = {
            "family": self.family,
            "sill": self.sill,
            "nugget": self.nugget,
            "range_h_m": self.range_h_m,
            "range_z_m": self.range_z_m,
            "range_t_s": self.range_t_s,
            "sill2": self.sill2,
            "range2_h_m": self.range2_h_m,
            "range2_z_m": self.range2_z_m,
            "range2_t_s": self.range2_t_s,
        }
        if self.tidal:  # only then: a model without one writes what it wrote before
            out.update({k: getattr(self, k) for k in TIDAL_KEYS})
        if self.share3b > 0.0:
            out.update({k: getattr(self, k) for k in SECOND_WAVE_KEYS})
        return out


#: The tidal component's fields, in :meth:`MetricModel.as_dict` only when the model has one.
TIDAL_KEYS: tuple[str, ...] = (
    "sill3", "range3_h_m", "range3_z_m", "range3_t_s", "period3_s", "wave3_kx_per_m", "wave3_ky_per_m",
)  # fmt: skip
#: The second wave's fields, in :meth:`MetricModel.as_dict` only when the model has one.
SECOND_WAVE_KEYS: tuple[str, ...] = ("share3b", "period3b_s", "wave3b_kx_per_m", "wave3b_ky_per_m")


@lru_cache(maxsize=64)
def _gstools_model(family: str, sill: float, nugget: float) -> gs.CovModel:
    # building a GSTools model checks its arguments (~0.3 ms): once per model, not once per kriging system
    cls = getattr(gs, family)
    return cls(dim=4, var=sill, len_scale=1.0, nugget=nugget)


@dataclass(frozen=True)
class EmpiricalVariogram:
    """Binned semivariances: lag centres (h, dz, dt), gamma and pair counts (bins with pairs only)."""

    h_m: np.ndarray
    dz_m: np.ndarray
    dt_s: np.ndarray
    gamma: np.ndarray
    count: np.ndarray


def _edges(max_value: float, n: int) -> np.ndarray:
    # finer bins at short lags, where the model's shape is decided
    return np.concatenate(([0.0], max_value * np.geomspace(1.0 / 2 ** (n - 1), 1.0, n)))


def empirical(
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    t_s: np.ndarray,
    value: np.ndarray,
    group: np.ndarray,
    *,
    n_pairs: int = 400_000,
    max_dz_m: float = 300.0,
    n_bins: int = 8,
    seed: int = 0,
) -> EmpiricalVariogram:
    """Eq. 65 on binned lags. ``group`` (cast id) selects the within-cast pairs."""
    n = value.size
    rng = np.random.default_rng(seed)
    ii: list[np.ndarray] = []
    jj: list[np.ndarray] = []
    # between casts: every pair at the same depth (the horizontal and temporal structure)
    zkey = np.round(z_m, 3)
    order = np.argsort(zkey, kind="stable")
    starts = np.flatnonzero(np.diff(np.concatenate(([-np.inf], zkey[order]))))
    ends = np.append(starts[1:], n)
    for a, b in zip(starts, ends, strict=True):
        idx = order[a:b]
        p, q = np.triu_indices(idx.size, 1)
        ii.append(idx[p])
        jj.append(idx[q])
    # within casts: pairs up to max_dz_m apart (the vertical structure)
    order = np.argsort(group, kind="stable")
    starts = np.flatnonzero(np.diff(np.concatenate(([-1], group[order]))))
    ends = np.append(starts[1:], n)
    for a, b in zip(starts, ends, strict=True):
        idx = order[a:b]
        p, q = np.triu_indices(idx.size, 1)
        close = np.abs(z_m[idx[p]] - z_m[idx[q]]) <= max_dz_m
        ii.append(idx[p[close]])
        jj.append(idx[q[close]])
    i = np.concatenate(ii)
    j = np.concatenate(jj)
    if i.size > n_pairs:  # a seeded subsample bounds the cost for long runs
        pick = rng.choice(i.size, n_pairs, replace=False)
        i, j = i[pick], j[pick]
    keep = i != j
    i, j = i[keep], j[keep]
    h = np.hypot(x_m[i] - x_m[j], y_m[i] - y_m[j])
    dz = np.abs(z_m[i] - z_m[j])
    dt = np.abs(t_s[i] - t_s[j])
    sq = 0.5 * (value[i] - value[j]) ** 2
    eh = _edges(max(float(h.max()), 1.0) * 0.5, n_bins)
    ez = _edges(max_dz_m, n_bins)
    et = _edges(max(float(dt.max()), 1.0) * 0.5, n_bins)
    bh = np.clip(np.searchsorted(eh, h, side="right") - 1, 0, n_bins)
    bz = np.clip(np.searchsorted(ez, dz, side="right") - 1, 0, n_bins)
    bt = np.clip(np.searchsorted(et, dt, side="right") - 1, 0, n_bins)
    inside = (bh < n_bins) & (bz < n_bins) & (bt < n_bins)
    key = (bh * n_bins + bz) * n_bins + bt
    key = key[inside]
    size = n_bins**3
    cnt = np.bincount(key, minlength=size)
    ok = cnt >= 30  # a semivariance from fewer pairs is noise
    tot = np.bincount(key, weights=sq[inside], minlength=size)
    mh = np.bincount(key, weights=h[inside], minlength=size)
    mz = np.bincount(key, weights=dz[inside], minlength=size)
    mt = np.bincount(key, weights=dt[inside], minlength=size)
    c = cnt[ok].astype(float)
    return EmpiricalVariogram(mh[ok] / c, mz[ok] / c, mt[ok] / c, tot[ok] / c, cnt[ok])


def fit_metric(emp: EmpiricalVariogram, family: str = "Exponential") -> MetricModel:
    """Weighted least squares (weights N / gamma_model^2) for sill, nugget and the three ranges."""
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}")
    var0 = float(np.average(emp.gamma, weights=emp.count))
    x0 = np.log(
        [
            var0,
            0.05 * var0 + 1e-12,
            max(float(np.median(emp.h_m)), 1.0),
            max(float(np.median(emp.dz_m)), 1.0),
            max(float(np.median(emp.dt_s)), 1.0),
        ]
    )
    sw = np.sqrt(emp.count)

    def model(p: np.ndarray) -> MetricModel:
        e = np.exp(p)
        return MetricModel(family, float(e[0]), float(e[1]), float(e[2]), float(e[3]), float(e[4]))

    def resid(p: np.ndarray) -> np.ndarray:
        g = model(p).gamma(emp.h_m, emp.dz_m, emp.dt_s)
        out: np.ndarray = sw * (emp.gamma - g) / np.maximum(g, 1e-12)
        return out

    # physical bounds keep a poorly constrained range from running off to a degenerate fit
    lo = np.log(
        [1e-3 * var0, 1e-6 * var0 + 1e-15, RANGE_BOUNDS[0][0], RANGE_BOUNDS[1][0], RANGE_BOUNDS[2][0]]
    )
    # and no range beyond the longest lag the empirical variogram holds (times RANGE_MAX_LAGS): a longer one
    # is not identified by the data, and the fit runs to the bound (the week's temperature: 60 days from a
    # 6-day record, which pins a cast of 3 days ago into the snapshot as if it were taken now)
    top = [
        min(RANGE_BOUNDS[i][1], max(RANGE_MAX_LAGS * float(np.max(lag)), RANGE_BOUNDS[i][0] * 2.0))
        for i, lag in enumerate((emp.h_m, emp.dz_m, emp.dt_s))
    ]
    hi = np.log([10.0 * var0, 2.0 * var0, *top])
    x0 = np.clip(x0, lo + 1e-6, hi - 1e-6)
    sol = least_squares(resid, x0, bounds=(lo, hi), x_scale=1.0, max_nfev=400)
    return model(sol.x)


def with_long_component(
    short: MetricModel, share: float, range_h_m: float, range_z_m: float, range_t_s: float
) -> MetricModel:
    """``short`` with ``share`` of its partial sill moved to a long-scale Gaussian component of the given
    ranges (a nested model; the total variance is unchanged)."""
    return replace(
        short, sill=short.sill * (1.0 - share), sill2=short.sill * share,
        range2_h_m=range_h_m, range2_z_m=range_z_m, range2_t_s=range_t_s,
    )  # fmt: skip


def with_tidal_component(
    model: MetricModel,
    share: float,
    range_h_m: float,
    range_z_m: float,
    range_t_s: float,
    period_s: float,
    wave_per_m: tuple[float, float] = (0.0, 0.0),
) -> MetricModel:
    """``model`` with ``share`` of its short component's partial sill moved to a tidal component: a Gaussian
    envelope of the given ranges times cos(kx dx + ky dy - 2 pi u / ``period_s``) in the lag (dx, dy, u),
    (kx, ky) = ``wave_per_m`` (the total variance is unchanged). The phase factor is the covariance of a
    plane wave of random phase, so the product is still a covariance: a heave of one tidal frequency that
    propagates with that wave vector (0, 0: in phase everywhere) and whose amplitude and phase change over
    the envelope's scales."""
    return replace(
        model, sill=model.sill * (1.0 - share), sill3=model.sill * share,
        range3_h_m=range_h_m, range3_z_m=range_z_m, range3_t_s=range_t_s, period3_s=period_s,
        wave3_kx_per_m=wave_per_m[0], wave3_ky_per_m=wave_per_m[1],
    )  # fmt: skip

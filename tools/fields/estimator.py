"""The product's one estimator: space-time simple kriging of standardised residuals, its model fitted from
the data alone, chosen per variable against the baselines by blocked cross-validation (issue 32, item 2).

Model (nothing in it is chosen by looking at a synthetic truth):

- trend: the mean profile of the casts (bin means by depth) and the spread (the standard deviation of the
  casts about it, per depth); the residual divided by the spread is what is kriged (the thermocline's
  variance is orders of magnitude above the deep water's);
- tide (:class:`Tide`): a harmonic regression of that residual at the tidal constituents (:data:`TIDES`,
  astronomical periods, not the generator's), each a plane wave whose wave vector the data choose and whose
  amplitude profile in depth is fitted; only the constituents the record resolves (:func:`resolvable_tides`)
  are tried, and the blocked CV keeps those that lower its score (none: no tide);
- covariance: one exponential metric model (sill, nugget, horizontal, vertical and temporal range) fitted by
  weighted least squares to the empirical variogram of the residuals after the tide
  (:mod:`tools.fields.variogram`);
- kriging: simple kriging around the trend (:mod:`tools.fields.kriging`), neighbourhoods of
  :data:`N_NEIGHBOURS` data.

Selection (:func:`blocked_cv`): the casts are left out in blocks, once by space (tiles of neighbouring casts,
by quantiles of their horizontal position) and once by time (windows of neighbouring cast times, every
vehicle), each block predicted from the others, for kriging, IDW and the nearest profile alike. Errors are
scored like the truth grid: only depths inside the grid, each depth bin weighing the same (the grid is
uniform in depth; the data are not). The variable's field is the estimator of least blocked-CV RMSE, so the
product never ships a field its own score puts behind IDW or the nearest profile. The maps must also be
continuous (:func:`tools.fields.steps.continuity`): a kriging field that fails that measure gives way to the
best-scored baseline that passes it (metrics.json says so, ``choice_note``).

Variance: each method's own error model (:mod:`tools.fields.errormodel`), fitted to that method's
blocked-CV residuals in distance to the casts and depth, bounded far from the casts by the data's variance
plus the mean profile's uncertainty: the shipped field's interval is its own method's, kriging or a
baseline. (The banded calibration of the kriging variance, :func:`banded_calibration`, is still computed
and reported, not used for the field.)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from tools.fields.baselines import ProfileMatrix, idw_and_nearest, idw_concentration
from tools.fields.derived import DERIVED_FROM
from tools.fields.errormodel import (
    ErrorModel,
    Reach,
    correlation_matrix,
    covariate_shift_weights,
    effective_casts,
    fit_error_model,
    nearest_scaled,
)
from tools.fields.kriging import Runner, _one_blas_thread, krige
from tools.fields.profiles import VARIABLES, BinnedProfiles, mean_profile, profile_moments
from tools.fields.steps import along_track_steps_at_depth, continuity
from tools.fields.variogram import MetricModel, empirical, fit_metric
from userinput.errors import ConfigError

#: The product's estimator (the ``--estimator`` choice that remains; metrics say which method each variable
#: got).
ESTIMATOR_NAME = "sk-blocked-cv"
#: The methods the per-variable choice is made among.
METHODS: tuple[str, ...] = ("kriging", "idw", "nearest_profile")
#: Data per kriging neighbourhood (grid and cross-validation alike: the score judges the grid's estimator).
N_NEIGHBOURS = 150
#: The covariance family. Matern (nu = 1, smooth at the origin) was tried on the week (seed 0): fit 137 s
#: against 7 s, T grid RMSE 0.2182 against 0.2196 and 55 isolated nodes against 16; Gaussian: 0.2181 and 106
#: isolated nodes (bull's-eyes around the casts near the grid's time): neither adopted.
FAMILY = "Exponential"
#: Grid nodes per kriging neighbourhood on the grid (x, y, z).
GRID_BLOCK: tuple[int, int, int] = (4, 4, 10)
#: Blocks per kind of blocked cross-validation (space tiles, time windows).
N_BLOCKS = 8
#: The two-sided 95 % normal quantile.
Z95 = 1.959964
#: Variance ratio at and above which the data do not constrain a node (half the prior variance).
UNCONSTRAINED = 0.5
#: Tidal constituents and their periods [h]: astronomical constants (not read from any generator), in the
#: order of their equilibrium amplitude (M2 0.91, K1 0.53, S2 0.42, O1 0.38), which decides which of two
#: constituents a record cannot separate is kept.
TIDES: tuple[tuple[str, float], ...] = (
    ("M2", 12.4206012),
    ("K1", 23.9344697),
    ("S2", 12.0),
    ("O1", 25.8193417),
)
#: Rayleigh criterion (t_tide's default 1): a constituent needs a record of at least ``RAYLEIGH`` periods
#: (else it cannot be told from the mean), two need ``RAYLEIGH`` / |f1 - f2| (else from each other).
RAYLEIGH = 1.0
#: Depth knots of the tide's amplitude profiles (piecewise linear between them, over the data's depths).
TIDE_KNOTS = 12
#: Ridge of the harmonic regression, relative to the mean diagonal of its normal matrix (keeps a knot few
#: data reach from taking a wild amplitude).
TIDE_RIDGE = 1e-2
#: The wave-vector search of the tide uses every this many data (bins are ordered by cast and depth, so
#: every cast keeps a quarter of its bins); the amplitudes are then fitted on all.
SEARCH_STRIDE = 4
#: Search the tide's wave vectors again for each held-out block (else the whole data's, which saw it).
WAVES_PER_BLOCK = True
#: Bands of the kriging variance ratio of the variance calibration (equal counts of held-out data).
CAL_RATIO_BANDS = 3
#: Refit the covariance model for each held-out block of the blocked CV (else the whole data's).
REFIT = True
#: The same for the search without each held-out block (16 searches a tide set: kept cheaper).
SEARCH_STRIDE_CV = 12
#: Depth bands of the variance calibration (equal counts of held-out data within the grid's depths).
CAL_BANDS = 5


#: The x, y, t (m, m, s) of the grid's columns, or x, y, t, z (m) of its nodes: the points an error model
#: is calibrated for.
Columns = tuple[np.ndarray, ...]


@dataclass(frozen=True)
class GridSpec:
    """A regular grid (x north, y east, z depth; metres) at one time ``t_s``."""

    nx: int
    ny: int
    nz: int
    x_min_m: float
    x_max_m: float
    y_min_m: float
    y_max_m: float
    z_min_m: float
    z_max_m: float
    t_s: float

    @property
    def x_m(self) -> np.ndarray:
        return np.linspace(self.x_min_m, self.x_max_m, self.nx)

    @property
    def y_m(self) -> np.ndarray:
        return np.linspace(self.y_min_m, self.y_max_m, self.ny)

    @property
    def z_m(self) -> np.ndarray:
        return np.linspace(self.z_min_m, self.z_max_m, self.nz)

    def points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flattened (x, y, z) of every node, in (nx, ny, nz) C order."""
        X, Y, Z = np.meshgrid(self.x_m, self.y_m, self.z_m, indexing="ij")
        return X.ravel(), Y.ravel(), Z.ravel()


def make_grid(
    b: BinnedProfiles,
    shape: tuple[int, int, int] = (40, 40, 100),
    t_s: float | None = None,
    depth_m: tuple[float, float] | None = None,
    source: str = "--grid",
) -> GridSpec:
    """A grid over the casts' horizontal extent (+5 %) and depth range, validated against the data."""
    nx, ny, nz = shape
    for name, n in zip(("NX", "NY", "NZ"), shape, strict=True):
        if not 2 <= n <= 400:
            raise ConfigError(source, name, f"must be an integer in [2, 400] (got {n})")
    t0, t1 = float(b.t_s.min()), float(b.t_s.max())
    t = 0.5 * (t0 + t1) if t_s is None else float(t_s)
    if not t0 <= t <= t1:
        raise ConfigError("--time", "T_S", f"must lie within the data, [{t0:.0f}, {t1:.0f}] s (got {t:g})")
    centres, _ = mean_profile(b, VARIABLES[0])
    z_lo, z_hi = float(centres[0]), float(centres[-1])
    if depth_m is not None:
        lo, hi = depth_m
        if not (z_lo <= lo < hi <= z_hi):
            raise ConfigError(
                "--depth",
                "MIN,MAX",
                f"must satisfy {z_lo:g} <= MIN < MAX <= {z_hi:g} m, the data's depths (got {lo:g},{hi:g})",
            )
        z_lo, z_hi = lo, hi
    pad_x = 0.05 * max(float(np.ptp(b.x_m)), 1000.0)
    pad_y = 0.05 * max(float(np.ptp(b.y_m)), 1000.0)
    return GridSpec(
        nx, ny, nz,
        float(b.x_m.min()) - pad_x, float(b.x_m.max()) + pad_x,
        float(b.y_m.min()) - pad_y, float(b.y_m.max()) + pad_y,
        z_lo, z_hi, t,
    )  # fmt: skip


def resolvable_tides(duration_s: float) -> tuple[str, ...]:
    """The constituents of :data:`TIDES` a record of ``duration_s`` resolves (:data:`RAYLEIGH`), the larger
    of an unresolved pair kept: a three-hour record resolves none, a week M2 and K1 (not S2 from M2, nor O1
    from K1: those need 15 and 14 days)."""
    kept: list[tuple[str, float]] = []
    for name, period_h in TIDES:
        f = 1.0 / (period_h * 3600.0)
        if duration_s * f < RAYLEIGH:
            continue
        if any(abs(f - g) * duration_s < RAYLEIGH for _n, g in kept):
            continue
        kept.append((name, f))
    return tuple(n for n, _f in kept)


def _tide_omega(names: tuple[str, ...]) -> np.ndarray:
    period = dict(TIDES)
    return np.array([2.0 * math.pi / (period[n] * 3600.0) for n in names])


def _hat(z: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Piecewise-linear basis (n, K) on ``knots`` (constant beyond the end knots)."""
    zc = np.clip(z, knots[0], knots[-1])
    h = np.diff(knots)
    i = np.clip(np.searchsorted(knots, zc, side="right") - 1, 0, knots.size - 2)
    w = (zc - knots[i]) / h[i]
    out = np.zeros((z.size, knots.size))
    rows = np.arange(z.size)
    out[rows, i] = 1.0 - w
    out[rows, i + 1] += w
    return out


@dataclass(frozen=True)
class Tide:
    """A harmonic regression of the standardised residual at tidal constituents: per constituent a plane
    wave cos(omega t - kx x - ky y) and its quadrature, each with an amplitude profile in depth (piecewise
    linear on ``knots_z``; a heave's profile). The wave vector ``k_xy`` (rad/m, one row per constituent;
    0, 0: a standing oscillation) is chosen among :func:`wave_vectors` by least squares on the data, the
    constituents' periods are :data:`TIDES`'. ``coef``: (constituents, 2, knots)."""

    names: tuple[str, ...]
    knots_z: np.ndarray
    k_xy: np.ndarray
    coef: np.ndarray

    def __call__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, t: np.ndarray) -> np.ndarray:
        hat = _hat(z, self.knots_z)
        out = np.zeros(z.size)
        for w, (kx, ky), c in zip(_tide_omega(self.names), self.k_xy, self.coef, strict=True):
            ph = w * t - kx * x - ky * y
            out += np.cos(ph) * (hat @ c[0]) + np.sin(ph) * (hat @ c[1])
        return out

    def amplitude(self) -> dict[str, float]:
        """Each constituent's largest amplitude over depth, in units of the spread."""
        return {n: float(np.max(np.hypot(c[0], c[1]))) for n, c in zip(self.names, self.coef, strict=True)}

    def wavelength_km(self) -> dict[str, float]:
        """Each constituent's horizontal wavelength (inf: standing)."""
        return {
            n: (2.0 * math.pi / math.hypot(*k) / 1000.0 if math.hypot(*k) > 0 else math.inf)
            for n, k in zip(self.names, self.k_xy, strict=True)
        }


def wave_vectors(extent_m: float) -> np.ndarray:
    """The wave vectors a constituent's fit chooses among: standing (0, 0) and plane waves of wavelengths
    from an eighth of the survey's extent to eight times it (13, in steps of sqrt 2), 16 directions each.
    The survey's size, not any model of the sea, sets the scale."""
    ks = [(0.0, 0.0)]
    for j in range(-6, 7):
        k = 2.0 * math.pi / (max(extent_m, 1000.0) * 2.0 ** (j / 2.0))
        for th in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
            ks.append((k * math.cos(th), k * math.sin(th)))
    return np.array(ks)


def _columns(hat: np.ndarray, ph: np.ndarray) -> np.ndarray:
    return np.concatenate((np.cos(ph)[:, None] * hat, np.sin(ph)[:, None] * hat), axis=1)


def _solve(a: np.ndarray, r: np.ndarray) -> np.ndarray:
    g = a.T @ a
    lam = TIDE_RIDGE * float(np.trace(g)) / max(g.shape[0], 1)
    out: np.ndarray = np.linalg.solve(g + lam * np.eye(g.shape[0]), a.T @ r)
    return out


def fit_tide(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, t: np.ndarray, r: np.ndarray, names: tuple[str, ...],
    knots: np.ndarray, k_xy: np.ndarray | None = None, stride: int = 0,
) -> Tide:  # fmt: skip
    """Least squares (ridge :data:`TIDE_RIDGE`) of the residual ``r`` on the constituents ``names``, each
    constituent's wave vector chosen in turn (the earlier ones fixed) as the one of least residual sum of
    squares, on every ``stride``-th datum (0: :data:`SEARCH_STRIDE`; then the amplitudes on all);
    ``k_xy`` given: those wave vectors, only the amplitudes fitted."""
    hat = _hat(z, knots)
    if k_xy is not None:
        a = np.concatenate(
            [
                _columns(hat, w * t - kx * x - ky * y)
                for w, (kx, ky) in zip(_tide_omega(names), k_xy, strict=True)
            ],
            axis=1,
        )
        return Tide(names, knots, k_xy, _solve(a, r).reshape(len(names), 2, knots.size))
    sub = slice(None, None, stride or SEARCH_STRIDE)
    k_found = _search_waves(x[sub], y[sub], t[sub], r[sub], hat[sub], names)
    return fit_tide(x, y, z, t, r, names, knots, k_found)


def _search_waves(
    x: np.ndarray, y: np.ndarray, t: np.ndarray, r: np.ndarray, hat: np.ndarray, names: tuple[str, ...]
) -> np.ndarray:
    """Each constituent's wave vector in turn (the earlier ones fixed): every candidate of
    :func:`wave_vectors` solved at once (batched normal equations), the least residual sum of squares kept."""
    extent = math.hypot(float(np.ptp(x)), float(np.ptp(y)))
    cands = wave_vectors(extent)
    fixed: list[np.ndarray] = []
    k_sel: list[tuple[float, float]] = []
    for w in _tide_omega(names):
        a0 = np.concatenate(fixed, axis=1) if fixed else np.zeros((r.size, 0))
        m0 = a0.shape[1]
        ph = w * t[None, :] - cands[:, :1] * x[None, :] - cands[:, 1:] * y[None, :]  # (candidates, n)
        ac = np.concatenate((np.cos(ph)[:, :, None] * hat[None], np.sin(ph)[:, :, None] * hat[None]), axis=2)
        m = m0 + ac.shape[2]
        g = np.empty((cands.shape[0], m, m))
        g[:, :m0, :m0] = a0.T @ a0
        act = np.transpose(ac, (0, 2, 1))
        g0c = a0.T[None] @ ac
        g[:, :m0, m0:] = g0c
        g[:, m0:, :m0] = np.transpose(g0c, (0, 2, 1))
        g[:, m0:, m0:] = act @ ac
        rhs = np.concatenate((np.broadcast_to(a0.T @ r, (cands.shape[0], m0)), act @ r), axis=1)
        lam = TIDE_RIDGE * np.trace(g, axis1=1, axis2=2) / m
        c = np.linalg.solve(g + lam[:, None, None] * np.eye(m)[None], rhs[:, :, None])[:, :, 0]
        # residual sum of squares up to the constant r.r (ridge term ignored)
        rss = np.einsum("ci,cij,cj->c", c, g, c) - 2.0 * np.einsum("ci,ci->c", c, rhs)
        i = int(np.argmin(rss))
        k_sel.append((float(cands[i, 0]), float(cands[i, 1])))
        fixed.append(ac[i])
    return np.array(k_sel)


@dataclass(frozen=True)
class Trend:
    """The mean profile and the spread about it, by depth bin (interpolated in depth between bins), and
    optionally a tide (:class:`Tide`) of the standardised residual."""

    z_m: np.ndarray
    mean: np.ndarray
    spread: np.ndarray
    tide: Tide | None = None
    #: The error models' scale (:func:`fit_trend`; None: :attr:`spread`).
    box_spread: np.ndarray | None = None

    def error_scale(self, z: np.ndarray) -> np.ndarray:
        """The error models' scale at depths ``z``: the box's spread about the mean profile."""
        out: np.ndarray = np.interp(z, self.z_m, self.spread if self.box_spread is None else self.box_spread)
        return out

    def standardise(
        self, z: np.ndarray, v: np.ndarray, t: np.ndarray, x: np.ndarray, y: np.ndarray
    ) -> np.ndarray:
        """(v - mean) / spread - tide at (x, y, z, t)."""
        out: np.ndarray = (v - np.interp(z, self.z_m, self.mean)) / np.interp(z, self.z_m, self.spread)
        if self.tide is not None:
            out = out - self.tide(x, y, z, t)
        return out

    def restore(
        self, z: np.ndarray, r: np.ndarray, var: np.ndarray, t: np.ndarray, x: np.ndarray, y: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Value and variance from a standardised residual and its variance at (x, y, z, t)."""
        sd = np.interp(z, self.z_m, self.spread)
        if self.tide is not None:
            r = r + self.tide(x, y, z, t)
        return np.interp(z, self.z_m, self.mean) + sd * r, sd**2 * var


def fit_trend(
    b: BinnedProfiles, name: str, tides: tuple[str, ...] = (), k_xy: np.ndarray | None = None, stride: int = 0
) -> Trend:
    """Mean profile and spread of ``name`` over every cast of ``b``, and the harmonic regression of the
    standardised residual at the constituents ``tides`` (none: no tide). A bin's spread is floored at a
    thousandth of the largest (a bin one cast covers has none of its own)."""
    zc, mu = mean_profile(b, name)
    k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    kc = np.round(zc / b.bin_m - 0.5).astype(int)
    n = int(k.max()) + 1
    dev = b.values[name] - np.interp(b.depth_m, zc, mu)
    cnt = np.bincount(k, minlength=n)[kc]
    ss = np.bincount(k, weights=dev**2, minlength=n)[kc]
    sd = np.sqrt(ss / np.maximum(cnt - 1, 1))
    # the error models' scale: the box's spread about this mean, where casts stop short estimated from the
    # shallower bins (Anderson's estimator) plus this mean's bias there. Not the kriging's: standardised by
    # it, the few deep casts' residuals are much smaller than the shallow ones', a depth-dependent variance
    # the kriging's stationary covariance cannot hold (fitted to them, its range fell to 645 m and left a
    # bull's-eye round a deep cast on the 18 h seed 3, 590-700 m)
    _zc, mu_box, sd_box = profile_moments(b, name)
    box = np.sqrt(sd_box**2 + (mu_box - mu) ** 2)
    # a bin of one or two casts: its neighbours' spread (smoothing over 5 bins keeps the profile's shape)
    sd, box = smooth_5(sd), smooth_5(box)
    floor = 1e-3 * float(sd.max()) + 1e-12
    trend = Trend(zc, mu, np.maximum(sd, floor), box_spread=np.maximum(box, floor))
    if not tides:
        return trend
    r = trend.standardise(b.depth_m, b.values[name], b.t_s, b.x_m, b.y_m)
    knots = np.linspace(float(zc[0]), float(zc[-1]), min(TIDE_KNOTS, max(zc.size, 2)))
    return replace(trend, tide=fit_tide(b.x_m, b.y_m, b.depth_m, b.t_s, r, tides, knots, k_xy, stride))


@dataclass
class VariableFit:
    """One variable's fitted model, its blocked-CV evidence and the method chosen for its field."""

    name: str
    trend: Trend
    model: MetricModel
    #: Multiplies the kriging variance (blocked-CV calibration; 1 = as the model says).
    variance_factor: float
    #: The blocked CV: kind ("space", "time", "combined") -> method -> score.
    blocked_cv: dict[str, dict[str, dict[str, float]]]
    #: Method of the variable's field: one of :data:`METHODS`.
    chosen: str
    #: Why the field's method is what it is (the score, or a continuity fallback).
    choice_note: str = "least combined blocked-CV grid-like RMSE"
    #: Per method but kriging: depth bins and the blocked-CV mean squared error there (the field's variance).
    baseline_mse: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    #: The tidal constituents the blocked CV kept (none: no tide), and the kriging's combined score of
    #: every set tried (``"none"``, ``"M2"``, ``"M2+K1"``...).
    tides: tuple[str, ...] = ()
    tide_cv: dict[str, float] = field(default_factory=dict)
    #: The constituents the record resolves (:func:`resolvable_tides`): those the selection could try.
    tide_resolvable: tuple[str, ...] = ()
    #: The banded calibration of the kriging variance (:func:`banded_calibration`).
    calibration: Calibration = field(
        default_factory=lambda: Calibration(np.zeros(0), np.zeros((1, 1)), np.ones((1, 1)))
    )
    #: Per method, its error model fitted to its own blocked-CV residuals (:mod:`tools.fields.errormodel`):
    #: the variance the field ships with, whichever method made it.
    error_models: dict[str, ErrorModel] = field(default_factory=dict)
    #: The effective number of independent casts (the mean profile's uncertainty in the far limit).
    n_eff: float = 1.0

    def factor_at(self, z: np.ndarray, ratio: np.ndarray | None = None) -> np.ndarray:
        """The kriging variance's calibration factor at depths ``z`` and variance ratios ``ratio`` (None:
        unconstrained, the last band)."""
        return self.calibration.at(z, np.full(z.size, np.inf) if ratio is None else ratio)

    @property
    def trend_z_m(self) -> np.ndarray:
        return self.trend.z_m

    @property
    def spread(self) -> np.ndarray:
        return self.trend.spread

    @property
    def tide_label(self) -> str:
        """The kept constituents as :attr:`tide_cv` names them (``"none"``, ``"M2"``, ``"M2+K1"``)."""
        return _tide_label(self.tides)

    def tide_summary(self) -> dict[str, Any]:
        """What metrics.json says of the tide: the constituents kept, every set's blocked-CV score, and the
        kept ones' largest amplitude (in spreads) and wavelength."""
        tide = self.trend.tide
        return {
            "kept": list(self.tides),
            "resolvable": list(self.tide_resolvable),
            "blocked_cv_kriging": self.tide_cv,
            "amplitude_in_spreads": tide.amplitude() if tide is not None else {},
            "wavelength_km": tide.wavelength_km() if tide is not None else {},
            "selected_by": "forward selection while the kriging's combined blocked-CV score falls",
        }

    def describe(self) -> str:
        """One line for metadata."""
        m = self.model
        return (
            f"{ESTIMATOR_NAME}: field by {self.chosen} (least blocked-CV RMSE of kriging, IDW, nearest "
            f"profile); kriging: simple, {m.family} model fitted to the data, ranges {m.range_h_m:.0f} m, "
            f"{m.range_z_m:.0f} m, {m.range_t_s / 3600.0:.1f} h, tide {_tide_label(self.tides)}, variance x "
            f"{self.variance_factor:.3g} (by band {np.round(self.calibration.factor, 2).tolist()})"
        )


def time_scale(fit: VariableFit) -> float:
    """Metres of horizontal distance equivalent to one second (range_h / range_t)."""
    return fit.model.range_h_m / fit.model.range_t_s


def fit_model(
    b: BinnedProfiles, name: str, tides: tuple[str, ...] = (), k_xy: np.ndarray | None = None, stride: int = 0
) -> tuple[Trend, MetricModel]:
    """Trend (with the constituents ``tides``, their wave vectors ``k_xy`` or searched) and covariance of
    ``name`` from the bins of ``b``."""
    trend = fit_trend(b, name, tides, k_xy, stride)
    r = trend.standardise(b.depth_m, b.values[name], b.t_s, b.x_m, b.y_m)
    emp = empirical(b.x_m, b.y_m, b.depth_m, b.t_s, r, b.cast)
    return trend, fit_metric(emp, FAMILY)


def krige_at(
    b: BinnedProfiles,
    trend: Trend,
    model: MetricModel,
    name: str,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    t: np.ndarray,
    *,
    runner: Runner | None = None,
    block_keys: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Kriged value and (uncalibrated) variance of the smooth field at points, from the bins of ``b``
    (``block_keys``: targets sharing a neighbourhood, default :func:`tools.fields.kriging.block_groups`')."""
    data = model.scale(b.x_m, b.y_m, b.depth_m, b.t_s)
    r = trend.standardise(b.depth_m, b.values[name], b.t_s, b.x_m, b.y_m)
    res = krige(
        model, data, r, model.scale(x, y, z, t), n_neighbours=N_NEIGHBOURS, tree=cKDTree(data), simple=True,
        runner=runner, block_keys=block_keys,
    )  # fmt: skip
    return trend.restore(z, res.estimate, res.variance, t, x, y)


def cv_blocks(b: BinnedProfiles, n_blocks: int = N_BLOCKS) -> dict[str, list[np.ndarray]]:
    """The held-out cast sets: ``space`` (tiles of neighbouring casts: quantiles of x, then of y within each
    x slab) and ``time`` (windows of neighbouring cast times). Casts without bins are left out."""
    casts = np.unique(b.cast)
    n = casts.size
    nb = max(2, min(n_blocks, n))
    by_t = casts[np.argsort(b.cast_t_s[casts], kind="stable")]
    time_blocks = [a for a in np.array_split(by_t, nb) if a.size]
    nsx = max(1, round(math.sqrt(nb)))
    nsy = max(1, nb // nsx)
    space_blocks: list[np.ndarray] = []
    for slab in np.array_split(casts[np.argsort(b.cast_x_m[casts], kind="stable")], nsx):
        for tile in np.array_split(slab[np.argsort(b.cast_y_m[slab], kind="stable")], nsy):
            if tile.size:
                space_blocks.append(tile)
    return {"space": space_blocks, "time": time_blocks}


def grid_like_score(err: np.ndarray, z: np.ndarray, bin_m: float, z_range: tuple[float, float]) -> float:
    """RMSE of ``err`` over the grid's support: depths in ``z_range`` only, each depth bin weighing the
    same."""
    ok = np.isfinite(err) & (z >= z_range[0] - 0.5 * bin_m) & (z <= z_range[1] + 0.5 * bin_m)
    if not ok.any():
        return math.nan
    k = np.round(z[ok] / bin_m - 0.5).astype(int)
    cnt = np.bincount(k)
    w = 1.0 / cnt[k]
    return float(np.sqrt(np.sum(w * err[ok] ** 2) / np.sum(w)))


def _per_depth_mse(err: np.ndarray, z: np.ndarray, bin_m: float) -> tuple[np.ndarray, np.ndarray]:
    ok = np.isfinite(err)
    k = np.round(z[ok] / bin_m - 0.5).astype(int)
    n = int(k.max()) + 1 if k.size else 1
    cnt = np.bincount(k, minlength=n)
    tot = np.bincount(k, weights=err[ok] ** 2, minlength=n)
    has = cnt > 0
    return (np.arange(n)[has] + 0.5) * bin_m, tot[has] / cnt[has]


def held_out_predictions(
    b: BinnedProfiles,
    name: str,
    blocks: list[np.ndarray],
    model: MetricModel,
    tides: tuple[str, ...] = (),
    *,
    refit: bool = True,
    baselines: bool = True,
    k_xy: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Each block's bins predicted from the other casts: the trend (with the constituents ``tides``) refit
    without them, and with ``refit`` the covariance too (a variogram fit per block, ~0.2 s; without it
    ``model``, the whole data's, whose ranges saw the block); the tide's wave vectors are ``k_xy`` (None:
    searched again without the block, on every :data:`SEARCH_STRIDE_CV`-th bin), its amplitudes refit. Arrays
    over every held-out bin, in block order: ``truth``, ``z``, kriging's estimate and ``sd_obs`` (its
    predicted std of an observation: variance plus nugget), and with ``baselines`` IDW's and the nearest
    profile's (time scale of ``model``)."""
    keys = ("truth", "z", "sd_obs", "ratio", "kriging", *(("idw", "nearest_profile") if baselines else ()))
    out: dict[str, list[np.ndarray]] = {k: [] for k in keys}
    scale = model.range_h_m / model.range_t_s
    pm = ProfileMatrix(b, name) if baselines else None
    for held in blocks:
        here = np.isin(b.cast, held)
        if not here.any() or here.all():
            continue
        rest = b.subset(~here)
        if refit:
            trend, mb = fit_model(rest, name, tides, k_xy, SEARCH_STRIDE_CV)
        else:
            trend, mb = fit_trend(rest, name, tides, k_xy, SEARCH_STRIDE_CV), model
        x, y, z, t = b.x_m[here], b.y_m[here], b.depth_m[here], b.t_s[here]
        est, var = krige_at(rest, trend, mb, name, x, y, z, t)
        sd2 = np.interp(z, trend.z_m, trend.spread) ** 2
        out["truth"].append(b.values[name][here])
        out["z"].append(z)
        out["kriging"].append(est)
        out["sd_obs"].append(np.sqrt(var + mb.nugget * sd2))
        out["ratio"].append(var / (sd2 * mb.total_sill))
        if pm is not None:
            idw, near = idw_and_nearest(pm, x, y, z, t, time_scale_m_per_s=scale, exclude_cast=held)
            out["idw"].append(idw)
            out["nearest_profile"].append(near)
    return {k: np.concatenate(v) if v else np.empty(0) for k, v in out.items()}


@dataclass(frozen=True)
class Calibration:
    """Variance factors by band of the kriging variance ratio (variance over the prior: 0 at a cast, 1
    where the data say nothing; the distance to the data as the model sees it) and, within each, by depth
    (interpolated between the bands' median depths). ``edges``: the ratio bands' inner edges;
    ``z_m`` and ``factor``: (ratio bands, depth bands)."""

    edges: np.ndarray
    z_m: np.ndarray
    factor: np.ndarray

    def at(self, z: np.ndarray, ratio: np.ndarray) -> np.ndarray:
        """The factor at depths ``z`` and variance ratios ``ratio`` (a ratio above every band's: the last)."""
        band = np.searchsorted(self.edges, ratio, side="right")
        out = np.empty(z.size)
        for i in range(self.factor.shape[0]):
            sel = band == i
            if sel.any():
                out[sel] = np.interp(z[sel], self.z_m[i], self.factor[i])
        return out

    def as_dict(self) -> dict[str, Any]:
        return {
            "ratio_edges": self.edges.tolist(),
            "depth_m": self.z_m.tolist(),
            "factor": self.factor.tolist(),
        }


def banded_calibration(
    err: np.ndarray, sd: np.ndarray, z: np.ndarray, ratio: np.ndarray, n_bands: int = CAL_BANDS,
    n_ratio: int = CAL_RATIO_BANDS,
) -> Calibration:  # fmt: skip
    """:func:`calibration_factor` in ``n_ratio`` bands of the variance ratio times ``n_bands`` depth bands,
    each of equal counts of held-out data (the thermocline's errors need not be as over- or under-predicted
    as the deep water's, nor those far from the casts as those near them)."""
    ok = np.isfinite(err) & (sd > 0.0) & np.isfinite(ratio)
    if ok.sum() < 20 * n_bands * n_ratio:
        f = calibration_factor(err, sd)
        return Calibration(np.zeros(0), np.zeros((1, 1)), np.full((1, 1), f))
    e, s_, zz, rr = err[ok], sd[ok], z[ok], ratio[ok]
    edges = np.quantile(rr, np.linspace(0.0, 1.0, n_ratio + 1)[1:-1])
    band = np.searchsorted(edges, rr, side="right")
    zs, fs = np.zeros((n_ratio, n_bands)), np.ones((n_ratio, n_bands))
    for i in range(n_ratio):
        sel = np.flatnonzero(band == i)
        order = sel[np.argsort(zz[sel], kind="stable")]
        for j, idx in enumerate(np.array_split(order, n_bands)):
            zs[i, j] = float(np.median(zz[idx])) if idx.size else 0.0
            fs[i, j] = calibration_factor(e[idx], s_[idx]) if idx.size else 1.0
    return Calibration(edges, zs, fs)


def calibration_factor(err: np.ndarray, sd: np.ndarray) -> float:
    """(q95(|err / sd|) / 1.96)^2: the variance factor that puts 95 % of held-out errors inside the
    interval."""
    ok = np.isfinite(err) & (sd > 0.0)
    if not ok.any():
        return 1.0
    return float((np.quantile(np.abs(err[ok] / sd[ok]), 0.95) / Z95) ** 2)


def _score(err: np.ndarray) -> dict[str, float]:
    e = err[np.isfinite(err)]
    if e.size == 0:
        return {"rmse": math.nan, "bias": math.nan, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(e**2))), "bias": float(np.mean(e)), "n": int(e.size)}


def _combined(scores: dict[str, dict[str, dict[str, float]]], m: str) -> float:
    """The root mean of the space and time blocks' grid-like mean squared errors of method ``m``."""
    return math.sqrt(
        0.5 * (scores["space"][m]["grid_like_rmse"] ** 2 + scores["time"][m]["grid_like_rmse"] ** 2)
    )


def _tide_label(tides: tuple[str, ...]) -> str:
    return "+".join(tides) if tides else "none"


def fit_variable(
    b: BinnedProfiles, name: str, z_range: tuple[float, float], target: Columns | None = None
) -> VariableFit:
    """:func:`_fit_variable` with BLAS on one thread (its many small products otherwise wait on the BLAS
    pool's wake-ups: 0.1 s each on a loaded machine against 1 ms)."""
    with _one_blas_thread():
        return _fit_variable(b, name, z_range, target)


def _fit_variable(
    b: BinnedProfiles, name: str, z_range: tuple[float, float], target: Columns | None = None
) -> VariableFit:
    """Fit ``name``'s model, run the blocked CV for every method and choose the field's method.

    The tide: the constituents the record resolves (:func:`resolvable_tides`) are added one at a time
    (forward selection) while the kriging's combined blocked-CV score improves; none is kept otherwise.
    ``z_range``: the grid's depths (the score's support). ``target``: the grid's columns or nodes
    (:data:`Columns`) the error models are calibrated for (covariate-shift weights,
    :func:`_error_models`; None: the held-out data unweighted)."""
    blocks = cv_blocks(b)
    available = resolvable_tides(float(np.ptp(b.t_s)))
    tried: dict[str, float] = {}
    runs: dict[tuple[str, ...], tuple[dict[str, dict[str, dict[str, float]]], dict[str, np.ndarray]]] = {}

    def kriging_cv(tides: tuple[str, ...]) -> float:
        trend_all, model = fit_model(b, name, tides)
        # the wave vectors searched again without each block (WAVES_PER_BLOCK), else the whole data's
        k_xy = trend_all.tide.k_xy if trend_all.tide is not None and not WAVES_PER_BLOCK else None
        sc: dict[str, dict[str, dict[str, float]]] = {}
        pooled: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "z", "sd_obs", "ratio", "kriging")}
        for kind, bl in blocks.items():
            p = held_out_predictions(b, name, bl, model, tides, refit=REFIT, baselines=False, k_xy=k_xy)
            for k in pooled:
                pooled[k].append(p[k])
            err = p["kriging"] - p["truth"]
            sc[kind] = {
                "kriging": {**_score(err), "grid_like_rmse": grid_like_score(err, p["z"], b.bin_m, z_range)}
            }
        runs[tides] = (sc, {k: np.concatenate(v) for k, v in pooled.items()})
        tried[_tide_label(tides)] = _combined(sc, "kriging")
        return tried[_tide_label(tides)]

    tides: tuple[str, ...] = ()
    best = kriging_cv(tides)
    while True:
        cands = [(*tides, c) for c in available if c not in tides]
        if not cands:
            break
        score_c = {c: kriging_cv(c) for c in cands}
        c_best = min(score_c, key=lambda c: score_c[c])
        if not score_c[c_best] < best:
            break
        tides, best = c_best, score_c[c_best]
    trend, model = fit_model(b, name, tides)
    scores, pool = runs[tides]
    # the baselines: held out the same way (their time scale from the chosen model)
    pooled_b: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "z", "idw", "nearest_profile")}
    for kind, bl in blocks.items():
        p = held_out_predictions_baselines(b, name, bl, model)
        for k in pooled_b:
            pooled_b[k].append(p[k])
        for m in ("idw", "nearest_profile"):
            err = p[m] - p["truth"]
            scores[kind][m] = {
                **_score(err),
                "grid_like_rmse": grid_like_score(err, p["z"], b.bin_m, z_range),
            }
    pool_b = {k: np.concatenate(v) for k, v in pooled_b.items()}
    combined = {m: _combined(scores, m) for m in METHODS}
    finite = {m: v for m, v in combined.items() if math.isfinite(v)}
    chosen = min(finite, key=lambda m: (finite[m], METHODS.index(m))) if finite else "idw"
    err_k = pool["kriging"] - pool["truth"]
    factor = calibration_factor(err_k, pool["sd_obs"])
    cal = banded_calibration(err_k, pool["sd_obs"], pool["z"], pool["ratio"])
    raw = float(np.mean(np.abs(err_k) <= Z95 * pool["sd_obs"])) if err_k.size else math.nan
    scores["combined"] = {m: {"grid_like_rmse": combined[m]} for m in METHODS}
    scores["combined"]["kriging"]["coverage_95_uncalibrated"] = raw
    inside = np.abs(err_k) <= Z95 * np.sqrt(cal.at(pool["z"], pool["ratio"])) * pool["sd_obs"]
    scores["combined"]["kriging"]["coverage_95_calibrated"] = (
        float(np.mean(inside)) if err_k.size else math.nan
    )
    mse = {
        m: _per_depth_mse(pool_b[m] - pool_b["truth"], pool_b["z"], b.bin_m)
        for m in ("idw", "nearest_profile")
    }
    for m in ("idw", "nearest_profile"):
        e = pool_b[m] - pool_b["truth"]
        zb, v = mse[m]
        sd = np.sqrt(np.interp(pool_b["z"], zb, v)) if zb.size else np.full(e.size, math.nan)
        scores["combined"][m]["coverage_95"] = float(np.mean(np.abs(e) <= Z95 * sd)) if e.size else math.nan
    models, n_eff = _error_models(b, name, trend, model, blocks, pool, pool_b, target)
    for m in METHODS:
        scores["combined"][m]["coverage_95_error_model"] = models[m].coverage
    return VariableFit(
        name, trend, model, factor, scores, chosen, baseline_mse=mse, tides=tides, tide_cv=tried,
        tide_resolvable=available, calibration=cal, error_models={m: e.model for m, e in models.items()},
        n_eff=n_eff,
    )  # fmt: skip


@dataclass(frozen=True)
class _Fitted:
    model: ErrorModel
    coverage: float


def _casts_of(b: BinnedProfiles, casts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return b.cast_x_m[casts], b.cast_y_m[casts], b.cast_t_s[casts]


def cast_reach(b: BinnedProfiles, casts: np.ndarray) -> Reach:
    """The depths each of ``casts`` covers: its shallowest and deepest bin, widened by half a bin."""
    n = int(b.cast.max()) + 1 if b.cast.size else 0
    top = np.full(n, np.inf)
    bottom = np.full(n, -np.inf)
    np.minimum.at(top, b.cast, b.depth_m)
    np.maximum.at(bottom, b.cast, b.depth_m)
    return top[casts] - 0.5 * b.bin_m, bottom[casts] + 0.5 * b.bin_m


def _pool_layout(
    b: BinnedProfiles, blocks: dict[str, list[np.ndarray]]
) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]], list[Reach | None]]:
    """The bins of the pooled held-out arrays (in :func:`held_out_predictions`' order) and, per block, the
    positions of its bins in them and the x, y, t of the casts it was predicted from, and their depths
    (:func:`cast_reach`)."""
    casts = np.unique(b.cast)
    bins: list[np.ndarray] = []
    rest: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
    reach: list[Reach | None] = []
    n = 0
    for bl in blocks.values():
        for held in bl:
            here = np.isin(b.cast, held)
            if not here.any() or here.all():
                continue
            idx = np.flatnonzero(here)
            bins.append(idx)
            train = casts[~np.isin(casts, held)]
            rest.append((np.arange(n, n + idx.size), *_casts_of(b, train)))
            reach.append(cast_reach(b, train))
            n += idx.size
    return (np.concatenate(bins) if bins else np.zeros(0, dtype=int)), rest, reach


def _pool_held(b: BinnedProfiles, blocks: dict[str, list[np.ndarray]]) -> list[np.ndarray]:
    """The held-out casts of each block of :func:`_pool_layout`, in its order (the same blocks skipped)."""
    out: list[np.ndarray] = []
    for bl in blocks.values():
        for held in bl:
            here = np.isin(b.cast, held)
            if here.any() and not here.all():
                out.append(np.asarray(held))
    return out


def model_correlation(model: MetricModel) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The covariance model's correlation at horizontal lags ``h`` and time lags ``dt`` (0 where the model
    needs a lag's direction, a propagating tide: the casts then count as independent)."""

    def corr(h: np.ndarray, dt: np.ndarray) -> np.ndarray:
        try:
            g = model.gamma(h, np.zeros(h.size), dt)
        except ValueError:
            return np.zeros(h.size)
        out: np.ndarray = 1.0 - g / model.total_sill
        return out

    return corr


def cast_correlation(b: BinnedProfiles, model: MetricModel) -> np.ndarray:
    """R: the casts' correlation matrix (casts x casts, by cast index) under the covariance model, clipped
    to [0, 1], 1 on the diagonal."""
    return correlation_matrix(b.cast_x_m, b.cast_y_m, b.cast_t_s, model_correlation(model))


def idw_far_factor(
    b: BinnedProfiles, name: str, model: MetricModel, x: np.ndarray, y: np.ndarray, z: np.ndarray,
    t: np.ndarray, exclude_cast: np.ndarray | None = None, corr: np.ndarray | None = None,
    pm: ProfileMatrix | None = None,
) -> np.ndarray:  # fmt: skip
    """IDW's far-limit factor 1 + w^T R w at points (:func:`tools.fields.baselines.idw_concentration`):
    far from every cast IDW's error is the field's anomaly less its weighted mean of the casts', whose
    variance is w^T R w of one cast's. Near a track its weights fall on one cast (factor ~2: it copies a
    profile the snapshot's anomaly has moved on from), amid many casts on none (~1 + 1 / n_eff). ``corr``
    and ``pm``: R and ``name``'s profile matrix, when the caller evaluates many blocks."""
    r = cast_correlation(b, model) if corr is None else corr
    q = idw_concentration(
        ProfileMatrix(b, name) if pm is None else pm, x, y, z, t, r,
        time_scale_m_per_s=model.range_h_m / model.range_t_s,
        exclude_cast=exclude_cast,
    )  # fmt: skip
    out: np.ndarray = 1.0 + np.nan_to_num(q, nan=1.0)
    return out


def _error_models(
    b: BinnedProfiles, name: str, trend: Trend, model: MetricModel, blocks: dict[str, list[np.ndarray]],
    pool: dict[str, np.ndarray], pool_b: dict[str, np.ndarray], target: Columns | None = None,
) -> tuple[dict[str, _Fitted], float]:  # fmt: skip
    """Each method's :class:`ErrorModel` from its pooled blocked-CV residuals, and n_eff. The far limit
    by depth (:func:`far_variance`): kriging's the share trend and tide leave, times 1 + 1 / n_eff (the
    mean profile's uncertainty); the baselines' the trend's alone (they interpolate the values, tide
    and all), times 2 for the nearest profile (one cast) and times IDW's own 1 + w^T R w at each point
    (:func:`idw_far_factor`).

    With ``target`` (the grid's nodes) the held-out data are weighted so that their distribution of
    the distance to the nearest training cast covering their depth (scaled by the covariance model's
    ranges) is the grid nodes' (:func:`covariate_shift_weights`): the blocked CV's tiles and
    windows are farther from their training casts than most of a mid-record snapshot's nodes."""
    idx, rest, reach = _pool_layout(b, blocks)
    far_z, s_z = far_variance(b, name, trend)
    # the baselines interpolate the values themselves, not the residual of trend and tide: far from the
    # casts their error holds the tide too
    _z0, s_z0 = far_variance(b, name, replace(trend, tide=None))
    s_var = float(np.mean(np.interp(b.depth_m, far_z, s_z)))
    noise_std = b.noise(name) / trend.error_scale(b.depth_m) ** 2
    casts = np.unique(b.cast)
    n_eff = effective_casts(*_casts_of(b, casts), model_correlation(model))
    x, y, z, t = b.x_m[idx], b.y_m[idx], b.depth_m[idx], b.t_s[idx]
    r_casts, pm = cast_correlation(b, model), ProfileMatrix(b, name)
    k_idw = np.ones(idx.size)
    for (i, _cx, _cy, _ct), held in zip(rest, _pool_held(b, blocks), strict=True):
        k_idw[i] = idw_far_factor(b, name, model, x[i], y[i], z[i], t[i], held, r_casts, pm)
    spread = trend.error_scale(z)
    n2 = noise_std[idx]
    weight = None
    if target is not None:
        lh, lt = model.range_h_m, model.range_t_s
        d_cv = np.full(idx.size, np.inf)
        for (i, cx, cy, ct), rc in zip(rest, reach, strict=True):
            d_cv[i] = nearest_scaled(x[i], y[i], t[i], cx, cy, ct, lh, lt, z=z[i], reach=rc)
        d_grid = _target_distance(b, casts, target, lh, lt)
        weight = covariate_shift_weights(d_cv, d_grid)
    out: dict[str, _Fitted] = {}
    for m, p in (("kriging", pool), ("idw", pool_b), ("nearest_profile", pool_b)):
        if p["truth"].size != idx.size:  # the pools are in the layout's order (same blocks, same skips)
            raise AssertionError(f"held-out pool of {m} does not match the blocks' layout")
        u = (p[m] - p["truth"]) / spread
        # the far limit: kriging's the residual's share plus the trend's uncertainty (1 / n_eff of it);
        # the nearest profile's the whole anomaly twice (one cast, as uncertain as the truth); IDW's the
        # whole anomaly times its own weights' factor at each point (idw_far_factor)
        share = s_z if m == "kriging" else s_z0
        k_far = {"kriging": 1.0 + 1.0 / n_eff, "idw": 1.0, "nearest_profile": 2.0}[m]
        k_pt = k_idw if m == "idw" else None
        em = fit_error_model(
            u,
            z,
            x,
            y,
            t,
            rest,
            (2.0 if m == "idw" else k_far) * float(np.max(share, initial=s_var)),
            weight,
            reach,
            n2,
            (far_z, k_far * share),
            (model.range_h_m, model.range_t_s),
            k_pt,
        )
        d = np.full(u.size, np.inf)
        far = np.zeros(u.size, dtype=bool)
        for (i, cx, cy, ct), rc in zip(rest, reach, strict=True):
            d[i] = nearest_scaled(x[i], y[i], t[i], cx, cy, ct, em.lh_m, em.lt_s, z=z[i], reach=rc)
            far[i] = em.beyond_tested(x[i], y[i], t[i], cx, cy, ct, z=z[i], reach=rc)
        w = np.ones(u.size) if weight is None else weight
        ok = np.isfinite(u) & (w > 0.0)
        k_ok = k_pt[ok] if k_pt is not None else None
        v = em.at(z[ok], d[ok], far[ok], k_ok) + n2[ok]  # an observation's: the field's error plus its noise
        inside = np.abs(u[ok]) <= Z95 * np.sqrt(v)
        cov = float(np.sum(w[ok] * inside) / np.sum(w[ok])) if ok.any() else math.nan
        out[m] = _Fitted(em, cov)
    return out, n_eff


def far_variance(b: BinnedProfiles, name: str, trend: Trend) -> tuple[np.ndarray, np.ndarray]:
    """The far limit's variance S(z) by depth bin, in units of the error scale (the box's spread): the
    share of the data's variance the trend and tide leave, measured in the casts' own spread at each depth
    (the box's variance is the casts' scaled up where few casts reach, the share is taken to be theirs).
    Less the bins' measurement noise (the far limit is the field's, not
    an observation's). One number for every depth mixed the thermocline's share (~1) with the deep
    water's (~0.3 in the box's units on the 18 h, whose few deep casts vary less than the box), and the
    noise's share of the deep salinity (~0.6 on the week) with the thermocline's (~0)."""
    k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    kc = np.round(trend.z_m / b.bin_m - 0.5).astype(int)
    n = int(max(int(k.max()), int(kc.max()))) + 1
    r2 = trend.standardise(b.depth_m, b.values[name], b.t_s, b.x_m, b.y_m) ** 2
    noise = b.noise(name) / np.interp(b.depth_m, trend.z_m, trend.spread) ** 2  # a share, as r2 is
    cnt = np.bincount(k, minlength=n)[kc]
    share, noise_share = (
        np.bincount(k, weights=w, minlength=n)[kc] / np.maximum(cnt, 1) for w in (r2, noise)
    )
    # the field's share is the data's less the noise's, each a mean over 5 bins as the spread is (a bin of
    # few casts: its neighbours'), but no lower than that mean's own sampling error: sqrt(2 / N) of the
    # data's share, N the bin values the 5 bins hold. Where the noise is most of the data's variance (the
    # deep salinity) the difference is within that error of 0, and an interval of 0 would claim a field
    # known exactly. The error is the 5-bin mean's, not one bin's (sqrt(5) larger): each bin's noise is
    # its own samples', so the bins' errors are independent where the noise dominates, and one bin's error
    # as the floor kept the deep salinity's interval 2-3 times its error (18 h seed 3, 800-1,000 m: a
    # median sd of 0.0007 psu against an error of 0.0003 rms; now 0.0005)
    field_share = np.maximum(
        smooth_5(share - noise_share), smooth_5(share) * np.sqrt(2.0 / np.maximum(5.0 * smooth_5(cnt), 1.0))
    )
    return trend.z_m, field_share


def smooth_5(v: np.ndarray) -> np.ndarray:
    """The running mean over 5 bins, the ends held (the spread's smoothing in :func:`fit_trend`)."""
    out: np.ndarray = np.convolve(np.pad(v.astype(float), 2, mode="edge"), np.ones(5) / 5.0, mode="valid")
    return out


def _target_distance(
    b: BinnedProfiles, casts: np.ndarray, target: Columns, lh: float, lt: float
) -> np.ndarray:
    """The scaled distance from the grid's nodes to the nearest cast covering their depth, for the
    covariate-shift weights: ``target`` is (x, y, t) of the grid's columns, or (x, y, t, z) of its nodes."""
    cx, cy, ct = _casts_of(b, casts)
    x, y, t = target[0], target[1], target[2]
    if len(target) == 3:
        return nearest_scaled(x, y, t, cx, cy, ct, lh, lt)
    reach = cast_reach(b, casts)
    return per_column_level(
        x,
        y,
        t,
        target[3],
        lambda xc, yc, tc, zc: nearest_scaled(xc, yc, tc, cx, cy, ct, lh, lt, z=zc, reach=reach),
    )


def per_column_level(
    x: np.ndarray, y: np.ndarray, t: np.ndarray, z: np.ndarray,
    fn: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray],
) -> np.ndarray:  # fmt: skip
    """``fn(x, y, t, z)`` evaluated once per distinct column (x, y, t) and depth level, mapped back to the
    points: a grid's nodes are columns x levels (1,600 x 100), and the distance to the casts covering a
    depth, or whether it is beyond a depth band's tested distances, depends on nothing else."""
    cols, col_of = np.unique(np.column_stack((x, y, t)), axis=0, return_inverse=True)
    levels, level_of = np.unique(z, return_inverse=True)
    col_of, level_of = col_of.ravel(), level_of.ravel()
    order = np.argsort(level_of, kind="stable")
    bounds = np.searchsorted(level_of[order], np.arange(levels.size + 1))
    out: np.ndarray | None = None
    for k in range(levels.size):
        sel = order[bounds[k] : bounds[k + 1]]
        cu, pos = np.unique(col_of[sel], return_inverse=True)
        res = np.asarray(fn(cols[cu, 0], cols[cu, 1], cols[cu, 2], np.full(cu.size, levels[k])))
        if out is None:
            out = np.empty(x.size, dtype=res.dtype)
        out[sel] = res[pos.ravel()]
    return out if out is not None else np.empty(0)


def grid_distance(
    b: BinnedProfiles,
    em: ErrorModel,
    x: np.ndarray,
    y: np.ndarray,
    t: np.ndarray,
    z: np.ndarray | None = None,
) -> np.ndarray:
    """The error model's scaled distance D from points to the nearest cast of ``b`` (covering the points'
    depths ``z``, when given)."""
    casts = np.unique(b.cast)
    reach = cast_reach(b, casts) if z is not None else None
    return nearest_scaled(x, y, t, *_casts_of(b, casts), em.lh_m, em.lt_s, z=z, reach=reach)


def error_variance(
    b: BinnedProfiles, fit: VariableFit, method: str, x: np.ndarray, y: np.ndarray, z: np.ndarray,
    t: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """``method``'s error variance at points (its error model times spread(z)^2)."""
    em = fit.error_models[method]
    spread = fit.trend.error_scale(z)
    casts = np.unique(b.cast)
    cx, cy, ct = _casts_of(b, casts)
    reach = cast_reach(b, casts)
    d = per_column_level(
        x,
        y,
        t,
        z,
        lambda xc, yc, tc, zc: nearest_scaled(xc, yc, tc, cx, cy, ct, em.lh_m, em.lt_s, z=zc, reach=reach),
    )
    far = per_column_level(
        x, y, t, z, lambda xc, yc, tc, zc: em.beyond_tested(xc, yc, tc, cx, cy, ct, z=zc, reach=reach)
    )
    k = idw_far_factor(b, fit.name, fit.model, x, y, z, t) if em.far_by_weights else None
    out: np.ndarray = spread**2 * em.at(z, d, far, k)
    return out


def held_out_predictions_baselines(
    b: BinnedProfiles, name: str, blocks: list[np.ndarray], model: MetricModel
) -> dict[str, np.ndarray]:
    """IDW's and the nearest profile's predictions of each block from the other casts (``truth``, ``z``,
    ``idw``, ``nearest_profile``; time scale of ``model``)."""
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "z", "idw", "nearest_profile")}
    scale = model.range_h_m / model.range_t_s
    pm = ProfileMatrix(b, name)
    for held in blocks:
        here = np.isin(b.cast, held)
        if not here.any() or here.all():
            continue
        x, y, z, t = b.x_m[here], b.y_m[here], b.depth_m[here], b.t_s[here]
        idw, near = idw_and_nearest(pm, x, y, z, t, time_scale_m_per_s=scale, exclude_cast=held)
        out["truth"].append(b.values[name][here])
        out["z"].append(z)
        out["idw"].append(idw)
        out["nearest_profile"].append(near)
    return {k: np.concatenate(v) if v else np.empty(0) for k, v in out.items()}


@dataclass
class FieldEstimate:
    """Field and variance on the grid, shape (nx, ny, nz); ``ratio``: the kriging variance over the prior
    before calibration (how much the data constrain each node), when known."""

    value: np.ndarray
    variance: np.ndarray
    ratio: np.ndarray | None = None


@dataclass
class Reconstruction:
    """Everything the outputs are made from. ``fields`` hold each variable's chosen method;
    ``kriged`` the kriging field (and variance) of each fitted variable, whatever was chosen."""

    grid: GridSpec
    fits: dict[str, VariableFit]
    fields: dict[str, FieldEstimate]
    baselines: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    kriged: dict[str, FieldEstimate] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)


def baselines_at(
    b: BinnedProfiles,
    name: str,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    t: np.ndarray,
    scale: float,
    exclude_cast: int | np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """IDW and nearest-profile estimates at the points."""
    pm = ProfileMatrix(b, name)
    est_idw, est_near = idw_and_nearest(pm, x, y, z, t, time_scale_m_per_s=scale, exclude_cast=exclude_cast)
    return {"idw": est_idw, "nearest_profile": est_near}


def estimate_grid(
    b: BinnedProfiles, fit: VariableFit, grid: GridSpec, *, runner: Runner | None = None
) -> tuple[FieldEstimate, FieldEstimate, dict[str, np.ndarray]]:
    """(the chosen method's field, the kriging field, the baselines' fields) of ``fit.name`` on ``grid``."""
    x, y, z = grid.points()
    t = np.full(x.size, grid.t_s)
    shape = (grid.nx, grid.ny, grid.nz)
    # neighbourhoods of GRID_BLOCK grid nodes: cells of half a range in the scaled space could hold a single
    # node, whose own neighbour set then made it stand out of its neighbours (16 such nodes in the week's
    # temperature, seed 0): fixed node blocks leave only block edges, lines, never an isolated node
    ix, iy, iz = np.meshgrid(np.arange(grid.nx), np.arange(grid.ny), np.arange(grid.nz), indexing="ij")
    bx, by, bz = GRID_BLOCK
    keys = np.column_stack(((ix // bx).ravel(), (iy // by).ravel(), (iz // bz).ravel())).astype(np.int64)
    est, var = krige_at(b, fit.trend, fit.model, fit.name, x, y, z, t, runner=runner, block_keys=keys)
    ratio = var / (np.interp(z, fit.trend.z_m, fit.trend.spread) ** 2 * fit.model.total_sill)
    if fit.error_models:  # kriging's own error model (the kriging variance's ratio still says "constrained")
        var_k = error_variance(b, fit, "kriging", x, y, z, t)
    else:
        var_k = fit.factor_at(z, ratio) * var
    kriged = FieldEstimate(est.reshape(shape), var_k.reshape(shape), ratio.reshape(shape))
    bl = {k: v.reshape(shape) for k, v in baselines_at(b, fit.name, x, y, z, t, time_scale(fit)).items()}
    steps, steps_z = along_track_steps_at_depth(
        b.cast, b.depth_m, b.values[fit.name], b.cast_system_id, b.cast_t_s
    )
    gz = grid.z_m
    if fit.chosen == "kriging" and not continuity(kriged.value, steps, steps_z, gz)["holds"]:
        # the maps must be continuous: a kriging field that fails the neighbour-jump measure (bull's-eyes one
        # node wide around casts near the grid's time) gives way to the best-scored baseline that passes
        combined = fit.blocked_cv["combined"]
        passing = [m for m in ("idw", "nearest_profile") if continuity(bl[m], steps, steps_z, gz)["holds"]]
        if passing:
            fit.chosen = min(passing, key=lambda m: combined[m]["grid_like_rmse"])
            fit.choice_note = "kriging had the least blocked-CV RMSE but failed the continuity measure"
    if fit.chosen == "kriging":
        return kriged, kriged, bl
    if fit.error_models:
        var_b = error_variance(b, fit, fit.chosen, x, y, z, t)
    else:
        zb, mse = fit.baseline_mse[fit.chosen]
        var_b = np.interp(z, zb, mse)
    return FieldEstimate(bl[fit.chosen], var_b.reshape(shape), kriged.ratio), kriged, bl


def cross_validate(fit: VariableFit, b: BinnedProfiles) -> dict[str, dict[str, float]]:
    """Leave-one-profile-out RMSE of each method (the kriging model the whole data's, the trend refit),
    with kriging's calibrated 95 % coverage of the held-out observations."""
    blocks = [np.array([c]) for c in np.unique(b.cast)]
    k_xy = fit.trend.tide.k_xy if fit.trend.tide is not None else None
    p = held_out_predictions(b, fit.name, blocks, fit.model, fit.tides, refit=False, k_xy=k_xy)
    out = {m: _score(p[m] - p["truth"]) for m in METHODS}
    e = p["kriging"] - p["truth"]
    ok = np.isfinite(e)
    f = fit.factor_at(p["z"], p["ratio"])[ok]
    out["kriging"]["coverage_95_banded"] = (
        float(np.mean(np.abs(e[ok]) <= Z95 * np.sqrt(f) * p["sd_obs"][ok])) if ok.any() else math.nan
    )
    # each method's own error model at the held-out bins (distance to the other casts)
    idx, rest, reach = _pool_layout(b, {"lopo": blocks})
    held_of = _pool_held(b, {"lopo": blocks})
    for m in METHODS:
        em = fit.error_models.get(m)
        if em is None:
            continue
        x, y, z, t = b.x_m[idx], b.y_m[idx], b.depth_m[idx], b.t_s[idx]
        d = np.full(idx.size, np.inf)
        far = np.zeros(idx.size, dtype=bool)
        k = np.ones(idx.size) if em.far_by_weights else None
        r_casts = cast_correlation(b, fit.model) if em.far_by_weights else None
        pm = ProfileMatrix(b, fit.name) if em.far_by_weights else None
        for (i, cx, cy, ct), rc, held in zip(rest, reach, held_of, strict=True):
            d[i] = nearest_scaled(x[i], y[i], t[i], cx, cy, ct, em.lh_m, em.lt_s, z=z[i], reach=rc)
            far[i] = em.beyond_tested(x[i], y[i], t[i], cx, cy, ct, z=z[i], reach=rc)
            if k is not None:
                k[i] = idw_far_factor(b, fit.name, fit.model, x[i], y[i], z[i], t[i], held, r_casts, pm)
        # the held-out values are observations: the field's error variance plus their noise
        var = fit.trend.error_scale(z) ** 2 * em.at(z, d, far, k) + b.noise(fit.name)[idx]
        out[m]["coverage_95"] = coverage(p[m] - p["truth"], var)
    return out


def coverage(err: np.ndarray, variance: np.ndarray) -> float:
    """Share of the errors inside the 95 % interval +- Z95 sqrt(variance) (NaN errors ignored)."""
    ok = np.isfinite(err)
    if not ok.any():
        return math.nan
    return float(np.mean(np.abs(err[ok]) <= Z95 * np.sqrt(variance[ok])))


def variance_ratio(rec: Reconstruction, name: str) -> np.ndarray:
    """Field variance over the residual's prior variance, on the grid (0: the data fix the field, 1: they
    say nothing about it). *Unconstrained* where this is >= :data:`UNCONSTRAINED`. A derived variable is as
    unconstrained as the least constrained of its sources."""
    if name in DERIVED_FROM:
        out_d: np.ndarray = np.maximum(*(variance_ratio(rec, src) for src in DERIVED_FROM[name]))
        return out_d
    fe = rec.fields[name]
    if fe.ratio is not None:  # the data's constraint, whatever the calibration made of the variance
        return fe.ratio
    fit = rec.fits[name]
    _x, _y, z = rec.grid.points()
    prior = (np.interp(z, fit.trend_z_m, fit.spread) ** 2).reshape(fe.variance.shape)
    prior = prior * fit.model.total_sill * fit.factor_at(z).reshape(fe.variance.shape)
    out: np.ndarray = fe.variance / np.maximum(prior, 1e-30)
    return out


def truth_scores(
    rec: Reconstruction, truth: dict[str, np.ndarray], well_sampled_fraction: float = UNCONSTRAINED
) -> dict[str, dict[str, Any]]:
    """RMSE and bias against the truth on the whole grid and where the data constrain it: ``default`` (the
    shipped field, its method in ``chosen``), ``kriging``, ``idw``, ``nearest_profile``; the 95 % coverage of
    the shipped field (share of truth values inside estimate +- 1.96 std) overall and there."""
    out: dict[str, dict[str, Any]] = {}
    for name, fe in rec.fields.items():
        if name not in truth:
            continue
        tr = truth[name]
        well = variance_ratio(rec, name) < well_sampled_fraction
        err = fe.value - tr
        scores: dict[str, Any] = {"default": _score(err), "default_well_sampled": _score(err[well])}
        kr = rec.kriged.get(name, fe)
        scores["kriging"] = _score(kr.value - tr)
        scores["kriging_well_sampled"] = _score((kr.value - tr)[well])
        scores["kriging_coverage_95"] = coverage(kr.value - tr, kr.variance)
        scores["coverage_95"] = {
            "all": coverage(err, fe.variance),
            "well_sampled": coverage(err[well], fe.variance[well]),
            "n_well_sampled": int(well.sum()),
        }
        for method, est in rec.baselines.get(name, {}).items():
            scores[method] = _score(est - tr)
            scores[f"{method}_well_sampled"] = _score((est - tr)[well])
        scores["truth_std"] = {"rmse": float(np.std(tr)), "bias": 0.0, "n": int(tr.size)}
        if name in rec.fits:
            scores["chosen"] = rec.fits[name].chosen
        out[name] = scores
    return out

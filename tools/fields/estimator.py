"""The product's one estimator: space-time simple kriging of standardised residuals, its model fitted from
the data alone, chosen per variable against the baselines by blocked cross-validation (issue 32, item 2).

Model (nothing in it is chosen by looking at a synthetic truth):

- trend: the mean profile of the casts (bin means by depth) and the spread (the standard deviation of the
  casts about it, per depth); the residual divided by the spread is what is kriged (the thermocline's
  variance is orders of magnitude above the deep water's);
- covariance: one exponential metric model (sill, nugget, horizontal, vertical and temporal range) fitted by
  weighted least squares to the empirical variogram of those residuals (:mod:`tools.fields.variogram`);
  no tide or internal-wave term (the former candidates that had one took their period from the generator:
  kept in ``research/``);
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

Variance: kriging's is calibrated by the blocked CV's standardised residuals z = error / predicted std
(predicted for an observation: the kriging variance plus the nugget): the factor (q95(|z|) / 1.96)^2 scales
the grid's variance, so that 95 % of held-out data fall inside the interval. A baseline's variance is its
blocked-CV mean squared error at that depth (interpolated between depth bins).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from tools.fields.baselines import ProfileMatrix, idw_and_nearest
from tools.fields.derived import DERIVED_FROM
from tools.fields.kriging import Runner, krige
from tools.fields.profiles import VARIABLES, BinnedProfiles, mean_profile
from tools.fields.steps import along_track_steps, continuity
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


@dataclass(frozen=True)
class Trend:
    """The mean profile and the spread about it, by depth bin (interpolated in depth between bins)."""

    z_m: np.ndarray
    mean: np.ndarray
    spread: np.ndarray

    def standardise(self, z: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(v - mean) / spread at depths ``z``."""
        out: np.ndarray = (v - np.interp(z, self.z_m, self.mean)) / np.interp(z, self.z_m, self.spread)
        return out

    def restore(self, z: np.ndarray, r: np.ndarray, var: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value and variance from a standardised residual and its variance."""
        sd = np.interp(z, self.z_m, self.spread)
        return np.interp(z, self.z_m, self.mean) + sd * r, sd**2 * var


def fit_trend(b: BinnedProfiles, name: str) -> Trend:
    """Mean profile and spread of ``name`` over every cast of ``b``. A bin's spread is floored at a thousandth
    of the largest (a bin one cast covers has none of its own)."""
    zc, mu = mean_profile(b, name)
    k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    kc = np.round(zc / b.bin_m - 0.5).astype(int)
    n = int(k.max()) + 1
    dev = b.values[name] - np.interp(b.depth_m, zc, mu)
    cnt = np.bincount(k, minlength=n)[kc]
    ss = np.bincount(k, weights=dev**2, minlength=n)[kc]
    sd = np.sqrt(ss / np.maximum(cnt - 1, 1))
    # a bin of one or two casts: its neighbours' spread (smoothing over 5 bins keeps the profile's shape)
    sd = np.convolve(np.pad(sd, 2, mode="edge"), np.ones(5) / 5.0, mode="valid")
    floor = 1e-3 * float(sd.max()) + 1e-12
    return Trend(zc, mu, np.maximum(sd, floor))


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

    @property
    def trend_z_m(self) -> np.ndarray:
        return self.trend.z_m

    @property
    def spread(self) -> np.ndarray:
        return self.trend.spread

    def describe(self) -> str:
        """One line for metadata."""
        m = self.model
        return (
            f"{ESTIMATOR_NAME}: field by {self.chosen} (least blocked-CV RMSE of kriging, IDW, nearest "
            f"profile); kriging: simple, {m.family} model fitted to the data, ranges {m.range_h_m:.0f} m, "
            f"{m.range_z_m:.0f} m, {m.range_t_s / 3600.0:.1f} h, variance x {self.variance_factor:.3g}"
        )


def time_scale(fit: VariableFit) -> float:
    """Metres of horizontal distance equivalent to one second (range_h / range_t)."""
    return fit.model.range_h_m / fit.model.range_t_s


def fit_model(b: BinnedProfiles, name: str) -> tuple[Trend, MetricModel]:
    """Trend and covariance of ``name`` from the bins of ``b``."""
    trend = fit_trend(b, name)
    r = trend.standardise(b.depth_m, b.values[name])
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
    r = trend.standardise(b.depth_m, b.values[name])
    res = krige(
        model, data, r, model.scale(x, y, z, t), n_neighbours=N_NEIGHBOURS, tree=cKDTree(data), simple=True,
        runner=runner, block_keys=block_keys,
    )  # fmt: skip
    return trend.restore(z, res.estimate, res.variance)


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
    b: BinnedProfiles, name: str, blocks: list[np.ndarray], model: MetricModel
) -> dict[str, np.ndarray]:
    """Each block's bins predicted from the other casts (trend refit without them; the covariance model is
    the whole data's: refitting it per block would cost a variogram fit each). Arrays over every held-out
    bin, in block order: ``truth``, ``z``, each method's estimate, and ``sd_obs`` (kriging's predicted std
    of an observation: variance plus nugget)."""
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "z", "sd_obs", *METHODS)}
    scale = model.range_h_m / model.range_t_s
    pm = ProfileMatrix(b, name)
    for held in blocks:
        here = np.isin(b.cast, held)
        if not here.any() or here.all():
            continue
        rest = b.subset(~here)
        trend = fit_trend(rest, name)
        x, y, z, t = b.x_m[here], b.y_m[here], b.depth_m[here], b.t_s[here]
        est, var = krige_at(rest, trend, model, name, x, y, z, t)
        sd2 = np.interp(z, trend.z_m, trend.spread) ** 2
        idw, near = idw_and_nearest(pm, x, y, z, t, time_scale_m_per_s=scale, exclude_cast=held)
        out["truth"].append(b.values[name][here])
        out["z"].append(z)
        out["kriging"].append(est)
        out["idw"].append(idw)
        out["nearest_profile"].append(near)
        out["sd_obs"].append(np.sqrt(var + model.nugget * sd2))
    return {k: np.concatenate(v) if v else np.empty(0) for k, v in out.items()}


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


def fit_variable(b: BinnedProfiles, name: str, z_range: tuple[float, float]) -> VariableFit:
    """Fit ``name``'s model, run the blocked CV for every method and choose the field's method.

    ``z_range``: the grid's depths (the score's support)."""
    trend, model = fit_model(b, name)
    scores: dict[str, dict[str, dict[str, float]]] = {}
    pooled: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "z", "sd_obs", *METHODS)}
    for kind, blocks in cv_blocks(b).items():
        p = held_out_predictions(b, name, blocks, model)
        for k in pooled:
            pooled[k].append(p[k])
        scores[kind] = {}
        for m in METHODS:
            err = p[m] - p["truth"]
            scores[kind][m] = {
                **_score(err),
                "grid_like_rmse": grid_like_score(err, p["z"], b.bin_m, z_range),
            }
    pool = {k: np.concatenate(v) for k, v in pooled.items()}
    # the combined score: the root mean of the two kinds' grid-like mean squared errors
    combined = {
        m: math.sqrt(
            0.5 * (scores["space"][m]["grid_like_rmse"] ** 2 + scores["time"][m]["grid_like_rmse"] ** 2)
        )
        for m in METHODS
    }
    finite = {m: v for m, v in combined.items() if math.isfinite(v)}
    chosen = min(finite, key=lambda m: (finite[m], METHODS.index(m))) if finite else "idw"
    err_k = pool["kriging"] - pool["truth"]
    factor = calibration_factor(err_k, pool["sd_obs"])
    raw = float(np.mean(np.abs(err_k) <= Z95 * pool["sd_obs"])) if err_k.size else math.nan
    scores["combined"] = {m: {"grid_like_rmse": combined[m]} for m in METHODS}
    scores["combined"]["kriging"]["coverage_95_uncalibrated"] = raw
    cal = np.abs(err_k) <= Z95 * math.sqrt(factor) * pool["sd_obs"]
    scores["combined"]["kriging"]["coverage_95_calibrated"] = float(np.mean(cal)) if err_k.size else math.nan
    mse = {m: _per_depth_mse(pool[m] - pool["truth"], pool["z"], b.bin_m) for m in ("idw", "nearest_profile")}
    for m in ("idw", "nearest_profile"):
        e = pool[m] - pool["truth"]
        zb, v = mse[m]
        sd = np.sqrt(np.interp(pool["z"], zb, v)) if zb.size else np.full(e.size, math.nan)
        scores["combined"][m]["coverage_95"] = float(np.mean(np.abs(e) <= Z95 * sd)) if e.size else math.nan
    return VariableFit(name, trend, model, factor, scores, chosen, baseline_mse=mse)


@dataclass
class FieldEstimate:
    """Field and variance on the grid, shape (nx, ny, nz)."""

    value: np.ndarray
    variance: np.ndarray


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
    kriged = FieldEstimate(est.reshape(shape), (fit.variance_factor * var).reshape(shape))
    bl = {k: v.reshape(shape) for k, v in baselines_at(b, fit.name, x, y, z, t, time_scale(fit)).items()}
    steps = along_track_steps(b.cast, b.depth_m, b.values[fit.name], b.cast_system_id, b.cast_t_s)
    if fit.chosen == "kriging" and not continuity(kriged.value, steps)["holds"]:
        # the maps must be continuous: a kriging field that fails the neighbour-jump measure (bull's-eyes one
        # node wide around casts near the grid's time) gives way to the best-scored baseline that passes
        combined = fit.blocked_cv["combined"]
        passing = [m for m in ("idw", "nearest_profile") if continuity(bl[m], steps)["holds"]]
        if passing:
            fit.chosen = min(passing, key=lambda m: combined[m]["grid_like_rmse"])
            fit.choice_note = "kriging had the least blocked-CV RMSE but failed the continuity measure"
    if fit.chosen == "kriging":
        return kriged, kriged, bl
    zb, mse = fit.baseline_mse[fit.chosen]
    return FieldEstimate(bl[fit.chosen], np.interp(z, zb, mse).reshape(shape)), kriged, bl


def cross_validate(fit: VariableFit, b: BinnedProfiles) -> dict[str, dict[str, float]]:
    """Leave-one-profile-out RMSE of each method (the kriging model the whole data's, the trend refit),
    with kriging's calibrated 95 % coverage of the held-out observations."""
    blocks = [np.array([c]) for c in np.unique(b.cast)]
    p = held_out_predictions(b, fit.name, blocks, fit.model)
    out = {m: _score(p[m] - p["truth"]) for m in METHODS}
    e = p["kriging"] - p["truth"]
    ok = np.isfinite(e)
    out["kriging"]["coverage_95"] = (
        float(np.mean(np.abs(e[ok]) <= Z95 * math.sqrt(fit.variance_factor) * p["sd_obs"][ok]))
        if ok.any()
        else math.nan
    )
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
    fit = rec.fits[name]
    _x, _y, z = rec.grid.points()
    prior = (np.interp(z, fit.trend_z_m, fit.spread) ** 2).reshape(fe.variance.shape)
    prior = prior * fit.model.total_sill * fit.variance_factor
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

"""The reconstruction pipeline: binned casts -> trend + residual variogram -> local kriging on a 3-D grid.

Each kriged variable (in-situ temperature, practical salinity; conductivity is derived from them by
TEOS-10, :mod:`tools.fields.derived`) is modelled as a horizontally uniform
trend (the mean profile of all casts, in depth bins, or a time-local mean profile: :mod:`tools.fields.trend`)
plus a residual that is a stationary spatio-temporal random field: its metric variogram is fitted by
weighted least squares and simple (or ordinary) kriging estimates it at the grid time. Field = trend + kriged
residual; variance = the residual's kriging variance (Eq. 66).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from research.fields.tide_wave import replicated_second_wave, wave_vector
from research.fields.trend import Trend, fit_trend, held_out_casts
from tools.fields.baselines import ProfileMatrix, idw_and_nearest
from tools.fields.derived import DERIVED_FROM
from tools.fields.kriging import Runner, krige
from tools.fields.profiles import VARIABLES, BinnedProfiles, mean_profile
from tools.fields.variogram import (
    MetricModel,
    empirical,
    fit_metric,
    with_long_component,
    with_tidal_component,
)
from userinput.errors import ConfigError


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


#: Data per kriging neighbourhood. 300 rather than 120: every block re-estimates the ordinary-kriging mean
#: from its own data, and with 120 the estimate steps at block edges (99th percentile of the step between
#: neighbouring nodes at 152 m on the network-trial week: 0.137 degC; 0.074 with 300), and the grid RMSE of
#: temperature drops from 0.159 to 0.152 degC, for about three times the kriging time. Blending four tilings
#: offset by half a block (a partition of unity) was tried: steps 0.054 degC but RMSE 0.162, not adopted.
N_NEIGHBOURS = 300
#: Neighbourhood blocks in physical units: targets within one share the kriging system.
BLOCK_H_M = 5_000.0
BLOCK_Z_M = 100.0
BLOCK_T_S = 21_600.0
#: The grid's blocks are twice as tall (:func:`krige_grid`, by default): half the systems for ~160 targets
#: more each. On the synthetic bench's temperature (40 x 40 x 100) the kriging took 7.5 s instead of 10.4 s,
#: RMSE 0.1775 against 0.1793, coverage 96.0 % both (round 7, measured; 10 km x 100 m blocks: 5.3 s but
#: 0.1799).
GRID_BLOCK_Z_M = 200.0
#: Round 8's grid blends neighbouring blocks across their horizontal edges, over a quarter of a block on
#: each side (:func:`krige_points` ``blend``). With the second wave the week's temperature stepped at the
#: edges (p99 0.150 degC at 146 m against the truth's 0.066); blended over 1/8, 1/4 and 1/2 of a block:
#: 0.112, 0.078, 0.074, RMSE 0.1073, 0.1040, 0.1018 (0.1081 unblended), kriging 1.6, 2.3, 4.0 x the
#: targets (measured, 40 x 40 x 100). Vertical block edges showed no step (p99 of the vertical change at
#: them 0.9-1.2 x the truth's, as elsewhere), so the blend is horizontal only.
GRID_BLEND = 0.25


@dataclass(frozen=True)
class Estimator:
    """One candidate reconstruction method (compared in docs/fields.md; :data:`ESTIMATOR` is the winner).

    ``signed``: the residual is standardised by its spread times the sign of its correlation with the
    temperature residual at that depth (see :func:`residuals`); ``simple``: simple kriging of the residual
    around zero (else ordinary kriging, which re-estimates a mean in every neighbourhood); ``family``: the
    GSTools covariance family of the variogram, or ``auto``: each variable gets the family of
    :data:`SELECT_FAMILIES` (and the vertical range) with the lowest leave-one-profile-out error;
    ``select`` (with ``select_sign``): the same over :data:`SELECT_FAMILIES_SHORT` and both
    standardisations, signed and unsigned, per variable. ``nested``: "select" adds the long-scale component
    of :data:`LONG_COMPONENTS` that lowers the same score (none if none does), "yes" always the first; the
    variances of a nested estimator are calibrated by cross-validation (:func:`calibrated`).
    ``nested_buffer_s``: the long component is chosen by the buffered score (:func:`_with_nested`).
    ``medium_time``: the selection also tries :data:`MEDIUM_COMPONENTS` (large horizontal and vertical
    ranges, time ranges of hours to a day). ``calibration_ratio_max`` (finite: coverage-aware family
    selection, :func:`_calibration_aware`): a family whose variance factor is more than this ratio farther
    from 1 than the best-calibrated family's is not chosen, whatever its score; ``probe_variance_ratio_min``
    (> 0): nor is one whose geometric-mean kriging variance at :func:`probe_points` is below this share of
    another calibrated family's. ``tidal``: a tidal covariance component (:data:`TIDAL_COMPONENTS`) is added
    where the buffered score prefers it and kept where :func:`tide_supported` (round 6). ``harmonic_trend``:
    "select" makes the whole fit with the mean profile and with the harmonic trend of
    :data:`TIDAL_PERIODS_S` (:mod:`tools.fields.trend`) and keeps the lower buffered score, "yes" only the
    harmonic one. ``tidal_wave``: the tidal component propagates, with the wave vector
    :func:`tools.fields.tide_wave.wave_vector` estimates from the residual (round 7). ``second_wave``: the
    chosen tidal fit is then tried with the strongest other plane wave of the residual under its envelope,
    where both halves of the record find it (:func:`tools.fields.tide_wave.replicated_second_wave`, round
    8), kept where the score prefers it. ``grid_neighbours`` (0: ``n_neighbours``) and ``grid_block_z_m``:
    the data per system and the blocks' height on the grid (:func:`krige_grid`); the fit, its calibration
    and the cross-validation keep ``n_neighbours``. ``grid_blend`` (> 0): the grid's blocks are blended
    across their horizontal edges over that share of a block (:func:`krige_points` ``blend``, round 8).
    """

    name: str
    signed: bool = True
    simple: bool = True
    family: str = "Exponential"
    n_neighbours: int = N_NEIGHBOURS
    select_sign: bool = False
    nested: str = "no"
    nested_buffer_s: float = 0.0
    medium_time: bool = False
    trend_windows_s: tuple[float, ...] = (math.inf,)
    calibration_ratio_max: float = math.inf
    probe_variance_ratio_min: float = 0.0
    tidal: bool = False
    harmonic_trend: str = "no"
    tidal_wave: bool = False
    second_wave: bool = False
    grid_neighbours: int = 0
    grid_block_z_m: float = GRID_BLOCK_Z_M
    grid_blend: float = 0.0

    @property
    def chooses_family_by_evidence(self) -> bool:
        """Whether the family is chosen with calibration evidence besides the score (round 5)."""
        return math.isfinite(self.calibration_ratio_max) or self.probe_variance_ratio_min > 0.0

    def describe(self) -> str:
        """One line for file metadata."""
        kind = "simple kriging around the trend" if self.simple else "ordinary kriging"
        sign = "signed (heave-following)" if self.signed else "unsigned"
        if self.select_sign:
            sign = "signed or unsigned (chosen per variable by LOPO)"
        lopo = f"LOPO buffered by {self.nested_buffer_s / 3600:g} h" if self.nested_buffer_s > 0 else "LOPO"
        kinds = "mesoscale or medium-time" if self.medium_time else "long-scale"
        two = {
            "yes": " plus a long-scale Gaussian component",
            "select": f" (plus a {kinds} Gaussian component where {lopo} prefers it)",
        }.get(self.nested, "")
        trend = "mean profile"
        if self.trend_windows_s != (math.inf,):
            hours = ", ".join(
                "inf" if not math.isfinite(w) else f"{w / 3600:g} h" for w in self.trend_windows_s
            )
            trend = f"time-local mean profile, window among {hours} chosen per variable by {lopo}"
        if math.isfinite(self.calibration_ratio_max):
            two += (
                f"; a family whose variance factor is > {self.calibration_ratio_max:g}x farther from 1 than"
                " another's is not chosen"
            )
        if self.tidal:
            wave = " propagating (wave vector fitted to the casts)" if self.tidal_wave else ""
            if self.second_wave:
                wave += " (and a second wave of fitted period and wave vector where the score prefers it)"
            two += (
                f"; an M2{wave} tidal component where the buffered score prefers it and its variance"
                " supports it"
            )
        if self.harmonic_trend != "no":
            trend += " or a harmonic (M2) trend, chosen by the buffered score"
        if self.probe_variance_ratio_min > 0.0:
            two += (
                "; a family whose variance away from the casts is < "
                f"{self.probe_variance_ratio_min:g}x another calibrated family's is not chosen"
            )
        data = f"{self.n_neighbours} data per neighbourhood"
        if self.grid_neighbours:
            data += f" ({self.grid_neighbours} on the grid, in blocks {self.grid_block_z_m:g} m tall)"
        if self.grid_blend:
            data += f"; grid blocks blended across horizontal edges over {self.grid_blend:g} block"
        return (
            f"estimator {self.name}: trend ({trend}) + {kind} of the {sign} standardised residual; "
            f"metric space-time {self.family} variogram{two}, {data}"
        )


#: The trend windows the ``-tw`` candidate chooses among per variable (round 4): inf is the mean profile of
#: all casts (today's default), the others time-local trends (:mod:`tools.fields.trend`).
TREND_WINDOWS_S: tuple[float, ...] = (math.inf, 48 * 3600.0, 24 * 3600.0, 12 * 3600.0, 6 * 3600.0)

#: The ``-cf`` candidate's limit (round 5): a family is passed over when its variance factor is more than
#: twice as far from 1 (as a ratio) as the best-calibrated family's, i.e. when its fitted variogram needs its
#: 95 % interval widened or narrowed by > sqrt(2) more than the other family's does to cover held-out casts.
CALIBRATION_RATIO_MAX = 2.0
#: The ``-cs`` candidate's limit (round 5): a family whose calibrated variance away from the casts
#: (geometric mean at :func:`probe_points`) is below half another calibrated family's is passed over: both
#: cover the same held-out casts, so that certainty comes from the family's shape, not from the data.
PROBE_VARIANCE_RATIO_MIN = 0.5

#: Round 3's winner; the later candidates are variants of it (another buffer, medium-time components, a
#: time-local trend), so that each differs from it in the one choice the comparison is about.
_B3H = Estimator(
    "sk-signed-select-nested-b3h", signed=True, family="select", nested="select", nested_buffer_s=3 * 3600.0
)

#: Round 5's winner; round 6's candidates add a tidal covariance component or a harmonic trend to it.
_CS = replace(_B3H, name="sk-signed-select-nested-b3h-cs", probe_variance_ratio_min=PROBE_VARIANCE_RATIO_MIN)

#: Round 7: round 6's default with a propagating tide (:mod:`tools.fields.tide_wave`).
_WAVE = replace(_CS, name="sk-signed-select-nested-b3h-cs-wave", tidal=True, tidal_wave=True)

#: Round 8: ``-cs-wave`` with a second internal wave under the tidal envelope where the score prefers it.
_WAVE2 = replace(_WAVE, name="sk-signed-select-nested-b3h-cs-wave2", second_wave=True, grid_blend=GRID_BLEND)

#: ``-cs-wave`` with 450 data per system on the grid, in 400 m blocks (the fit unchanged): lower grid errors,
#: but the estimate steps at block edges (docs/fields.md, round 7; not the default).
_WAVE_G450 = replace(
    _WAVE, name="sk-signed-select-nested-b3h-cs-wave-g450", grid_neighbours=450, grid_block_z_m=400.0
)

#: The candidates of the comparison in docs/fields.md, in its order.
CANDIDATES: dict[str, Estimator] = {
    e.name: e
    for e in (
        Estimator("ok", signed=False, simple=False),  # issue 7's method
        Estimator("ok-signed", signed=True, simple=False),
        Estimator("sk", signed=False, simple=True),
        Estimator("sk-signed", signed=True, simple=True),
        Estimator("sk-signed-gaussian", signed=True, simple=True, family="Gaussian"),
        Estimator("sk-signed-matern", signed=True, simple=True, family="Matern"),
        Estimator("ok-signed-gaussian", signed=True, simple=False, family="Gaussian"),
        Estimator("ok-signed-auto", signed=True, simple=False, family="auto"),
        Estimator("sk-signed-auto", signed=True, simple=True, family="auto"),
        Estimator("sk-select", simple=True, family="select", select_sign=True),
        Estimator("ok-select", simple=False, family="select", select_sign=True),
        Estimator("sk-select-nested", simple=True, family="select", select_sign=True, nested="yes"),
        Estimator("sk-select-nested-select", simple=True, family="select", select_sign=True, nested="select"),
        Estimator("sk-signed-select-nested", simple=True, signed=True, family="select", nested="select"),
        Estimator("sk-signed-nested", simple=True, signed=True, nested="select"),
        _B3H,
        replace(_B3H, name="sk-signed-select-nested-b6h", nested_buffer_s=6 * 3600.0),
        replace(_B3H, name="sk-signed-select-nested-b12h", nested_buffer_s=12 * 3600.0),
        replace(_B3H, name="sk-signed-select-nested-b3h-mt", medium_time=True),
        replace(_B3H, name="sk-signed-select-nested-b3h-tw", trend_windows_s=TREND_WINDOWS_S),
        replace(_B3H, name="sk-signed-select-nested-b3h-cf", calibration_ratio_max=CALIBRATION_RATIO_MAX),
        _CS,
        replace(_CS, name="sk-signed-select-nested-b3h-cs-tide", tidal=True),
        replace(_CS, name="sk-signed-select-nested-b3h-cs-ht", harmonic_trend="select"),
        replace(_CS, name="sk-signed-select-nested-b3h-cs-ht-tide", harmonic_trend="select", tidal=True),
        _WAVE,
        replace(_WAVE, name="sk-signed-select-nested-b3h-cs-wave-n450", n_neighbours=450),
        _WAVE_G450,
        _WAVE2,
    )
}
#: The estimator ``duv fields`` uses: the winner of the comparison (docs/fields.md). Round 6: round 5's
#: ``-cs`` with an M2 tidal covariance component where the buffered score prefers it and its variance away
#: from the casts supports it. Round 7: that tide propagates, with the wave vector fitted to the casts; every
#: grid figure of the two synthetic data sets is 14-32 % lower, 17 of 18 figures beat both baselines. Round
#: 8: a second internal wave under the tidal envelope where both halves of the record find it and the score
#: prefers it, and the grid's blocks blended across their edges; the week's temperature grid 0.1057 against
#: round 7's 0.1456 (the nearest profile: 0.1431), all 18 figures won.
ESTIMATOR = CANDIDATES["sk-signed-select-nested-b3h-cs-wave2"]


@dataclass
class VariableFit:
    """Trend, residual spread and residual model of one variable."""

    name: str
    trend_z_m: np.ndarray
    trend: np.ndarray
    spread: np.ndarray  # std of the residual across casts at trend_z_m (smoothed)
    model: MetricModel  # of the standardised residual (sill ~ 1)
    wls_range_z_m: float = math.nan  # the vertical range the WLS fit gave (before selection)
    variance_factor: float = 1.0  # the calibration of the variances by cross-validation (:func:`calibrated`)
    estimator: Estimator = ESTIMATOR
    trend_window_s: float = math.inf  # window of the time-local trend (:mod:`tools.fields.trend`); inf: mean
    #: tidal periods of a harmonic trend (:mod:`tools.fields.trend`); () for none
    trend_periods_s: tuple[float, ...] = ()
    #: per covariance family, the evidence on its calibrated fit when the estimator chooses the family with
    #: it (``Estimator.chooses_family_by_evidence``; metrics.json)
    family_evidence: dict[str, FamilyEvidence] = field(default_factory=dict)
    #: the (reduced leave-one-out) score that chose the family, sign and vertical range; NaN when unscored
    selection_score: float = math.nan


def _per_bin(b: BinnedProfiles, zc: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Mean of ``a`` over the bins at each trend depth, 5-bin smoothed (edge-padded)."""
    k = np.clip(np.searchsorted(zc, b.depth_m - 1e-9), 0, zc.size - 1)
    mean = np.bincount(k, weights=a, minlength=zc.size) / np.maximum(np.bincount(k, minlength=zc.size), 1)
    pad = np.pad(mean, 2, mode="edge")
    out: np.ndarray = np.convolve(pad, np.ones(5) / 5.0, mode="valid")
    return out


def residuals(
    b: BinnedProfiles,
    name: str,
    signed: bool = False,
    window_s: float = math.inf,
    periods_s: tuple[float, ...] = (),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(trend depths, mean profile, residual scale, standardised residual of every bin).

    The residual's variance changes by orders of magnitude with depth (largest in the thermocline, where
    the internal waves and the eddy move the steepest gradients), so it is divided by its depth-dependent
    spread before the (stationary) variogram is fitted, and the kriged residual multiplied back.

    ``signed``: the scale also carries the sign of the residual's correlation with the temperature
    residual at that depth. Most of the variability is heave (the eddy and the internal waves move the
    water column up and down), so a residual is about -dmean/dz times the displacement: temperature falls
    monotonically with depth, but salinity has a maximum and a minimum in the column, and there its
    residual changes sign although the displacement does not. Unsigned, a salinity residual above the
    maximum is anticorrelated with one below, which a stationary positive covariance cannot express;
    signed, the standardised residuals of every variable follow the displacement.

    ``window_s``: the residual is taken from the time-local trend of that window (:mod:`tools.fields.trend`);
    the sign is always that of the residuals from the mean profile, a property of the mean column's shape.
    ``periods_s``: the residual is taken from the harmonic trend of those tidal periods.
    """
    trend, spread, res = _standardised(b, name, signed, window_s, periods_s)
    return trend.z_m, trend.mean, spread, res


def _standardised(
    b: BinnedProfiles, name: str, signed: bool, window_s: float, periods_s: tuple[float, ...] = ()
) -> tuple[Trend, np.ndarray, np.ndarray]:
    """The trend, the signed or unsigned residual scale at the trend's depths, the standardised residuals."""
    trend = fit_trend(b, name, window_s, periods_s)
    zc = trend.z_m
    res = b.values[name] - trend.at_bins(b)
    spread = np.sqrt(_per_bin(b, zc, res**2))
    spread = np.maximum(spread, 1e-3 * float(spread.max()) + 1e-12)
    if signed and name != VARIABLES[0]:
        zt, mt = mean_profile(b, VARIABLES[0])
        res_t = b.values[VARIABLES[0]] - np.interp(b.depth_m, zt, mt)
        res_g = b.values[name] - np.interp(b.depth_m, zc, trend.mean)
        sign = np.where(_per_bin(b, zc, res_g * res_t) < 0.0, -1.0, 1.0)
        spread = spread * sign
    return trend, spread, res / np.interp(b.depth_m, zc, spread)


#: Vertical ranges tried besides the weighted-least-squares one (see :func:`fit_variable`).
RANGE_Z_CANDIDATES_M: tuple[float, ...] = (50.0, 100.0, 200.0, 400.0)


def fit_variable(
    b: BinnedProfiles,
    name: str,
    *,
    estimator: Estimator = ESTIMATOR,
    seed: int = 0,
    select_range_z: bool = True,
) -> VariableFit:
    """Trend, scale and fitted variogram of the standardised residual of ``name``.

    Sill, nugget and the horizontal and temporal ranges come from the weighted least-squares fit. The
    vertical range does too, but the standardised residual is so coherent in the vertical (an isotherm
    displacement moves the whole column) that the fit runs to long ranges which make a cast's whole column
    one neighbourhood; so with ``select_range_z`` the vertical range is chosen among the WLS value and
    :data:`RANGE_Z_CANDIDATES_M` by leave-one-profile-out error on every fifth cast (disclosed in metrics);
    an ``auto`` estimator chooses the covariance family the same way, per variable. With several
    ``trend_windows_s`` the whole fit is made for each window and the one with the lowest
    :func:`_trend_score` is kept.
    """
    harmonic = {"no": ((),), "yes": (TIDAL_PERIODS_S,), "select": ((), TIDAL_PERIODS_S)}
    fits = [
        _fit_window(b, name, estimator, w, seed=seed, select_range_z=select_range_z, periods_s=periods)
        for w in estimator.trend_windows_s
        for periods in harmonic[estimator.harmonic_trend]
    ]
    if len(fits) == 1 or b.n_casts < 6:
        return fits[0]
    scores = [_trend_score(f, b) for f in fits]
    return fits[int(np.argmin(scores))]


def _trend_score(fit: VariableFit, b: BinnedProfiles) -> float:
    """The score that chooses the trend's window: the buffered selection score of the finished fit."""
    return _selection_score(fit, b, fit.estimator.nested_buffer_s)


def _fit_window(
    b: BinnedProfiles,
    name: str,
    estimator: Estimator,
    window_s: float,
    *,
    seed: int,
    select_range_z: bool,
    periods_s: tuple[float, ...] = (),
) -> VariableFit:
    """:func:`fit_variable` for one trend (window, harmonic periods)."""
    choice = {"auto": SELECT_FAMILIES, "select": SELECT_FAMILIES_SHORT}
    families = choice.get(estimator.family, (estimator.family,))
    signs = (True, False) if estimator.select_sign else (estimator.signed,)
    best: tuple[float, VariableFit] | None = None
    per_family: dict[str, tuple[float, VariableFit]] = {}
    for signed in signs:
        est = replace(estimator, signed=signed)
        zc, mean, spread, res = residuals(b, name, signed, window_s, periods_s)
        emp = empirical(b.x_m, b.y_m, b.depth_m, b.t_s, res, b.cast, seed=seed)
        for family in families:
            fit = VariableFit(
                name, zc, mean, spread, fit_metric(emp, family), estimator=est, trend_window_s=window_s,
                trend_periods_s=periods_s,
            )  # fmt: skip
            fit.wls_range_z_m = fit.model.range_z_m
            can_select = select_range_z and b.n_casts >= 6
            if not can_select and len(families) * len(signs) == 1:
                return _with_nested(fit, b)
            for rz in (fit.model.range_z_m, *RANGE_Z_CANDIDATES_M) if can_select else (fit.model.range_z_m,):
                trial = replace(fit, model=replace(fit.model, range_z_m=rz))
                trial.selection_score = rmse = _selection_score(trial, b)
                if best is None or rmse < best[0]:
                    best = (rmse, trial)
                if family not in per_family or rmse < per_family[family][0]:
                    per_family[family] = (rmse, trial)
    assert best is not None
    if estimator.chooses_family_by_evidence and len(per_family) > 1 and b.n_casts >= 6:
        return _evidence_aware(per_family, b)
    return calibrated(_with_nested(best[1], b), b)


@dataclass(frozen=True)
class FamilyEvidence:
    """What the coverage-aware selection knows of one covariance family's calibrated fit, from the data
    alone: its selection score, its variance factor (:func:`calibrated`) and the mean log kriging variance
    (in standardised units) at :func:`probe_points` (NaN when the estimator does not look at it)."""

    score: float
    variance_factor: float
    probe_log_variance: float = math.nan


def _evidence_aware(per_family: dict[str, tuple[float, VariableFit]], b: BinnedProfiles) -> VariableFit:
    """The calibrated fit of the family :func:`choose_family` takes from each family's evidence.

    Every family's fit is calibrated on the same held-out casts, so each covers them; where they differ is
    away from the casts. There a smooth family (the Gaussian: its variance grows with the square of the
    distance to the data) can claim far more certainty than a rough one from its shape alone, and on the
    week that claim failed: its 95 % interval covered 58 % of the salinity grid where the Exponential's,
    three times wider, covered 95 % (docs/fields.md, round 5). Ties keep the order of ``per_family`` (the
    order of the families tried), so the choice is deterministic.
    """
    est = next(iter(per_family.values()))[1].estimator
    probes = probe_points(b) if est.probe_variance_ratio_min > 0.0 else None
    longs = {fam: _with_long(trial, b) for fam, (_score, trial) in per_family.items()}
    fits = {fam: calibrated(fit, b) for fam, (_s, fit) in longs.items()}
    evidence = _evidence(per_family, fits, b, probes)
    out = fits[choose_family(evidence, est.calibration_ratio_max, est.probe_variance_ratio_min)]
    if est.tidal:
        out = _tidal_if_supported(per_family, longs, fits, out, evidence, b, probes)
    else:
        out.family_evidence = evidence
    return out


def tide_supported(tidal: FamilyEvidence, plain: FamilyEvidence, probe_ratio_min: float) -> bool:
    """Whether a tidal fit's geometric-mean variance at the probes is at least ``probe_ratio_min`` times
    that of the fit chosen without the tide (:func:`choose_family`'s rule between two families)."""
    return tidal.probe_log_variance >= plain.probe_log_variance + math.log(probe_ratio_min)


#: Suffix of a tidal fit's entry in ``VariableFit.family_evidence`` (metrics.json).
TIDAL_TAG = "+tide"


def _evidence(
    per_family: dict[str, tuple[float, VariableFit]],
    fits: dict[str, VariableFit],
    b: BinnedProfiles,
    probes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None,
) -> dict[str, FamilyEvidence]:
    """Each family's evidence on its calibrated fit in ``fits``."""
    return {
        fam: FamilyEvidence(
            per_family[fam][0],
            fits[fam].variance_factor,
            math.nan if probes is None else _probe_log_variance(b, fits[fam], probes),
        )
        for fam in fits
    }


def _tidal_if_supported(
    per_family: dict[str, tuple[float, VariableFit]],
    longs: dict[str, tuple[float, VariableFit]],
    plain_fits: dict[str, VariableFit],
    plain: VariableFit,
    plain_evidence: dict[str, FamilyEvidence],
    b: BinnedProfiles,
    probes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None,
) -> VariableFit:
    """The tidal estimator's choice: each family's fit with the tidal component its score prefers, the
    family chosen by the same rule as without it; but where the chosen fit has a tidal component whose
    variance away from the casts is below ``probe_variance_ratio_min`` of ``plain``'s (the fit chosen
    without the tide, round 5's choice), ``plain`` instead. The same rule as between two families: both
    cover the same held-out casts, so a model that claims far more certainty between the casts than the
    model without the tide does so from its shape, and on the week's salinity that claim failed
    (docs/fields.md, round 6)."""
    est = plain.estimator
    tidal = {}
    # the wave vector depends on the residual only (its standardisation), not on the family: one estimate each
    waves: dict[bool, dict[float, tuple[float, float]]] = {}
    for fam in longs:
        fam_fit = longs[fam][1]
        signed = fam_fit.estimator.signed
        if signed not in waves:
            waves[signed] = tidal_waves(fam_fit, b)
        fit = _with_tidal(longs[fam], b, waves[signed])[1]
        # no tidal component chosen: the calibrated fit without one is this family's fit
        tidal[fam] = calibrated(fit, b) if fit.model.tidal else plain_fits[fam]
    with_tide = {fam: fit for fam, fit in tidal.items() if fit.model.tidal}
    tidal_evidence = {**plain_evidence, **_evidence(per_family, with_tide, b, probes)}
    chosen = tidal[choose_family(tidal_evidence, est.calibration_ratio_max, est.probe_variance_ratio_min)]
    every = {**plain_evidence, **{fam + TIDAL_TAG: tidal_evidence[fam] for fam in with_tide}}
    supported = (
        probes is None
        or not chosen.model.tidal
        or tide_supported(
            tidal_evidence[chosen.model.family],
            plain_evidence[plain.model.family],
            est.probe_variance_ratio_min,
        )
    )
    out = chosen if supported else plain
    if out.model.tidal:
        out = _with_second_wave(out, b, waves[out.estimator.signed])
    out.family_evidence = every
    return out


#: The largest share of the short component's sill a second wave takes (:func:`_with_second_wave`): the
#: short component keeps a tenth, whatever the periodogram says.
SECOND_WAVE_SHORT_MAX = 0.9


def _with_second_wave(
    fit: VariableFit, b: BinnedProfiles, waves: dict[float, tuple[float, float]]
) -> VariableFit:
    """``fit`` (tidal, chosen) with the second wave of :func:`second_wave_of` under its tidal envelope,
    recalibrated, where that lowers the buffered selection score; else ``fit``. A last step after the family
    and the tide are chosen, so that those choices stay round 7's: tried inside the family selection, the
    second wave lowered the tidal fits' variances at the probes and the rule of :func:`tide_supported`
    then dropped the tide altogether (the week's temperature grid 0.1789 against 0.1456, round 8).

    The wave's variance comes from the short component, which held it before (on the week its time range
    is an hour, its horizontal range 500 km: the 3 h wave's signature): sill3 share / (1 - share) of it, so
    that the M2 wave keeps its own, and at most :data:`SECOND_WAVE_SHORT_MAX` of the short component's
    sill. Taking the share from the M2 wave instead lowered the week's grid RMSE less (0.1237 against
    0.1100) and raised its CV (0.1506 against 0.1242)."""
    second = second_wave_of(fit, b, waves)
    if second is None:
        return fit
    m = fit.model
    period, kx, ky, share = second
    # share -> 1 (no M2 wave in the periodogram) asks for everything: the cap then holds
    extra = min(m.sill3 * share / max(1.0 - share, 1e-12), SECOND_WAVE_SHORT_MAX * m.sill)
    model = replace(
        m, sill=m.sill - extra, sill3=m.sill3 + extra, share3b=extra / (m.sill3 + extra),
        period3b_s=period, wave3b_kx_per_m=kx, wave3b_ky_per_m=ky,
    )  # fmt: skip
    trial = replace(fit, model=model)
    buffer_s = fit.estimator.nested_buffer_s
    if _selection_score(trial, b, buffer_s) >= _selection_score(fit, b, buffer_s):
        return fit
    return calibrated(trial, b)


#: Probe targets of the coverage-aware selection (:func:`probe_points`): horizontal nodes per axis, depth
#: levels, and the instants (as fractions of the data's time span).
PROBE_SHAPE: tuple[int, int, int] = (6, 6, 20)
PROBE_TIMES: tuple[float, ...] = (0.1, 0.3, 0.5, 0.7, 0.9)
#: Data per neighbourhood at the probes: the selection score's 60 (:func:`_selection_score`), not the grid's
#: 300; the probes compare two families' variances, and with 300 their kriging cost 7-8 s per family and
#: variable on the synthetic bench, three quarters of the coverage-aware fit (docs/fields.md, round 5).
PROBE_NEIGHBOURS = 60


def probe_points(b: BinnedProfiles) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, z, t) of targets where the families' variances are compared: a coarse grid over the casts'
    box and depths (:func:`make_grid`) at several instants, so the comparison does not depend on the grid
    or the time a user asks for."""
    t0, t1 = float(b.t_s.min()), float(b.t_s.max())
    parts = []
    for frac in PROBE_TIMES:
        g = make_grid(b, PROBE_SHAPE, t_s=t0 + frac * (t1 - t0))
        x, y, z = g.points()
        parts.append((x, y, z, np.full(x.size, g.t_s)))
    x, y, z, t = (np.concatenate([p[k] for p in parts]) for k in range(4))
    return x, y, z, t


def _probe_log_variance(
    b: BinnedProfiles, fit: VariableFit, probes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
) -> float:
    """Mean log kriging variance of ``fit`` at the probes, in the standardised residual's units (the
    depth-dependent scale divides out, so families are compared node by node)."""
    x, y, z, t = probes
    _est, var = krige_points(b, fit, x, y, z, t, n_neighbours=PROBE_NEIGHBOURS)
    scale2 = np.interp(z, fit.trend_z_m, np.abs(fit.spread)) ** 2
    return float(np.mean(np.log(np.maximum(var / scale2, 1e-300))))


def choose_family(
    evidence: dict[str, FamilyEvidence], ratio_max: float = math.inf, probe_ratio_min: float = 0.0
) -> str:
    """The family of ``evidence`` with the lowest score among the eligible ones; the first in
    ``evidence``'s order on a tie. Eligible: its variance factor's distance from 1, |log factor|, is within
    log ``ratio_max`` of the smallest such distance, and (``probe_ratio_min`` > 0) its geometric-mean
    variance at the probes is at least ``probe_ratio_min`` times the largest family's. With the defaults
    (inf, 0): the lowest score, as the default estimator chooses."""
    miss = {fam: abs(math.log(ev.variance_factor)) for fam, ev in evidence.items()}
    limit = min(miss.values()) + math.log(ratio_max)
    eligible = [fam for fam in evidence if miss[fam] <= limit]
    if probe_ratio_min > 0.0:
        widest = max(ev.probe_log_variance for ev in evidence.values())
        eligible = [
            fam for fam in eligible if evidence[fam].probe_log_variance >= widest + math.log(probe_ratio_min)
        ]
    return min(eligible or list(evidence), key=lambda fam: evidence[fam].score)


def calibrated(fit: VariableFit, b: BinnedProfiles) -> VariableFit:
    """``fit`` with its variances scaled so that 95 % of the held-out bins of a buffered leave-one-profile-out
    run (every fifth cast, the same vehicle's casts within :data:`CALIBRATION_BUFFER_S` left out with it)
    lie inside the 95 % interval.

    The fitted sill describes the residual's variance, but the kriging variance also depends on how well
    the model's shape fits the lags that matter (casts hours apart, an aliased internal tide), and on the
    trial it came out too small (95 % intervals covering 55-72 % on the grid). Scaling sill, nugget and
    the long component by one factor leaves the kriging weights, hence the estimate, unchanged and scales
    every variance by it. The factor is in ``VariableFit.variance_factor`` (metrics.json); with fewer than 6
    casts it is 1. The buffer makes the held-out casts about as far from the remaining data as the grid
    nodes are: calibrated on plain leave-one-out, where the same vehicle's previous cast sits an hour away
    at the same place, the grid's intervals covered 83 % (T) of the synthetic truth; with 6 h, 94 %.
    """
    if b.n_casts < 6 or fit.estimator.nested == "no":
        return fit
    cv = cross_validate(fit, b, casts=range(0, b.n_casts, 5), baselines=False, buffer_s=CALIBRATION_BUFFER_S)[
        "kriging"
    ]
    ratio = cv.get("z_ratio_95", math.nan)
    if not math.isfinite(ratio) or ratio <= 0.0:
        return fit
    f = ratio**2
    m = fit.model
    out = replace(
        fit, model=replace(m, sill=m.sill * f, nugget=m.nugget * f, sill2=m.sill2 * f, sill3=m.sill3 * f)
    )
    out.variance_factor = f * fit.variance_factor
    return out


#: The long-scale components a ``nested`` estimator tries (:func:`_with_nested`): (share of the partial
#: sill, horizontal [m], vertical [m] and temporal [s] range). Mesoscale scales (an eddy of ~50 km that
#: drifts over days), because the weighted least squares cannot see them in lags up to half the survey's
#: extent: the fit runs to its bounds. Chosen by the same leave-one-profile-out score as the rest.
LONG_COMPONENTS: tuple[tuple[float, float, float, float], ...] = (
    (0.1, 50_000.0, 1_000.0, 4 * 86_400.0),
    (0.3, 50_000.0, 1_000.0, 4 * 86_400.0),
    (0.1, 100_000.0, 1_000.0, 8 * 86_400.0),
    (0.3, 100_000.0, 1_000.0, 8 * 86_400.0),
)
#: The medium-time components an estimator with ``medium_time`` tries besides :data:`LONG_COMPONENTS`:
#: the whole box and the whole column (100 km, 1 000 m) but hours to a day in time. The grid is a snapshot,
#: and the column at that instant departs from the mean profile of the whole run (the eddy drifts, the
#: internal tide heaves it); a component that correlates every cast within hours of the instant, anywhere
#: in the box, lets those casts carry that departure, as the baselines (the casts nearest in time) do.
MEDIUM_COMPONENTS: tuple[tuple[float, float, float, float], ...] = tuple(
    (share, 100_000.0, 1_000.0, hours * 3600.0) for hours in (6.0, 12.0, 24.0) for share in (0.3, 0.6)
)


#: Tidal periods [s] a ``tidal`` estimator tries: the principal semidiurnal lunar constituent M2 (a week's
#: record cannot separate it from S2, 12.00 h, so it stands for the band). The diurnal K1 (23.93 h) was tried
#: too: on the synthetic bench, whose ocean has no diurnal tide, the score chose it from the casts' regular
#: timing and the grid got worse (docs/fields.md, round 6).
TIDAL_PERIODS_S: tuple[float, ...] = (12.4206 * 3600.0,)
#: The tidal components a ``tidal`` estimator tries (:func:`_with_nested`): (share of the short component's
#: partial sill, envelope ranges horizontal [m], vertical [m], temporal [s], period [s]). The envelope is
#: long: a low-mode internal tide heaves the whole column (1 000 m) in phase over a good part of its
#: wavelength (tens of km) and keeps its phase for days; the share is chosen by the score.
TIDAL_COMPONENTS: tuple[tuple[float, float, float, float, float], ...] = tuple(
    (share, h_m, 1_000.0, 4 * 86_400.0, period)
    for period in TIDAL_PERIODS_S
    for h_m in (10_000.0, 30_000.0)
    for share in (0.3, 0.6)
)


def _with_nested(fit: VariableFit, b: BinnedProfiles) -> VariableFit:
    """``fit`` with the long-scale component of :data:`LONG_COMPONENTS` that lowers the selection score
    (buffered by the estimator's ``nested_buffer_s``) most (estimator ``nested`` "select"; unchanged if none
    does), or the first of them ("yes").

    The long component matters where the data are hours and kilometres away, as they are from most grid
    nodes; scored on plain leave-one-out, where the same vehicle's cast of an hour before stands beside the
    held-out one, it was chosen where it made the grid worse (docs/fields.md). A ``tidal`` estimator then
    adds the tidal component the same score prefers (:func:`_with_tidal`)."""
    return _with_tidal(_with_long(fit, b), b)[1]


def _with_long(fit: VariableFit, b: BinnedProfiles) -> tuple[float, VariableFit]:
    """The long-component step of :func:`_with_nested`: (buffered score, fit); the score is NaN where
    nothing was scored (nested "no" or "yes", or fewer than 6 casts)."""
    if fit.estimator.nested == "no":
        return math.nan, fit
    components = LONG_COMPONENTS + (MEDIUM_COMPONENTS if fit.estimator.medium_time else ())
    trials = [replace(fit, model=with_long_component(fit.model, *c)) for c in components]
    if fit.estimator.nested == "yes" or b.n_casts < 6:
        return math.nan, trials[0]
    buffer_s = fit.estimator.nested_buffer_s
    best = (_selection_score(fit, b, buffer_s), fit)
    for trial in trials:
        rmse = _selection_score(trial, b, buffer_s)
        if rmse < best[0]:
            best = (rmse, trial)
    return best


def offered_tidal_components(b: BinnedProfiles) -> tuple[tuple[float, float, float, float, float], ...]:
    """The :data:`TIDAL_COMPONENTS` whose envelope's time range the record spans (the casts' first to last
    time). A component says the tide keeps its phase for that long; a shorter record holds no pair of casts
    that far apart to show it, and the buffered score cannot test it. On a 45 h run of 14 dives the
    propagating tide was chosen and covered 77 % of the grid with 95 % intervals, its temperature grid
    losing to IDW (docs/fields.md, round 7)."""
    span_s = float(b.t_s.max() - b.t_s.min()) if b.n else 0.0
    return tuple(c for c in TIDAL_COMPONENTS if c[3] <= span_s)


def tidal_waves(fit: VariableFit, b: BinnedProfiles) -> dict[float, tuple[float, float]]:
    """The wave vector [rad/m] of each of :data:`TIDAL_PERIODS_S` for ``fit``'s tidal component: estimated
    from its standardised residual (:func:`tools.fields.tide_wave.wave_vector`) by a ``tidal_wave``
    estimator where a tidal component is offered (:func:`offered_tidal_components`), else (0, 0)."""
    if not fit.estimator.tidal_wave or not offered_tidal_components(b):
        return {period: (0.0, 0.0) for period in TIDAL_PERIODS_S}
    _trend, _spread, res = _standardised(
        b, fit.name, fit.estimator.signed, fit.trend_window_s, fit.trend_periods_s
    )
    return {period: wave_vector(b, res, period) for period in TIDAL_PERIODS_S}


def second_wave_of(
    fit: VariableFit, b: BinnedProfiles, waves: dict[float, tuple[float, float]]
) -> tuple[float, float, float, float] | None:
    """The second plane wave a ``second_wave`` estimator tries under the tidal envelope: (period [s], kx, ky
    [rad/m], share), the strongest in ``fit``'s standardised residual once the M2 wave of ``waves`` is
    removed, found again in both halves of the record (:func:`tools.fields.tide_wave.replicated_second_wave`);
    None where it is not, for other estimators, or where no tidal component is offered."""
    if not fit.estimator.second_wave or not offered_tidal_components(b):
        return None
    _trend, _spread, res = _standardised(
        b, fit.name, fit.estimator.signed, fit.trend_window_s, fit.trend_periods_s
    )
    period = TIDAL_PERIODS_S[0]
    return replicated_second_wave(b, res, period, waves[period])


def _with_tidal(
    scored: tuple[float, VariableFit],
    b: BinnedProfiles,
    waves: dict[float, tuple[float, float]] | None = None,
) -> tuple[float, VariableFit]:
    """On top of the long component chosen, the tidal component of :func:`offered_tidal_components` that
    lowers the same buffered score most (estimator ``tidal``; unchanged if none does), with the wave vectors
    ``waves`` (default: :func:`tidal_waves`)."""
    best = scored
    chosen = scored[1]
    if not chosen.estimator.tidal or not math.isfinite(scored[0]):
        return best
    if waves is None:
        waves = tidal_waves(chosen, b)
    for c in offered_tidal_components(b):
        trial = replace(chosen, model=with_tidal_component(chosen.model, *c, wave_per_m=waves[c[4]]))
        rmse = _selection_score(trial, b, chosen.estimator.nested_buffer_s)
        if rmse < best[0]:
            best = (rmse, trial)
    return best


#: Covariance families tried when an estimator's family is ``auto`` (chosen per variable by LOPO error).
SELECT_FAMILIES: tuple[str, ...] = ("Exponential", "Gaussian", "Matern")
#: The same for the ``select`` estimators (Matern never won on the bench and costs a third more).
SELECT_FAMILIES_SHORT: tuple[str, ...] = ("Exponential", "Gaussian")


#: Buffer of the held-out casts (:func:`cross_validate` ``buffer_s``) in the variance calibration
#: (:func:`calibrated`; 6 h, compared in docs/fields.md).
CALIBRATION_BUFFER_S = 6 * 3600.0


def _selection_score(fit: VariableFit, b: BinnedProfiles, buffer_s: float = 0.0) -> float:
    """The model-selection score: leave-one-profile-out RMSE on every fifth cast, 60 data per system
    (buffered by ``buffer_s``, :func:`cross_validate`)."""
    if b.n_casts < 6:
        return 0.0
    score = cross_validate(
        fit, b, n_neighbours=60, casts=range(0, b.n_casts, 5), baselines=False, buffer_s=buffer_s
    )
    return float(score["kriging"]["rmse"])


@dataclass
class FieldEstimate:
    """Kriged field and variance on the grid, shape (nx, ny, nz)."""

    value: np.ndarray
    variance: np.ndarray


def krige_points(
    b: BinnedProfiles,
    fit: VariableFit,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    t: np.ndarray,
    *,
    n_neighbours: int,
    runner: Runner | None = None,
    block_z_m: float = BLOCK_Z_M,
    blend: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Trend + kriged residual (and its variance) at points, from the bins of ``b`` (trend refit on ``b``);
    the targets of one block (:data:`BLOCK_H_M` x ``block_z_m`` x :data:`BLOCK_T_S`) share a system.

    ``blend`` > 0: a point within ``blend`` x :data:`BLOCK_H_M` of a horizontal block edge is estimated by
    the blocks on both sides (four at a corner), the estimates weighted by a partition of unity that ramps
    linearly across the edge (:func:`horizontal_blend`), so that the field has no step there; its standard
    deviation is the same weighted sum of theirs, a bound on the blend's (Minkowski's inequality)."""
    trend, spread, res = _standardised(
        b, fit.name, fit.estimator.signed, fit.trend_window_s, fit.trend_periods_s
    )
    zc = trend.z_m
    m = fit.model
    data = m.scale(b.x_m, b.y_m, b.depth_m, b.t_s)
    tgt = m.scale(x, y, z, t)
    if blend > 0.0:
        idx, weight, bx, by = horizontal_blend(x / BLOCK_H_M, y / BLOCK_H_M, blend)
    else:
        idx, weight, bx, by = (
            np.arange(x.size),
            np.ones(x.size),
            np.floor(x / BLOCK_H_M),
            np.floor(y / BLOCK_H_M),
        )
    keys = np.column_stack((bx, by, np.floor(z[idx] / block_z_m), np.floor(t[idx] / BLOCK_T_S))).astype(
        np.int64
    )
    r = krige(
        m, data, res, tgt[idx], n_neighbours=n_neighbours, block_keys=keys, tree=cKDTree(data),
        simple=fit.estimator.simple, runner=runner,
    )  # fmt: skip
    estimate, variance = r.estimate, r.variance
    if blend > 0.0:
        estimate = np.bincount(idx, weight * r.estimate, minlength=x.size)
        variance = np.bincount(idx, weight * np.sqrt(r.variance), minlength=x.size) ** 2
    # the signed scale passes through zero between two bins of opposite sign: the estimate there is the
    # trend (the residual changes sign), but the variance takes the magnitude of the scale
    sd = np.interp(z, zc, spread)
    sd_abs = np.interp(z, zc, np.abs(spread))
    return trend.at(z, t, x, y) + sd * estimate, sd_abs**2 * variance


def _edge_ramp(u: np.ndarray, half_width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Along one axis in block units (block i holds i <= u < i + 1): the block of ``u``, its weight, and the
    nearer neighbouring block (weight 1 - that). The weight is 1 farther than ``half_width`` from an edge
    and falls linearly to 1/2 at it; the neighbour's rises to 1/2 there: a partition of unity."""
    i = np.floor(u)
    f = u - i
    own = np.minimum(
        np.clip((f + half_width) / (2.0 * half_width), 0.0, 1.0),
        np.clip((1.0 - f + half_width) / (2.0 * half_width), 0.0, 1.0),
    )
    return i, own, np.where(f < 0.5, i - 1.0, i + 1.0)


def horizontal_blend(
    ux: np.ndarray, uy: np.ndarray, half_width: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The (point, block) pairs of a blend across horizontal block edges: point index, weight, block x and
    y (positions ``ux``, ``uy`` in block units; ``half_width`` in block units, at most 1/2). Pairs of zero
    weight are left out; each point's weights sum to 1."""
    ix, wx, nx = _edge_ramp(ux, half_width)
    iy, wy, ny = _edge_ramp(uy, half_width)
    idx, weight, bx, by = [], [], [], []
    for block_x, w_x in ((ix, wx), (nx, 1.0 - wx)):
        for block_y, w_y in ((iy, wy), (ny, 1.0 - wy)):
            w = w_x * w_y
            keep = np.flatnonzero(w > 0.0)
            idx.append(keep)
            weight.append(w[keep])
            bx.append(block_x[keep])
            by.append(block_y[keep])
    return np.concatenate(idx), np.concatenate(weight), np.concatenate(bx), np.concatenate(by)


def krige_grid(
    b: BinnedProfiles, fit: VariableFit, grid: GridSpec, *, runner: Runner | None = None
) -> FieldEstimate:
    """The field of ``fit.name`` on ``grid`` (its estimator's grid neighbourhoods: ``grid_neighbours`` data,
    else ``n_neighbours``, in blocks ``grid_block_z_m`` tall)."""
    x, y, z = grid.points()
    t = np.full(x.size, grid.t_s)
    est = fit.estimator
    est_v, var = krige_points(
        b, fit, x, y, z, t, n_neighbours=est.grid_neighbours or est.n_neighbours, runner=runner,
        block_z_m=est.grid_block_z_m, blend=est.grid_blend,
    )  # fmt: skip
    shape = (grid.nx, grid.ny, grid.nz)
    return FieldEstimate(est_v.reshape(shape), var.reshape(shape))


def trend_window_h(fit: VariableFit) -> float | None:
    """The fit's trend window in hours for metrics.json (None: the mean profile of all casts)."""
    return fit.trend_window_s / 3600.0 if math.isfinite(fit.trend_window_s) else None


def time_scale(fit: VariableFit) -> float:
    """Metres of horizontal distance equivalent to one second (range_h / range_t)."""
    return fit.model.range_h_m / fit.model.range_t_s


def _score(err: np.ndarray) -> dict[str, float]:
    e = err[np.isfinite(err)]
    if e.size == 0:
        return {"rmse": math.nan, "bias": math.nan, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(e**2))), "bias": float(np.mean(e)), "n": int(e.size)}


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


def cross_validate(
    fit: VariableFit,
    b: BinnedProfiles,
    *,
    n_neighbours: int | None = None,
    casts: Iterable[int] | None = None,
    baselines: bool = True,
    buffer_s: float = 0.0,
) -> dict[str, dict[str, float]]:
    """Leave-one-profile-out: each cast predicted from all the others (trend and spread refit without it).

    ``buffer_s`` > 0: a *buffered* leave-one-out; the casts of the same vehicle whose mean time lies within
    ``buffer_s`` of the held-out cast's are left out too, so the prediction rests on data as far from it as
    a grid node usually is from the data (the other vehicle, kilometres away, and the same vehicle hours
    earlier or later), not on the cast just before or after it at the same place.
    """
    errs: dict[str, list[np.ndarray]] = {"kriging": []}
    var_obs: list[np.ndarray] = []
    if baselines:
        errs.update({"idw": [], "nearest_profile": []})
    scale = time_scale(fit)
    for c in range(b.n_casts) if casts is None else casts:
        here = b.cast == c
        if not here.any() or here.all():
            continue
        out_casts = held_out_casts(b, c, buffer_s)
        rest = b.subset(~np.isin(b.cast, out_casts))
        if rest.n == 0:
            continue
        x, y, z, t = b.x_m[here], b.y_m[here], b.depth_m[here], b.t_s[here]
        truth = b.values[fit.name][here]
        nn = fit.estimator.n_neighbours if n_neighbours is None else n_neighbours
        est, var = krige_points(rest, fit, x, y, z, t, n_neighbours=nn)
        errs["kriging"].append(est - truth)
        # a held-out bin is an observation: its error includes the nugget (measurement and small scales)
        zc, _m, spread, _r = residuals(
            rest, fit.name, fit.estimator.signed, fit.trend_window_s, fit.trend_periods_s
        )
        var_obs.append(var + fit.model.nugget * np.interp(z, zc, np.abs(spread)) ** 2)
        if baselines:
            for k, v in baselines_at(b, fit.name, x, y, z, t, scale, exclude_cast=out_casts).items():
                errs[k].append(v - truth)
    out = {k: _score(np.concatenate(v) if v else np.array([])) for k, v in errs.items()}
    if var_obs:
        e, v = np.concatenate(errs["kriging"]), np.concatenate(var_obs)
        out["kriging"]["coverage_95"] = coverage(e, v)
        ok = np.isfinite(e) & (v > 0.0)
        if ok.any():  # the 95th percentile of |error| / std, in units of the normal's 1.96
            out["kriging"]["z_ratio_95"] = float(np.quantile(np.abs(e[ok]) / np.sqrt(v[ok]), 0.95) / Z95)
    return out


@dataclass
class Reconstruction:
    """Everything the outputs are made from."""

    grid: GridSpec
    fits: dict[str, VariableFit]
    fields: dict[str, FieldEstimate]
    baselines: dict[str, dict[str, np.ndarray]] = field(
        default_factory=dict
    )  # variable -> method -> (nx,ny,nz)
    timings_s: dict[str, float] = field(default_factory=dict)


#: The two-sided 95 % normal quantile: the interval estimate +- Z95 x kriging std.
Z95 = 1.959964


def coverage(err: np.ndarray, variance: np.ndarray) -> float:
    """Share of the errors inside the 95 % interval +- Z95 sqrt(variance) (NaN errors ignored)."""
    ok = np.isfinite(err)
    if not ok.any():
        return math.nan
    return float(np.mean(np.abs(err[ok]) <= Z95 * np.sqrt(variance[ok])))


def variance_ratio(rec: Reconstruction, name: str) -> np.ndarray:
    """Kriging variance over the residual's prior variance, on the grid (0: the data fix the field, 1:
    they say nothing about it). The field is *unconstrained* where this is >= :data:`UNCONSTRAINED`. A
    derived variable (:data:`tools.fields.derived.DERIVED_FROM`) is as unconstrained as the least
    constrained of its sources."""
    if name in DERIVED_FROM:
        out_d: np.ndarray = np.maximum(*(variance_ratio(rec, src) for src in DERIVED_FROM[name]))
        return out_d
    fe = rec.fields[name]
    fit = rec.fits[name]
    _x, _y, z = rec.grid.points()
    prior = (np.interp(z, fit.trend_z_m, np.abs(fit.spread)) ** 2).reshape(fe.variance.shape)
    prior = prior * fit.model.total_sill
    out: np.ndarray = fe.variance / np.maximum(prior, 1e-30)
    return out


#: Variance ratio at and above which the data do not constrain a node (half the prior variance).
UNCONSTRAINED = 0.5


def truth_scores(
    rec: Reconstruction, truth: dict[str, np.ndarray], well_sampled_fraction: float = UNCONSTRAINED
) -> dict[str, dict[str, dict[str, float]]]:
    """RMSE and bias against the truth on the whole grid and where the kriging variance is below
    ``well_sampled_fraction`` of the prior (the part of the grid the data constrain); the coverage of the
    95 % interval (share of truth values inside estimate +- 1.96 kriging std) overall and there."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for name, fe in rec.fields.items():
        if name not in truth:
            continue
        tr = truth[name]
        well = variance_ratio(rec, name) < well_sampled_fraction
        err = fe.value - tr
        scores = {"kriging": _score(err), "kriging_well_sampled": _score(err[well])}
        scores["coverage_95"] = {
            "all": coverage(err, fe.variance),
            "well_sampled": coverage(err[well], fe.variance[well]),
            "n_well_sampled": int(well.sum()),
        }
        for method, est in rec.baselines.get(name, {}).items():
            scores[method] = _score(est - tr)
            scores[f"{method}_well_sampled"] = _score((est - tr)[well])
        scores["truth_std"] = {"rmse": float(np.std(tr)), "bias": 0.0, "n": int(tr.size)}
        out[name] = scores
    return out

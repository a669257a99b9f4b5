"""Casts (one-way vertical passes) and their bin-averaged profiles.

A cast is a descent or an ascent between two turning points of the depth record. Turning points are found
with hysteresis (a turn counts once the depth has moved ``turn_m`` back from the running extreme), so CTD
pressure noise and the hull bobbing at the surface never split a cast. Argo dives give one descent and one
ascent cast; a glider sawtooth gives one cast per half-yo (slanted, so each depth bin keeps its own mean
position and time). Casts spanning less than ``min_span_m`` (surface drifting) are dropped.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from tools.fields.samples import CtdSamples

#: Variables carried through binning, kriging and exports.
VARIABLES: tuple[str, ...] = ("temperature_c", "salinity_psu", "conductivity_s_per_m")


@dataclass
class BinnedProfiles:
    """Bin means of every cast, flattened: one entry per (cast, depth bin) that holds samples.

    ``cast`` indexes :attr:`cast_system_id` etc.; ``x_m, y_m, t_s`` are the bin's mean position and time;
    ``depth_m`` is the bin centre. ``values[name]`` for each of :data:`VARIABLES` (plus ``SA``, ``CT``).
    """

    bin_m: float
    cast: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    t_s: np.ndarray
    depth_m: np.ndarray
    values: dict[str, np.ndarray]
    cast_system_id: np.ndarray
    cast_direction: np.ndarray  # +1 descent, -1 ascent
    cast_t_s: np.ndarray  # mean time
    cast_x_m: np.ndarray
    cast_y_m: np.ndarray
    #: Per variable, each bin mean's measurement-noise variance (:func:`bin_noise_variance`, pooled over the
    #: bins of a depth; 0 where no bin at that depth holds enough samples to say, or for data binned
    #: elsewhere): what separates an observation from the field the grid estimates.
    noise_var: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n_casts(self) -> int:
        return int(self.cast_system_id.size)

    @property
    def n(self) -> int:
        return int(self.cast.size)

    def subset(self, mask: np.ndarray) -> BinnedProfiles:
        """The bins where ``mask`` is true (cast tables unchanged, so cast indices stay valid)."""
        return BinnedProfiles(
            self.bin_m,
            self.cast[mask],
            self.x_m[mask],
            self.y_m[mask],
            self.t_s[mask],
            self.depth_m[mask],
            {k: v[mask] for k, v in self.values.items()},
            self.cast_system_id,
            self.cast_direction,
            self.cast_t_s,
            self.cast_x_m,
            self.cast_y_m,
            {k: v[mask] for k, v in self.noise_var.items()},
        )

    def noise(self, name: str) -> np.ndarray:
        """Each bin's noise variance of ``name`` (zeros where unknown)."""
        out = self.noise_var.get(name)
        return out if out is not None else np.zeros(self.n)


def turning_points(depth_m: np.ndarray, turn_m: float) -> list[int]:
    """Indices of the depth record's turning points (first and last sample included)."""
    n = depth_m.size
    if n == 0:
        return []
    turns = [0]
    hi_i = lo_i = 0
    direction = 0  # 0 unknown, +1 going down, -1 going up
    for i in range(1, n):
        d = depth_m[i]
        if d > depth_m[hi_i]:
            hi_i = i
        if d < depth_m[lo_i]:
            lo_i = i
        if direction >= 0 and depth_m[hi_i] - d > turn_m:
            if direction == 1:
                turns.append(hi_i)
            direction = -1
            lo_i = i
        elif direction <= 0 and d - depth_m[lo_i] > turn_m:
            if direction == -1:
                turns.append(lo_i)
            direction = 1
            hi_i = i
    turns.append(n - 1)
    return sorted(set(turns))


def split_casts(s: CtdSamples, turn_m: float = 15.0, min_span_m: float = 50.0) -> np.ndarray:
    """Cast number of every sample (-1: not in a cast), casts numbered in (vehicle, time) order."""
    cast = np.full(s.n, -1, dtype=int)
    next_id = 0
    for sid in np.unique(s.system_id):
        idx = np.flatnonzero(s.system_id == sid)
        d = s.depth_m[idx]
        tp = turning_points(d, turn_m)
        for a, b in itertools.pairwise(tp):
            seg = d[a : b + 1]
            if seg.max() - seg.min() < min_span_m:
                continue
            # the cast runs between the extremes; the shared turning sample goes to the earlier cast
            lo = a if a == tp[0] else a + 1
            cast[idx[lo : b + 1]] = next_id
            next_id += 1
    return cast


def bin_profiles(
    s: CtdSamples,
    bin_m: float = 10.0,
    turn_m: float = 15.0,
    min_span_m: float = 50.0,
    cast: np.ndarray | None = None,
) -> BinnedProfiles:
    """Split into casts and average each cast in depth bins of ``bin_m`` (centres at (k + 1/2) bin_m).

    ``cast``: the cast number of every sample when the data say it (an archive's profiles,
    :mod:`tools.fields.readers`); None splits at the depth record's turning points (:func:`split_casts`).
    """
    if s.salinity_psu is None or s.conservative_temperature_c is None or s.absolute_salinity_g_kg is None:
        raise ValueError("add_teos10() first")
    if cast is None:
        cast = split_casts(s, turn_m, min_span_m)
    keep = (cast >= 0) & (s.depth_m >= 0.0)
    c = cast[keep]
    k = np.floor(s.depth_m[keep] / bin_m).astype(int)
    n_bins = int(k.max()) + 1 if k.size else 1
    key = c * n_bins + k
    uniq, inv, counts = np.unique(key, return_inverse=True, return_counts=True)

    def mean(a: np.ndarray) -> np.ndarray:
        return np.bincount(inv, weights=a[keep], minlength=uniq.size) / counts

    fields = {
        "temperature_c": s.temperature_c,
        "salinity_psu": s.salinity_psu,
        "conductivity_s_per_m": s.conductivity_s_per_m,
        "absolute_salinity_g_kg": s.absolute_salinity_g_kg,
        "conservative_temperature_c": s.conservative_temperature_c,
    }
    values = {name: mean(a) for name, a in fields.items()}
    noise = {
        name: bin_noise_variance(inv, counts, s.depth_m[keep], fields[name][keep], level=uniq % n_bins)
        for name in ("temperature_c", "salinity_psu")
    }
    bcast = uniq // n_bins
    n_casts = int(cast.max()) + 1 if (cast >= 0).any() else 0
    sid = np.zeros(n_casts)
    direction = np.zeros(n_casts)
    ct = np.zeros(n_casts)
    cx = np.zeros(n_casts)
    cy = np.zeros(n_casts)
    for j in range(n_casts):
        m = cast == j
        sid[j] = s.system_id[m][0]
        dd = s.depth_m[m]
        direction[j] = 1.0 if dd[-1] >= dd[0] else -1.0
        ct[j] = s.t_s[m].mean()
        cx[j] = s.x_m[m].mean()
        cy[j] = s.y_m[m].mean()
    return BinnedProfiles(
        bin_m=bin_m,
        cast=bcast,
        x_m=mean(s.x_m),
        y_m=mean(s.y_m),
        t_s=mean(s.t_s),
        depth_m=(uniq % n_bins + 0.5) * bin_m,
        values=values,
        cast_system_id=sid,
        cast_direction=direction,
        cast_t_s=ct,
        cast_x_m=cx,
        cast_y_m=cy,
        noise_var=noise,
    )


#: Samples a bin needs for its noise estimate (a line through them leaves this minus 2 degrees of freedom).
MIN_NOISE_SAMPLES = 5


def bin_noise_variance(
    inv: np.ndarray, counts: np.ndarray, z: np.ndarray, v: np.ndarray, level: np.ndarray | None = None
) -> np.ndarray:
    """The variance of each bin's mean from its samples' scatter about a straight line in depth (the
    profile's gradient across the bin is the field's, not noise): residual variance / (n - 2) / n. ``inv``:
    each sample's bin, ``counts``: samples per bin. A bin of fewer than :data:`MIN_NOISE_SAMPLES` samples
    gets 0 (unknown: the error model then counts all of the held-out error as the field's, the wider
    interval).

    With ``level`` (each bin's depth index) the samples' variance is pooled over the bins of a level (sum
    of residual squares over sum of n - 2, bins of :data:`MIN_NOISE_SAMPLES` or more), and each bin's is
    that over its own n: the noise is the instrument's, the same for every cast at a depth, and one bin's
    ~20 samples estimate it only to +-33 % (sqrt(2 / 18)); the error model's tail quantile of (u^2 - noise)
    took those errors for field. Every bin of a level some bin estimates then gets a noise variance."""
    nb = counts.size
    zm = np.bincount(inv, weights=z, minlength=nb) / counts
    vm = np.bincount(inv, weights=v, minlength=nb) / counts
    dz = z - zm[inv]
    dv = v - vm[inv]
    szz = np.bincount(inv, weights=dz * dz, minlength=nb)
    slope = np.bincount(inv, weights=dz * dv, minlength=nb) / np.maximum(szz, 1e-12)
    res = dv - np.where(szz > 0.0, slope, 0.0)[inv] * dz
    ss = np.bincount(inv, weights=res * res, minlength=nb)
    enough = counts >= MIN_NOISE_SAMPLES
    if level is None:
        out: np.ndarray = np.where(enough, ss / np.maximum(counts - 2, 1) / counts, 0.0)
        return out
    nl = int(level.max()) + 1 if level.size else 1
    ss_l = np.bincount(level, weights=np.where(enough, ss, 0.0), minlength=nl)
    dof_l = np.bincount(level, weights=np.where(enough, counts - 2.0, 0.0), minlength=nl)
    var_l = np.where(dof_l > 0.0, ss_l / np.maximum(dof_l, 1.0), 0.0)
    out = var_l[level] / counts
    return out


def mean_profile(b: BinnedProfiles, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The horizontally averaged profile (the trend kriging works around): bin centres and bin means."""
    k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    n = int(k.max()) + 1
    cnt = np.bincount(k, minlength=n)
    tot = np.bincount(k, weights=b.values[name], minlength=n)
    ok = cnt > 0
    centres = (np.arange(n) + 0.5) * b.bin_m
    return centres[ok], tot[ok] / cnt[ok]


#: A bin whose casts are fewer than the shallower reference bin's by this factor is estimated by regression on
#: that bin (:func:`profile_moments`); a bin that a few casts miss at random keeps its own sample moments.
TRUNCATION_RATIO = 1.25
#: Casts a bin must share with its reference bin for the regression (fewer: the bin's own sample moments).
MIN_SHARED_CASTS = 5


def profile_moments(b: BinnedProfiles, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin centres, means and standard deviations of ``name`` over the casts, corrected for casts that stop
    short (Anderson's estimator for monotone missing data).

    Casts end at different depths (the 18 h's gliders at ~600 m, a few dives to 1,000 m), and the few deep
    casts are not a sample of the whole box: on the synthetic 18 h they sit within 5 km of each other, so the
    plain deep spread was a third of the box's. Under the usual assumption (whether a cast goes deeper does
    not depend on its deep values once its shallower ones are known), the maximum-likelihood moments of a
    bin covered by fewer casts regress it on the deepest shallower bin that has :data:`TRUNCATION_RATIO`
    times its casts and that no cast ends in (its reference, itself corrected the same way), over the
    casts that hold both:
    mean = a + beta mean_ref, var = residual var + beta^2 var_ref. Where a bin's casts are its reference's,
    the moments are the plain sample moments."""
    k = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    n = int(k.max()) + 1
    casts, row = np.unique(b.cast, return_inverse=True)
    m = np.full((casts.size, n), np.nan)
    m[row.ravel(), k] = b.values[name]
    has = np.isfinite(m)
    cnt = has.sum(axis=0)
    # a bin some cast turns in holds only the part of that cast's dive above its turn: its mean sits
    # above the bin's centre, by up to half a bin where the gradient is steep (the week's 600-610 m bin:
    # 0.007 degC/m, so up to ~0.03 degC off, and its spread 0.033 against the box's 0.018), and a
    # reference that biased inflated every deeper bin's variance twofold. So a reference is a bin no cast
    # ends in.
    last = np.max(np.where(has, np.arange(n)[None], -1), axis=1)
    turns = np.bincount(last[last >= 0], minlength=n)
    mean = np.full(n, np.nan)
    var = np.full(n, np.nan)
    for kk in np.flatnonzero(cnt):
        col = m[has[:, kk], kk]
        mean[kk] = float(np.mean(col))
        var[kk] = float(np.var(col, ddof=1)) if col.size > 1 else 0.0
        above = np.flatnonzero((cnt[:kk] >= TRUNCATION_RATIO * cnt[kk]) & (turns[:kk] == 0))
        if above.size == 0:
            continue
        ref = int(above[-1])
        both = has[:, kk] & has[:, ref]
        if int(both.sum()) < MIN_SHARED_CASTS:
            continue
        c = np.cov(m[both, kk], m[both, ref])
        if not c[1, 1] > 0.0:
            continue
        beta = float(c[0, 1] / c[1, 1])
        mean[kk] = float(np.mean(m[both, kk])) + beta * (mean[ref] - float(np.mean(m[both, ref])))
        var[kk] = float(c[0, 0] - beta * c[0, 1]) + beta * beta * var[ref]
    ok = cnt > 0
    centres = (np.arange(n) + 0.5) * b.bin_m
    return centres[ok], mean[ok], np.sqrt(np.maximum(var[ok], 0.0))

"""The internal tide's horizontal wave vector, estimated from the casts (a least-squares periodogram).

A low-mode internal tide is, over a survey box of tens of km, a plane wave: the isotherms heave as
cos(w t - k . x + phi(z)). Round 6's tidal covariance took k = 0 (the whole envelope heaves in phase),
which on the week's 16 x 15 km box puts the phase of a node 6 km from the casts wrong by up to a
sixth of a cycle for a 40 km wave. Here k comes from the data: for each (kx, ky) on a grid, the residual
of every depth bin is regressed on cos and sin of w t - kx x - ky y (and a constant), and the k whose
regressions explain the most variance, summed over the bins, is kept; k = (0, 0) is on the grid, so a
standing heave is found as one. A refinement around the best node follows. The frequency w is the tidal
constituent's (M2), not fitted.

Two vehicles profiling in a box give the phase at two moving points at every instant, which is what
separates the wave vector from the frequency; a single moored profiler could not.

Round 8: the residual may hold a second wave of its own period (an internal wave off the tidal lines).
:func:`second_wave` removes the M2 wave's regression and scans frequency and wave vector together; on the
week it finds the synthetic ocean's 3 h wave (3.004 h; 12.3 km towards -80.5 deg, the truth 15 km towards
-45.5 deg).
"""

from __future__ import annotations

import math

import numpy as np

from tools.fields.profiles import BinnedProfiles

#: The shortest wavelength [m] searched: below twice the box's sampling scale the fit aliases.
MIN_WAVELENGTH_M = 10_000.0
#: Nodes per axis of the coarse wave-vector grid (odd: (0, 0) is a node) and of its refinement. The coarse
#: spacing (2 pi / 60 km) is well inside the periodogram's peak (~2 pi / the box's ~15 km).
COARSE_NODES = 25
FINE_NODES = 11
#: Wave vectors per block of the vectorised regressions (bounds the (k, n) temporaries to ~50 MB).
_K_BLOCK = 96


class _Levels:
    """Bins sorted by depth level, for per-level sums by ``np.add.reduceat`` (the one-hot matrix product
    it replaces cost 1.6 x as much on the week's 101 levels)."""

    def __init__(
        self, level: np.ndarray, t: np.ndarray, x: np.ndarray, y: np.ndarray, res: np.ndarray
    ) -> None:
        self.order = np.argsort(level, kind="stable")
        lv = level[self.order]
        self.starts = np.flatnonzero(np.diff(np.concatenate(([lv[0] - 1], lv)))) if lv.size else lv
        self.t, self.x, self.y, self.res = t[self.order], x[self.order], y[self.order], res[self.order]
        self.n = np.diff(np.append(self.starts, lv.size)).astype(float)

    @classmethod
    def of(cls, b: BinnedProfiles, res: np.ndarray, every: int = 1) -> _Levels:
        """The bins of ``b`` (every ``every``-th depth level) with their residual ``res``."""
        level = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
        keep = level % every == 0
        return cls(level[keep], b.t_s[keep], b.x_m[keep], b.y_m[keep], res[keep])

    def sums(self, a: np.ndarray) -> np.ndarray:
        """Per-level sums of the rows of ``a`` (k, n) in this order."""
        return np.add.reduceat(a, self.starts, axis=1)


def _regressions(lv: _Levels, omega: np.ndarray, kx: np.ndarray, ky: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per (row, level): the centred normal equations of the regression on [cos, sin, 1] of
    omega t - kx x - ky y, and whether each is solvable."""
    phase = omega[:, None] * lv.t[None, :] - kx[:, None] * lv.x[None, :] - ky[:, None] * lv.y[None, :]
    c, s = np.cos(phase), np.sin(phase)
    n = np.maximum(lv.n, 1.0)
    s_c, s_s = lv.sums(c), lv.sums(s)
    s_r = lv.sums(lv.res[None, :])
    # centre on each level's mean: the constant's column drops out
    a11 = lv.sums(c * c) - s_c * s_c / n
    a22 = lv.sums(s * s) - s_s * s_s / n
    a12 = lv.sums(c * s) - s_c * s_s / n
    r1 = lv.sums(c * lv.res) - s_c * s_r / n
    r2 = lv.sums(s * lv.res) - s_s * s_r / n
    det = a11 * a22 - a12 * a12
    ok = (lv.n >= 3) & (det > 1e-9 * np.maximum(a11 * a22, 1e-300))
    return a11, a22, a12, r1, r2, np.where(ok, det, 1.0), ok, c, s, s_c, s_s, s_r


def _explained(lv: _Levels, omega: np.ndarray, kx: np.ndarray, ky: np.ndarray) -> np.ndarray:
    out = np.empty(kx.size)
    for a in range(0, kx.size, _K_BLOCK):
        sl = slice(a, a + _K_BLOCK)
        a11, a22, a12, r1, r2, det, ok, *_ = _regressions(lv, omega[sl], kx[sl], ky[sl])
        # explained sum of squares of a 2-regressor fit: r^T A^-1 r
        ess = (a22 * r1 * r1 - 2.0 * a12 * r1 * r2 + a11 * r2 * r2) / det
        out[sl] = np.where(ok, ess, 0.0).sum(axis=1)
    return out


def explained_variance(
    b: BinnedProfiles, res: np.ndarray, period_s: float, kx: np.ndarray, ky: np.ndarray
) -> np.ndarray:
    """For each wave vector (kx[i], ky[i]) [rad/m], the variance of ``res`` (one value per bin of ``b``)
    explained by per-depth-bin regressions on cos and sin of 2 pi t / period - kx x - ky y, summed over
    the depth bins (the sum of squares beyond each bin's mean)."""
    omega = np.full(kx.size, 2.0 * math.pi / period_s)
    return _explained(_Levels.of(b, res), omega, np.asarray(kx, float), np.asarray(ky, float))


def without_wave(b: BinnedProfiles, res: np.ndarray, period_s: float, k: tuple[float, float]) -> np.ndarray:
    """``res`` less its per-depth-bin regression on cos and sin of the wave (``period_s``, ``k``): what a
    second wave is looked for in (the first one's spectral peak and side lobes removed)."""
    lv = _Levels.of(b, res)
    one = np.ones(1)
    a11, a22, a12, r1, r2, det, ok, c, s, s_c, s_s, _s_r = _regressions(
        lv, one * (2.0 * math.pi / period_s), one * k[0], one * k[1]
    )
    beta_c = np.where(ok, (a22 * r1 - a12 * r2) / det, 0.0)[0]
    beta_s = np.where(ok, (a11 * r2 - a12 * r1) / det, 0.0)[0]
    n = np.maximum(lv.n, 1.0)
    mean_c, mean_s = s_c[0] / n, s_s[0] / n
    level_of = np.repeat(np.arange(lv.n.size), lv.n.astype(int))
    fitted = beta_c[level_of] * (c[0] - mean_c[level_of]) + beta_s[level_of] * (s[0] - mean_s[level_of])
    out = np.empty_like(res)
    out[lv.order] = lv.res - fitted
    return out


def wave_vector(b: BinnedProfiles, res: np.ndarray, period_s: float) -> tuple[float, float]:
    """The (kx, ky) [rad/m] of the plane wave of period ``period_s`` that explains most of ``res``
    (:func:`explained_variance` on a grid of wavelengths down to :data:`MIN_WAVELENGTH_M`, then refined)."""
    k_max = 2.0 * math.pi / MIN_WAVELENGTH_M
    axis = np.linspace(-k_max, k_max, COARSE_NODES)
    kx, ky = (g.ravel() for g in np.meshgrid(axis, axis, indexing="ij"))
    best = int(np.argmax(explained_variance(b, res, period_s, kx, ky)))
    step = axis[1] - axis[0]
    fine = np.linspace(-step, step, FINE_NODES)
    fx, fy = (g.ravel() for g in np.meshgrid(kx[best] + fine, ky[best] + fine, indexing="ij"))
    i = int(np.argmax(explained_variance(b, res, period_s, fx, fy)))
    return float(fx[i]), float(fy[i])


#: The band a second internal wave is looked for in (:func:`second_wave`), periods [s]: from the time a
#: profile takes through the thermocline to a little over a day (the diurnal band; longer periods are the
#: trend's and the long component's).
SCAN_PERIODS_S: tuple[float, float] = (2 * 3600.0, 30 * 3600.0)
#: Every this-many-th depth level in the scan (the heave is coherent over the column, so a quarter of the
#: levels find the same peak at a quarter of the cost); the refinement uses every level.
SCAN_LEVEL_STEP = 4
#: Nodes per axis of the scan's wave-vector grid (spacing 2 pi / 30 km: half the peak's width on a 15 km
#: box).
SCAN_NODES = 7


def second_wave(
    b: BinnedProfiles, res: np.ndarray, period_s: float, k: tuple[float, float]
) -> tuple[float, float, float, float]:
    """The strongest plane wave in ``res`` besides the one of ``period_s`` and ``k`` (which is removed
    first, :func:`without_wave`): (period [s], kx, ky [rad/m], its share of the two waves' explained
    variance). A frequency-wavenumber periodogram over :data:`SCAN_PERIODS_S`, frequencies spaced by half
    the record's resolution (1 / (2 span)), then refined in both. Whether the wave belongs in the model is
    the selection score's decision (:func:`tools.fields.reconstruct._with_tidal`)."""
    span = float(b.t_s.max() - b.t_s.min())
    rest = without_wave(b, res, period_s, k)
    df = 0.5 / span
    freqs = np.arange(1.0 / SCAN_PERIODS_S[1], 1.0 / SCAN_PERIODS_S[0], df)
    # not inside the first wave's main lobe (1 / span either side): a line there is not resolved from it, and
    # on the synthetic bench a 13.5 h "wave" at the wave-vector grid's corner (7 km) was found there
    freqs = freqs[np.abs(freqs - 1.0 / period_s) >= 1.0 / span]
    k_max = 2.0 * math.pi / MIN_WAVELENGTH_M
    axis = np.linspace(-k_max, k_max, SCAN_NODES)
    gx, gy = (g.ravel() for g in np.meshgrid(axis, axis, indexing="ij"))
    inside = np.hypot(gx, gy) <= k_max * (1.0 + 1e-9)  # wavelengths down to MIN_WAVELENGTH_M, not below
    gx, gy = gx[inside], gy[inside]
    omega = np.repeat(2.0 * math.pi * freqs, gx.size)
    kx, ky = np.tile(gx, freqs.size), np.tile(gy, freqs.size)
    i = int(np.argmax(_explained(_Levels.of(b, rest, SCAN_LEVEL_STEP), omega, kx, ky)))
    # refine: a quarter of the frequency step, a fifth of the wave-vector step, on every level
    step = axis[1] - axis[0]
    fine_k = np.linspace(-step, step, FINE_NODES)
    fine_f = omega[i] + 2.0 * math.pi * df * np.linspace(-0.5, 0.5, 5)
    fo, fx, fy = (g.ravel() for g in np.meshgrid(fine_f, kx[i] + fine_k, ky[i] + fine_k, indexing="ij"))
    keep = np.hypot(fx, fy) <= k_max * (1.0 + 1e-9)
    fo, fx, fy = fo[keep], fx[keep], fy[keep]
    ev = _explained(_Levels.of(b, rest), fo, fx, fy)
    j = int(np.argmax(ev))
    first = float(explained_variance(b, res, period_s, np.array([k[0]]), np.array([k[1]]))[0])
    share = float(ev[j]) / (float(ev[j]) + first) if ev[j] + first > 0.0 else 0.0
    return 2.0 * math.pi / float(fo[j]), float(fx[j]), float(fy[j]), share


def replicated_second_wave(
    b: BinnedProfiles, res: np.ndarray, period_s: float, k: tuple[float, float]
) -> tuple[float, float, float, float] | None:
    """:func:`second_wave` of the whole record, or None where the two halves of the record (split at its
    middle time), each scanned on its own, do not both find its frequency within 1 / span (the whole
    record's resolution). A wave of the ocean keeps its period through the record; a peak made by the
    sampling does not: on the synthetic bench the halves found 25.9 h and 18.3 h where the whole record
    found 3.07 h, on the week 3.004 h three times (round 8)."""
    found = second_wave(b, res, period_s, k)
    t0, t1 = float(b.t_s.min()), float(b.t_s.max())
    mid = 0.5 * (t0 + t1)
    for half in (b.t_s < mid, b.t_s >= mid):
        part = b.subset(half)
        if part.n == 0 or float(part.t_s.max() - part.t_s.min()) <= 0.0:
            return None
        part_res = res[half]
        part_period = second_wave(part, part_res, period_s, wave_vector(part, part_res, period_s))[0]
        if abs(1.0 / part_period - 1.0 / found[0]) > 1.0 / (t1 - t0):
            return None
    return found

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


def explained_variance(
    b: BinnedProfiles, res: np.ndarray, period_s: float, kx: np.ndarray, ky: np.ndarray
) -> np.ndarray:
    """For each wave vector (kx[i], ky[i]) [rad/m], the variance of ``res`` (one value per bin of ``b``)
    explained by per-depth-bin regressions on cos and sin of 2 pi t / period - kx x - ky y, summed over
    the depth bins (the sum of squares beyond each bin's mean)."""
    w = 2.0 * math.pi / period_s
    level = np.round(b.depth_m / b.bin_m - 0.5).astype(int)
    _, level = np.unique(level, return_inverse=True)
    onehot = np.zeros((res.size, int(level.max()) + 1))
    onehot[np.arange(res.size), level] = 1.0
    n = onehot.sum(axis=0)
    s_r = res @ onehot
    out = np.empty(kx.size)
    for a in range(0, kx.size, _K_BLOCK):
        sl = slice(a, a + _K_BLOCK)
        phase = w * b.t_s[None, :] - kx[sl, None] * b.x_m[None, :] - ky[sl, None] * b.y_m[None, :]
        c, s = np.cos(phase), np.sin(phase)
        # normal equations of [cos, sin, 1] per (wave vector, depth bin): sums through the one-hot matrix
        s_cc, s_ss, s_cs = (c * c) @ onehot, (s * s) @ onehot, (c * s) @ onehot
        s_c, s_s = c @ onehot, s @ onehot
        s_cr, s_sr = (c * res) @ onehot, (s * res) @ onehot
        # centre on each bin's mean: the constant's column drops out
        ncl = np.maximum(n, 1.0)
        a11 = s_cc - s_c * s_c / ncl
        a22 = s_ss - s_s * s_s / ncl
        a12 = s_cs - s_c * s_s / ncl
        r1 = s_cr - s_c * s_r / ncl
        r2 = s_sr - s_s * s_r / ncl
        det = a11 * a22 - a12 * a12
        ok = (n >= 3) & (det > 1e-9 * np.maximum(a11 * a22, 1e-300))
        det = np.where(ok, det, 1.0)
        # explained sum of squares of a 2-regressor fit: r^T A^-1 r
        ess = (a22 * r1 * r1 - 2.0 * a12 * r1 * r2 + a11 * r2 * r2) / det
        out[sl] = np.where(ok, ess, 0.0).sum(axis=1)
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

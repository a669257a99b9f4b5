"""The kriging's covariance matrices in one compiled pass (numba), for the two families the selection uses.

:meth:`tools.fields.variogram.MetricModel.covariance_between` was the kriging's largest cost (a third of
``duv fields`` on the synthetic bench, round 6): a nested tidal model made three ``cdist`` matrices, three
exponentials and two outer products per system, each a full (n, m) array. Here one loop over the pairs
computes every component from the four coordinate differences, with no temporary array, and fills only
one triangle of a system's symmetric matrix. The same arithmetic as the numpy path, to rounding
(``tests/test_fields_kernel.py``: equal to 1e-12).

Compiled on first use and cached on disk next to this module (numba's ``cache=True``; its user-wide cache
when that is read-only). Without numba, :data:`fill` is None and the numpy path runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

#: Family codes of :func:`_fill_source` (``MetricModel.family`` -> code); other families take the numpy path.
FAMILY_CODES: dict[str, int] = {"Exponential": 0, "Gaussian": 1}


def _fill_source(
    a: np.ndarray,
    b: np.ndarray,
    symmetric: bool,
    family: int,
    sill: float,
    k2: np.ndarray,
    sill2: float,
    k3: np.ndarray,
    sill3: float,
    wave: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out[i, j]`` = covariance of ``a[i]`` and ``b[j]`` (scaled coordinates, (n, 4) and (m, 4)).

    First component: ``sill`` exp(-r) (family 0, Exponential) or ``sill`` exp(-pi r^2 / 4) (1, GSTools'
    Gaussian); then ``sill2`` exp(-|k2 d|^2) and ``sill3`` exp(-|k3 d|^2) cos(w d_t - kx d_x - ky d_y),
    (kx, ky, w) = ``wave``, where their sills are > 0 (``k2``, ``k3``: per-axis factors to their scaled
    coordinates). ``symmetric``: ``a`` is ``b``; the lower triangle is computed and mirrored."""
    n = a.shape[0]
    m = b.shape[0]
    quarter_pi = math.pi / 4.0
    # cos(pa - pb) = cos pa cos pb + sin pa sin pb (p: a point's phase): n + m cosines instead of n m
    pa = wave[2] * a[:, 3] - wave[0] * a[:, 0] - wave[1] * a[:, 1]
    pb = wave[2] * b[:, 3] - wave[0] * b[:, 0] - wave[1] * b[:, 1]
    ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
    for i in range(n):
        a0, a1, a2, a3 = a[i, 0], a[i, 1], a[i, 2], a[i, 3]
        stop = i + 1 if symmetric else m
        for j in range(stop):
            d0 = a0 - b[j, 0]
            d1 = a1 - b[j, 1]
            d2 = a2 - b[j, 2]
            d3 = a3 - b[j, 3]
            r2 = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3
            c = sill * math.exp(-math.sqrt(r2)) if family == 0 else sill * math.exp(-quarter_pi * r2)
            if sill2 > 0.0:
                e0 = d0 * k2[0]
                e1 = d1 * k2[1]
                e2 = d2 * k2[2]
                e3 = d3 * k2[3]
                c += sill2 * math.exp(-(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3))
            if sill3 > 0.0:
                e0 = d0 * k3[0]
                e1 = d1 * k3[1]
                e2 = d2 * k3[2]
                e3 = d3 * k3[3]
                phase = ca[i] * cb[j] + sa[i] * sb[j]
                c += sill3 * math.exp(-(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)) * phase
            out[i, j] = c
            if symmetric:
                out[j, i] = c


def _compiled() -> Callable[..., Any] | None:
    try:
        import numba
    except ImportError:  # an install without numba: the numpy path
        return None
    try:  # nogil: a Dask worker's other threads may run while a system fills
        return numba.njit(cache=True, nogil=True)(_fill_source)
    except RuntimeError:  # no writable cache directory: compile in every process
        return numba.njit(nogil=True)(_fill_source)


#: The compiled :func:`_fill_source`, or None without numba.
fill: Callable[..., Any] | None = _compiled()

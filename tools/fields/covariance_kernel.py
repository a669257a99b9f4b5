"""A kriging system's own covariance matrix in one compiled pass (numba), for the two families the
selection uses.

:meth:`tools.fields.variogram.MetricModel.covariance_between` was the kriging's largest cost (a third of
``duv fields`` on the synthetic bench, round 6): a nested tidal model made three ``cdist`` matrices, three
exponentials and two outer products per system, each a full (n, n) array. Here one loop over one triangle
of the symmetric matrix computes every component from the four coordinate differences, with no temporary
array (7.3 against 15.3 ms for 600 data of a tidal model). Between data and targets numpy's path stays:
its vectorised exponentials beat this loop's scalar ones there. The same arithmetic as the numpy path, to
rounding (``tests/test_fields_derived.py``, ``tests/test_fields_tide_wave.py``: equal to 1e-12).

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
    family: int,
    sill: float,
    k2: np.ndarray,
    sill2: float,
    k3: np.ndarray,
    sill3: float,
    features: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out[i, j]`` = covariance of ``a[i]`` and ``a[j]`` (scaled coordinates, (n, 4)); the lower triangle is
    computed and mirrored.

    First component: ``sill`` exp(-r) (family 0, Exponential) or ``sill`` exp(-pi r^2 / 4) (1, GSTools'
    Gaussian); then ``sill2`` exp(-|k2 d|^2) and ``sill3`` exp(-|k3 d|^2) times the tidal phase factor, where
    their sills are > 0 (``k2``, ``k3``: per-axis factors to their scaled coordinates). ``features``: each
    point's :meth:`tools.fields.variogram.MetricModel.tidal_features`, whose dot product is the phase factor
    (cos(pi - pj) = cos pi cos pj + sin pi sin pj per wave: n cosines instead of n^2)."""
    n = a.shape[0]
    nf = features.shape[1]
    quarter_pi = math.pi / 4.0
    for i in range(n):
        a0, a1, a2, a3 = a[i, 0], a[i, 1], a[i, 2], a[i, 3]
        for j in range(i + 1):
            d0 = a0 - a[j, 0]
            d1 = a1 - a[j, 1]
            d2 = a2 - a[j, 2]
            d3 = a3 - a[j, 3]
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
                cos_phase = 0.0
                for f in range(nf):
                    cos_phase += features[i, f] * features[j, f]
                c += sill3 * math.exp(-(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)) * cos_phase
            out[i, j] = c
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

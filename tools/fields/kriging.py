"""Ordinary kriging with estimation variance (paper Eq. 66) in local neighbourhoods.

Targets are grouped into blocks of the scaled space (where the metric model is isotropic, one range per unit);
each block solves one ordinary-kriging system over the ``n_neighbours`` data nearest to the block centre
(scipy cKDTree), for all the block's targets at once. That keeps every system small (~100-200 data), so the
cost grows linearly with the grid and the data. The covariance comes from the fitted GSTools model; the
solver is ours (one LU per block, many right-hand sides), because building a ``gstools.krige.Ordinary`` per
block costs ~0.5 s here. With every datum in one neighbourhood it gives GSTools' own answer (tested).

The nugget is treated as measurement error (GSTools ``exact=False``): the estimate is of the smooth field,
and the variance sigma^2 = C(0) - sum lambda_i c_i - mu is E[(Z - Z*)^2] of that field (Eq. 66).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lu_factor, lu_solve
from scipy.spatial import cKDTree

from tools.fields.variogram import MetricModel


@dataclass(frozen=True)
class KrigingResult:
    """Estimate and estimation variance at the targets (the variable's unit and its square)."""

    estimate: np.ndarray
    variance: np.ndarray


def krige(
    model: MetricModel,
    data_pos: np.ndarray,
    data_val: np.ndarray,
    target_pos: np.ndarray,
    *,
    n_neighbours: int = 150,
    block_keys: np.ndarray | None = None,
    tree: cKDTree | None = None,
) -> KrigingResult:
    """Ordinary kriging of ``data_val`` at ``target_pos``; positions (n, 4) already scaled by ``model``.

    ``block_keys`` (n_targets, d) integer keys group the targets that share one neighbourhood (default: cells
    of half a range in the scaled space); ``tree`` may be passed when the same data serve several calls.
    """
    cov = model.gstools()
    sill = model.sill
    n_data = data_val.size
    k = min(n_neighbours, n_data)
    if tree is None:
        tree = cKDTree(data_pos)
    est = np.empty(target_pos.shape[0])
    var = np.empty(target_pos.shape[0])
    keys = np.floor(target_pos / 0.5).astype(np.int64) if block_keys is None else block_keys
    _, block_of, _ = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    block_of = block_of.ravel()
    order = np.argsort(block_of, kind="stable")
    bounds = np.flatnonzero(np.diff(np.concatenate(([-1], block_of[order]))))
    ends = np.append(bounds[1:], order.size)
    a_mat = np.empty((k + 1, k + 1))
    for a, b in zip(bounds, ends, strict=True):
        tgt = order[a:b]
        centre = target_pos[tgt].mean(axis=0)
        _, nb = tree.query(centre, k=k)
        nb = np.atleast_1d(nb)
        p = data_pos[nb]
        d = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2))
        a_mat[:k, :k] = cov.covariance(d)
        a_mat[np.arange(k), np.arange(k)] = sill + model.nugget
        a_mat[:k, k] = 1.0
        a_mat[k, :k] = 1.0
        a_mat[k, k] = 0.0
        lu = lu_factor(a_mat, check_finite=False)
        q = target_pos[tgt]
        dt = np.sqrt(((p[:, None, :] - q[None, :, :]) ** 2).sum(axis=2))
        rhs = np.empty((k + 1, tgt.size))
        rhs[:k] = cov.covariance(dt)
        rhs[k] = 1.0
        w = lu_solve(lu, rhs, check_finite=False)
        est[tgt] = w[:k].T @ data_val[nb]
        var[tgt] = sill - np.einsum("ij,ij->j", w, rhs)
    np.maximum(var, 0.0, out=var)
    return KrigingResult(est, var)

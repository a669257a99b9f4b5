"""Ordinary kriging with estimation variance (paper Eq. 66) in local neighbourhoods.

Targets are grouped into blocks of the scaled space (where the metric model is isotropic, one range per unit);
each block solves one ordinary-kriging system over the ``n_neighbours`` data nearest to the block centre
(scipy cKDTree), for all the block's targets at once. That keeps every system small (~100-200 data), so the
cost grows linearly with the grid and the data. The covariance comes from the fitted GSTools model; the
solver is ours (one Cholesky for simple kriging, one LU for ordinary kriging per block, many right-hand
sides), because building a ``gstools.krige.Ordinary`` per block costs ~0.5 s here. With every datum in one
neighbourhood it gives GSTools' own answer (tested).

The nugget is treated as measurement error (GSTools ``exact=False``): the estimate is of the smooth field,
and the variance sigma^2 = C(0) - sum lambda_i c_i - mu is E[(Z - Z*)^2] of that field (Eq. 66).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import cho_solve, cholesky, lu_factor, lu_solve, solve_triangular
from scipy.spatial import cKDTree
from threadpoolctl import ThreadpoolController

from tools.fields.variogram import MetricModel


@dataclass(frozen=True)
class KrigingResult:
    """Estimate and estimation variance at the targets (the variable's unit and its square)."""

    estimate: np.ndarray
    variance: np.ndarray


#: Neighbourhood blocks per task when the blocks run on a Dask cluster (6: the week's 40 x 40 x 100 grid
#: makes 20 tasks per variable; with 24 it made 5, and 2 workers were slower than 1, round 7). A constant,
#: not a function of the number of workers, so the same blocks are solved the same way on 1 worker or 100
#: (identical results).
BLOCKS_PER_TASK = 6

#: ``runner(fn, args_list)`` -> results in the order of ``args_list`` (serial or a Dask cluster).
Runner = Callable[[Callable[..., Any], list[tuple[Any, ...]]], list[Any]]


def serial_runner(fn: Callable[..., Any], args_list: list[tuple[Any, ...]]) -> list[Any]:
    """Run every task here, one after the other."""
    return [fn(*args) for args in args_list]


#: The BLAS thread controller, made on first use (scipy's BLAS is loaded by then): building one scans the
#: process's libraries, 2.8 ms each time, which the selection's ~700 small kriging calls per variable paid
#: every call (2 s of a 19 s fit on the synthetic bench, round 6).
_BLAS: list[ThreadpoolController] = []


def _one_blas_thread() -> Any:
    """A context manager that holds BLAS to one thread inside it."""
    if not _BLAS:
        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


def block_groups(target_pos: np.ndarray, block_keys: np.ndarray | None = None) -> list[np.ndarray]:
    """Target indices grouped by neighbourhood block (default: cells of half a range in the scaled space)."""
    keys = np.floor(target_pos / 0.5).astype(np.int64) if block_keys is None else block_keys
    _, block_of = np.unique(keys, axis=0, return_inverse=True)
    block_of = block_of.ravel()
    order = np.argsort(block_of, kind="stable")
    bounds = np.flatnonzero(np.diff(np.concatenate(([-1], block_of[order]))))
    ends = np.append(bounds[1:], order.size)
    return [order[a:b] for a, b in zip(bounds, ends, strict=True)]


def krige_blocks(
    model: MetricModel,
    data_pos: np.ndarray,
    data_val: np.ndarray,
    block_targets: list[np.ndarray],
    *,
    n_neighbours: int,
    simple: bool,
    tree: cKDTree | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Estimate and variance for the targets of each block (positions (n, 4), scaled), blocks concatenated.

    One kriging system per block over the ``n_neighbours`` data nearest to the block's centre. A pure
    function of its arguments: this is the unit of work a Dask task runs. BLAS runs on one thread here:
    the systems are small (~300), and a threaded LU of that size was 37x slower on a loaded 2-core machine
    (4.7 ms against 171 ms per factorisation, measured).
    """
    with _one_blas_thread():
        return _solve_blocks(model, data_pos, data_val, block_targets, n_neighbours, simple, tree)


def _solve_blocks(
    model: MetricModel,
    data_pos: np.ndarray,
    data_val: np.ndarray,
    block_targets: list[np.ndarray],
    n_neighbours: int,
    simple: bool,
    tree: cKDTree | None,
) -> tuple[np.ndarray, np.ndarray]:
    sill = model.total_sill
    k = min(n_neighbours, data_val.size)
    if tree is None:
        tree = cKDTree(data_pos)
    # a nested model also takes the data nearest in its long component's scaled space (days, tens of km)
    ratio2 = model.ratio2() if model.nested else None
    tree2 = cKDTree(data_pos * ratio2) if ratio2 is not None else None
    # and a tidal model the data nearest in its envelope's space (the same phase days before or after)
    ratio3 = model.ratio3() if model.tidal else None
    tree3 = cKDTree(data_pos * ratio3) if ratio3 is not None else None
    # each extra component brings half the short component's count: sharing that half between the long and
    # the tidal component left the selection score (60 data) 15 of each, too few to see the tide, which it
    # then never chose on the synthetic bench (round 6); a system is up to 600 data when there are both
    k2 = min(n_neighbours // 2, data_val.size)
    est: list[np.ndarray] = []
    var: list[np.ndarray] = []
    for q in block_targets:
        centre = q.mean(axis=0)
        _, nb = tree.query(centre, k=k)
        nb = np.atleast_1d(nb)
        if tree2 is not None and ratio2 is not None:
            _, nb2 = tree2.query(centre * ratio2, k=k2)
            nb = np.union1d(nb, np.atleast_1d(nb2))
        if tree3 is not None and ratio3 is not None:
            _, nb3 = tree3.query(centre * ratio3, k=k2)
            nb = np.union1d(nb, np.atleast_1d(nb3))
        n = nb.size
        m = n if simple else n + 1  # simple kriging has no unbiasedness row
        a_mat = np.empty((m, m))
        p = data_pos[nb]
        a_mat[:n, :n] = model.covariance_between(p, p)
        a_mat[np.arange(n), np.arange(n)] = sill + model.nugget
        if not simple:
            a_mat[:n, n] = 1.0
            a_mat[n, :n] = 1.0
            a_mat[n, n] = 0.0
        rhs = np.empty((m, q.shape[0]))
        rhs[:n] = model.covariance_between(p, q)
        if simple:
            # C + nugget is symmetric positive definite: with C = L L^T the estimate is c^T (C^-1 z) (one
            # solve for the data, not one per target) and the variance sill - |L^-1 c|^2 (one triangular
            # solve for the targets instead of two): about half the cost of the LU route below
            chol = cholesky(a_mat, lower=True, check_finite=False)
            half = solve_triangular(chol, rhs, lower=True, check_finite=False)
            alpha = cho_solve((chol, True), data_val[nb], check_finite=False)
            est.append(rhs.T @ alpha)
            var.append(sill - np.einsum("ij,ij->j", half, half))
            continue
        rhs[n] = 1.0  # ordinary kriging: the unbiasedness row makes the system indefinite
        w = lu_solve(lu_factor(a_mat, check_finite=False), rhs, check_finite=False)
        est.append(w[:n].T @ data_val[nb])
        var.append(sill - np.einsum("ij,ij->j", w, rhs))
    if not est:
        return np.empty(0), np.empty(0)
    return np.concatenate(est), np.maximum(np.concatenate(var), 0.0)


def _task(
    model: MetricModel,
    data_pos: np.ndarray,
    data_val: np.ndarray,
    block_targets: list[np.ndarray],
    n_neighbours: int,
    simple: bool,
) -> tuple[np.ndarray, np.ndarray]:
    return krige_blocks(model, data_pos, data_val, block_targets, n_neighbours=n_neighbours, simple=simple)


def krige(
    model: MetricModel,
    data_pos: np.ndarray,
    data_val: np.ndarray,
    target_pos: np.ndarray,
    *,
    n_neighbours: int = 150,
    block_keys: np.ndarray | None = None,
    tree: cKDTree | None = None,
    simple: bool = False,
    runner: Runner | None = None,
) -> KrigingResult:
    """Kriging of ``data_val`` at ``target_pos``; positions (n, 4) already scaled by ``model``.

    ``block_keys`` (n_targets, d) integer keys group the targets that share one neighbourhood (default: cells
    of half a range in the scaled space); ``tree`` may be passed when the same data serve several calls.
    ``simple``: simple kriging around a known mean of zero (the data are residuals from a trend) instead of
    ordinary kriging; no block then re-estimates a mean of its own, so neighbouring blocks join without a
    step. ``runner``: where the blocks are solved, :data:`BLOCKS_PER_TASK` per task (default: here,
    serially); see :mod:`tools.fields.parallel` for the Dask runner.
    """
    groups = block_groups(target_pos, block_keys)
    est = np.empty(target_pos.shape[0])
    var = np.empty(target_pos.shape[0])
    if runner is None:
        e, v = krige_blocks(
            model, data_pos, data_val, [target_pos[g] for g in groups],
            n_neighbours=n_neighbours, simple=simple, tree=tree,
        )  # fmt: skip
        idx = np.concatenate(groups) if groups else np.empty(0, dtype=np.int64)
        est[idx], var[idx] = e, v
        return KrigingResult(est, var)
    chunks = [groups[i : i + BLOCKS_PER_TASK] for i in range(0, len(groups), BLOCKS_PER_TASK)]
    args = [
        (model, data_pos, data_val, [target_pos[g] for g in chunk], n_neighbours, simple) for chunk in chunks
    ]
    for chunk, (e, v) in zip(chunks, runner(_task, args), strict=True):
        idx = np.concatenate(chunk)
        est[idx], var[idx] = e, v
    return KrigingResult(est, var)

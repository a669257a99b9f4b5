"""Steps between neighbouring grid nodes: how visible the kriging neighbourhoods' edges are.

Every block of targets has its own set of neighbours (:mod:`tools.fields.kriging`), so the estimate can jump
where two blocks meet. A smooth field changes little from one node to the next; the 99th percentile of the
absolute change between horizontally adjacent nodes at one depth, set beside the same figure of the truth
(when it is known), says whether such jumps stand out from the field's own gradients.
"""

from __future__ import annotations

import numpy as np

#: Depth of the level the steps are measured on (the thermocline, where the gradients and errors are largest).
STEP_DEPTH_M = 150.0


def neighbour_step_p99(field: np.ndarray, z_m: np.ndarray, depth_m: float = STEP_DEPTH_M) -> dict[str, float]:
    """99th percentile of |difference| between horizontally adjacent nodes of ``field`` (nx, ny, nz) at the
    level of ``z_m`` nearest to ``depth_m``; also the level's depth."""
    k = int(np.argmin(np.abs(z_m - depth_m)))
    level = field[:, :, k]
    steps = np.concatenate((np.abs(np.diff(level, axis=0)).ravel(), np.abs(np.diff(level, axis=1)).ravel()))
    steps = steps[np.isfinite(steps)]
    p99 = float(np.quantile(steps, 0.99)) if steps.size else float("nan")
    return {"depth_m": float(z_m[k]), "p99": p99}


def isolated_cells(field: np.ndarray, threshold: float | np.ndarray) -> int:
    """Nodes standing out of all four horizontal neighbours (above the largest or below the smallest) by
    more than ``threshold`` (one value, or one per level): a single-cell artefact. A smooth field's local
    extrema stand out by its curvature times a node spacing squared, far below a datum-to-datum step (edge
    nodes are not judged)."""
    c = field[1:-1, 1:-1, :]
    nb = np.stack((field[:-2, 1:-1, :], field[2:, 1:-1, :], field[1:-1, :-2, :], field[1:-1, 2:, :]))
    out = np.maximum(c - nb.max(axis=0), nb.min(axis=0) - c)
    thr = np.asarray(threshold, dtype=float)
    thr = thr[None, None, :] if thr.ndim == 1 else thr
    return int(np.sum(np.nan_to_num(out, nan=0.0) > thr))


def along_track_steps(
    cast: np.ndarray, depth_m: np.ndarray, value: np.ndarray, cast_system_id: np.ndarray, cast_t_s: np.ndarray
) -> np.ndarray:
    """|difference| between each cast's bin and the same depth bin of the same vehicle's next cast in time:
    the data's own neighbour jumps."""
    return along_track_steps_at_depth(cast, depth_m, value, cast_system_id, cast_t_s)[0]


def along_track_steps_at_depth(
    cast: np.ndarray, depth_m: np.ndarray, value: np.ndarray, cast_system_id: np.ndarray, cast_t_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`along_track_steps` and the depth of each step."""
    order = np.lexsort((cast_t_s, cast_system_id))
    nxt = np.full(cast_system_id.size, -1)
    same = cast_system_id[order[1:]] == cast_system_id[order[:-1]]
    nxt[order[:-1][same]] = order[1:][same]
    key = {(int(c), float(z)): v for c, z, v in zip(cast, depth_m, value, strict=True)}
    pairs = [
        (abs(v - key[(int(nxt[c]), float(z))]), float(z))
        for c, z, v in zip(cast, depth_m, value, strict=True)
        if nxt[c] >= 0 and (int(nxt[c]), float(z)) in key
    ]
    if not pairs:
        return np.zeros(0), np.zeros(0)
    arr = np.asarray(pairs, dtype=float)
    return arr[:, 0], arr[:, 1]


#: Depth bands (equal counts of along-track steps) of the per-level isolation threshold.
STEP_DEPTH_BANDS = 20


def step_median_by_depth(steps: np.ndarray, depth_m: np.ndarray, z_m: np.ndarray) -> np.ndarray:
    """The data's median along-track step at each level ``z_m``: medians in :data:`STEP_DEPTH_BANDS` depth
    bands of equal counts, interpolated in depth (constant beyond the end bands)."""
    order = np.argsort(depth_m, kind="stable")
    zs, ms = [], []
    for band in np.array_split(order, min(STEP_DEPTH_BANDS, max(order.size, 1))):
        if band.size:
            zs.append(float(np.median(depth_m[band])))
            ms.append(float(np.median(steps[band])))
    out: np.ndarray = np.interp(z_m, np.asarray(zs), np.asarray(ms))
    return out


def continuity(
    field: np.ndarray,
    data_steps: np.ndarray,
    data_depth_m: np.ndarray | None = None,
    grid_z_m: np.ndarray | None = None,
) -> dict[str, float | int | bool | str]:
    """The neighbour-jump measure of a field (nx, ny, nz) against the data's along-track steps.

    ``grid_step_p99``: the 99th percentile of |difference| between horizontally adjacent nodes, every level;
    ``data_step_p99``: the same of the data's along-track neighbours (nodes are closer together than casts,
    so a field with no artefacts stays below it); ``isolated_cells``: nodes standing out of their four
    neighbours by more than the data's median along-track step *at that level* when the steps' depths
    (``data_depth_m``) and the levels (``grid_z_m``) are given (:func:`step_median_by_depth`), else the
    median over every depth. ``holds``: both criteria met.

    Why per level: a map across the thermocline spans two orders of magnitude of the data's own steps (the
    week's temperature: 0.2-0.4 degC at 50-150 m, 0.001-0.002 degC below 700 m); their median over every
    depth (0.028 degC there) is the deep water's, which makes a 0.05 degC bump at 100 m an "artefact" and
    lets a 0.02 degC square at 900 m pass."""
    steps = np.concatenate((np.abs(np.diff(field, axis=0)).ravel(), np.abs(np.diff(field, axis=1)).ravel()))
    steps = steps[np.isfinite(steps)]
    grid_p99 = float(np.quantile(steps, 0.99)) if steps.size else float("nan")
    data_p99 = float(np.quantile(data_steps, 0.99)) if data_steps.size else float("nan")
    data_p50 = float(np.quantile(data_steps, 0.5)) if data_steps.size else float("nan")
    per_level = data_depth_m is not None and grid_z_m is not None and data_steps.size > 0
    if per_level:
        assert data_depth_m is not None and grid_z_m is not None
        thr: float | np.ndarray = step_median_by_depth(data_steps, data_depth_m, grid_z_m)
    else:
        thr = data_p50
    n_iso = isolated_cells(field, thr) if data_steps.size else 0
    return {
        "grid_step_p99": grid_p99,
        "data_step_p99": data_p99,
        "data_step_p50": data_p50,
        "isolated_threshold": "data's median along-track step per level" if per_level else "pooled median",
        "isolated_cells": n_iso,
        "holds": bool(grid_p99 <= data_p99 and n_iso == 0),
    }

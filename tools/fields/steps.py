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


def isolated_cells(field: np.ndarray, threshold: float) -> int:
    """Nodes standing out of all four horizontal neighbours (above the largest or below the smallest) by
    more than ``threshold``: a single-cell artefact. A smooth field's local extrema stand out by its
    curvature times a node spacing squared, far below a datum-to-datum step (edge nodes are not judged)."""
    c = field[1:-1, 1:-1, :]
    nb = np.stack((field[:-2, 1:-1, :], field[2:, 1:-1, :], field[1:-1, :-2, :], field[1:-1, 2:, :]))
    out = np.maximum(c - nb.max(axis=0), nb.min(axis=0) - c)
    return int(np.sum(np.nan_to_num(out, nan=0.0) > threshold))


def along_track_steps(
    cast: np.ndarray, depth_m: np.ndarray, value: np.ndarray, cast_system_id: np.ndarray, cast_t_s: np.ndarray
) -> np.ndarray:
    """|difference| between each cast's bin and the same depth bin of the same vehicle's next cast in time:
    the data's own neighbour jumps."""
    order = np.lexsort((cast_t_s, cast_system_id))
    nxt = np.full(cast_system_id.size, -1)
    same = cast_system_id[order[1:]] == cast_system_id[order[:-1]]
    nxt[order[:-1][same]] = order[1:][same]
    key = {(int(c), float(z)): v for c, z, v in zip(cast, depth_m, value, strict=True)}
    out = [
        abs(v - key[(int(nxt[c]), float(z))])
        for c, z, v in zip(cast, depth_m, value, strict=True)
        if nxt[c] >= 0 and (int(nxt[c]), float(z)) in key
    ]
    return np.asarray(out, dtype=float)


def continuity(field: np.ndarray, data_steps: np.ndarray) -> dict[str, float | int | bool]:
    """The neighbour-jump measure of a field (nx, ny, nz) against the data's along-track steps.

    ``grid_step_p99``: the 99th percentile of |difference| between horizontally adjacent nodes, every level;
    ``data_step_p99``: the same of the data's along-track neighbours (nodes are closer together than casts,
    so a field with no artefacts stays below it); ``isolated_cells``: nodes standing out of their four
    neighbours by more than the data's median along-track step. ``holds``: both criteria met."""
    steps = np.concatenate((np.abs(np.diff(field, axis=0)).ravel(), np.abs(np.diff(field, axis=1)).ravel()))
    steps = steps[np.isfinite(steps)]
    grid_p99 = float(np.quantile(steps, 0.99)) if steps.size else float("nan")
    data_p99 = float(np.quantile(data_steps, 0.99)) if data_steps.size else float("nan")
    data_p50 = float(np.quantile(data_steps, 0.5)) if data_steps.size else float("nan")
    n_iso = isolated_cells(field, data_p50) if data_steps.size else 0
    return {
        "grid_step_p99": grid_p99,
        "data_step_p99": data_p99,
        "data_step_p50": data_p50,
        "isolated_cells": n_iso,
        "holds": bool(grid_p99 <= data_p99 and n_iso == 0),
    }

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

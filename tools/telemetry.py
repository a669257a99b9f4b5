"""telemetry.rrd from a plant trace, for runs where no MAVLink reaches this process (multi-process topology).

In-process ``duv run`` records through the ground station (tools/gcs/lockstep.py). When the firmware runs in
another process, this writes the harness's trace instead, with the ground station's recorder, entity paths and
blueprint, so both recordings open with the same panels. The values are the plant's truth at 1 Hz (the
in-process recording holds what the vehicle reported).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tools.gcs.entities import E
from tools.gcs.lockstep import open_recording
from tools.gcs.recorder import RerunRecorder

_DEG = 180.0 / math.pi

#: trace column -> (entity path, scale to display units)
SERIES: dict[str, tuple[str, float]] = {
    "depth_m": (E.DEPTH, 1.0),
    "speed_mps": (E.SPEED, 1.0),
    "vz_mps": (E.VSPEED, 1.0),
    "pitch_rad": (E.PITCH, _DEG),
    "roll_rad": (E.ROLL, _DEG),
    "heading_rad": (E.HEADING, _DEG),
    "theta_d_rad": (E.PITCH_SP, _DEG),
    "psi_d_rad": (E.HEADING_SP, _DEG),
    "u_d_mps": (E.SPEED_SP, 1.0),
    "m_b_kg": (E.M_B, 1.0),
    "m_b_target_kg": (E.M_B_TARGET, 1.0),
    "gamma_rad": (E.GAMMA, _DEG),
    "gamma_target_rad": (E.GAMMA_TARGET, _DEG),
    "r_mrx_m": (E.R_MRX, 1000.0),
    "r_mrx_target_m": (E.R_MRX_TARGET, 1000.0),
    "mode": (E.MODE, 1.0),
}

_LEVELS = {"emergency": "CRITICAL", "alert": "CRITICAL", "critical": "CRITICAL", "error": "ERROR"}


def write_recording(
    path: Path, columns: dict[str, np.ndarray], events: Sequence[dict[str, Any]], *, name: str, seed: int
) -> None:
    """Write ``columns`` (hil.trace layout) and ``events`` to ``path`` (same inputs, same content)."""
    rec = open_recording(path, name=name, seed=seed)
    recorder = RerunRecorder(rec, flush_rows=0)
    t = columns["t_s"]
    for col, (entity, scale) in SERIES.items():
        for ti, v in zip(t, columns[col] * scale, strict=True):
            recorder.scalar(entity, float(ti), float(v))
    # north x, east y, depth -> world east, north, up
    for ti, x, y, d, ro, pi, he in zip(
        t,
        columns["x_m"],
        columns["y_m"],
        columns["depth_m"],
        columns["roll_rad"],
        columns["pitch_rad"],
        columns["heading_rad"],
        strict=True,
    ):
        recorder.position(float(ti), float(y), float(x), -float(d))
        recorder.pose(float(ti), float(y), float(x), -float(d), float(ro), float(pi), float(he))
    for e in events:
        sev = str(e["severity"])
        recorder.text(
            float(e["t_s"]), str(e["text"]), _LEVELS.get(sev, "WARN" if sev == "warning" else "INFO")
        )
    recorder.close()
    rec.disconnect()

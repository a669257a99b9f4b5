"""telemetry.rrd: a run's time series as a Rerun recording on the simulated-time timeline.

Entity paths mirror the subsystems (``/duv/attitude/pitch``, ``/duv/actuators/m_b``); bulk series go in with
``send_columns`` so a mission of hours is logged in one call per series, not per sample (STYLE.md 11).
"""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

TIMELINE = "sim_time"

#: trace column -> (entity path, scale to display units)
SERIES: dict[str, tuple[str, float]] = {
    "depth_m": ("/duv/nav/depth_m", 1.0),
    "speed_mps": ("/duv/nav/speed_mps", 1.0),
    "vz_mps": ("/duv/nav/vertical_speed_mps", 1.0),
    "pitch_rad": ("/duv/attitude/pitch_deg", 180.0 / np.pi),
    "roll_rad": ("/duv/attitude/roll_deg", 180.0 / np.pi),
    "heading_rad": ("/duv/attitude/heading_rad", 1.0),
    "theta_d_rad": ("/duv/setpoint/pitch_deg", 180.0 / np.pi),
    "psi_d_rad": ("/duv/setpoint/heading_rad", 1.0),
    "u_d_mps": ("/duv/setpoint/speed_mps", 1.0),
    "m_b_kg": ("/duv/actuators/m_b_kg", 1.0),
    "gamma_rad": ("/duv/actuators/gamma_deg", 180.0 / np.pi),
    "r_mrx_m": ("/duv/actuators/r_mrx_mm", 1000.0),
    "battery_wh": ("/duv/power/battery_wh", 1.0),
    "mode": ("/duv/mode", 1.0),
}


def write_recording(
    path: Path, columns: dict[str, np.ndarray], events: Sequence[dict[str, Any]], *, name: str, seed: int
) -> None:
    """Write ``columns`` (hil.trace layout) and ``events`` to ``path``; same inputs give the same content."""
    rec_id = uuid.uuid5(uuid.NAMESPACE_URL, f"duv:{name}:{seed}")
    rec = rr.RecordingStream("duv", recording_id=rec_id, send_properties=False)
    t = columns["t_s"]
    times = [rr.TimeColumn(TIMELINE, duration=t)]
    for col, (entity, scale) in SERIES.items():
        rr.send_columns(
            entity, indexes=times, columns=rr.Scalars.columns(scalars=columns[col] * scale), recording=rec
        )
    # The trajectory: inertial x north, y east, z down -> Rerun's right-handed view with z up.
    pos = np.column_stack([columns["y_m"], columns["x_m"], -columns["depth_m"]]).astype(np.float32)
    rr.send_columns(
        "/duv/trajectory/position",
        indexes=times,
        columns=rr.Points3D.columns(positions=pos).partition(np.ones(len(t), dtype=np.int64)),
        recording=rec,
    )
    rr.log("/duv/trajectory/path", rr.LineStrips3D([pos]), static=True, recording=rec)
    for e in events:
        rec.set_time(TIMELINE, duration=float(e["t_s"]))
        rr.log("/duv/events", rr.TextLog(str(e["text"]), level=str(e["severity"]).upper()), recording=rec)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec.save(str(path))

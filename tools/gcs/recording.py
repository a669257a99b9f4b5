"""A run's Rerun recording: its id (from the run's name and seed) and the stream that saves it to a file.

Shared by the in-process ground station (tools/gcs/lockstep.py), the station process it can run instead
(tools/gcs/station_process.py, which imports only this, so the two do not import each other) and the fleet
runner (tools/run_fleet.py).
"""

from __future__ import annotations

import uuid
from datetime import UTC, datetime
from pathlib import Path
from typing import Final

import rerun as rr
import rerun.blueprint as rrb

from tools.gcs.blueprint import build_blueprint

#: Unix time the simulated run starts at (signing timestamps only; the recording uses time_boot_ms).
SIM_EPOCH_UNIX_S: Final[float] = datetime(2026, 1, 1, tzinfo=UTC).timestamp()


def recording_id(name: str, seed: int) -> str:
    """The Rerun recording id of a run (derived from its name and seed, so reruns and add-ons share it)."""
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"duv:{name}:{seed}"))


def open_recording(
    path: Path, *, name: str, seed: int, blueprint: rrb.Blueprint | None = None
) -> rr.RecordingStream:
    """A stream saving to ``path`` with a blueprint (default: one vehicle's); its id is from (name, seed)."""
    rec = rr.RecordingStream("duv", recording_id=recording_id(name, seed), send_properties=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec.save(str(path), default_blueprint=blueprint if blueprint is not None else build_blueprint())
    return rec

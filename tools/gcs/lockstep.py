"""The ground station inside the lockstep harness: the vehicle's MAVLink endpoint and a GCS on a MemoryLink.

``duv run`` records telemetry.rrd through this: a :class:`~firmware_py.mavlink_endpoint.MavlinkEndpoint` on
the in-process firmware, serviced at every 0.1 s lockstep step with the simulated time, and a
:class:`~tools.gcs.station.GroundStation` on the other end logging into the recording. Everything runs in
simulated time on an in-memory link, so two runs with one seed record the same messages.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

import rerun as rr

from firmware_py.flight import FlightSoftware
from firmware_py.mavlink_endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from tools.gcs.blueprint import build_blueprint
from tools.gcs.recorder import RerunRecorder
from tools.gcs.station import GroundStation

#: Unix time the simulated run starts at (signing timestamps only; the recording uses time_boot_ms).
SIM_EPOCH_UNIX_S: Final[float] = datetime(2026, 1, 1, tzinfo=UTC).timestamp()
#: Queue bound of the in-memory link: far above one step's traffic, so nothing is ever dropped.
LINK_CAPACITY: Final[int] = 65536


def open_recording(path: Path, *, name: str, seed: int) -> rr.RecordingStream:
    """A recording stream saving to ``path`` with the blueprint; its id is derived from (name, seed)."""
    rec_id = uuid.uuid5(uuid.NAMESPACE_URL, f"duv:{name}:{seed}")
    rec = rr.RecordingStream("duv", recording_id=rec_id, send_properties=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec.save(str(path), default_blueprint=build_blueprint())
    return rec


class LockstepGroundStation:
    """A step hook (``RunConfig.step_hooks``): service the vehicle endpoint, then let the GCS read."""

    def __init__(
        self,
        fw: FlightSoftware,
        rrd_path: Path,
        *,
        name: str,
        seed: int,
        log_source: Callable[[], bytes] | None = None,
    ) -> None:
        vehicle_end, ground_end = memory_link_pair(LINK_CAPACITY)
        self._t_s = 0.0
        self.endpoint = MavlinkEndpoint(
            fw, vehicle_end, clock_unix_s=self._unix_s, t_boot_s=0.0, log_source=log_source
        )
        self.recording = open_recording(rrd_path, name=name, seed=seed)
        self.recorder = RerunRecorder(self.recording, flush_rows=0)  # one chunk per entity at close
        self.station = GroundStation(ground_end, recorder=self.recorder, clock_unix_s=self._unix_s)

    def _unix_s(self) -> float:
        return SIM_EPOCH_UNIX_S + self._t_s

    def __call__(self, harness: Any) -> None:
        if not harness.firmware_alive:
            return  # a dead firmware sends nothing
        t = float(harness.plant.t_s)
        self._t_s = t
        self.endpoint.service(t)
        self.station.poll()

    def close(self) -> None:
        """Flush the recording and finish the file."""
        self.recorder.close()
        self.recording.disconnect()

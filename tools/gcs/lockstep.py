"""The ground station inside the lockstep harness: the vehicle's MAVLink endpoint and a GCS on a MemoryLink.

``duv run`` records telemetry.rrd through this: a :class:`~firmware_py.mavlink.endpoint.MavlinkEndpoint` on
the in-process firmware, serviced by the firmware's own flight loop after each SYNC's tick with the
firmware's time (:meth:`LockstepGroundStation.attach`), and a :class:`~tools.gcs.station.GroundStation` on the
other end, a step hook after the exchange, logging into the recording. Everything runs in
simulated time on an in-memory link, so two runs with one seed record the same messages.

``link="surface"`` puts the satellite-like link model of :mod:`tools.gcs.linkmodel` between the two (up
while ``harness.plant.truth.at_surface``); ``"bench"`` (the default) is the plain, always-on link.

``process=True`` runs the station in its own process (:mod:`tools.gcs.station_process`): the datagrams that
reach the ground go down a pipe instead of being decoded here, and the recording holds the same messages.
The vehicle's endpoint and the link model stay in the lockstep either way.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import rerun as rr

from firmware_py.core.flight import FlightSoftware
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import Link, memory_link_pair
from tools.gcs.linkmodel import LINK_MODELS, SurfaceLink, SurfaceLinkConfig, surface_link_pair
from tools.gcs.recorder import RerunRecorder
from tools.gcs.recording import SIM_EPOCH_UNIX_S, open_recording, recording_id
from tools.gcs.station import GroundStation
from userinput.errors import ConfigError

if TYPE_CHECKING:
    from tools.gcs.station_process import StationPipe

#: Queue bound of the in-memory link: far above one step's traffic, so nothing is ever dropped.
LINK_CAPACITY: Final[int] = 65536

# SIM_EPOCH_UNIX_S, recording_id and open_recording live in tools/gcs/recording.py (the station process
# imports them from there, not from here: no import circle); re-exported for their existing importers.
__all__ = ["LINK_CAPACITY", "SIM_EPOCH_UNIX_S", "LockstepGroundStation", "open_recording", "recording_id"]


def _always_up() -> bool:
    return True


class LockstepGroundStation:
    """The vehicle endpoint, serviced by the in-process flight loop, and the GCS reading it in a step hook.

    :meth:`attach` puts :meth:`service` on the harness's ``FlightLoop`` (``add_service``: after each
    SYNC's tick, the firmware's time) and the station's read (this object's call) in ``step_hooks``.
    """

    def __init__(
        self,
        fw: FlightSoftware,
        rrd_path: Path,
        *,
        name: str,
        seed: int,
        log_source: Callable[[], bytes] | None = None,
        link: str = "bench",
        surface: SurfaceLinkConfig | None = None,
        process: bool = False,
        waypoints: list[tuple[float, float]] | None = None,
    ) -> None:
        if link not in LINK_MODELS:
            raise ConfigError("--link", link, f"must be one of {', '.join(LINK_MODELS)}")
        self.link_model = link
        # Typed as the Protocol both link kinds meet: this module is natively compiled, which checks types.
        vehicle_end: Link
        ground_end: Link
        vehicle_end, ground_end = memory_link_pair(LINK_CAPACITY)
        self._t_s = 0.0
        self._up = True
        self._at_surface: Callable[[], bool] = _always_up
        self.downlink: SurfaceLink | None = None
        self.uplink: SurfaceLink | None = None
        if link == "surface":
            self.downlink, self.uplink = surface_link_pair(
                vehicle_end, ground_end, self._is_up, self._sim_s, surface
            )
            vehicle_end, ground_end = self.downlink, self.uplink
        self.endpoint = MavlinkEndpoint(
            fw, vehicle_end, clock_unix_s=self._unix_s, t_boot_s=0.0, log_source=log_source
        )
        self._ground = ground_end
        self.pipe: StationPipe | None = None
        self.station: GroundStation | None = None
        self.recording: rr.RecordingStream | None = None
        self.recorder: RerunRecorder | None = None
        if process:
            # imported here: the station process runs that module as __main__ (python -m), and the package
            # (tools/gcs/__init__.py imports this module) must not have imported it before
            from tools.gcs.station_process import StationPipe

            self.pipe = StationPipe(rrd_path, name=name, seed=seed, waypoints=waypoints)
        else:
            self.recording = open_recording(rrd_path, name=name, seed=seed)
            self.recorder = RerunRecorder(self.recording, flush_rows=0)  # one chunk per entity at close
            if waypoints:  # the mission's, for the map view (a live link's come from the mission protocol)
                self.recorder.waypoints(0.0, waypoints)
            self.station = GroundStation(ground_end, recorder=self.recorder, clock_unix_s=self._unix_s)

    def _is_up(self) -> bool:
        return self._up

    def _sim_s(self) -> float:
        return self._t_s

    def _unix_s(self) -> float:
        return SIM_EPOCH_UNIX_S + self._t_s

    def attach(self, harness: Any) -> None:
        """Run in ``harness`` (a ``hil.harness.Harness`` with the firmware in process): the endpoint is
        serviced by its flight loop, the station reads in a step hook after the exchange."""
        assert harness.fw_loop is not None, "the lockstep ground station needs the firmware in process"
        plant = harness.plant
        self._at_surface = lambda: bool(plant.truth.at_surface)
        harness.fw_loop.add_service(self.service)
        harness.cfg.step_hooks.append(self)

    def service(self, t_s: float) -> None:
        """The vehicle side at the firmware's time ``t_s``, after a tick: the endpoint, then the downlink."""
        self._t_s = t_s
        if self.downlink is not None:
            self._up = self._at_surface()
        self.endpoint.service(t_s)
        if self.downlink is not None:
            self.downlink.pump()  # what the endpoint just queued goes now, if the budget allows

    def __call__(self, harness: Any) -> None:
        """The ground side, a step hook: the station reads what reached the ground (a killed firmware's
        endpoint was not serviced, so nothing new did)."""
        if not harness.firmware_alive:
            return  # a dead firmware sends nothing
        if self.station is not None:
            self.station.poll()
            return
        assert self.pipe is not None
        recv = self._ground.recv
        feed = self.pipe.feed
        data = recv()
        while data is not None:
            feed(data)
            data = recv()

    def link_stats(self) -> dict[str, object]:
        """The link model and, for ``surface``, what each direction queued, sent, superseded and dropped."""
        if self.downlink is None or self.uplink is None:
            return {"model": self.link_model}
        cfg = self.downlink.cfg
        return {
            "model": self.link_model,
            "bytes_per_s": cfg.bytes_per_s,
            "queue_bytes": cfg.queue_bytes,
            "up_s": round(self.downlink.up_s, 1),
            "downlink": self.downlink.stats(),
            "uplink": self.uplink.stats(),
        }

    def finish_input(self) -> None:
        """The run is over: with ``process``, end the station's input so it writes the recording meanwhile.

        Inline there is nothing to hand over; :meth:`close` finishes the file either way.
        """
        if self.pipe is not None:
            self.pipe.finish_input()

    def close(self) -> None:
        """Flush the recording and finish the file (with ``process``: wait for the station process)."""
        if self.pipe is not None:
            self.pipe.close()
            return
        assert self.recorder is not None and self.recording is not None
        self.recorder.close()
        self.recording.disconnect()

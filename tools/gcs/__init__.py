"""The ground station: MAVLink from the vehicle into Rerun, commands, parameters, science-log download.

``duv gcs`` (tools/cli/gcs_cmd.py) is the command line; docs/gcs.md the manual. What users need:

* :class:`GroundStation` (decode, vehicle state, recording), :class:`RerunRecorder`, :func:`build_blueprint`;
* :class:`Client` (commands and parameters with timeouts) and :class:`GcsTimeoutError`;
* :class:`LogDownloader` (lossless LOG_* download, resumable) and :class:`LossyLink` (loss injection);
* :class:`LockstepGroundStation` (``duv run`` records telemetry.rrd with it, attached to the harness).
"""

from __future__ import annotations

from tools.gcs.blueprint import build_blueprint
from tools.gcs.client import Client, GcsTimeoutError
from tools.gcs.entities import TIMELINE, E
from tools.gcs.lockstep import LockstepGroundStation
from tools.gcs.logdl import LogDownloader
from tools.gcs.lossy import LossyLink
from tools.gcs.recorder import RerunRecorder
from tools.gcs.station import GroundStation, VehicleState

#: Where ``duv gcs`` listens by default (QGroundControl and MAVProxy do too; the vehicle sends there).
DEFAULT_CONNECT = "udp:127.0.0.1:14550"

__all__ = [
    "DEFAULT_CONNECT",
    "TIMELINE",
    "Client",
    "E",
    "GcsTimeoutError",
    "GroundStation",
    "LockstepGroundStation",
    "LogDownloader",
    "LossyLink",
    "RerunRecorder",
    "VehicleState",
    "build_blueprint",
]

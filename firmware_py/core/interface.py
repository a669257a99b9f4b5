"""The flight core as the shell sees it: one declared interface, :class:`FlightCore`.

The shell (the CAN node :mod:`firmware_py.can_node`, the MAVLink endpoint :mod:`firmware_py.mavlink.endpoint`
and its services) moves bytes and time; the core (:class:`~firmware_py.core.flight.FlightSoftware`)
computes. Everything the shell reads or calls on the core is declared here, in five groups:

* **inputs**: :attr:`FlightCore.inputs`, the sensor frames decoded by the CAN node (written field by field,
  with the time of each; the ground link's last-heard time too);
* **targets**: :attr:`FlightCore.targets`, what the CAN node puts on the bus after a tick;
* **telemetry**: :attr:`FlightCore.telemetry` (the 1 Hz housekeeping snapshot), :attr:`FlightCore.mode`,
  :attr:`FlightCore.armed`, :attr:`FlightCore.nav` and the state the MAVLink streams report (mission,
  sequencer, estimator, failsafes, geofence, scheduler group, parameters);
* **events**: :attr:`FlightCore.events`, the ring the endpoint turns into STATUSTEXT;
* **commands**: :meth:`FlightCore.tick` and the ``command_*``/``set_*``/``stage_mission`` methods; each
  validates and answers a :class:`~firmware_py.core.results.CommandResult` (or a bool), never raises.

A :class:`typing.Protocol`: :class:`FlightSoftware` satisfies it structurally (mypy checks it where the shell
is handed one), nothing is wrapped or copied, and the compiled build reads the same attributes. It is a
Python module (not in duv_native/build.py's MODULES): mypyc compiles no Protocol.
"""

from __future__ import annotations

from typing import Protocol

from firmware_py.control.types import NavState, Setpoint
from firmware_py.core.estimator import Estimator
from firmware_py.core.events import EventRing
from firmware_py.core.failsafes import Failsafes, Geofence
from firmware_py.core.flight import HousekeepingSnapshot
from firmware_py.core.inputs import ActuatorTargets, SensorInputs
from firmware_py.core.mission import Mission
from firmware_py.core.params import ActParams, ParamStore, SchedParams
from firmware_py.core.results import CommandResult
from firmware_py.core.scheduler import RateGroup, Scheduler
from firmware_py.core.sequencer import Sequencer
from protocol.enums import DuvMode


class FlightCore(Protocol):
    """What the CAN node and the MAVLink endpoint use of the flight core (the module docstring)."""

    # ------------------------------------------------------------------ inputs and targets
    @property
    def inputs(self) -> SensorInputs:
        """Sensor frames in (the shell writes the fields)."""

    @property
    def targets(self) -> ActuatorTargets:
        """Actuator targets out (the shell reads them after each tick)."""

    # ------------------------------------------------------------------ telemetry
    @property
    def telemetry(self) -> HousekeepingSnapshot:
        """The housekeeping snapshot (1 Hz)."""

    @property
    def mode(self) -> DuvMode:
        """The current mode."""

    @property
    def armed(self) -> bool:
        """Armed (the actuators follow the law) or disarmed (they hold)."""

    @property
    def nav(self) -> NavState:
        """The estimator's navigation state."""

    @property
    def setpoint(self) -> Setpoint:
        """The setpoint of the last tick."""

    @property
    def mission(self) -> Mission | None:
        """The mission flown (None: none loaded)."""

    @property
    def mission_id(self) -> int:
        """Its id (MAVLink MISSION_CURRENT.mission_id)."""

    @property
    def staged_mission_id(self) -> int:
        """The id of a mission waiting to be swapped in (0: none)."""

    @property
    def sequencer(self) -> Sequencer:
        """Mission progress (leg, yo count, navigation)."""

    @property
    def estimator(self) -> Estimator:
        """Navigation state, GPS and current estimates."""

    @property
    def failsafes(self) -> Failsafes:
        """Fault bits (active and latched)."""

    @property
    def geofence(self) -> Geofence:
        """The loaded geofence."""

    @property
    def ctl_group(self) -> RateGroup:
        """The control rate group (runs, overruns, timing)."""

    @property
    def scheduler(self) -> Scheduler:
        """The rate groups (the executable's exit line reports them)."""

    @property
    def sched_prm(self) -> SchedParams:
        """The scheduler's parameters."""

    @property
    def act(self) -> ActParams:
        """The actuators' parameters."""

    @property
    def params(self) -> ParamStore:
        """The parameter store (PARAM_* reads it; writes go through :meth:`set_param`)."""

    # ------------------------------------------------------------------ events
    @property
    def events(self) -> EventRing:
        """The event ring."""

    # ------------------------------------------------------------------ commands
    def tick(self, t_s: float) -> int:
        """Run the rate groups due at ``t_s``; how many ran."""
        ...

    def prearm_failures(self) -> tuple[str, ...]:
        """The names of the pre-arm checks failing now."""
        ...

    def set_link_security(self, key_set: bool, store_ok: bool) -> None:
        """The link's signing state (a pre-arm check)."""
        ...

    def command_arm(self, t_s: float, force: bool = False) -> CommandResult:
        """Arm (``force``: past failing pre-arm checks)."""
        ...

    def command_disarm(self, t_s: float, force: bool = False) -> CommandResult:
        """Disarm (``force``: also submerged)."""
        ...

    def command_start_mission(self, t_s: float) -> CommandResult:
        """Start the loaded mission."""
        ...

    def command_set_mode(self, t_s: float, mode: int) -> CommandResult:
        """Ask for a mode through the mode table."""
        ...

    def command_abort(self, t_s: float) -> CommandResult:
        """Abort: drop weight, full buoyancy."""
        ...

    def command_clear_faults(self, t_s: float, bits: int) -> CommandResult:
        """Clear latched fault bits."""
        ...

    def command_set_current_leg(self, t_s: float, leg: int) -> bool:
        """Jump to leg ``leg``."""
        ...

    def set_param(self, t_s: float, name: str, value: object) -> CommandResult:
        """Set one parameter (live or at the next boot)."""
        ...

    def stage_mission(self, t_s: float, mission: Mission | None, mission_id: int) -> bool:
        """Stage an uploaded mission (swapped in at once when disarmed, else at the surface)."""
        ...

    def set_fence(
        self, kinds: list[int], counts: list[int], radii: list[float], lats: list[float], lons: list[float]
    ) -> None:
        """Replace the geofence."""
        ...

"""Request/response on top of :class:`~tools.gcs.station.GroundStation`: commands, parameters, waiting.

Every wait polls the station, checks for the answer, and otherwise calls ``pump`` (on the command line a
short sleep; in tests a step of the simulated vehicle) until ``timeout_s`` on the injected ``clock`` has
passed; then :class:`GcsTimeoutError` says what did not arrive. Commands are resent (``confirmation`` + 1, as
MAVLink asks) a few times within the timeout, so one lost datagram does not fail a command.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, Final, TypeVar

import numpy as np

import protocol.mavlink as pm
from protocol.enums import DuvMode
from tools.gcs.station import GroundStation
from userinput.errors import ConfigError

_mod = pm.mavlink_module()
T = TypeVar("T")

#: Sends of one command within its timeout (the first plus resends).
COMMAND_ATTEMPTS: Final[int] = 3
CMD_SET_MODE: Final[int] = int(_mod.MAV_CMD_DO_SET_MODE)
CMD_MISSION_START: Final[int] = int(_mod.MAV_CMD_MISSION_START)
CMD_TERMINATE: Final[int] = int(_mod.MAV_CMD_DO_FLIGHTTERMINATION)
CMD_ARM_DISARM: Final[int] = int(_mod.MAV_CMD_COMPONENT_ARM_DISARM)
#: MAV_CMD_COMPONENT_ARM_DISARM param2 that forces it (MAVLink common.xml).
ARM_DISARM_FORCE: Final[float] = 21196.0
_INT32: Final[int] = int(_mod.MAV_PARAM_TYPE_INT32)
_REAL32: Final[int] = int(_mod.MAV_PARAM_TYPE_REAL32)


class GcsTimeoutError(Exception):
    """The vehicle did not answer in time (the message says what was awaited)."""


def result_name(result: int) -> str:
    """``MAV_RESULT`` number -> name without the prefix (``ACCEPTED``, ``DENIED``, ...)."""
    entry = _mod.enums["MAV_RESULT"].get(result)
    return entry.name.removeprefix("MAV_RESULT_") if entry is not None else str(result)


def mode_number(name: str) -> int:
    """A DuvMode by name (case-insensitive); ConfigError listing the names otherwise."""
    try:
        return int(DuvMode[name.upper()])
    except KeyError:
        names = ", ".join(m.name for m in DuvMode)
        raise ConfigError("duv gcs cmd mode", "NAME", f"must be one of {names} (got {name!r})") from None


def param_value_as_typed(value: float, param_type: int) -> float:
    """The value a PARAM_VALUE carries: INT32 parameters travel C-cast as floats (ArduPilot style)."""
    if param_type == _INT32:
        return float(value)
    return float(str(np.float32(value)))  # the shortest decimal that rounds to the float32 (0.1f -> 0.1)


class Client:
    """Commands and parameters with timeouts; see the module docstring."""

    def __init__(
        self,
        station: GroundStation,
        *,
        clock: Callable[[], float] = time.monotonic,
        pump: Callable[[], None] | None = None,
    ) -> None:
        self.station = station
        self.clock = clock
        self.pump = pump if pump is not None else _short_sleep

    def wait_for(self, ready: Callable[[], T | None], timeout_s: float, what: str) -> T:
        """Poll until ``ready()`` returns something (returned) or ``timeout_s`` passes (GcsTimeoutError)."""
        deadline = self.clock() + timeout_s
        while True:
            self.station.poll()
            got = ready()
            if got is not None:
                return got
            if self.clock() >= deadline:
                raise GcsTimeoutError(
                    f"no {what} from system {self.station.target_system} within {timeout_s:g} s"
                )
            self.pump()

    def wait_heartbeat(self, timeout_s: float) -> int:
        """Wait for the vehicle's HEARTBEAT (which also tells a UDP link where the vehicle is); its mode."""
        st = self.station.state
        seen = st.heartbeats
        self.wait_for(lambda: True if st.heartbeats > seen else None, timeout_s, "HEARTBEAT")
        return st.mode

    def command(self, command: int, *params: float, timeout_s: float = 3.0) -> int:
        """Send COMMAND_LONG; the COMMAND_ACK's MAV_RESULT (resent on silence, GcsTimeoutError at the end)."""
        st = self.station
        st.acks.clear()
        per_try = timeout_s / COMMAND_ATTEMPTS
        for attempt in range(COMMAND_ATTEMPTS):
            st.command_long(command, *params, confirmation=attempt)
            try:
                ack: Any = self.wait_for(lambda: _ack_for(st, command), per_try, "COMMAND_ACK")
            except GcsTimeoutError:
                continue
            return int(ack.result)
        name = _mod.enums["MAV_CMD"][command].name if command in _mod.enums["MAV_CMD"] else str(command)
        raise GcsTimeoutError(
            f"no COMMAND_ACK for {name} from system {st.target_system} within {timeout_s:g} s "
            f"({COMMAND_ATTEMPTS} sends; wrong endpoint, vehicle down, or a signing key mismatch?)"
        )

    def set_mode(self, name: str, timeout_s: float = 3.0) -> int:
        """Request a DuvMode by name; the MAV_RESULT."""
        custom = float(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
        return self.command(CMD_SET_MODE, custom, float(mode_number(name)), timeout_s=timeout_s)

    def abort(self, timeout_s: float = 3.0) -> int:
        """Flight termination (drop weight, full buoyancy): the MAV_RESULT."""
        return self.command(CMD_TERMINATE, 1.0, timeout_s=timeout_s)

    def arm(self, force: bool = False, timeout_s: float = 3.0) -> int:
        """Arm (pre-arm checks run on the vehicle unless ``force``): the MAV_RESULT."""
        return self.command(CMD_ARM_DISARM, 1.0, ARM_DISARM_FORCE if force else 0.0, timeout_s=timeout_s)

    def disarm(self, force: bool = False, timeout_s: float = 3.0) -> int:
        """Disarm (``force``: also where the vehicle would refuse, e.g. mid-dive): the MAV_RESULT."""
        return self.command(CMD_ARM_DISARM, 0.0, ARM_DISARM_FORCE if force else 0.0, timeout_s=timeout_s)

    def mission_start(self, timeout_s: float = 3.0) -> int:
        """Start the loaded mission (all legs): the MAV_RESULT."""
        return self.command(CMD_MISSION_START, 0.0, 0.0, timeout_s=timeout_s)

    # ------------------------------------------------------------------ parameters
    def param_get(self, name: str, timeout_s: float = 3.0) -> float:
        """One parameter's value (PARAM_REQUEST_READ, resent on silence)."""
        st = self.station
        st.params.pop(name, None)
        per_try = timeout_s / COMMAND_ATTEMPTS
        for _ in range(COMMAND_ATTEMPTS):
            st.send(
                st.mav.param_request_read_encode(st.target_system, st.target_component, name.encode(), -1)
            )
            try:
                v, ptype, _, _ = self.wait_for(lambda: st.params.get(name), per_try, "PARAM_VALUE")
            except GcsTimeoutError:
                continue
            return param_value_as_typed(v, ptype)
        raise GcsTimeoutError(
            f"no PARAM_VALUE for {name} within {timeout_s:g} s (unknown name or no vehicle)"
        )

    def param_set(self, name: str, value: float, timeout_s: float = 3.0) -> float:
        """Set a parameter; returns the value in force afterwards (the old one when the vehicle refused)."""
        if not math.isfinite(value):
            raise ConfigError("duv gcs param set", "VALUE", f"must be a finite number (got {value!r})")
        st = self.station
        ptype = st.params[name][1] if name in st.params else _REAL32
        per_try = timeout_s / COMMAND_ATTEMPTS
        for _ in range(COMMAND_ATTEMPTS):
            st.params.pop(name, None)
            st.send(
                st.mav.param_set_encode(
                    st.target_system, st.target_component, name.encode(), float(value), ptype
                )
            )
            try:
                v, vtype, _, _ = self.wait_for(lambda: st.params.get(name), per_try, "PARAM_VALUE")
            except GcsTimeoutError:
                continue
            return param_value_as_typed(v, vtype)
        raise GcsTimeoutError(
            f"no PARAM_VALUE for {name} within {timeout_s:g} s (unknown name or no vehicle)"
        )

    def param_list(self, timeout_s: float = 10.0) -> dict[str, float]:
        """Every parameter (PARAM_REQUEST_LIST; missing indices are read one by one)."""
        st = self.station
        st.params.clear()
        st.param_count = -1
        st.send(st.mav.param_request_list_encode(st.target_system, st.target_component))

        def all_in() -> bool | None:
            return True if st.param_count >= 0 and len(st.params) >= st.param_count else None

        try:
            self.wait_for(all_in, timeout_s, "complete parameter list")
        except GcsTimeoutError:
            if st.param_count < 0:
                raise
            have = {idx for _, _, idx, _ in st.params.values()}
            for idx in range(st.param_count):  # fill the holes the lossy link left
                if idx not in have:
                    st.send(st.mav.param_request_read_encode(st.target_system, st.target_component, b"", idx))
            self.wait_for(all_in, timeout_s, "complete parameter list")
        return {k: param_value_as_typed(v, t) for k, (v, t, _, _) in sorted(st.params.items())}


def _ack_for(st: GroundStation, command: int) -> Any:
    for ack in st.acks:
        if int(ack.command) == command:
            return ack
    return None


def _short_sleep() -> None:
    time.sleep(0.002)  # the command line waits on a real link; tests inject a pump instead


def gcs_heartbeat(mav: Any) -> Any:
    """The ground station's own HEARTBEAT (MAV_TYPE_GCS): keeps the vehicle's ground link alive."""
    return mav.heartbeat_encode(
        int(_mod.MAV_TYPE_GCS), int(_mod.MAV_AUTOPILOT_INVALID), 0, 0, int(_mod.MAV_STATE_ACTIVE)
    )

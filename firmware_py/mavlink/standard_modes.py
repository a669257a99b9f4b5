"""The MAVLink standard-modes microservice, AUTOPILOT_VERSION and the capability bits, for ground stations.

A ground station that knows no DUV table learns our mode names from the vehicle itself:

* AVAILABLE_MODES, one per :class:`~protocol.enums.DuvMode` (``mode_index`` = value + 1, ``custom_mode`` =
  value, ``mode_name`` = the enum name), sent for ``MAV_CMD_REQUEST_MESSAGE`` (param2 = the mode index, 0 =
  all, as the spec defines). ``standard_mode`` is NON_STANDARD for every mode: the vehicle does not accept
  ``MAV_CMD_DO_SET_STANDARD_MODE``, so claiming e.g. SAFE_RECOVERY would invite a command it refuses.
  ``properties``: NOT_USER_SELECTABLE for a mode no operator request can enter (derived from the mode table,
  :data:`~firmware_py.core.modes.TRANSITIONS`: only SET_MODE rows and ABORT count), ADVANCED for ABORT (it
  releases the drop weight: irreversible).
* CURRENT_MODE on every mode change and every :data:`CURRENT_MODE_PERIOD_S` (the spec's nominal 0.5 Hz);
  ``intended_custom_mode`` is the mode the operator last asked for and the vehicle accepted (0, the spec's
  "unknown", before any: BOOT, mode 0, is never commanded).
* AVAILABLE_MODES_MONITOR: the set of modes of this firmware never changes at run time, so its ``seq`` stays
  0 and, as the spec says ("only emitted after the first change"), it is sent only when requested.
* AUTOPILOT_VERSION for ``MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES`` and REQUEST_MESSAGE; its ``capabilities``
  are :data:`PROTOCOL_CAPABILITIES` (the one table: a service that lands adds its bit there, e.g. MISSION_INT
  with the mission protocol).
"""

from __future__ import annotations

from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.core.interface import FlightCore
from firmware_py.core.modes import TRANSITIONS, ModeEvent
from protocol.enums import DuvMode

_mod = pm.mavlink_module()

#: CURRENT_MODE is broadcast this often [s of t_s] besides on every change (the spec's nominal 0.5 Hz).
CURRENT_MODE_PERIOD_S: Final[float] = 2.0
#: AUTOPILOT_VERSION.flight_sw_version: major.minor.patch.type (FIRMWARE_VERSION_TYPE_DEV), as PX4 packs it.
FLIGHT_SW_VERSION: Final[int] = (0 << 24) | (1 << 16) | (0 << 8) | int(_mod.FIRMWARE_VERSION_TYPE_DEV)

#: The protocol capabilities the vehicle implements, each with the service that makes it true. The one table
#: AUTOPILOT_VERSION.capabilities is built from: add a row when a service lands, never a bit it lacks.
PROTOCOL_CAPABILITIES: Final[tuple[tuple[int, str], ...]] = (
    (int(_mod.MAV_PROTOCOL_CAPABILITY_MAVLINK2), "every frame is MAVLink 2 (signing needs it)"),
    (int(_mod.MAV_PROTOCOL_CAPABILITY_COMMAND_INT), "COMMAND_INT is handled like COMMAND_LONG"),
    (int(_mod.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST), "integer parameters go as their float value"),
    (int(_mod.MAV_PROTOCOL_CAPABILITY_FLIGHT_TERMINATION), "MAV_CMD_DO_FLIGHTTERMINATION: abort"),
    (
        int(_mod.MAV_PROTOCOL_CAPABILITY_MISSION_INT),
        "the mission protocol with MISSION_ITEM_INT (mission_protocol.py)",
    ),
    (
        int(_mod.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE),
        "fence items up- and downloaded (MAV_MISSION_TYPE_FENCE)",
    ),
)


def capability_bits() -> int:
    """AUTOPILOT_VERSION.capabilities: the OR of :data:`PROTOCOL_CAPABILITIES`."""
    bits = 0
    for bit, _why in PROTOCOL_CAPABILITIES:
        bits |= bit
    return bits


def operator_selectable() -> frozenset[DuvMode]:
    """The modes an operator request can enter: a SET_MODE row's target, or ABORT (always accepted)."""
    out = {DuvMode.ABORT}
    for (_mode, event), row in TRANSITIONS.items():
        if event is ModeEvent.SET_MODE:
            if row.next is not None:
                out.add(row.next)
            out.update(row.allowed)
    return frozenset(out)


def mode_properties(mode: DuvMode) -> int:
    """AVAILABLE_MODES.properties of ``mode`` (MAV_MODE_PROPERTY bits)."""
    props = 0
    if mode not in operator_selectable():
        props |= int(_mod.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE)
    if mode is DuvMode.ABORT:
        props |= int(_mod.MAV_MODE_PROPERTY_ADVANCED)
    return props


#: (custom_mode, properties, name) per mode, in mode_index order (index = position + 1).
MODE_TABLE: Final[tuple[tuple[int, int, bytes], ...]] = tuple(
    (int(m), mode_properties(m), m.name.encode("ascii")) for m in DuvMode
)
#: AVAILABLE_MODES.number_modes.
N_MODES: Final[int] = len(MODE_TABLE)


class StandardModes:
    """The vehicle's answers to the standard-modes and version requests, and its CURRENT_MODE broadcast."""

    def __init__(self, fw: FlightCore, mav: Any, t_boot_s: float, system_id: int) -> None:
        self.fw = fw
        self._mav = mav
        self._last_mode = -1
        self._t_next_s = t_boot_s
        self._system_id = system_id
        #: AVAILABLE_MODES_MONITOR.seq (the set never changes in this firmware: stays 0).
        self.monitor_seq = 0
        #: CURRENT_MODE.intended_custom_mode: the last operator request the vehicle accepted (0: none yet).
        self.intended_mode = 0

    def operator_set(self, mode: int) -> None:
        """An operator mode request was accepted (CURRENT_MODE then says what was intended)."""
        self.intended_mode = mode

    def send_available(self, index: int) -> None:
        """AVAILABLE_MODES for mode ``index`` (1..N_MODES), or for every mode when ``index`` is 0."""
        first, last = (1, N_MODES) if index == 0 else (index, index)
        for i in range(first, last + 1):
            custom, props, name = MODE_TABLE[i - 1]
            self._mav.send(
                self._mav.available_modes_encode(
                    N_MODES, i, int(_mod.MAV_STANDARD_MODE_NON_STANDARD), custom, props, name
                )
            )

    def send_current(self) -> None:
        """CURRENT_MODE now."""
        self._mav.send(
            self._mav.current_mode_encode(
                int(_mod.MAV_STANDARD_MODE_NON_STANDARD), int(self.fw.mode), self.intended_mode
            )
        )

    def send_monitor(self) -> None:
        """AVAILABLE_MODES_MONITOR now."""
        self._mav.send(self._mav.available_modes_monitor_encode(self.monitor_seq))

    def send_autopilot_version(self) -> None:
        """AUTOPILOT_VERSION now: :func:`capability_bits` and the firmware version."""
        zeros8 = b"\0" * 8
        self._mav.send(
            self._mav.autopilot_version_encode(
                capability_bits(),
                FLIGHT_SW_VERSION,
                0,
                0,
                0,
                zeros8,
                zeros8,
                zeros8,
                0,
                0,
                self._system_id,  # uid: no hardware serial in the simulated vehicle; unique per network
                [0] * 18,
            )
        )

    def service(self, t_s: float) -> None:
        """CURRENT_MODE on a mode change and every :data:`CURRENT_MODE_PERIOD_S`."""
        mode = int(self.fw.mode)
        if mode != self._last_mode or t_s >= self._t_next_s:
            self._last_mode = mode
            self._t_next_s = t_s + CURRENT_MODE_PERIOD_S
            self.send_current()

"""The vehicle's MAVLink endpoint: streams, commands, parameters, logs and signing over a :class:`Link`.

A thin shell around :class:`~firmware_py.core.flight.FlightSoftware` (the pure core) that assembles the
services of
:mod:`firmware_py.mavlink` (one module each, as PX4's mavlink module is split): the firmware process calls
:meth:`MavlinkEndpoint.service` (every control tick is fine); it reads what arrived, handles it, and sends
what is due, all against the time it is given (simulated in lockstep, monotonic on the bench), never its own
clock. It runs at telemetry rates, so unlike the core it may allocate (message objects, text).

The contract is docs/protocol_mavlink.md (messages, rates, commands); what this module adds is in
docs/firmware_mavlink.md and docs/security.md. In short:

* HEARTBEAT and the telemetry streams of :data:`firmware_py.mavlink.streams.STREAMS`, each within its rate
  floor and ceiling, for files and ``MAV_CMD_SET_MESSAGE_INTERVAL`` alike (HEARTBEAT cannot be turned off).
* COMMAND_LONG / COMMAND_INT for the commands of :data:`firmware_py.mavlink.commands.COMMANDS`: one validator
  refuses NaN, inf and out-of-range parameters (COMMAND_ACK DENIED + STATUSTEXT) before any handler runs.
* Arming: ``MAV_CMD_COMPONENT_ARM_DISARM`` (p1 1 arm / 0 disarm, p2 21196 force, as the MAVLink spec says);
  a refused arm is one STATUSTEXT per failed pre-arm check, "PreArm: <reason>" at CRITICAL as PX4 words
  and grades them, sent before the COMMAND_ACK DENIED so the ground has the reasons when the ACK arrives.
  HEARTBEAT ``base_mode`` carries ``MAV_MODE_FLAG_SAFETY_ARMED`` while the core is armed.
* The parameter protocol, the LOG_* protocol, STATUSTEXT for core events (rate limited).
* With a key every incoming message must be validly signed and at most a minute ahead of the vehicle's clock;
  with a ``signing_store`` the timestamps survive restarts (no replay of a command captured before one).
* Link discipline (:mod:`firmware_py.mavlink.receiver`): each datagram parsed on its own, a per-call budget,
  unknown ids and frames bearing our own system id dropped; only an accepted frame counts as ground-link
  activity, and only an accepted frame from a ground station's system id (``gcs_system_ids``) may move the
  reply address.

Wire input never raises: bad frames are dropped and counted in :class:`EndpointCounters`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.core.estimator import EARTH_RADIUS_M
from firmware_py.core.events import event_severity
from firmware_py.core.interface import FlightCore
from firmware_py.core.results import CommandResult
from firmware_py.events_text import event_text
from firmware_py.mavlink.commands import ARM_DISARM_FORCE, COMMANDS, command_params, validate
from firmware_py.mavlink.counters import EndpointCounters
from firmware_py.mavlink.log_handler import (
    LOG_CHUNK_BYTES,
    LOG_CHUNKS_PER_SERVICE,
    SCIENCE_LOG_ID,
    LogService,
)
from firmware_py.mavlink.mission_protocol import (
    MISSION_ACTING_TYPES,
    MISSION_MESSAGE_TYPES,
    MissionProtocol,
)
from firmware_py.mavlink.parameters import PARAMS_PER_SERVICE, ParameterService
from firmware_py.mavlink.receiver import RX_BUDGET_BYTES, RX_BUDGET_FRAMES, MavlinkReceiver
from firmware_py.mavlink.signing_storage import SigningStore, open_signing_store
from firmware_py.mavlink.standard_modes import N_MODES, StandardModes
from firmware_py.mavlink.streams import (
    MAX_STREAM_HZ,
    MIN_HEARTBEAT_HZ,
    STREAM_OF_MSG,
    STREAMS,
    StreamRates,
    StreamSchedule,
)
from firmware_py.mavlink.telemetry import ATM_DBAR, INT32_UNKNOWN, UINT16_UNKNOWN, TelemetrySender
from firmware_py.udp_link import Link
from protocol.enums import DuvMode, Severity
from protocol.mavlink.signing import (
    SigningClock,
    configure_signing,
    install_signature_check,
    refresh_timestamp,
)
from userinput.errors import ConfigError

_mod = pm.mavlink_module()

#: One STATUSTEXT carries at most this many characters; a longer text goes in chunks (:meth:`statustext`).
STATUSTEXT_MAX_CHARS: Final[int] = 50
#: A text is cut to this many chunks at most (250 characters): event and refusal texts are far shorter.
STATUSTEXT_MAX_CHUNKS: Final[int] = 5
#: Event STATUSTEXT rate limit: a token bucket of this many messages, refilled at this rate [1/s]. Command
#: refusals bypass it (one per ground request).
STATUSTEXT_BURST: Final[float] = 10.0
STATUSTEXT_PER_S: Final[float] = 2.0
#: Datagrams read per :meth:`MavlinkEndpoint.service` call at most (bounds the work of one call).
MAX_DATAGRAMS_PER_SERVICE: Final[int] = 64
#: Save the signing timestamps at least this often [s of ``t_s``] while they change (and at once after an
#: accepted command or parameter set, so that exactly those cannot be replayed after a restart).
SIGNING_SAVE_PERIOD_S: Final[float] = 10.0

_HEARTBEAT_ID: Final[int] = int(_mod.MAVLINK_MSG_ID_HEARTBEAT)
_CMD_SET_MODE: Final[int] = int(_mod.MAV_CMD_DO_SET_MODE)
_CMD_MISSION_START: Final[int] = int(_mod.MAV_CMD_MISSION_START)
_CMD_TERMINATE: Final[int] = int(_mod.MAV_CMD_DO_FLIGHTTERMINATION)
_CMD_SET_INTERVAL: Final[int] = int(_mod.MAV_CMD_SET_MESSAGE_INTERVAL)
_CMD_REQUEST_MESSAGE: Final[int] = int(_mod.MAV_CMD_REQUEST_MESSAGE)
_CMD_ARM_DISARM: Final[int] = int(_mod.MAV_CMD_COMPONENT_ARM_DISARM)
_CMD_REQUEST_CAPABILITIES: Final[int] = int(_mod.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES)
_CMD_SET_MISSION_CURRENT: Final[int] = int(_mod.MAV_CMD_DO_SET_MISSION_CURRENT)
_CMD_GET_HOME: Final[int] = int(_mod.MAV_CMD_GET_HOME_POSITION)
_MSG_HOME_POSITION: Final[int] = int(_mod.MAVLINK_MSG_ID_HOME_POSITION)
_MSG_AVAILABLE_MODES: Final[int] = int(_mod.MAVLINK_MSG_ID_AVAILABLE_MODES)
_MSG_CURRENT_MODE: Final[int] = int(_mod.MAVLINK_MSG_ID_CURRENT_MODE)
_MSG_AVAILABLE_MODES_MONITOR: Final[int] = int(_mod.MAVLINK_MSG_ID_AVAILABLE_MODES_MONITOR)
_MSG_AUTOPILOT_VERSION: Final[int] = int(_mod.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
#: The legacy SET_MODE message's id: its COMMAND_ACK carries it as ``command`` (ArduPilot's convention; the
#: message itself defines no answer, and a silent refusal is what the operator saw before).
_MSG_SET_MODE: Final[int] = int(_mod.MAVLINK_MSG_ID_SET_MODE)
#: The prefix of a refused arm's STATUSTEXTs (PX4's wording, which ground stations and operators know).
PREARM_PREFIX: Final[str] = "PreArm: "
#: Incoming messages the endpoint acts on (all carry target_system / target_component).
_ADDRESSED_TYPES: Final[frozenset[str]] = frozenset(
    {
        "COMMAND_LONG",
        "COMMAND_INT",
        "PARAM_REQUEST_LIST",
        "PARAM_REQUEST_READ",
        "PARAM_SET",
        "LOG_REQUEST_LIST",
        "LOG_REQUEST_DATA",
        "LOG_REQUEST_END",
    }
    | MISSION_MESSAGE_TYPES
)
#: Accepted messages whose stream timestamps are saved at once (a replay of one of them would act).
_ACTING_TYPES: Final[frozenset[str]] = (
    frozenset({"COMMAND_LONG", "COMMAND_INT", "PARAM_SET", "SET_MODE"}) | MISSION_ACTING_TYPES
)

__all__ = [
    "ATM_DBAR",
    "INT32_UNKNOWN",
    "LOG_CHUNKS_PER_SERVICE",
    "LOG_CHUNK_BYTES",
    "MAX_DATAGRAMS_PER_SERVICE",
    "MAX_STREAM_HZ",
    "MIN_HEARTBEAT_HZ",
    "PARAMS_PER_SERVICE",
    "PREARM_PREFIX",
    "RX_BUDGET_BYTES",
    "RX_BUDGET_FRAMES",
    "SCIENCE_LOG_ID",
    "STATUSTEXT_BURST",
    "STATUSTEXT_MAX_CHARS",
    "STATUSTEXT_MAX_CHUNKS",
    "STATUSTEXT_PER_S",
    "UINT16_UNKNOWN",
    "EndpointCounters",
    "MavlinkEndpoint",
    "StreamRates",
]


class _LinkWriter:
    """The file-like object pymavlink's ``MAVLink.send`` writes to: one frame, one datagram."""

    __slots__ = ("link", "counters")

    def __init__(self, link: Link, counters: EndpointCounters) -> None:
        self.link = link
        self.counters = counters

    def write(self, buf: bytes | bytearray) -> None:
        self.link.send(bytes(buf))
        self.counters.tx_messages += 1
        self.counters.tx_bytes += len(buf)


class MavlinkEndpoint:
    """The vehicle side of the ground link; see the module docstring.

    ``fw``: the flight software core. ``link``: any :class:`~firmware_py.udp_link.Link`. ``key``: a 32-byte
    signing key (None: unsigned operation). ``link_id``: the signing link id
    (:class:`~protocol.mavlink.signing.LinkId`). ``clock_unix_s``: Unix seconds for signing timestamps only
    (default ``time.time``; inject simulated time plus an epoch in the harness). ``t_boot_s``: the ``t_s``
    of boot, so ``time_boot_ms`` = ``t_s - t_boot_s``. ``log_source``: returns the onboard log's bytes so far
    (e.g. ``Path(p).read_bytes``); None: no log is offered (LOG_ENTRY with ``num_logs`` 0).
    ``signing_store``: a file keeping the signing timestamps across restarts (with a key; see
    :mod:`firmware_py.mavlink.signing_storage`): created when missing, ConfigError when damaged, started
    afresh when ``reset_signing_store``. ``gcs_system_ids``: the system ids of ground stations; only an
    accepted frame from one of them may move the reply address (a UdpLink in listen mode). Frames bearing
    ``system_id`` itself are refused (``rx_own_sysid``).
    """

    def __init__(
        self,
        fw: FlightCore,
        link: Link,
        *,
        system_id: int = pm.DUV_SYSTEM_ID_DEFAULT,
        component_id: int = pm.DUV_COMPONENT_ID,
        key: bytes | None = None,
        link_id: int = 0,
        rates: StreamRates | None = None,
        clock_unix_s: Callable[[], float] | None = None,
        t_boot_s: float = 0.0,
        log_source: Callable[[], bytes] | None = None,
        signing_store: str | Path | None = None,
        reset_signing_store: bool = False,
        gcs_system_ids: tuple[int, ...] = (pm.GCS_SYSTEM_ID_DEFAULT,),
    ) -> None:
        if not 1 <= system_id <= 255:
            raise ConfigError("MavlinkEndpoint", "system_id", f"must be in [1, 255] (got {system_id})")
        if not 1 <= component_id <= 255:
            raise ConfigError("MavlinkEndpoint", "component_id", f"must be in [1, 255] (got {component_id})")
        self.fw = fw
        self.link = link
        self.system_id = system_id
        self.component_id = component_id
        for g in gcs_system_ids:
            if not 1 <= g <= 255 or g == system_id:
                raise ConfigError(
                    "MavlinkEndpoint", "gcs_system_ids", f"must be in [1, 255] and not {system_id} (got {g})"
                )
        self.gcs_system_ids: frozenset[int] = frozenset(gcs_system_ids)
        self.counters = EndpointCounters()
        self.rates = rates if rates is not None else StreamRates()
        self.t_boot_s = t_boot_s
        self._mav = pm.new_mavlink(system_id, component_id)
        self._mav.file = _LinkWriter(link, self.counters)
        self._signing_clock: SigningClock | None = None
        self._store: SigningStore | None = None
        self.signed = key is not None
        if key is not None:
            self._signing_clock = SigningClock(clock_unix_s if clock_unix_s is not None else time.time)
            # nothing is exempt from signing: commands and parameters above all (docs/firmware_mavlink.md)
            configure_signing(self._mav, key, link_id, self._signing_clock, allow_unsigned_ids=())
            install_signature_check(self._mav, self._signing_clock)
            if signing_store is not None:
                self._store = open_signing_store(signing_store, reset=reset_signing_store)
                own, streams = self._store.load()
                self._signing_clock.advance_to(own)
                self._mav.signing.stream_timestamps.update(streams)
                refresh_timestamp(self._mav, self._signing_clock)
        self._saved_stamps: dict[tuple[int, int, int], int] = dict(self._mav.signing.stream_timestamps)
        self._t_saved_s = t_boot_s
        self._save_now = False
        # the reply address moves only on an accepted frame (see UdpLink.require_confirmation)
        hold = getattr(link, "require_confirmation", None)
        if callable(hold):
            hold()
        confirm = getattr(link, "confirm_sender", None)
        self._confirm_sender: Callable[[], None] | None = confirm if callable(confirm) else None
        self.streams = StreamSchedule(self.rates)
        self.receiver = MavlinkReceiver(self._mav, self.counters, system_id)
        self.telemetry = TelemetrySender(fw, self._mav, self.counters, self.streams, t_boot_s)
        self.parameters = ParameterService(fw, self._mav, self.counters, self.statustext)
        self.logs = LogService(self._mav, self.counters, log_source)
        self.missions = MissionProtocol(fw, self._mav, self.statustext, t_boot_s)
        self.standard = StandardModes(fw, self._mav, t_boot_s, system_id)
        self._event_cursor = 0
        self._now_s = t_boot_s
        self._text_tokens = STATUSTEXT_BURST
        self._text_t_s = t_boot_s
        self._text_held = 0
        self._text_id = 0  # STATUSTEXT.id of the last chunked text (1..65535; 0 means "not chunked")

    @property
    def ctd_seq(self) -> int:
        """DUV_CTD_SAMPLE sequence number of the last sample sent."""
        return self.telemetry.ctd_seq

    # ------------------------------------------------------------------ the one entry point
    def service(self, t_s: float) -> None:
        """Receive and handle everything that arrived, then send what is due at ``t_s``."""
        self._now_s = t_s
        if self._signing_clock is not None:
            refresh_timestamp(self._mav, self._signing_clock)
        rx = self.receiver
        rx.begin()
        for _ in range(MAX_DATAGRAMS_PER_SERVICE):
            data = self.link.recv()
            if data is None:
                break
            accepted = rx.feed(data)
            if self._confirm_sender is not None:
                for msg in accepted:
                    if msg.get_srcSystem() in self.gcs_system_ids:
                        # a ground station's accepted frame: its sender may become the peer, before the
                        # frame is handled so that the answer (COMMAND_ACK...) goes there too
                        self._confirm_sender()
                        break
            for msg in accepted:
                self._handle(t_s, msg)
        self._send_events(t_s)
        self.missions.service(t_s)
        tm = self.telemetry
        tm.send_ctd_if_new(t_s)
        tm.send_on_change(t_s)
        tm.send_due_streams(t_s)
        self.standard.service(t_s)
        self.parameters.send_burst()
        self.logs.send_burst()
        if self._store is not None:
            self._persist_signing(t_s)

    def stream_hz(self, msg_id: int) -> float:
        """The current rate of a periodic stream [Hz] (0 off); KeyError for ids that are not streams."""
        return self.streams.hz(STREAM_OF_MSG[msg_id])

    # ------------------------------------------------------------------ dispatch
    def _for_us(self, msg: Any) -> bool:
        ok = msg.target_system in (0, self.system_id) and msg.target_component in (0, self.component_id)
        if not ok:
            self.counters.rx_not_for_us += 1
        return bool(ok)

    def _handle(self, t_s: float, msg: Any) -> None:
        # a live ground station (or another vehicle's relay); our own system id never gets here
        # (MavlinkReceiver)
        self.fw.inputs.t_ground_link_s = t_s
        kind = msg.get_type()
        if kind == "SET_MODE":  # the legacy message: target_system only, no component
            if msg.target_system in (0, self.system_id):
                self._save_now = True
                self._legacy_set_mode(t_s, msg)
            else:
                self.counters.rx_not_for_us += 1
            return
        if kind not in _ADDRESSED_TYPES or not self._for_us(msg):
            return
        if kind in _ACTING_TYPES:
            self._save_now = True
        if kind == "COMMAND_LONG" or kind == "COMMAND_INT":
            self._command(t_s, msg, kind == "COMMAND_INT")
        elif kind == "PARAM_REQUEST_LIST":
            self.parameters.request_list()
        elif kind == "PARAM_REQUEST_READ":
            self.parameters.read(msg)
        elif kind == "PARAM_SET":
            self.parameters.set(t_s, msg)
        elif kind == "LOG_REQUEST_LIST":
            self.logs.request_list()
        elif kind in MISSION_MESSAGE_TYPES:
            self.missions.handle(t_s, msg)
        elif kind == "LOG_REQUEST_DATA":
            self.logs.request_data(int(msg.id), int(msg.ofs), int(msg.count))
        else:  # LOG_REQUEST_END
            self.logs.request_end()

    # ------------------------------------------------------------------ commands
    def _command(self, t_s: float, msg: Any, is_int: bool) -> None:
        cmd = int(msg.command)
        c = self.counters
        spec = COMMANDS.get(cmd)
        if spec is None or cmd not in pm.ACCEPTED_COMMANDS:
            self._ack(msg, cmd, CommandResult.UNSUPPORTED)
            c.cmds_unsupported += 1
            return
        p = command_params(msg, is_int)
        reason = validate(spec, p)  # the one validator: no handler below sees NaN, inf or out of range
        if reason:
            c.cmds_invalid += 1
            result = CommandResult.DENIED
        elif cmd == _CMD_SET_MODE:
            result, reason = self._cmd_set_mode(t_s, int(p[0]), int(p[1]))
        elif cmd == _CMD_MISSION_START:
            result, reason = self._cmd_mission_start(t_s)
        elif cmd == _CMD_TERMINATE:
            if p[0] > 0.5:
                result = self.fw.command_abort(t_s)
            else:
                result, reason = CommandResult.DENIED, "abort needs param1 > 0.5"
        elif cmd == _CMD_SET_INTERVAL:
            result, reason = self._cmd_set_interval(int(p[0]), p[1])
        elif cmd == _CMD_ARM_DISARM:
            result, reason = self._cmd_arm_disarm(t_s, int(p[0]), int(p[1]))
            if result is not CommandResult.ACCEPTED and not reason:
                self._ack(msg, cmd, result)  # the PreArm STATUSTEXTs went out already
                c.cmds_denied += 1
                return
        elif cmd == _CMD_REQUEST_CAPABILITIES:  # p1 = 1 (validated): AUTOPILOT_VERSION after the ACK
            result, reason = CommandResult.ACCEPTED, ""
        elif cmd == _CMD_SET_MISSION_CURRENT:  # the same rules as the MISSION_SET_CURRENT message
            ok, reason = self.missions.set_current(t_s, int(p[0]))
            result = CommandResult.ACCEPTED if ok else CommandResult.DENIED
        elif cmd == _CMD_GET_HOME:
            result, reason = self._home_check()
            if result is not CommandResult.ACCEPTED:
                # no STATUSTEXT: MAVProxy asks every 2 s until the first fix, and the ACK says it all
                self._ack(msg, cmd, result)
                c.cmds_denied += 1
                return
        else:  # _CMD_REQUEST_MESSAGE: the ACK goes first, then the message
            result, reason = self._cmd_request_message_check(int(p[0]), p[1])
        self._ack(msg, cmd, result)
        if result is CommandResult.ACCEPTED:
            c.cmds_accepted += 1
            if cmd == _CMD_REQUEST_MESSAGE:
                self._send_requested(int(p[0]), p[1], t_s)
            elif cmd == _CMD_GET_HOME:
                self._send_home(t_s)
            elif cmd == _CMD_REQUEST_CAPABILITIES:
                self.standard.send_autopilot_version()
            elif cmd == _CMD_SET_MODE:
                self.standard.operator_set(int(p[1]))
            elif cmd == _CMD_SET_MISSION_CURRENT:
                self.statustext(Severity.INFO, reason)
        elif result is CommandResult.UNSUPPORTED:
            c.cmds_unsupported += 1
        else:
            c.cmds_denied += 1
            self.statustext(Severity.WARNING, reason or f"{spec.name}: {result.name}")
        if cmd == _CMD_SET_MISSION_CURRENT:  # the spec: MISSION_CURRENT whether or not the item changed
            self.telemetry.send_message_now(int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT), t_s)

    def _ack(self, msg: Any, cmd: int, result: CommandResult) -> None:
        self._mav.send(
            self._mav.command_ack_encode(
                cmd, int(result), 0, 0, int(msg.get_srcSystem()), int(msg.get_srcComponent())
            )
        )

    def _cmd_set_mode(self, t_s: float, base_mode: int, custom_mode: int) -> tuple[CommandResult, str]:
        if not base_mode & int(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED):
            return CommandResult.DENIED, "SET_MODE: param1 needs CUSTOM_MODE flag"
        target = DuvMode(custom_mode)  # the validator bounded it to the DuvMode range
        src = self.fw.mode
        result = self.fw.command_set_mode(t_s, target)
        if result is CommandResult.UNSUPPORTED:  # no table row: the command exists, the transition not
            result = CommandResult.DENIED
        return result, f"{target.name} from {src.name}: {result.name}"

    def _cmd_mission_start(self, t_s: float) -> tuple[CommandResult, str]:
        src = self.fw.mode
        result = self.fw.command_start_mission(t_s)
        if result is CommandResult.UNSUPPORTED:
            result = CommandResult.DENIED
        return result, f"MISSION_START in {src.name}: {result.name}"

    def _cmd_arm_disarm(self, t_s: float, arm: int, force_code: int) -> tuple[CommandResult, str]:
        """Arm (p1 1) or disarm (p1 0), forced when p2 is :data:`ARM_DISARM_FORCE`.

        A refused arm sends its "PreArm: ..." STATUSTEXTs here and returns an empty reason (the caller then
        only ACKs); any other refusal returns the one reason for the caller's STATUSTEXT.
        """
        if force_code not in (0, ARM_DISARM_FORCE):
            return CommandResult.DENIED, f"ARM_DISARM: p2 is 0 or {ARM_DISARM_FORCE} (force)"
        force = force_code == ARM_DISARM_FORCE
        fw = self.fw
        if arm == 0:
            result = fw.command_disarm(t_s, force=force)
            if result is CommandResult.UNSUPPORTED:
                result = CommandResult.DENIED
            return result, f"disarm in {fw.mode.name}: {result.name}"
        result = fw.command_arm(t_s, force=force)
        if result is CommandResult.UNSUPPORTED:
            result = CommandResult.DENIED
        if result is CommandResult.ACCEPTED:
            return result, ""
        failures = fw.prearm_failures()
        if not failures:
            return result, f"arm in {fw.mode.name}: {result.name}"
        for failure in failures:  # one per failed check, uncounted by the event rate limit (one request)
            self.statustext(Severity.CRITICAL, PREARM_PREFIX + failure)
        return result, ""

    def _cmd_set_interval(self, msg_id: int, interval_us: float) -> tuple[CommandResult, str]:
        i = STREAM_OF_MSG.get(msg_id)
        if i is None:
            return CommandResult.DENIED, f"msg {msg_id} has no settable rate"
        if interval_us == 0.0:
            hz = self.streams.default_hz(i)
        elif interval_us < 0.0:
            if interval_us != -1.0:
                return CommandResult.DENIED, "interval: -1 off, 0 default, > 0 us"
            if msg_id == _HEARTBEAT_ID:
                return CommandResult.DENIED, "HEARTBEAT cannot be turned off"
            hz = 0.0
        else:
            hz = 1e6 / interval_us
            if hz > MAX_STREAM_HZ:
                return CommandResult.DENIED, f"msg {msg_id}: max {MAX_STREAM_HZ:g} Hz"
        reason = self.streams.set_hz(i, hz)  # the stream table's floor and ceiling, as for files
        if reason:
            return CommandResult.DENIED, reason.replace("_hz: rate", "")
        return CommandResult.ACCEPTED, ""

    def _legacy_set_mode(self, t_s: float, msg: Any) -> None:
        """The SET_MODE message, handled as DO_SET_MODE (same validator, same table) and ACKed."""
        c = self.counters
        spec = COMMANDS[_CMD_SET_MODE]
        reason = validate(spec, (float(msg.base_mode), float(msg.custom_mode), 0.0, 0.0, 0.0, 0.0, 0.0))
        if reason:
            c.cmds_invalid += 1
            result = CommandResult.DENIED
        else:
            result, reason = self._cmd_set_mode(t_s, int(msg.base_mode), int(msg.custom_mode))
        self._ack(msg, _MSG_SET_MODE, result)
        if result is CommandResult.ACCEPTED:
            c.cmds_accepted += 1
            self.standard.operator_set(int(msg.custom_mode))
        else:
            c.cmds_denied += 1
            self.statustext(Severity.WARNING, reason)

    def _send_requested(self, msg_id: int, p2: float, t_s: float) -> None:
        """The message a REQUEST_MESSAGE asked for (checked by :meth:`_cmd_request_message_check`)."""
        std = self.standard
        if msg_id == _MSG_AVAILABLE_MODES:
            std.send_available(int(p2))  # checked finite and in range before the ACK
        elif msg_id == _MSG_CURRENT_MODE:
            std.send_current()
        elif msg_id == _MSG_AVAILABLE_MODES_MONITOR:
            std.send_monitor()
        elif msg_id == _MSG_AUTOPILOT_VERSION:
            std.send_autopilot_version()
        elif msg_id == _MSG_HOME_POSITION:
            self._send_home(t_s)
        else:
            self.telemetry.send_message_now(msg_id, t_s)

    def _cmd_request_message_check(self, msg_id: int, p2: float) -> tuple[CommandResult, str]:
        if msg_id in STREAM_OF_MSG:
            return CommandResult.ACCEPTED, ""
        if msg_id == _MSG_AVAILABLE_MODES:
            # param2: the mode index (1..N_MODES) or 0 for all (MAVLink's AVAILABLE_MODES definition)
            if not (math.isfinite(p2) and p2 == math.floor(p2) and 0 <= p2 <= N_MODES):
                return CommandResult.DENIED, f"REQUEST_MESSAGE: p2 mode_index not in [0,{N_MODES}]"
            return CommandResult.ACCEPTED, ""
        if msg_id in (_MSG_CURRENT_MODE, _MSG_AVAILABLE_MODES_MONITOR, _MSG_AUTOPILOT_VERSION):
            return CommandResult.ACCEPTED, ""
        if msg_id == _MSG_HOME_POSITION:
            return self._home_check()
        if msg_id == pm.MSG_ID_DUV_CTD_SAMPLE:
            if not self.telemetry.has_ctd:
                return CommandResult.DENIED, "no CTD sample yet"
            return CommandResult.ACCEPTED, ""
        return CommandResult.DENIED, f"cannot send msg {msg_id}"

    def _home_check(self) -> tuple[CommandResult, str]:
        """ACCEPTED once the home is known (the first accepted GPS fix), TEMPORARILY_REJECTED before."""
        if self.fw.estimator.home_lat_deg != self.fw.estimator.home_lat_deg:  # NaN: no fix yet
            return CommandResult.TEMPORARILY_REJECTED, "no home yet (no GPS fix)"
        return CommandResult.ACCEPTED, ""

    def _send_home(self, t_s: float) -> None:
        """HOME_POSITION now: the first accepted fix at the sea surface (altitude 0 m MSL).

        ``x, y, z`` are the home in the local NED frame, whose origin is the dead reckoning's (the last
        accepted fix, so they are 0 until the vehicle has had a second fix); ``q`` is the identity and the
        approach vector 0, as a surfaced hull launched from the water has no approach direction.
        """
        est = self.fw.estimator
        k = math.radians(EARTH_RADIUS_M)
        north = (est.home_lat_deg - est.ref_lat_deg) * k
        east = (est.home_lon_deg - est.ref_lon_deg) * k * math.cos(math.radians(est.ref_lat_deg))
        self._mav.send(
            self._mav.home_position_encode(
                round(est.home_lat_deg * 1e7),
                round(est.home_lon_deg * 1e7),
                0,
                north,
                east,
                0.0,
                (1.0, 0.0, 0.0, 0.0),
                0.0,
                0.0,
                0.0,
                max(0, round((t_s - self.t_boot_s) * 1e6)),
            )
        )

    # ------------------------------------------------------------------ signing persistence
    def _persist_signing(self, t_s: float) -> None:
        assert self._store is not None
        stamps = self._mav.signing.stream_timestamps
        periodic = t_s - self._t_saved_s >= SIGNING_SAVE_PERIOD_S and stamps != self._saved_stamps
        if not (self._save_now or periodic):
            return
        if self._store.save(self._mav.signing.timestamp, stamps):
            self.counters.signing_saves += 1
        self._saved_stamps = dict(stamps)
        self._t_saved_s = t_s
        self._save_now = False

    # ------------------------------------------------------------------ event-driven messages
    def statustext(self, severity: Severity | int, text: str) -> None:
        """Send ``text`` now: one STATUSTEXT up to 50 characters, else chunks (MAVLink 2 id, chunk_seq).

        A text of up to :data:`STATUSTEXT_MAX_CHARS` goes as one message with ``id`` 0 ("the only chunk",
        as the spec says). A longer one goes in 50-character chunks sharing a non-zero ``id``, ``chunk_seq``
        0, 1, ...; the last chunk is shorter than 50 (NUL-terminated on the wire), so a text of an exact
        multiple of 50 characters ends with an empty chunk. Cut at :data:`STATUSTEXT_MAX_CHUNKS` chunks.
        """
        raw = text.encode("ascii", "replace")
        sev = int(severity)
        n = STATUSTEXT_MAX_CHARS
        if len(raw) <= n:
            self._mav.send(self._mav.statustext_encode(sev, raw, 0, 0))
            return
        raw = raw[: n * STATUSTEXT_MAX_CHUNKS - 1]  # room for the terminating (shorter) chunk
        self._text_id = self._text_id % 65535 + 1
        for seq in range(len(raw) // n + 1):
            self._mav.send(self._mav.statustext_encode(sev, raw[seq * n : (seq + 1) * n], self._text_id, seq))

    def _send_events(self, t_s: float) -> None:
        """New core events as STATUSTEXT, through a token bucket so an event storm cannot flood the link.

        Everything stays in the onboard log; what the bucket holds back is counted and summarised in one
        STATUSTEXT as soon as there is room again.
        """
        dt = t_s - self._text_t_s
        self._text_t_s = t_s
        if dt > 0.0:
            self._text_tokens = min(STATUSTEXT_BURST, self._text_tokens + dt * STATUSTEXT_PER_S)
        ev = self.fw.events
        cursor = self._event_cursor
        c = self.counters
        if ev.total != cursor:
            oldest = ev.total - ev.count
            if cursor < oldest:
                c.events_missed += oldest - cursor
            for _t, event_id, a0, a1 in ev.since(cursor):
                if self._text_tokens >= 1.0:
                    self._text_tokens -= 1.0
                    self.statustext(event_severity(event_id), event_text(event_id, a0, a1))
                else:
                    c.events_suppressed += 1
                    self._text_held += 1
            self._event_cursor = ev.total
        if self._text_held and self._text_tokens >= 1.0:
            self._text_tokens -= 1.0
            self.statustext(Severity.WARNING, f"{self._text_held} events not sent (rate limit)")
            self._text_held = 0


assert len(STREAMS) == len(StreamRates.__dataclass_fields__)

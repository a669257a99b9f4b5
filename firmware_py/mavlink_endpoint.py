"""The vehicle's MAVLink endpoint: telemetry streams, commands, parameters and signing over a :class:`Link`.

A thin shell around :class:`~firmware_py.flight.FlightSoftware` (the pure core): the firmware process calls
:meth:`MavlinkEndpoint.service` (every control tick is fine); it reads what arrived, handles it, and sends
what is due, all against the time it is given (simulated in lockstep, monotonic on the bench), never its own
clock.
It runs at telemetry rates, so unlike the core it may allocate (message objects, text).

The contract is docs/protocol_mavlink.md (messages, rates, commands); what this module adds is in
docs/firmware_mavlink.md. In short:

* HEARTBEAT (``MAV_TYPE_SUBMARINE``, ``custom_mode`` = :class:`~protocol.enums.DuvMode`) and the telemetry
  streams at :class:`StreamRates`; ``MAV_CMD_SET_MESSAGE_INTERVAL`` changes a rate at run time.
  DUV_CTD_SAMPLE for every new CTD sample, STATUSTEXT for every new core event; MISSION_CURRENT and
  DUV_MODE_DETAIL also on change.
* COMMAND_LONG for the commands in :data:`protocol.mavlink.ACCEPTED_COMMANDS`, each answered by COMMAND_ACK
  (MAV_RESULT = the core's :class:`~firmware_py.results.CommandResult`); a refusal also gets a STATUSTEXT
  saying why; anything else is ``MAV_RESULT_UNSUPPORTED``.
* The parameter protocol over :class:`~firmware_py.params.ParamStore` (index = schema order).
* With a key every incoming message must be validly signed (nothing is exempt); outgoing ones are signed.
* Any valid message from another system refreshes ``fw.inputs.t_ground_link_s`` (the link-lost failsafe).
* The science log (the onboard log file, given as ``log_source``) is served with the common LOG_* protocol:
  LOG_REQUEST_LIST -> LOG_ENTRY + DUV_LOG_SUMMARY (size, CRC-32), LOG_REQUEST_DATA -> LOG_DATA chunks,
  paced at :data:`LOG_CHUNKS_PER_SERVICE` per service call; the ground re-requests what it missed.

Wire input never raises: bad frames are dropped and counted in :class:`EndpointCounters`.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any, Final

import numpy as np

import protocol.mavlink as pm
from firmware_py.events import event_severity, event_text
from firmware_py.flight import FlightSoftware
from firmware_py.onboard_log import RecordType, read_records
from firmware_py.results import CommandResult
from firmware_py.udp_link import Link
from protocol.enums import Actuator, DuvMode, Fault, Severity
from protocol.errors import ConfigError
from protocol.mavlink.signing import (
    SigningClock,
    configure_signing,
    install_signature_check,
    refresh_timestamp,
)

_mod = pm.mavlink_module()

#: Highest telemetry rate a stream may be set to [Hz] (the ground link is a radio modem at best).
MAX_STREAM_HZ: Final[float] = 50.0
#: STATUSTEXT carries at most this many characters.
STATUSTEXT_MAX_CHARS: Final[int] = 50
#: Event STATUSTEXT rate limit: a token bucket of this many messages, refilled at this rate [1/s]. Command
#: refusals bypass it (one per ground request).
STATUSTEXT_BURST: Final[float] = 10.0
STATUSTEXT_PER_S: Final[float] = 2.0
#: Datagrams read per :meth:`MavlinkEndpoint.service` call at most (bounds the work of one call).
MAX_DATAGRAMS_PER_SERVICE: Final[int] = 64
#: PARAM_VALUE messages sent per service call while answering PARAM_REQUEST_LIST (paces the burst).
PARAMS_PER_SERVICE: Final[int] = 10
#: LOG_DATA chunks sent per service call while answering LOG_REQUEST_DATA (90 bytes each: 9 kB/s at 10 Hz).
LOG_CHUNKS_PER_SERVICE: Final[int] = 10
#: LOG_DATA payload size [bytes] (MAVLink common.xml).
LOG_CHUNK_BYTES: Final[int] = 90
#: The one log the vehicle offers: the whole onboard log (append-only, so a later snapshot extends it).
SCIENCE_LOG_ID: Final[int] = 1
#: Sea-level atmospheric pressure [dbar]: absolute = sea pressure + this.
ATM_DBAR: Final[float] = 10.1325
#: MAVLink "unknown" markers.
INT32_UNKNOWN: Final[int] = 2**31 - 1
UINT16_UNKNOWN: Final[int] = 65535
_J_PER_WH: Final[float] = 3600.0
_TIME_EPS_S: Final[float] = 1e-9  # simulated times like k * 0.1 must not miss a due message by rounding

_DIVE_MODES: Final[frozenset[DuvMode]] = frozenset(
    {
        DuvMode.ARGO_DESCENT,
        DuvMode.ARGO_PARK,
        DuvMode.ARGO_ASCENT,
        DuvMode.TO_GLIDE,
        DuvMode.GLIDE_DOWN,
        DuvMode.GLIDE_UP,
        DuvMode.TO_ARGO,
    }
)


@dataclass(frozen=True)
class StreamRates:
    """Rates of the periodic telemetry streams [Hz]; 0 turns a stream off (HEARTBEAT cannot be off).

    Defaults are docs/protocol_mavlink.md's. Validated on construction (ConfigError naming the field).
    """

    heartbeat_hz: float = 1.0
    attitude_hz: float = 4.0
    global_position_int_hz: float = 1.0
    scaled_pressure_hz: float = 1.0
    sys_status_hz: float = 1.0
    battery_status_hz: float = 0.2
    mission_current_hz: float = 1.0
    duv_mode_detail_hz: float = 1.0
    duv_actuator_state_hz: float = 1.0
    duv_sched_stats_hz: float = 0.2

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ConfigError("StreamRates", f.name, f"must be a number of Hz (got {value!r})")
            lo = 0.01 if f.name == "heartbeat_hz" else 0.0
            if not lo <= value <= MAX_STREAM_HZ:
                raise ConfigError(
                    "StreamRates", f.name, f"must be in [{lo:g}, {MAX_STREAM_HZ:g}] Hz (got {value!r})"
                )

    @classmethod
    def from_mapping(cls, data: Mapping[str, object], source: str) -> StreamRates:
        """From a parsed table (e.g. a TOML ``[mavlink.rates]``): unknown keys are a ConfigError."""
        names = [f.name for f in fields(cls)]
        for key in data:
            if key not in names:
                raise ConfigError(source, str(key), f"unknown stream; allowed: {', '.join(names)}")
        try:
            return cls(**data)  # type: ignore[arg-type]
        except ConfigError as exc:
            raise ConfigError(source, exc.field, exc.allowed) from None


# Periodic streams: (StreamRates field, MAVLink message id), in the order they are sent when due together.
_STREAMS: Final[tuple[tuple[str, int], ...]] = (
    ("heartbeat_hz", int(_mod.MAVLINK_MSG_ID_HEARTBEAT)),
    ("attitude_hz", int(_mod.MAVLINK_MSG_ID_ATTITUDE)),
    ("global_position_int_hz", int(_mod.MAVLINK_MSG_ID_GLOBAL_POSITION_INT)),
    ("scaled_pressure_hz", int(_mod.MAVLINK_MSG_ID_SCALED_PRESSURE)),
    ("sys_status_hz", int(_mod.MAVLINK_MSG_ID_SYS_STATUS)),
    ("battery_status_hz", int(_mod.MAVLINK_MSG_ID_BATTERY_STATUS)),
    ("mission_current_hz", int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT)),
    ("duv_mode_detail_hz", pm.MSG_ID_DUV_MODE_DETAIL),
    ("duv_actuator_state_hz", pm.MSG_ID_DUV_ACTUATOR_STATE),
    ("duv_sched_stats_hz", pm.MSG_ID_DUV_SCHED_STATS),
)
_STREAM_OF_MSG: Final[dict[int, int]] = {msg_id: i for i, (_, msg_id) in enumerate(_STREAMS)}
_HEARTBEAT_ID: Final[int] = int(_mod.MAVLINK_MSG_ID_HEARTBEAT)
#: Incoming messages the endpoint acts on (all carry target_system / target_component).
_ADDRESSED_TYPES: Final[frozenset[str]] = frozenset(
    {
        "COMMAND_LONG",
        "PARAM_REQUEST_LIST",
        "PARAM_REQUEST_READ",
        "PARAM_SET",
        "LOG_REQUEST_LIST",
        "LOG_REQUEST_DATA",
        "LOG_REQUEST_END",
    }
)

_CMD_SET_MODE: Final[int] = int(_mod.MAV_CMD_DO_SET_MODE)
_CMD_MISSION_START: Final[int] = int(_mod.MAV_CMD_MISSION_START)
_CMD_TERMINATE: Final[int] = int(_mod.MAV_CMD_DO_FLIGHTTERMINATION)
_CMD_SET_INTERVAL: Final[int] = int(_mod.MAV_CMD_SET_MESSAGE_INTERVAL)
_CMD_REQUEST_MESSAGE: Final[int] = int(_mod.MAV_CMD_REQUEST_MESSAGE)
_CMD_NAMES: Final[dict[int, str]] = {
    _CMD_SET_MODE: "SET_MODE",
    _CMD_MISSION_START: "MISSION_START",
    _CMD_TERMINATE: "TERMINATION",
    _CMD_SET_INTERVAL: "SET_MSG_INTERVAL",
    _CMD_REQUEST_MESSAGE: "REQUEST_MESSAGE",
}

_BIT_BUOYANCY: Final[int] = 1 << Actuator.BUOYANCY
_BIT_SHIFTER: Final[int] = 1 << Actuator.SHIFTER
_BIT_ROTATOR: Final[int] = 1 << Actuator.ROTATOR

_SENSOR_BITS: Final[int] = int(
    _mod.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | _mod.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | _mod.MAV_SYS_STATUS_AHRS
    | _mod.MAV_SYS_STATUS_SENSOR_GPS
)


class EndpointCounters:
    """What the endpoint received, rejected and sent (since construction)."""

    __slots__ = (
        "rx_ok",
        "rx_bad_crc",
        "rx_bad_signature",
        "rx_unsigned_rejected",
        "rx_bad_other",
        "rx_not_for_us",
        "cmds_accepted",
        "cmds_denied",
        "cmds_unsupported",
        "params_set",
        "params_rejected",
        "tx_messages",
        "tx_bytes",
        "events_missed",
        "events_suppressed",
        "log_chunks_sent",
    )

    rx_ok: int  # valid messages (signature checked when a key is set)
    rx_bad_crc: int  # frame CRC wrong (corruption on the link)
    rx_bad_signature: int  # signed, but the signature, key or timestamp (replay) is wrong
    rx_unsigned_rejected: int  # unsigned while a key is set
    rx_bad_other: int  # garbage between frames, bad lengths, unknown ids
    rx_not_for_us: int  # COMMAND_LONG / PARAM_* addressed to another system or component
    cmds_accepted: int
    cmds_denied: int  # answered with anything but ACCEPTED or UNSUPPORTED
    cmds_unsupported: int
    params_set: int
    params_rejected: int
    tx_messages: int
    tx_bytes: int
    events_missed: int  # core events overwritten in the ring before the endpoint could send them
    events_suppressed: int  # core events not sent as STATUSTEXT by the rate limit (still in the onboard log)
    log_chunks_sent: int  # LOG_DATA messages sent

    def __init__(self) -> None:
        for name in self.__slots__:
            setattr(self, name, 0)

    def as_dict(self) -> dict[str, int]:
        """Name -> count (for logs, summaries and tests)."""
        return {name: int(getattr(self, name)) for name in self.__slots__}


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


def _float32_as_typed(value: float) -> float:
    """The decimal the operator most likely typed for a float32 on the wire (0.1f -> 0.1, not 0.10000000149).

    Without this a value at a schema bound (e.g. 0.171) arrives just above it and would be refused.
    """
    return float(str(np.float32(value)))


def _deg_e7(deg: float) -> int:
    return INT32_UNKNOWN if deg != deg else round(deg * 1e7)


def _clamp_int(x: float, lo: int, hi: int) -> int:
    if x != x:
        return 0
    return lo if x < lo else (hi if x > hi else round(x))


class MavlinkEndpoint:
    """The vehicle side of the ground link; see the module docstring.

    ``fw``: the flight software core. ``link``: any :class:`~firmware_py.udp_link.Link`. ``key``: a 32-byte
    signing key (None: unsigned operation). ``link_id``: the signing link id
    (:class:`~protocol.mavlink.signing.LinkId`). ``clock_unix_s``: Unix seconds for signing timestamps only
    (default ``time.time``; inject simulated time plus an epoch in the harness). ``t_boot_s``: the ``t_s``
    of boot, so ``time_boot_ms`` = ``t_s - t_boot_s``. ``log_source``: returns the onboard log's bytes so far
    (e.g. ``Path(p).read_bytes``); None: no log is offered (LOG_ENTRY with ``num_logs`` 0).
    """

    def __init__(
        self,
        fw: FlightSoftware,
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
    ) -> None:
        if not 1 <= system_id <= 255:
            raise ConfigError("MavlinkEndpoint", "system_id", f"must be in [1, 255] (got {system_id})")
        if not 1 <= component_id <= 255:
            raise ConfigError("MavlinkEndpoint", "component_id", f"must be in [1, 255] (got {component_id})")
        self.fw = fw
        self.link = link
        self.system_id = system_id
        self.component_id = component_id
        self.counters = EndpointCounters()
        self.rates = rates if rates is not None else StreamRates()
        self.t_boot_s = t_boot_s
        self._mav = pm.new_mavlink(system_id, component_id)
        self._mav.file = _LinkWriter(link, self.counters)
        self._signing_clock: SigningClock | None = None
        self.signed = key is not None
        if key is not None:
            self._signing_clock = SigningClock(clock_unix_s if clock_unix_s is not None else time.time)
            # nothing is exempt from signing: commands and parameters above all (docs/firmware_mavlink.md)
            configure_signing(self._mav, key, link_id, self._signing_clock, allow_unsigned_ids=())
            install_signature_check(self._mav)
        n = len(_STREAMS)
        self._period_s = [0.0] * n  # 0: off
        self._next_due_s = [math.nan] * n  # NaN: send at the next service call
        for i in range(n):
            self._apply_rate(i, self._default_hz(i))
        self._event_cursor = 0
        self._last_ctd_t = math.nan
        self._last_ctd: tuple[float, ...] | None = None
        self.ctd_seq = 0
        self._last_mode = -1
        self._last_leg = -1
        self._last_mission_state = -1
        self._param_defs = tuple(fw.params.defs.values())  # index = schema order (fixed at build time)
        self._param_next = -1  # index of the next PARAM_VALUE of a PARAM_REQUEST_LIST answer, -1 idle
        self._batt_wh0 = math.nan
        self._now_s = t_boot_s
        self._seen_badsig = 0
        self._text_tokens = STATUSTEXT_BURST
        self._text_t_s = t_boot_s
        self._text_held = 0
        self.log_source = log_source
        self._log = b""  # the snapshot being served (taken at LOG_REQUEST_LIST)
        self._log_next = -1  # offset of the next LOG_DATA, -1 idle
        self._log_end = 0

    # ------------------------------------------------------------------ the one entry point
    def service(self, t_s: float) -> None:
        """Receive and handle everything that arrived, then send what is due at ``t_s``."""
        self._now_s = t_s
        if self._signing_clock is not None:
            refresh_timestamp(self._mav, self._signing_clock)
        for _ in range(MAX_DATAGRAMS_PER_SERVICE):
            data = self.link.recv()
            if data is None:
                break
            self._receive(t_s, data)
        self._send_events(t_s)
        self._send_ctd_if_new(t_s)
        self._send_on_change(t_s)
        self._send_due_streams(t_s)
        self._send_param_burst()
        self._send_log_burst()

    def stream_hz(self, msg_id: int) -> float:
        """The current rate of a periodic stream [Hz] (0 off); KeyError for ids that are not streams."""
        period = self._period_s[_STREAM_OF_MSG[msg_id]]
        return 0.0 if period == 0.0 else 1.0 / period

    # ------------------------------------------------------------------ receiving
    def _receive(self, t_s: float, data: bytes) -> None:
        mav = self._mav
        sig = mav.signing
        c = self.counters
        self._seen_badsig = sig.badsig_count
        msg: Any = mav.parse_char(data)
        while msg is not None:
            if msg.get_type() == "BAD_DATA":
                reason = str(msg.reason)
                if reason.startswith("invalid MAVLink CRC"):
                    c.rx_bad_crc += 1
                elif reason == "Invalid signature":
                    # pymavlink counts a signed-but-wrong frame in badsig_count; an unsigned one only in
                    # reject_count: the difference tells them apart
                    if sig.badsig_count > self._seen_badsig:
                        c.rx_bad_signature += 1
                    else:
                        c.rx_unsigned_rejected += 1
                else:
                    c.rx_bad_other += 1
            else:
                c.rx_ok += 1
                self._handle(t_s, msg)
            self._seen_badsig = sig.badsig_count
            msg = mav.parse_char(b"")

    def _for_us(self, msg: Any) -> bool:
        ok = msg.target_system in (0, self.system_id) and msg.target_component in (0, self.component_id)
        if not ok:
            self.counters.rx_not_for_us += 1
        return bool(ok)

    def _handle(self, t_s: float, msg: Any) -> None:
        if msg.get_srcSystem() != self.system_id:
            self.fw.inputs.t_ground_link_s = t_s  # a live ground station (or another vehicle's relay)
        kind = msg.get_type()
        if kind not in _ADDRESSED_TYPES or not self._for_us(msg):
            return
        if kind == "COMMAND_LONG":
            self._command(t_s, msg)
        elif kind == "PARAM_REQUEST_LIST":
            self._param_next = 0
        elif kind == "PARAM_REQUEST_READ":
            self._param_read(msg)
        elif kind == "PARAM_SET":
            self._param_set(t_s, msg)
        elif kind == "LOG_REQUEST_LIST":
            self._log_list()
        elif kind == "LOG_REQUEST_DATA":
            self._log_request(int(msg.id), int(msg.ofs), int(msg.count))
        else:  # LOG_REQUEST_END
            self._log_next = -1

    # ------------------------------------------------------------------ commands
    def _command(self, t_s: float, msg: Any) -> None:
        cmd = int(msg.command)
        reason = ""
        if cmd not in pm.ACCEPTED_COMMANDS:
            result = CommandResult.UNSUPPORTED
            reason = f"command {cmd} unsupported"
        elif cmd == _CMD_SET_MODE:
            result, reason = self._cmd_set_mode(t_s, msg.param1, msg.param2)
        elif cmd == _CMD_MISSION_START:
            result, reason = self._cmd_mission_start(t_s, msg.param1, msg.param2)
        elif cmd == _CMD_TERMINATE:
            if msg.param1 > 0.5:
                result = self.fw.command_abort(t_s)
            else:
                result, reason = CommandResult.DENIED, "abort needs param1 > 0.5"
        elif cmd == _CMD_SET_INTERVAL:
            result, reason = self._cmd_set_interval(msg.param1, msg.param2)
        else:  # _CMD_REQUEST_MESSAGE: the ACK goes first, then the message
            result, reason = self._cmd_request_message_check(msg.param1)
        self._ack(msg, cmd, result)
        c = self.counters
        if result is CommandResult.ACCEPTED:
            c.cmds_accepted += 1
            if cmd == _CMD_REQUEST_MESSAGE:
                self._send_message_now(int(msg.param1), t_s)
        elif result is CommandResult.UNSUPPORTED:
            c.cmds_unsupported += 1
        else:
            c.cmds_denied += 1
            self.statustext(Severity.WARNING, reason or f"{_CMD_NAMES[cmd]}: {result.name}")

    def _ack(self, msg: Any, cmd: int, result: CommandResult) -> None:
        self._mav.send(
            self._mav.command_ack_encode(
                cmd, int(result), 0, 0, int(msg.get_srcSystem()), int(msg.get_srcComponent())
            )
        )

    def _cmd_set_mode(self, t_s: float, p1: float, p2: float) -> tuple[CommandResult, str]:
        if not int(p1) & int(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED):
            return CommandResult.DENIED, "SET_MODE: param1 needs CUSTOM_MODE flag"
        if p2 != p2 or p2 != int(p2) or not 0 <= p2 < len(DuvMode):
            return CommandResult.DENIED, f"SET_MODE: no mode {p2:g}"
        target = DuvMode(int(p2))
        src = self.fw.mode
        result = self.fw.command_set_mode(t_s, target)
        if result is CommandResult.UNSUPPORTED:  # no table row: the command exists, the transition not
            result = CommandResult.DENIED
        return result, f"{target.name} from {src.name}: {result.name}"

    def _cmd_mission_start(self, t_s: float, p1: float, p2: float) -> tuple[CommandResult, str]:
        if p1 != 0.0 or p2 != 0.0:
            return CommandResult.DENIED, "MISSION_START: only all legs (0, 0)"
        src = self.fw.mode
        result = self.fw.command_start_mission(t_s)
        if result is CommandResult.UNSUPPORTED:
            result = CommandResult.DENIED
        return result, f"MISSION_START in {src.name}: {result.name}"

    def _cmd_set_interval(self, p1: float, p2: float) -> tuple[CommandResult, str]:
        msg_id = int(p1) if p1 == p1 else -1
        i = _STREAM_OF_MSG.get(msg_id)
        if i is None:
            return CommandResult.DENIED, f"msg {msg_id} has no settable rate"
        if p2 != p2:
            return CommandResult.DENIED, "interval is NaN"
        if p2 == 0.0:
            hz = self._default_hz(i)
        elif p2 < 0.0:
            if msg_id == _HEARTBEAT_ID:
                return CommandResult.DENIED, "HEARTBEAT cannot be turned off"
            hz = 0.0
        else:
            hz = 1e6 / p2
            if hz > MAX_STREAM_HZ:
                return CommandResult.DENIED, f"msg {msg_id}: max {MAX_STREAM_HZ:g} Hz"
        self._apply_rate(i, hz)
        return CommandResult.ACCEPTED, ""

    def _cmd_request_message_check(self, p1: float) -> tuple[CommandResult, str]:
        msg_id = int(p1) if p1 == p1 else -1
        if msg_id in _STREAM_OF_MSG:
            return CommandResult.ACCEPTED, ""
        if msg_id == pm.MSG_ID_DUV_CTD_SAMPLE:
            if self._last_ctd is None:
                return CommandResult.DENIED, "no CTD sample yet"
            return CommandResult.ACCEPTED, ""
        return CommandResult.DENIED, f"cannot send msg {msg_id}"

    # ------------------------------------------------------------------ parameters
    def _param_value(self, index: int) -> None:
        params = self.fw.params
        d = self._param_defs[index]
        ptype = _mod.MAV_PARAM_TYPE_INT32 if d.type is int else _mod.MAV_PARAM_TYPE_REAL32
        self._mav.send(
            self._mav.param_value_encode(
                d.name.encode("ascii"), float(params.get(d.name)), int(ptype), len(params.defs), index
            )
        )

    def _send_param_burst(self) -> None:
        i = self._param_next
        if i < 0:
            return
        n = len(self.fw.params.defs)
        end = min(n, i + PARAMS_PER_SERVICE)
        for k in range(i, end):
            self._param_value(k)
        self._param_next = -1 if end >= n else end

    def _param_read(self, msg: Any) -> None:
        params = self.fw.params
        index = int(msg.param_index)
        if index >= 0:
            if index < len(params.defs):
                self._param_value(index)
            else:
                self.statustext(Severity.WARNING, f"no parameter index {index}")
            return
        name = str(msg.param_id)
        if name in params.index:
            self._param_value(params.index[name])
        else:
            self.statustext(Severity.WARNING, f"unknown parameter {name}")

    def _param_set(self, t_s: float, msg: Any) -> None:
        params = self.fw.params
        name = str(msg.param_id)
        c = self.counters
        if name not in params.index:
            c.params_rejected += 1
            self.statustext(Severity.WARNING, f"unknown parameter {name}")
            return
        value = _float32_as_typed(float(msg.param_value))
        result = self.fw.set_param(t_s, name, value)
        if result is CommandResult.ACCEPTED:
            c.params_set += 1
        else:
            c.params_rejected += 1
            d = params.defs[name]
            self.statustext(Severity.WARNING, f"{name}={value:g} rejected: [{d.min:g}, {d.max:g}]")
        self._param_value(params.index[name])  # the value now in force (unchanged when rejected)

    # ------------------------------------------------------------------ science log (LOG_* protocol)
    def _log_snapshot(self) -> None:
        if self.log_source is None:
            return
        try:
            data = self.log_source()
        except OSError:
            return  # keep the previous snapshot; the ground asks again
        if len(data) >= len(self._log):  # append-only: a later snapshot extends the earlier one
            self._log = bytes(data)

    def _log_list(self) -> None:
        mav = self._mav
        if self.log_source is None:
            mav.send(mav.log_entry_encode(0, 0, 0, 0, 0))
            return
        self._log_snapshot()
        data = self._log
        size = len(data)
        samples = sum(1 for r in read_records(data)[0] if r.type is RecordType.CTD)
        mav.send(mav.log_entry_encode(SCIENCE_LOG_ID, 1, SCIENCE_LOG_ID, 0, size))
        mav.send(
            mav.duv_log_summary_encode(
                SCIENCE_LOG_ID, size, zlib.crc32(data), samples, 1 if samples else 0, samples
            )
        )

    def _log_request(self, log_id: int, ofs: int, count: int) -> None:
        if log_id != SCIENCE_LOG_ID or self.log_source is None:
            return
        if not self._log:
            self._log_snapshot()
        size = len(self._log)
        if ofs >= size:  # past the end: one empty chunk says so
            self._mav.send(self._mav.log_data_encode(log_id, ofs, 0, bytes(LOG_CHUNK_BYTES)))
            self._log_next = -1
            return
        self._log_next = ofs  # a new request replaces the one in progress (ArduPilot does the same)
        self._log_end = min(size, ofs + count)

    def _send_log_burst(self) -> None:
        ofs = self._log_next
        if ofs < 0:
            return
        data = self._log
        mav = self._mav
        end = self._log_end
        for _ in range(LOG_CHUNKS_PER_SERVICE):
            chunk = data[ofs : min(end, ofs + LOG_CHUNK_BYTES)]
            n = len(chunk)
            mav.send(mav.log_data_encode(SCIENCE_LOG_ID, ofs, n, chunk + bytes(LOG_CHUNK_BYTES - n)))
            self.counters.log_chunks_sent += 1
            ofs += n
            if ofs >= end:
                self._log_next = -1
                return
        self._log_next = ofs

    # ------------------------------------------------------------------ event-driven messages
    def statustext(self, severity: Severity | int, text: str) -> None:
        """Send one STATUSTEXT now (text cut to 50 characters)."""
        raw = text.encode("ascii", "replace")[:STATUSTEXT_MAX_CHARS]
        self._mav.send(self._mav.statustext_encode(int(severity), raw))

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

    def _send_ctd_if_new(self, t_s: float) -> None:
        si = self.fw.inputs
        t = si.t_ctd_s
        if t != t or t == self._last_ctd_t:
            return
        self._last_ctd_t = t
        est = self.fw.estimator
        self._last_ctd = (t, si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, est.nav.depth_m)
        self.ctd_seq += 1
        self._send_ctd()

    def _send_ctd(self) -> None:
        assert self._last_ctd is not None
        t, cond, temp, pres, depth = self._last_ctd
        est = self.fw.estimator
        by_gps = est.at_surface and est.has_fix and self.fw.inputs.gps_fix > 0.0
        self._mav.send(
            self._mav.duv_ctd_sample_encode(
                self._boot_ms(t),
                self.ctd_seq,
                cond,
                temp,
                pres,
                depth,
                _deg_e7(est.lat_deg),
                _deg_e7(est.lon_deg),
                0 if by_gps else 1,
            )
        )

    def _mission_state(self) -> int:
        seq = self.fw.sequencer
        if self.fw.mission is None or seq.n_legs == 0:
            return int(_mod.MISSION_STATE_NO_MISSION)
        if seq.done:
            return int(_mod.MISSION_STATE_COMPLETE)
        if seq.started:
            return int(_mod.MISSION_STATE_ACTIVE)
        return int(_mod.MISSION_STATE_NOT_STARTED)

    def _send_on_change(self, t_s: float) -> None:
        mode = int(self.fw.mode)
        if mode != self._last_mode:
            if self._last_mode >= 0:  # the first report is the periodic one
                self._send_stream(_STREAM_OF_MSG[pm.MSG_ID_DUV_MODE_DETAIL], t_s)
            self._last_mode = mode
        leg = self.fw.sequencer.leg_index
        state = self._mission_state()
        if leg != self._last_leg or state != self._last_mission_state:
            if self._last_leg >= 0:
                self._send_stream(_STREAM_OF_MSG[int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT)], t_s)
            self._last_leg = leg
            self._last_mission_state = state

    # ------------------------------------------------------------------ periodic streams
    def _default_hz(self, i: int) -> float:
        return float(getattr(self.rates, _STREAMS[i][0]))

    def _apply_rate(self, i: int, hz: float) -> None:
        self._period_s[i] = 0.0 if hz <= 0.0 else 1.0 / hz
        self._next_due_s[i] = math.nan  # (re)start the stream at the next service call

    def _send_due_streams(self, t_s: float) -> None:
        for i in range(len(_STREAMS)):
            period = self._period_s[i]
            if period == 0.0:
                continue
            due = self._next_due_s[i]
            if due == due and t_s + _TIME_EPS_S < due:
                continue
            self._send_stream(i, t_s)
            # fixed cadence (no drift); after a stall, restart from now rather than send a burst
            nxt = t_s + period if due != due else due + period
            if nxt + _TIME_EPS_S <= t_s:
                nxt = t_s + period
            self._next_due_s[i] = nxt

    def _send_message_now(self, msg_id: int, t_s: float) -> None:
        if msg_id == pm.MSG_ID_DUV_CTD_SAMPLE:
            self._send_ctd()
        else:
            self._send_stream(_STREAM_OF_MSG[msg_id], t_s)

    def _boot_ms(self, t_s: float) -> int:
        ms = (t_s - self.t_boot_s) * 1000.0
        return 0 if ms != ms or ms < 0.0 else int(ms) % (1 << 32)

    def _send_stream(self, i: int, t_s: float) -> None:
        msg_id = _STREAMS[i][1]
        mav = self._mav
        fw = self.fw
        ms = self._boot_ms(t_s)
        if msg_id == _HEARTBEAT_ID:
            mav.send(
                mav.heartbeat_encode(
                    pm.DUV_MAV_TYPE,
                    pm.DUV_MAV_AUTOPILOT,
                    int(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED),
                    int(fw.mode),
                    self._system_status(),
                )
            )
        elif msg_id == _mod.MAVLINK_MSG_ID_ATTITUDE:
            nav = fw.nav
            mav.send(mav.attitude_encode(ms, nav.phi, nav.theta, nav.psi, nav.p, nav.q, nav.r))
        elif msg_id == _mod.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            self._send_global_position(ms)
        elif msg_id == _mod.MAVLINK_MSG_ID_SCALED_PRESSURE:
            si = fw.inputs
            p = si.pressure_dbar
            hpa_abs = (p + ATM_DBAR) * 100.0 if p == p else 0.0
            hpa_sea = p * 100.0 if p == p else 0.0
            mav.send(
                mav.scaled_pressure_encode(
                    ms, hpa_abs, hpa_sea, _clamp_int(si.ctd_temp_c * 100.0, -32768, 32767)
                )
            )
        elif msg_id == _mod.MAVLINK_MSG_ID_SYS_STATUS:
            self._send_sys_status()
        elif msg_id == _mod.MAVLINK_MSG_ID_BATTERY_STATUS:
            self._send_battery_status()
        elif msg_id == _mod.MAVLINK_MSG_ID_MISSION_CURRENT:
            seq = fw.sequencer
            mav.send(mav.mission_current_encode(seq.leg_index, seq.n_legs, self._mission_state()))
        elif msg_id == pm.MSG_ID_DUV_MODE_DETAIL:
            self._send_mode_detail(t_s, ms)
        elif msg_id == pm.MSG_ID_DUV_ACTUATOR_STATE:
            self._send_actuator_state(ms)
        else:  # DUV_SCHED_STATS
            g = fw.ctl_group
            mav.send(
                mav.duv_sched_stats_encode(
                    ms,
                    g.runs % (1 << 32),
                    g.overruns % (1 << 32),
                    _clamp_int(g.max_jitter_us, 0, 2**32 - 1),
                    _clamp_int(g.max_exec_us, 0, 2**32 - 1),
                    _clamp_int(fw.sched_prm.SCH_CTL_PER_S * 1e6, 0, 2**32 - 1),
                    self._bad_frames() % (1 << 32),
                )
            )

    def _bad_frames(self) -> int:
        c = self.counters
        return c.rx_bad_crc + c.rx_bad_signature + c.rx_unsigned_rejected + c.rx_bad_other

    def _system_status(self) -> int:
        mode = self.fw.mode
        if mode is DuvMode.ABORT:
            return int(_mod.MAV_STATE_EMERGENCY)
        if self.fw.failsafes.active:
            return int(_mod.MAV_STATE_CRITICAL)
        if mode is DuvMode.BOOT:
            return int(_mod.MAV_STATE_BOOT)
        if mode in _DIVE_MODES:
            return int(_mod.MAV_STATE_ACTIVE)
        return int(_mod.MAV_STATE_STANDBY)

    def _send_global_position(self, ms: int) -> None:
        fw = self.fw
        est = fw.estimator
        nav = fw.nav
        depth_mm = _clamp_int(-nav.depth_m * 1000.0, -(2**31), 2**31 - 1)
        vh = est.horiz_speed_mps * 100.0
        hdg_cdeg = math.degrees(nav.psi) % 360.0 * 100.0
        hdg = UINT16_UNKNOWN if hdg_cdeg != hdg_cdeg else int(hdg_cdeg) % 36000
        self._mav.send(
            self._mav.global_position_int_encode(
                ms,
                _deg_e7(est.lat_deg),
                _deg_e7(est.lon_deg),
                depth_mm,
                depth_mm,
                _clamp_int(vh * math.cos(nav.psi), -32768, 32767),
                _clamp_int(vh * math.sin(nav.psi), -32768, 32767),
                _clamp_int(nav.depth_rate_mps * 100.0, -32768, 32767),
                hdg,
            )
        )

    def _sensor_health(self) -> int:
        active = self.fw.failsafes.active
        health = _SENSOR_BITS
        if active & Fault.PRESSURE_TIMEOUT:
            health &= ~int(_mod.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE)
        if active & Fault.AHRS_TIMEOUT:
            health &= ~int(_mod.MAV_SYS_STATUS_SENSOR_3D_GYRO | _mod.MAV_SYS_STATUS_AHRS)
        if active & Fault.GPS_TIMEOUT:
            health &= ~int(_mod.MAV_SYS_STATUS_SENSOR_GPS)
        return health

    def _send_sys_status(self) -> None:
        fw = self.fw
        si = fw.inputs
        g = fw.ctl_group
        load = _clamp_int(g.last_exec_us / (fw.sched_prm.SCH_CTL_PER_S * 1e6) * 1000.0, 0, 1000)
        mv = UINT16_UNKNOWN if si.batt_v != si.batt_v else _clamp_int(si.batt_v * 1000.0, 0, 65534)
        ca = -1 if si.batt_a != si.batt_a else _clamp_int(si.batt_a * 100.0, -32768, 32767)
        self._mav.send(
            self._mav.sys_status_encode(
                _SENSOR_BITS,
                _SENSOR_BITS,
                self._sensor_health(),
                load,
                mv,
                ca,
                -1,  # remaining [%]: the power node reports energy, not capacity
                0,
                self._bad_frames() % 65536,
                0,  # errors_count1 = bad CAN frames: the CAN node adapter owns that count
                0,
                0,
                0,
            )
        )

    def _send_battery_status(self) -> None:
        si = self.fw.inputs
        wh = si.batt_wh
        if wh == wh and self._batt_wh0 != self._batt_wh0:
            self._batt_wh0 = wh
        consumed_hj = -1 if wh != wh else _clamp_int((self._batt_wh0 - wh) * _J_PER_WH / 100.0, 0, 2**31 - 1)
        mv = UINT16_UNKNOWN if si.batt_v != si.batt_v else _clamp_int(si.batt_v * 1000.0, 0, 65534)
        ca = -1 if si.batt_a != si.batt_a else _clamp_int(si.batt_a * 100.0, -32768, 32767)
        cells = [mv] + [UINT16_UNKNOWN] * 9  # pack voltage in cell 0 (no per-cell data)
        self._mav.send(
            self._mav.battery_status_encode(
                0,
                int(_mod.MAV_BATTERY_FUNCTION_ALL),
                int(_mod.MAV_BATTERY_TYPE_LION),
                32767,  # temperature unknown
                cells,
                ca,
                -1,
                consumed_hj,
                -1,
            )
        )

    def _depth_target_m(self) -> float:
        leg = self.fw.sequencer.leg()
        mode = self.fw.mode
        if mode is DuvMode.ARGO_DESCENT or mode is DuvMode.ARGO_PARK:
            return float(getattr(leg, "target_depth_m", math.nan))
        if mode is DuvMode.GLIDE_DOWN:
            return float(getattr(leg, "bottom_m", math.nan))
        if mode is DuvMode.GLIDE_UP:
            return float(getattr(leg, "top_m", math.nan))
        if mode is DuvMode.ARGO_ASCENT or mode is DuvMode.ABORT:
            return 0.0
        return math.nan

    def _send_mode_detail(self, t_s: float, ms: int) -> None:
        fw = self.fw
        seq = fw.sequencer
        sp = fw.setpoint
        t_in = t_s - seq.phase_t0_s
        self._mav.send(
            self._mav.duv_mode_detail_encode(
                ms,
                int(fw.mode),
                seq.leg_index % 65536,
                seq.yo_count % 65536,
                sp.theta_d,
                sp.psi_d,
                sp.u_d,
                self._depth_target_m(),
                int(fw.failsafes.active) & 0xFFFFFFFF,
                t_in if t_in == t_in else 0.0,
            )
        )

    def _send_actuator_state(self, ms: int) -> None:
        fw = self.fw
        si = fw.inputs
        tg = fw.targets
        act = fw.act
        flags = 0
        if tg.m_b_kg <= act.ACT_MB_MIN_KG or tg.m_b_kg >= act.ACT_MB_MAX_KG:
            flags |= _BIT_BUOYANCY
        if abs(tg.m_b_dot) >= act.ACT_MB_RATE:
            flags |= _BIT_BUOYANCY
        if tg.r_mrx_m <= act.ACT_RMX_MIN_M or tg.r_mrx_m >= act.ACT_RMX_MAX_M:
            flags |= _BIT_SHIFTER
        if abs(tg.r_mrx_dot) >= act.ACT_RMX_RATE:
            flags |= _BIT_SHIFTER
        if tg.gamma_rad <= act.ACT_GAM_MIN_RAD or tg.gamma_rad >= act.ACT_GAM_MAX_RAD:
            flags |= _BIT_ROTATOR
        if abs(tg.gamma_dot) >= act.ACT_GAM_RATE:
            flags |= _BIT_ROTATOR
        dropped = tg.release_drop_weight or si.drop_weight_released > 0.5
        self._mav.send(
            self._mav.duv_actuator_state_encode(
                ms,
                si.m_b_kg,
                tg.m_b_kg,
                tg.m_b_dot,
                math.nan,  # oil volume: no feedback for it in SensorInputs yet
                si.r_mrx_m,
                tg.r_mrx_m,
                tg.r_mrx_dot,
                si.gamma_rad,
                tg.gamma_rad,
                tg.gamma_dot,
                flags,
                1 if dropped else 0,
            )
        )

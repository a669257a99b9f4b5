"""The ground station core: decode the vehicle's MAVLink, keep its state, log it to Rerun, send requests.

:class:`GroundStation` owns a pymavlink codec on a :class:`~firmware_py.udp_link.Link` (UDP to a real or
simulated vehicle, or a MemoryLink in the lockstep harness). :meth:`GroundStation.poll` reads what arrived;
each message updates :class:`VehicleState`, goes to the :class:`~tools.gcs.recorder.RerunRecorder` (if any)
and to the listeners (the log downloader). Replies the command line waits for (COMMAND_ACK, PARAM_VALUE) are
kept for :mod:`tools.gcs.client`. No clock of its own: time on the recording is the vehicle's
``time_boot_ms``; the signing timestamp comes from the injected ``clock_unix_s``.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.mavlink.signing_storage import SigningPersistence, open_signing_store
from protocol.enums import DuvMode
from protocol.link import Link
from protocol.mavlink.signing import (
    LinkId,
    SigningClock,
    configure_signing,
    install_signature_check,
    refresh_timestamp,
)
from tools.gcs.entities import E
from tools.gcs.linktext import printable
from tools.gcs.recorder import RerunRecorder, local_en_m

_mod = pm.mavlink_module()

INT32_UNKNOWN: Final[int] = 2**31 - 1
UINT16_UNKNOWN: Final[int] = 65535
_DEG: Final[float] = 180.0 / math.pi
_ARMED_FLAG: Final[int] = int(_mod.MAV_MODE_FLAG_SAFETY_ARMED)
#: MAV_SEVERITY -> Rerun TextLog level.
_LEVELS: Final[tuple[str, ...]] = (
    "CRITICAL",
    "CRITICAL",
    "CRITICAL",
    "ERROR",
    "WARN",
    "INFO",
    "INFO",
    "DEBUG",
)
#: COMMAND_ACKs / STATUSTEXTs kept for the command line (the oldest drop out).
_KEEP: Final[int] = 64
#: A chunked STATUSTEXT whose chunks have not all arrived this long [s of vehicle time] after its first is
#: shown with what arrived (" ... " where a chunk is missing), as MAVProxy does.
STATUSTEXT_CHUNK_TIMEOUT_S: Final[float] = 3.0
#: Chunked texts assembled at once at most (a flood of ids cannot grow the table without bound).
_MAX_PENDING_TEXTS: Final[int] = 16
_CHUNK_CHARS: Final[int] = 50


class TextChunks:
    """Reassembles chunked STATUSTEXTs (MAVLink 2 ``id`` / ``chunk_seq``); pure, on the time it is given.

    ``add`` returns the whole text when it is complete (``id`` 0: at once); ``expire`` returns the texts that
    waited longer than :data:`STATUSTEXT_CHUNK_TIMEOUT_S` for a lost chunk, gaps marked " ... ".
    """

    def __init__(self) -> None:
        #: id -> [first time, severity, {chunk_seq: text}, last chunk_seq (-1: not seen)]
        self.pending: dict[int, list[Any]] = {}
        self.timed_out = 0

    def add(self, t_s: float, text_id: int, seq: int, severity: int, text: str) -> str | None:
        """One chunk; the assembled text when this completed it, else None."""
        if text_id == 0:
            return text
        entry = self.pending.get(text_id)
        if entry is None:
            if len(self.pending) >= _MAX_PENDING_TEXTS:  # the oldest is dropped (counted in timed_out)
                oldest = min(self.pending, key=lambda k: self.pending[k][0])
                self.pending.pop(oldest)
                self.timed_out += 1
            entry = [t_s, severity, {}, -1]
            self.pending[text_id] = entry
        entry[2][seq] = text
        if len(text) < _CHUNK_CHARS:
            entry[3] = seq
        last = entry[3]
        if last >= 0 and all(i in entry[2] for i in range(last + 1)):
            self.pending.pop(text_id)
            return "".join(entry[2][i] for i in range(last + 1))
        return None

    def expire(self, t_s: float) -> list[tuple[int, str]]:
        """(severity, text so far) of every text older than the timeout (removed from :attr:`pending`)."""
        out: list[tuple[int, str]] = []
        for text_id in [k for k, e in self.pending.items() if t_s - e[0] > STATUSTEXT_CHUNK_TIMEOUT_S]:
            _t, sev, chunks, last = self.pending.pop(text_id)
            end = last if last >= 0 else max(chunks)
            parts = [chunks.get(i, " ... ") for i in range(end + 1)]
            out.append((sev, "".join(parts) + ("" if last >= 0 else " ...")))
            self.timed_out += 1
        return out


@dataclass
class VehicleState:
    """The latest of everything the vehicle reported (NaN / -1 until first heard)."""

    t_s: float = math.nan  # latest time_boot_ms / 1000
    mode: int = -1  # DuvMode (HEARTBEAT custom_mode)
    system_status: int = -1
    armed: int = -1  # HEARTBEAT base_mode MAV_MODE_FLAG_SAFETY_ARMED: 1 armed, 0 disarmed, -1 not heard
    heartbeats: int = 0
    depth_m: float = math.nan
    pitch_rad: float = math.nan
    roll_rad: float = math.nan
    heading_rad: float = math.nan
    speed_mps: float = math.nan
    battery_v: float = math.nan
    consumed_wh: float = math.nan
    leg: int = -1  # the newer of DUV_MODE_DETAIL.leg_index and DUV_MISSION_STATE.leg_index
    running_id: int = -1  # DUV_MISSION_STATE.running_id: the mission version ``leg`` belongs to (0 none)
    staged_id: int = -1  # DUV_MISSION_STATE.staged_id: accepted, waiting for the next surfacing (0 none)
    item: int = -1  # MISSION_CURRENT.seq: the item of the leg being flown
    n_items: int = 0  # MISSION_CURRENT.total
    mission_state: int = 0
    lat_deg: float = math.nan
    lon_deg: float = math.nan
    ctd_samples: int = 0

    @property
    def mode_name(self) -> str:
        """The mode's name, or ``?`` before the first HEARTBEAT."""
        return DuvMode(self.mode).name if 0 <= self.mode < len(DuvMode) else "?"

    @property
    def armed_name(self) -> str:
        """``ARMED``, ``DISARMED``, or ``?`` before the first HEARTBEAT."""
        return "?" if self.armed < 0 else ("ARMED" if self.armed else "DISARMED")


class StationCounters:
    """What the ground station received (since construction)."""

    __slots__ = ("rx_ok", "rx_bad_crc", "rx_bad_signature", "rx_bad_other", "seq_lost", "tx_messages")

    def __init__(self) -> None:
        self.rx_ok = 0
        self.rx_bad_crc = 0
        self.rx_bad_signature = 0  # unsigned while a key is set, or signed wrongly / replayed
        self.rx_bad_other = 0
        self.seq_lost = 0  # vehicle messages missing by MAVLink sequence number
        self.tx_messages = 0


class _LinkWriter:
    __slots__ = ("link", "counters")

    def __init__(self, link: Link, counters: StationCounters) -> None:
        self.link = link
        self.counters = counters

    def write(self, buf: bytes | bytearray) -> None:
        self.link.send(bytes(buf))
        self.counters.tx_messages += 1


class GroundStation:
    """Decode, track, record; see the module docstring.

    ``key``: a 32-byte signing key (sign everything sent, accept only validly signed messages).
    ``target_system``: the vehicle's system id (commands and parameters are addressed to it).
    ``origin_deg``: (lat, lon) the 3-D scene is centred on; default: the vehicle's first position fix. A fleet
    gives every vehicle's station the same origin so the tracks share one scene. ``signing_store`` (with a
    key): the signing timestamps kept across restarts (:class:`SigningPersistence`); ``reset_signing_store``
    starts it afresh.
    """

    def __init__(
        self,
        link: Link,
        *,
        recorder: RerunRecorder | None = None,
        key: bytes | None = None,
        link_id: int = LinkId.RADIO,
        clock_unix_s: Callable[[], float] = time.time,
        system_id: int = pm.GCS_SYSTEM_ID_DEFAULT,
        component_id: int = pm.GCS_COMPONENT_ID,
        target_system: int = pm.DUV_SYSTEM_ID_DEFAULT,
        target_component: int = pm.DUV_COMPONENT_ID,
        origin_deg: tuple[float, float] | None = None,
        signing_store: str | Path | None = None,
        reset_signing_store: bool = False,
    ) -> None:
        self.link = link
        self.recorder = recorder
        self.target_system = target_system
        self.target_component = target_component
        self.state = VehicleState()
        self.counters = StationCounters()
        self.mav = pm.new_mavlink(system_id, component_id)
        self.mav.file = _LinkWriter(link, self.counters)
        self._signing_clock: SigningClock | None = None
        if key is not None:
            self._signing_clock = SigningClock(clock_unix_s)
            configure_signing(self.mav, key, link_id, self._signing_clock, allow_unsigned_ids=())
            install_signature_check(self.mav)
        # with a key and a store: timestamps survive restarts (firmware_py/mavlink/signing_storage.py)
        self.signing: SigningPersistence | None = None
        if self._signing_clock is not None and signing_store is not None:
            store = open_signing_store(signing_store, reset=reset_signing_store)
            self.signing = SigningPersistence(self.mav, store, clock_unix_s, self._signing_clock.advance_to)
        self.acks: deque[Any] = deque(maxlen=_KEEP)
        self.statustexts: deque[tuple[float, int, str]] = deque(maxlen=_KEEP)
        self.text_chunks = TextChunks()
        self.params: dict[str, tuple[float, int, int, int]] = {}  # name -> (value, type, index, count)
        self.param_count = -1
        self.listeners: list[Callable[[Any], None]] = []
        self._last_seq = -1
        self._lat0, self._lon0 = origin_deg if origin_deg is not None else (math.nan, math.nan)
        self._east_m = 0.0
        self._north_m = 0.0
        self._seen_badsig = 0
        self.messages = 0
        self._handlers: dict[str, Callable[[Any], None]] = {
            "HEARTBEAT": self._on_heartbeat,
            "ATTITUDE": self._on_attitude,
            "GLOBAL_POSITION_INT": self._on_position,
            "SYS_STATUS": self._on_sys_status,
            "BATTERY_STATUS": self._on_battery,
            "MISSION_CURRENT": self._on_mission_current,
            "STATUSTEXT": self._on_statustext,
            "DUV_CTD_SAMPLE": self._on_ctd,
            "DUV_ACTUATOR_STATE": self._on_actuators,
            "DUV_MODE_DETAIL": self._on_mode_detail,
            "DUV_CURRENT_ESTIMATE": self._on_current,
            "DUV_MISSION_STATE": self._on_mission_state,
            "COMMAND_ACK": self._on_ack,
            "PARAM_VALUE": self._on_param_value,
        }

    # ------------------------------------------------------------------ receiving
    def poll(self, max_datagrams: int = 1 << 30) -> int:
        """Read and handle what arrived (up to ``max_datagrams``); returns the messages handled."""
        n = 0
        recv = self.link.recv
        for _ in range(max_datagrams):
            data = recv()
            if data is None:
                break
            n += self.feed(data)
        if self.signing is not None:
            self.signing.save()
        return n

    def feed(self, data: bytes) -> int:
        """Handle one datagram's bytes; returns the valid messages in it. Wire input never raises."""
        mav = self.mav
        c = self.counters
        n = 0
        msg: Any = mav.parse_char(data)
        while msg is not None:
            if msg.get_type() == "BAD_DATA":
                reason = str(msg.reason)
                if reason.startswith("invalid MAVLink CRC"):
                    c.rx_bad_crc += 1
                elif reason == "Invalid signature":
                    c.rx_bad_signature += 1
                else:
                    c.rx_bad_other += 1
            else:
                c.rx_ok += 1
                n += 1
                self.handle(msg)
            msg = mav.parse_char(b"")
        return n

    def handle(self, msg: Any) -> None:
        """Act on one decoded message (only the vehicle's: other systems are counted and ignored)."""
        if msg.get_srcSystem() != self.target_system:
            return
        self.messages += 1
        seq = msg.get_seq()
        if self._last_seq >= 0:
            self.counters.seq_lost += (seq - self._last_seq - 1) % 256
        self._last_seq = seq
        handler = self._handlers.get(msg.get_type())
        if handler is not None:
            handler(msg)
        if self.text_chunks.pending:  # a chunked text that lost a chunk: show what came, after the timeout
            for sev, text in self.text_chunks.expire(self.state.t_s):
                self._text(sev, text)
        for listener in self.listeners:
            listener(msg)

    @property
    def link_quality_pct(self) -> float:
        """Vehicle messages received / sent (by sequence number) since the first one, in percent."""
        got = self.messages
        total = got + self.counters.seq_lost
        return 100.0 * got / total if total else math.nan

    # ------------------------------------------------------------------ handlers
    def _t(self, time_boot_ms: int) -> float:
        t = time_boot_ms / 1000.0
        self.state.t_s = t
        return t

    def _scalar(self, entity: str, t_s: float, value: float) -> None:
        if self.recorder is not None and t_s == t_s:
            self.recorder.scalar(entity, t_s, value)

    def _on_heartbeat(self, msg: Any) -> None:
        st = self.state
        st.heartbeats += 1
        st.system_status = int(msg.system_status)
        mode = int(msg.custom_mode)
        t = st.t_s
        self._mode_seen(mode, t)
        armed = 1 if int(msg.base_mode) & _ARMED_FLAG else 0
        if armed != st.armed:
            st.armed = armed
            if self.recorder is not None and t == t:
                self.recorder.text(t, f"heartbeat: {st.armed_name}", "WARN" if armed else "INFO")
        self._scalar(E.MODE, t, float(mode))
        self._scalar(E.ARMED, t, float(armed))
        self._scalar(E.LINK_QUALITY, t, self.link_quality_pct)

    def _mode_seen(self, mode: int, t_s: float) -> None:
        st = self.state
        if mode != st.mode:
            st.mode = mode
            if self.recorder is not None and t_s == t_s:
                self.recorder.text(t_s, f"mode {st.mode_name}", "INFO")

    def _on_attitude(self, msg: Any) -> None:
        t = self._t(msg.time_boot_ms)
        st = self.state
        st.roll_rad, st.pitch_rad, st.heading_rad = float(msg.roll), float(msg.pitch), float(msg.yaw)
        rec = self.recorder
        if rec is not None:
            rec.scalar(E.PITCH, t, st.pitch_rad * _DEG)
            rec.scalar(E.ROLL, t, st.roll_rad * _DEG)
            rec.scalar(E.HEADING, t, (st.heading_rad * _DEG) % 360.0)
            depth = st.depth_m if st.depth_m == st.depth_m else 0.0
            rec.pose(t, self._east_m, self._north_m, -depth, st.roll_rad, st.pitch_rad, st.heading_rad)

    def _on_position(self, msg: Any) -> None:
        t = self._t(msg.time_boot_ms)
        st = self.state
        st.depth_m = -msg.relative_alt / 1000.0
        st.speed_mps = math.hypot(msg.vx, msg.vy) / 100.0
        if msg.lat != INT32_UNKNOWN and msg.lon != INT32_UNKNOWN:
            st.lat_deg, st.lon_deg = msg.lat / 1e7, msg.lon / 1e7
            if self._lat0 != self._lat0:
                self._lat0, self._lon0 = st.lat_deg, st.lon_deg
            self._east_m, self._north_m = local_en_m(st.lat_deg, st.lon_deg, self._lat0, self._lon0)
        rec = self.recorder
        if rec is not None:
            rec.scalar(E.DEPTH, t, st.depth_m)
            rec.scalar(E.SPEED, t, st.speed_mps)
            rec.scalar(E.VSPEED, t, msg.vz / 100.0)
            rec.position(t, self._east_m, self._north_m, -st.depth_m)
            if st.lat_deg == st.lat_deg:  # the map view: only a real fix (not NaN)
                rec.geo(t, st.lat_deg, st.lon_deg)

    def _on_sys_status(self, msg: Any) -> None:
        if msg.voltage_battery != UINT16_UNKNOWN:
            self.state.battery_v = msg.voltage_battery / 1000.0
            self._scalar(E.BATTERY_V, self.state.t_s, self.state.battery_v)

    def _on_battery(self, msg: Any) -> None:
        if msg.energy_consumed >= 0:
            self.state.consumed_wh = msg.energy_consumed * 100.0 / 3600.0  # hJ -> Wh
            self._scalar(E.BATTERY_USED_WH, self.state.t_s, self.state.consumed_wh)

    def _on_mission_current(self, msg: Any) -> None:
        st = self.state
        st.item, st.n_items, st.mission_state = int(msg.seq), int(msg.total), int(msg.mission_state)

    def _on_mission_state(self, msg: Any) -> None:
        # The leg index beside the id of the mission it indexes: at a swap a DUV_MODE_DETAIL leg 0 could be
        # the old plan's or the new one's; this message says both at once and is sent on every leg change,
        # so the console's "leg N of ID" never pairs one plan's leg with another's id.
        st = self.state
        st.running_id, st.staged_id = int(msg.running_id), int(msg.staged_id)
        st.leg = int(msg.leg_index)
        self._scalar(E.LEG, self._t(msg.time_boot_ms), float(st.leg))

    def _on_statustext(self, msg: Any) -> None:
        sev = int(msg.severity)
        whole = self.text_chunks.add(self.state.t_s, int(msg.id), int(msg.chunk_seq), sev, str(msg.text))
        if whole is not None:
            self._text(sev, whole)

    def _text(self, sev: int, raw: str) -> None:
        text = printable(raw, _CHUNK_CHARS * 5)  # the vehicle echoes names it was sent: never raw to a tty
        t = self.state.t_s
        self.statustexts.append((t, sev, text))
        if self.recorder is not None and t == t:
            self.recorder.text(t, text, _LEVELS[sev] if 0 <= sev < len(_LEVELS) else "INFO")

    def _on_ctd(self, msg: Any) -> None:
        t = self._t(msg.time_boot_ms)
        self.state.ctd_samples += 1
        rec = self.recorder
        if rec is not None:
            rec.scalar(E.CTD_TEMP, t, float(msg.temperature))
            rec.scalar(E.CTD_COND, t, float(msg.conductivity))
            rec.scalar(E.CTD_PRES, t, float(msg.pressure))
            rec.ctd(t, self._east_m, self._north_m, -float(msg.depth), float(msg.temperature))

    def _on_actuators(self, msg: Any) -> None:
        t = self._t(msg.time_boot_ms)
        rec = self.recorder
        if rec is not None:
            rec.scalar(E.M_B, t, float(msg.m_b))
            rec.scalar(E.M_B_TARGET, t, float(msg.m_b_target))
            rec.scalar(E.GAMMA, t, float(msg.gamma) * _DEG)
            rec.scalar(E.GAMMA_TARGET, t, float(msg.gamma_target) * _DEG)
            rec.scalar(E.R_MRX, t, float(msg.r_mrx) * 1000.0)
            rec.scalar(E.R_MRX_TARGET, t, float(msg.r_mrx_target) * 1000.0)

    def _on_mode_detail(self, msg: Any) -> None:
        t = self._t(msg.time_boot_ms)
        self._mode_seen(int(msg.mode), t)  # sent on every change: catches modes shorter than a HEARTBEAT
        self.state.leg = int(msg.leg_index)
        self._scalar(E.LEG, t, float(self.state.leg))
        rec = self.recorder
        if rec is not None:
            rec.scalar(E.PITCH_SP, t, float(msg.theta_d) * _DEG)
            rec.scalar(E.HEADING_SP, t, (float(msg.psi_d) * _DEG) % 360.0)
            rec.scalar(E.SPEED_SP, t, float(msg.u_d))

    def _on_current(self, msg: Any) -> None:
        rec = self.recorder
        if rec is not None:
            t = self._t(msg.time_boot_ms)
            rec.scalar(E.CURRENT_N, t, float(msg.current_n))
            rec.scalar(E.CURRENT_E, t, float(msg.current_e))

    def _on_ack(self, msg: Any) -> None:
        self.acks.append(msg)

    def _on_param_value(self, msg: Any) -> None:
        self.params[printable(str(msg.param_id))] = (
            float(msg.param_value),
            int(msg.param_type),
            int(msg.param_index),
            int(msg.param_count),
        )
        self.param_count = int(msg.param_count)

    # ------------------------------------------------------------------ sending
    def send(self, msg: Any) -> None:
        """Send one message (signed when a key is set)."""
        if self._signing_clock is not None:
            refresh_timestamp(self.mav, self._signing_clock)
        self.mav.send(msg)
        if self.signing is not None and msg.get_type() in ("COMMAND_LONG", "COMMAND_INT", "PARAM_SET"):
            self.signing.save(force=True)  # the vehicle accepts it: our next frames must be newer

    def command_long(self, command: int, *params: float, confirmation: int = 0) -> None:
        """Send COMMAND_LONG ``command`` to the vehicle (up to seven parameters, the rest 0)."""
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        self.send(
            self.mav.command_long_encode(
                self.target_system, self.target_component, command, confirmation, *p[:7]
            )
        )

    # ------------------------------------------------------------------ the console
    def status_line(self) -> str:
        """One line for the live console: armed, mode, depth, pitch, heading, battery, link, progress."""
        st = self.state
        leg = f"{st.leg + 1} (item {st.item}/{st.n_items})" if st.n_items else "-"
        if st.running_id > 0:
            leg += f" of {st.running_id:08x}" + (f" (staged {st.staged_id:08x})" if st.staged_id > 0 else "")
        return (
            f"t {st.t_s:8.1f} s  {st.armed_name:<8} {st.mode_name:<12} depth {st.depth_m:7.1f} m  "
            f"pitch {st.pitch_rad * _DEG:+6.1f} deg  hdg {(st.heading_rad * _DEG) % 360.0:5.1f} deg  "
            f"batt {st.battery_v:5.2f} V  link {self.link_quality_pct:5.1f} %  leg {leg}  "
            f"ctd {st.ctd_samples}"
        )

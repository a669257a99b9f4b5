"""The periodic telemetry streams as one declared table, with the rate floor and ceiling of each.

Every stream is a :class:`StreamSpec` row: the :class:`StreamRates` field that configures it, its MAVLink
message id, its default rate and the range a rate may be set to, by a file or by the ground at run time
(``MAV_CMD_SET_MESSAGE_INTERVAL``): one check for both, so no command can do what no file may. HEARTBEAT's
floor is above zero: the ground must always be able to tell the vehicle is alive. :class:`StreamSchedule`
keeps each stream's period and next due time (fixed cadence, no drift; after a stall it restarts from now).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Final

import protocol.mavlink as pm
from userinput.errors import ConfigError

_mod = pm.mavlink_module()

#: Highest telemetry rate a stream may be set to [Hz] (the ground link is a radio modem at best).
MAX_STREAM_HZ: Final[float] = 50.0
#: Lowest HEARTBEAT rate [Hz]: one at least every 10 s, by file or by command (week-long fleet runs use it).
MIN_HEARTBEAT_HZ: Final[float] = 0.1
_TIME_EPS_S: Final[float] = 1e-9  # simulated times like k * 0.1 must not miss a due message by rounding


@dataclass(frozen=True)
class StreamSpec:
    """One periodic stream: config field, message id, default rate and allowed range [Hz] (0 = off)."""

    field: str
    msg_id: int
    default_hz: float
    floor_hz: float
    ceiling_hz: float = MAX_STREAM_HZ

    def check(self, hz: float) -> str:
        """'' when ``hz`` is an allowed rate for this stream, else why not."""
        if not math.isfinite(hz):
            return f"{self.field}: rate not finite"
        if hz == 0.0 and self.floor_hz == 0.0:
            return ""
        if not self.floor_hz <= hz <= self.ceiling_hz:
            off = "" if self.floor_hz > 0.0 else ", 0 = off"
            return f"{self.field}: rate must be in [{self.floor_hz:g}, {self.ceiling_hz:g}] Hz{off}"
        return ""


#: The streams, in the order they are sent when due together (defaults: docs/protocol_mavlink.md).
STREAMS: Final[tuple[StreamSpec, ...]] = (
    StreamSpec("heartbeat_hz", int(_mod.MAVLINK_MSG_ID_HEARTBEAT), 1.0, MIN_HEARTBEAT_HZ),
    StreamSpec("attitude_hz", int(_mod.MAVLINK_MSG_ID_ATTITUDE), 4.0, 0.0),
    StreamSpec("global_position_int_hz", int(_mod.MAVLINK_MSG_ID_GLOBAL_POSITION_INT), 1.0, 0.0),
    StreamSpec("scaled_pressure_hz", int(_mod.MAVLINK_MSG_ID_SCALED_PRESSURE), 1.0, 0.0),
    StreamSpec("sys_status_hz", int(_mod.MAVLINK_MSG_ID_SYS_STATUS), 1.0, 0.0),
    StreamSpec("battery_status_hz", int(_mod.MAVLINK_MSG_ID_BATTERY_STATUS), 0.2, 0.0),
    StreamSpec("mission_current_hz", int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT), 1.0, 0.0),
    StreamSpec("duv_mode_detail_hz", pm.MSG_ID_DUV_MODE_DETAIL, 1.0, 0.0),
    StreamSpec("duv_actuator_state_hz", pm.MSG_ID_DUV_ACTUATOR_STATE, 1.0, 0.0),
    StreamSpec("duv_sched_stats_hz", pm.MSG_ID_DUV_SCHED_STATS, 0.2, 0.0),
    StreamSpec("duv_current_estimate_hz", pm.MSG_ID_DUV_CURRENT_ESTIMATE, 0.2, 0.0),
)
#: Message id -> row of :data:`STREAMS`.
STREAM_OF_MSG: Final[dict[int, int]] = {s.msg_id: i for i, s in enumerate(STREAMS)}
_SPEC_OF_FIELD: Final[dict[str, StreamSpec]] = {s.field: s for s in STREAMS}


@dataclass(frozen=True)
class StreamRates:
    """Rates of the periodic telemetry streams [Hz]; 0 turns a stream off (HEARTBEAT cannot be off).

    Defaults are docs/protocol_mavlink.md's. Validated on construction against :data:`STREAMS` (ConfigError
    naming the field).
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
    duv_current_estimate_hz: float = 0.2

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ConfigError("StreamRates", f.name, f"must be a number of Hz (got {value!r})")
            reason = _SPEC_OF_FIELD[f.name].check(float(value))
            if reason:
                raise ConfigError("StreamRates", f.name, f"{reason.split(': ', 1)[1]} (got {value!r})")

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
        except TypeError as exc:  # e.g. a non-string key from a hand-built mapping
            raise ConfigError(source, "-", str(exc)) from None


class StreamSchedule:
    """Each stream's period and next due time; :meth:`due` says which to send at ``t_s``."""

    __slots__ = ("rates", "_period_s", "_next_due_s")

    def __init__(self, rates: StreamRates) -> None:
        self.rates = rates
        n = len(STREAMS)
        self._period_s = [0.0] * n  # 0: off
        self._next_due_s = [math.nan] * n  # NaN: send at the next service call
        for i in range(n):
            self.set_hz(i, self.default_hz(i))

    def default_hz(self, i: int) -> float:
        """The configured rate of stream ``i`` (what interval 0 restores)."""
        return float(getattr(self.rates, STREAMS[i].field))

    def set_hz(self, i: int, hz: float) -> str:
        """Set stream ``i`` to ``hz`` if its row allows it ('' ), else leave it and return why not."""
        reason = STREAMS[i].check(hz)
        if reason:
            return reason
        self._period_s[i] = 0.0 if hz <= 0.0 else 1.0 / hz
        self._next_due_s[i] = math.nan  # (re)start the stream at the next service call
        return ""

    def hz(self, i: int) -> float:
        """Current rate of stream ``i`` [Hz] (0 off)."""
        period = self._period_s[i]
        return 0.0 if period == 0.0 else 1.0 / period

    def due(self, i: int, t_s: float) -> bool:
        """True when stream ``i`` is due at ``t_s``; if so its next due time is advanced (fixed cadence)."""
        period = self._period_s[i]
        if period == 0.0:
            return False
        due = self._next_due_s[i]
        if due == due and t_s + _TIME_EPS_S < due:
            return False
        # fixed cadence (no drift); after a stall, restart from now rather than send a burst
        nxt = t_s + period if due != due else due + period
        if nxt + _TIME_EPS_S <= t_s:
            nxt = t_s + period
        self._next_due_s[i] = nxt
        return True

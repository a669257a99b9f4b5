"""How each telemetry message is filled from the flight software core (the streams' encoders).

:class:`TelemetrySender` sends one stream's message on demand (:meth:`TelemetrySender.send_stream`), the
periodic ones
that :class:`~firmware_py.mavlink.streams.StreamSchedule` says are due, DUV_CTD_SAMPLE for each new CTD sample
and the on-change messages (DUV_MODE_DETAIL on a mode change, MISSION_CURRENT on a leg or mission change).
Field choices are docs/firmware_mavlink.md's. NaN and out-of-range core values are clamped or sent as the
MAVLink "unknown" marker, never raised on. MISSION_CURRENT's uint16 ``seq`` and ``total`` saturate at
:data:`UINT16_SATURATED` (65,534: 65,535 means "no mission" in ``total``), so a mission of 65,536 legs or more
reports 65,534 there instead of killing the process; DUV_MODE_DETAIL's leg field wraps (mod 65,536). Behind
these, :class:`~firmware_py.mavlink.fastpack.StreamPacker` saturates any value a field cannot hold.
"""

from __future__ import annotations

import math
from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.core.interface import FlightCore
from firmware_py.core.mission import Mission, leg_item_seqs, mission_to_items
from firmware_py.mavlink.counters import EndpointCounters
from firmware_py.mavlink.fastpack import StreamPacker
from firmware_py.mavlink.streams import STREAM_OF_MSG, STREAMS, StreamSchedule
from protocol.enums import Actuator, DuvMode, Fault

_mod = pm.mavlink_module()

#: Sea-level atmospheric pressure [dbar]: absolute = sea pressure + this.
ATM_DBAR: Final[float] = 10.1325
#: MAVLink "unknown" markers.
INT32_UNKNOWN: Final[int] = 2**31 - 1
UINT16_UNKNOWN: Final[int] = 65535
#: Largest leg index / count MISSION_CURRENT reports (the largest uint16 that is not the "unknown" marker).
UINT16_SATURATED: Final[int] = 65534
_J_PER_WH: Final[float] = 3600.0
_HEARTBEAT_ID: Final[int] = int(_mod.MAVLINK_MSG_ID_HEARTBEAT)
_BASE_MODE: Final[int] = int(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
#: HEARTBEAT base_mode while armed: the flag every ground station reads as ARMED (MAVProxy, QGC, pymavlink).
_BASE_MODE_ARMED: Final[int] = _BASE_MODE | int(_mod.MAV_MODE_FLAG_SAFETY_ARMED)

# One packer per streamed message (firmware_py/mavlink/fastpack.py: pymavlink's bytes, fewer steps).
_ATTITUDE: Final = StreamPacker(_mod.MAVLink_attitude_message)
_BATTERY_STATUS: Final = StreamPacker(_mod.MAVLink_battery_status_message)
_DUV_ACTUATOR_STATE: Final = StreamPacker(_mod.MAVLink_duv_actuator_state_message)
_DUV_CTD_SAMPLE: Final = StreamPacker(_mod.MAVLink_duv_ctd_sample_message)
_DUV_CURRENT_ESTIMATE: Final = StreamPacker(_mod.MAVLink_duv_current_estimate_message)
_DUV_MODE_DETAIL: Final = StreamPacker(_mod.MAVLink_duv_mode_detail_message)
_DUV_SCHED_STATS: Final = StreamPacker(_mod.MAVLink_duv_sched_stats_message)
_GLOBAL_POSITION_INT: Final = StreamPacker(_mod.MAVLink_global_position_int_message)
_HEARTBEAT: Final = StreamPacker(_mod.MAVLink_heartbeat_message)
_MISSION_CURRENT: Final = StreamPacker(_mod.MAVLink_mission_current_message)
_SCALED_PRESSURE: Final = StreamPacker(_mod.MAVLink_scaled_pressure_message)
_SYS_STATUS: Final = StreamPacker(_mod.MAVLink_sys_status_message)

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
_BIT_BUOYANCY: Final[int] = 1 << Actuator.BUOYANCY
_BIT_SHIFTER: Final[int] = 1 << Actuator.SHIFTER
_BIT_ROTATOR: Final[int] = 1 << Actuator.ROTATOR

_SENSOR_BITS: Final[int] = int(
    _mod.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | _mod.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | _mod.MAV_SYS_STATUS_AHRS
    | _mod.MAV_SYS_STATUS_SENSOR_GPS
)

#: Health bits of subsystems the vehicle does not have, reported healthy: MAVLink's health field means "0:
#: error", and MAVProxy's fence module announced "fence breach" on our first SYS_STATUS because the GEOFENCE
#: health bit was clear (it starts from "healthy" and reads a clear bit as a breach). A geofence, when one is
#: flown, sets the bit in present/enabled and clears it in health on a breach.
_HEALTH_ABSENT_OK: Final[int] = int(_mod.MAV_SYS_STATUS_GEOFENCE)


def _deg_e7(deg: float) -> int:
    return INT32_UNKNOWN if deg != deg else round(deg * 1e7)


def _clamp_int(x: float, lo: int, hi: int) -> int:
    if x != x:
        return 0
    return lo if x < lo else (hi if x > hi else round(x))


class TelemetrySender:
    """The vehicle's outgoing telemetry over one pymavlink codec (``mav``, which writes to the link)."""

    def __init__(
        self,
        fw: FlightCore,
        mav: Any,
        counters: EndpointCounters,
        schedule: StreamSchedule,
        t_boot_s: float,
    ) -> None:
        self.fw = fw
        self._mav = mav
        self.counters = counters
        self.schedule = schedule
        self.t_boot_s = t_boot_s
        self._last_ctd_t = math.nan
        self._last_ctd: tuple[float, ...] | None = None
        #: DUV_CTD_SAMPLE sequence number of the last sample sent.
        self.ctd_seq = 0
        self._last_mode = -1
        self._last_leg = -1
        self._last_mission_state = -1
        self._batt_wh0 = math.nan
        # MISSION_CURRENT speaks item numbers (what a ground station lists): the leg items' seqs of the
        # mission flying, recomputed only when the mission object changes (an upload swapped in)
        self._mc_mission: Mission | None = None
        self._mc_seqs: tuple[int, ...] = ()
        self._mc_total = 0

    @property
    def has_ctd(self) -> bool:
        """True once a CTD sample has been sent (REQUEST_MESSAGE can repeat it)."""
        return self._last_ctd is not None

    def send_ctd_if_new(self, t_s: float) -> None:
        """DUV_CTD_SAMPLE when the inputs hold a CTD sample not sent yet."""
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
        _DUV_CTD_SAMPLE.send(
            self._mav,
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

    def _mission_item(self) -> tuple[int, int]:
        """MISSION_CURRENT's (seq, total): the item seq of the leg being flown (its leg item; the last leg's
        once the mission is done) and the item count, as a standard ground station numbers the plan it
        downloaded. The leg index itself is DUV_MODE_DETAIL.leg_index."""
        fw = self.fw
        if fw.mission is not self._mc_mission:
            self._mc_mission = fw.mission
            items = () if fw.mission is None else mission_to_items(fw.mission)
            self._mc_seqs = leg_item_seqs(items)
            self._mc_total = len(items)
        seqs = self._mc_seqs
        if not seqs:
            return 0, self._mc_total
        leg = fw.sequencer.leg_index
        return (seqs[leg] if 0 <= leg < len(seqs) else seqs[len(seqs) - 1]), self._mc_total

    def _mission_mode(self) -> int:
        """MISSION_CURRENT.mission_mode: 1 flying the mission, 2 a mission held but not flown, 0 none."""
        seq = self.fw.sequencer
        if self.fw.mission is None or seq.n_legs == 0:
            return 0
        return 1 if seq.started and not seq.done else 2

    def _mission_state(self) -> int:
        seq = self.fw.sequencer
        if self.fw.mission is None or seq.n_legs == 0:
            return int(_mod.MISSION_STATE_NO_MISSION)
        if seq.done:
            return int(_mod.MISSION_STATE_COMPLETE)
        if seq.started:
            return int(_mod.MISSION_STATE_ACTIVE)
        return int(_mod.MISSION_STATE_NOT_STARTED)

    def send_on_change(self, t_s: float) -> None:
        """DUV_MODE_DETAIL on a mode change, MISSION_CURRENT on a leg or mission-state change."""
        mode = int(self.fw.mode)
        if mode != self._last_mode:
            if self._last_mode >= 0:  # the first report is the periodic one
                self.send_stream(STREAM_OF_MSG[pm.MSG_ID_DUV_MODE_DETAIL], t_s)
            self._last_mode = mode
        leg = self.fw.sequencer.leg_index
        state = self._mission_state()
        if (
            leg != self._last_leg
            or state != self._last_mission_state
            or self.fw.mission is not self._mc_mission
        ):
            if self._last_leg >= 0:
                self.send_stream(STREAM_OF_MSG[int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT)], t_s)
            self._last_leg = leg
            self._last_mission_state = state

    def send_due_streams(self, t_s: float) -> None:
        """Every periodic stream due at ``t_s``, in table order."""
        due = self.schedule.due
        for i in range(len(STREAMS)):
            if due(i, t_s):
                self.send_stream(i, t_s)

    def send_message_now(self, msg_id: int, t_s: float) -> None:
        """One message now (REQUEST_MESSAGE): a stream's, or the last DUV_CTD_SAMPLE."""
        if msg_id == pm.MSG_ID_DUV_CTD_SAMPLE:
            self._send_ctd()
        else:
            self.send_stream(STREAM_OF_MSG[msg_id], t_s)

    def _boot_ms(self, t_s: float) -> int:
        ms = (t_s - self.t_boot_s) * 1000.0
        return 0 if ms != ms or ms < 0.0 else int(ms) % (1 << 32)

    def send_stream(self, i: int, t_s: float) -> None:
        """The message of stream ``i`` (row of :data:`STREAMS`), filled from the core now."""
        msg_id = STREAMS[i].msg_id
        mav = self._mav
        fw = self.fw
        ms = self._boot_ms(t_s)
        if msg_id == _HEARTBEAT_ID:
            _HEARTBEAT.send(
                mav,
                pm.DUV_MAV_TYPE,
                pm.DUV_MAV_AUTOPILOT,
                _BASE_MODE_ARMED if fw.armed else _BASE_MODE,
                int(fw.mode),
                self._system_status(),
            )
        elif msg_id == _mod.MAVLINK_MSG_ID_ATTITUDE:
            nav = fw.nav
            _ATTITUDE.send(mav, ms, nav.phi, nav.theta, nav.psi, nav.p, nav.q, nav.r)
        elif msg_id == _mod.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            self._send_global_position(ms)
        elif msg_id == _mod.MAVLINK_MSG_ID_SCALED_PRESSURE:
            si = fw.inputs
            p = si.pressure_dbar
            hpa_abs = (p + ATM_DBAR) * 100.0 if p == p else 0.0
            hpa_sea = p * 100.0 if p == p else 0.0
            _SCALED_PRESSURE.send(mav, ms, hpa_abs, hpa_sea, _clamp_int(si.ctd_temp_c * 100.0, -32768, 32767))
        elif msg_id == _mod.MAVLINK_MSG_ID_SYS_STATUS:
            self._send_sys_status()
        elif msg_id == _mod.MAVLINK_MSG_ID_BATTERY_STATUS:
            self._send_battery_status()
        elif msg_id == _mod.MAVLINK_MSG_ID_MISSION_CURRENT:
            item, total = self._mission_item()
            _MISSION_CURRENT.send(
                mav,
                _clamp_int(item, 0, UINT16_SATURATED),
                _clamp_int(total, 0, UINT16_SATURATED),
                self._mission_state(),
                self._mission_mode(),
            )
        elif msg_id == pm.MSG_ID_DUV_MODE_DETAIL:
            self._send_mode_detail(t_s, ms)
        elif msg_id == pm.MSG_ID_DUV_ACTUATOR_STATE:
            self._send_actuator_state(ms)
        elif msg_id == pm.MSG_ID_DUV_CURRENT_ESTIMATE:
            cur = fw.estimator.current
            _DUV_CURRENT_ESTIMATE.send(mav, ms, cur.north_mps, cur.east_mps, cur.updates % 65536)
        else:  # DUV_SCHED_STATS
            g = fw.ctl_group
            _DUV_SCHED_STATS.send(
                mav,
                ms,
                g.runs % (1 << 32),
                g.overruns % (1 << 32),
                _clamp_int(g.max_jitter_us, 0, 2**32 - 1),
                _clamp_int(g.max_exec_us, 0, 2**32 - 1),
                _clamp_int(fw.sched_prm.SCH_CTL_PER_S * 1e6, 0, 2**32 - 1),
                self.counters.bad_frames() % (1 << 32),
            )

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
        _GLOBAL_POSITION_INT.send(
            self._mav,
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

    def _sensor_health(self) -> int:
        active = self.fw.failsafes.active
        health = _SENSOR_BITS | _HEALTH_ABSENT_OK
        if self.fw.geofence.breached:
            health &= ~_HEALTH_ABSENT_OK  # outside the fence: MAVProxy's fence module says "fence breach"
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
        fence = _HEALTH_ABSENT_OK if fw.geofence.n_zones else 0  # a fence flown: present and enabled
        _SYS_STATUS.send(
            self._mav,
            _SENSOR_BITS | fence,
            _SENSOR_BITS | fence,
            self._sensor_health(),
            load,
            mv,
            ca,
            -1,  # remaining [%]: the power node reports energy, not capacity
            0,
            self.counters.bad_frames() % 65536,
            # errors_count1..3: CAN frames the firmware refused (corrupt, stale/replayed, unknown id)
            _clamp_int(si.can_rx_corrupt, 0, 65535),
            _clamp_int(si.can_rx_stale, 0, 65535),
            _clamp_int(si.can_rx_unknown, 0, 65535),
            # errors_count4: navigation inputs refused (GPS fixes, implausible current estimates)
            _clamp_int(float(fw.telemetry.nav_gps_rejected + fw.telemetry.nav_current_refused), 0, 65535),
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
        _BATTERY_STATUS.send(
            self._mav,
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
        _DUV_MODE_DETAIL.send(
            self._mav,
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
            fw.telemetry.nav_eta_s,  # extensions: the navigator's arrival time and progress
            fw.telemetry.nav_progress_mps,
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
        _DUV_ACTUATOR_STATE.send(
            self._mav,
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

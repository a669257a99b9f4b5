"""The firmware's CAN node: frames in -> :class:`SensorInputs`, :class:`ActuatorTargets` -> frames out.

A thin shell (I/O only, around a pure law) around :class:`~firmware_py.core.flight.FlightSoftware`.
``handle(frame_id, data)`` decodes each received frame into the protocol CanReceiver (which counts rejects by
reason: length, CRC, range, unknown id, repeated or replayed counter; wire input never raises) and marks the
sensor fresh. SYNC is also checked for plausibility (:class:`~protocol.can.sync.SyncGuard`: the step moves
forward a little, the time neither goes back nor leaps) before it may move the firmware's time; a refused
one is counted as IMPLAUSIBLE. The reject counts go into the core's inputs (``can_rx_*``), so telemetry
reports them. ``on_time(t_s)`` stamps the fresh sensors with ``t_s``
and copies them into the core's inputs. In lockstep, SYNC carries the time: the node runs the core's due
ticks, sends the actuator targets, the heartbeats that are due and STEP_DONE. In real time the process loop
calls :meth:`run_tick` from its own clock. Nothing is allocated per frame or tick: values live in
preallocated lists, frames in preallocated buffers.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from firmware_py.core.interface import FlightCore
from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.status import (
    BAD_CRC,
    BAD_LENGTH,
    IMPLAUSIBLE,
    OUT_OF_RANGE,
    REPEATED,
    REPLAYED,
    STALE,
    UNKNOWN_ID,
    accepted,
)
from protocol.can.sync import SyncGuard
from protocol.can.tx import SendFn, TxFrame
from protocol.enums import NodeId

_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi

# fresh-sensor bits
_PRESSURE = 1 << 0
_AHRS = 1 << 1
_CTD = 1 << 2
_GPS = 1 << 3
_LEAK = 1 << 4
_POWER = 1 << 5
_ACT = 1 << 6
# per actuator node, on top of _ACT: the pre-arm checks name which node is silent (a mixed bench)
_BUOY_ST = 1 << 7
_MASS_ST = 1 << 8

_RX_FRAMES = (
    "SYNC",
    "DEPTH",
    "AHRS_QUAT",
    "AHRS_EULER",
    "AHRS_RATES",
    "CTD",
    "GPS_POS",
    "GPS_STATUS",
    "LEAK",
    "POWER",
    "BUOYANCY_STATUS",
    "MASS_STATUS",
    "DROP_WEIGHT_STATUS",
)


def gamma_from_wire(gamma_rad: float) -> float:
    """Map the wire's [0, 2 pi) onto (-pi/2, 3 pi/2]: glide angles (near 0) and the vertical hang (pi) both
    sit away from the seam, so the controller never sees a 2 pi jump."""
    return (gamma_rad + _HALF_PI) % _TWO_PI - _HALF_PI


class FirmwareCanNode:
    """Bridges the flight software core to the CAN bus (see the module docstring)."""

    def __init__(self, fw: FlightCore, send: SendFn, *, heartbeat_s: float = 1.0) -> None:
        self.fw = fw
        self.heartbeat_s = heartbeat_s
        self.rx = CanReceiver(_RX_FRAMES)
        v = self.rx.values
        self._v_depth = v["DEPTH"]
        self._v_quat = v["AHRS_QUAT"]
        self._v_euler = v["AHRS_EULER"]
        self._v_rates = v["AHRS_RATES"]
        self._v_ctd = v["CTD"]
        self._v_gps = v["GPS_POS"]
        self._v_gps_st = v["GPS_STATUS"]
        self._v_leak = v["LEAK"]
        self._v_power = v["POWER"]
        self._v_buoy = v["BUOYANCY_STATUS"]
        self._v_mass = v["MASS_STATUS"]
        self._v_dw = v["DROP_WEIGHT_STATUS"]
        self._v_sync = v["SYNC"]
        self._bits = {
            CODECS["DEPTH"].frame_id: _PRESSURE,
            CODECS["AHRS_QUAT"].frame_id: _AHRS,
            CODECS["AHRS_EULER"].frame_id: _AHRS,
            CODECS["AHRS_RATES"].frame_id: _AHRS,
            CODECS["CTD"].frame_id: _CTD,
            CODECS["GPS_POS"].frame_id: _GPS,
            CODECS["GPS_STATUS"].frame_id: _GPS,
            CODECS["LEAK"].frame_id: _LEAK,
            CODECS["POWER"].frame_id: _POWER,
            CODECS["BUOYANCY_STATUS"].frame_id: _ACT | _BUOY_ST,
            CODECS["MASS_STATUS"].frame_id: _ACT | _MASS_ST,
            CODECS["DROP_WEIGHT_STATUS"].frame_id: _ACT,
        }
        self._id_sync = CODECS["SYNC"].frame_id
        self.sync_guard = SyncGuard()
        self._fresh = 0
        self._any_rx = False
        self._t_next_hb = 0.0
        self.t_s = 0.0
        #: Steps answered (lockstep) and ticks run.
        self.steps = 0
        self.ticks = 0
        self.tx_cmd_mb = TxFrame("BUOYANCY_CMD", send)
        self.tx_cmd_sh = TxFrame("SHIFTER_CMD", send)
        self.tx_cmd_rot = TxFrame("ROTATOR_CMD", send)
        self.tx_dw = TxFrame("DROP_WEIGHT_CMD", send)
        self.tx_hb = TxFrame("FW_HEARTBEAT", send)
        self.tx_node_hb = TxFrame("NODE_HB_FIRMWARE", send)
        self.tx_done = TxFrame("STEP_DONE", send)
        self._done_node = (
            self.tx_done.codec.signal_names.index("NODE") if "NODE" in self.tx_done.codec.signal_names else -1
        )
        #: Called with each SYNC step before the core ticks (the harness's hook; None on a vehicle).
        self.on_sync: Callable[[int, float], None] | None = None

    # ------------------------------------------------------------------ incoming
    def handle(self, frame_id: int, data: bytes | bytearray) -> None:
        """Decode one received frame; SYNC runs the lockstep step."""
        status = self.rx.feed(frame_id, data, self.t_s)
        if not accepted(status):
            return
        self._any_rx = True
        if frame_id == self._id_sync:
            t_s = self._v_sync[F.SYNC.SIM_TIME]
            step = self.sync_guard.accept(self._v_sync[F.SYNC.STEP], t_s)
            if step < 0:  # intact but implausible: it must not move the firmware's clock
                self.rx.counts[IMPLAUSIBLE] += 1
                self.rx.health["SYNC"].counts[IMPLAUSIBLE] += 1
                return
            if self.on_sync is not None:
                self.on_sync(step, t_s)
            ticks = self.run_tick(t_s)
            self._send_done(step, ticks)
            return
        self._fresh |= self._bits.get(frame_id, 0)

    def on_time(self, t_s: float) -> None:
        """Stamp the sensors that arrived since the last call with ``t_s`` and copy them into the core."""
        self.t_s = t_s
        si = self.fw.inputs
        fresh = self._fresh
        self._fresh = 0
        if self._any_rx:
            si.t_can_rx_s = t_s
            self._any_rx = False
        n = self.rx.counts
        si.can_rx_corrupt = float(n[BAD_LENGTH] + n[BAD_CRC] + n[OUT_OF_RANGE])
        si.can_rx_stale = float(n[REPEATED] + n[REPLAYED] + n[IMPLAUSIBLE] + n[STALE])
        si.can_rx_unknown = float(n[UNKNOWN_ID])
        if fresh & _PRESSURE:
            si.pressure_dbar = self._v_depth[F.DEPTH.PRESSURE]
            si.t_pressure_s = t_s
        if fresh & _AHRS:
            q = self._v_quat
            si.q0 = q[F.AHRS_QUAT.Q0]
            si.q1 = q[F.AHRS_QUAT.Q1]
            si.q2 = q[F.AHRS_QUAT.Q2]
            si.q3 = q[F.AHRS_QUAT.Q3]
            e = self._v_euler
            si.roll_rad = e[F.AHRS_EULER.ROLL]
            si.pitch_rad = e[F.AHRS_EULER.PITCH]
            heading = e[F.AHRS_EULER.HEADING]
            si.heading_rad = heading - _TWO_PI if heading > math.pi else heading
            w = self._v_rates
            si.p_rps = w[F.AHRS_RATES.P]
            si.q_rps = w[F.AHRS_RATES.Q]
            si.r_rps = w[F.AHRS_RATES.R]
            si.t_ahrs_s = t_s
        if fresh & _CTD:
            c = self._v_ctd
            si.ctd_cond_s_m = c[F.CTD.CONDUCTIVITY]
            si.ctd_temp_c = c[F.CTD.TEMPERATURE]
            si.ctd_pres_dbar = c[F.CTD.PRESSURE]
            si.t_ctd_s = t_s
        if fresh & _GPS:
            si.gps_lat_deg = self._v_gps[F.GPS_POS.LAT]
            si.gps_lon_deg = self._v_gps[F.GPS_POS.LON]
            si.gps_fix = 1.0 if self._v_gps_st[F.GPS_STATUS.FIX] >= 1.0 else 0.0
            si.t_gps_s = t_s
        if fresh & _LEAK:
            si.leak = 1.0 if int(self._v_leak[F.LEAK.FLAGS]) & 1 else 0.0
            si.t_leak_s = t_s
        if fresh & _POWER:
            p = self._v_power
            si.batt_v = p[F.POWER.VOLTAGE]
            si.batt_a = p[F.POWER.CURRENT]
            si.batt_wh = p[F.POWER.ENERGY]
            si.t_power_s = t_s
        if fresh & _ACT:
            si.m_b_kg = self._v_buoy[F.BUOYANCY_STATUS.M_B]
            si.r_mrx_m = self._v_mass[F.MASS_STATUS.R_MRX]
            si.gamma_rad = gamma_from_wire(self._v_mass[F.MASS_STATUS.GAMMA])
            si.drop_weight_released = 1.0 if self._v_dw[F.DROP_WEIGHT_STATUS.STATE] >= 2.0 else 0.0
            buoy = int(self._v_buoy[F.BUOYANCY_STATUS.FAULT_FLAGS]) != 0
            mass = int(self._v_mass[F.MASS_STATUS.FAULT_FLAGS])
            si.actuator_faults = float((1 if buoy else 0) | ((mass & 3) << 1))
            si.t_actuator_s = t_s
            if fresh & _BUOY_ST:
                si.t_buoyancy_s = t_s
            if fresh & _MASS_ST:
                si.t_mass_s = t_s

    # ------------------------------------------------------------------ outgoing
    def run_tick(self, t_s: float) -> int:
        """Bring the inputs up to ``t_s``, run the core's due rate groups, send targets; returns ticks run."""
        self.on_time(t_s)
        ran = self.fw.tick(t_s)
        self.ticks += ran
        if ran:
            self._send_targets()
        if t_s >= self._t_next_hb:
            self._t_next_hb = t_s + self.heartbeat_s
            self._send_heartbeats(t_s)
        return ran

    def _send_targets(self) -> None:
        # Disarmed (FlightSoftware.armed): the commands still go out, so the nodes see a live firmware,
        # but with ENABLE = 0 (hold, motor off) and never a drop-weight release. Gated here as well as in
        # the core: the last line before the wire.
        armed = self.fw.armed
        enable = 1.0 if armed else 0.0
        tg = self.fw.targets
        v = self.tx_cmd_mb.values
        v[F.BUOYANCY_CMD.TARGET_M_B] = tg.m_b_kg
        v[F.BUOYANCY_CMD.ENABLE] = enable
        self.tx_cmd_mb.emit()
        v = self.tx_cmd_sh.values
        v[F.SHIFTER_CMD.TARGET_R_MRX] = tg.r_mrx_m
        v[F.SHIFTER_CMD.ENABLE] = enable
        self.tx_cmd_sh.emit()
        v = self.tx_cmd_rot.values
        v[F.ROTATOR_CMD.TARGET_GAMMA] = tg.gamma_rad % _TWO_PI
        v[F.ROTATOR_CMD.ENABLE] = enable
        self.tx_cmd_rot.emit()
        if armed and tg.release_drop_weight and self.fw.inputs.drop_weight_released < 0.5:
            v = self.tx_dw.values
            v[F.DROP_WEIGHT_CMD.RELEASE] = 1.0
            v[F.DROP_WEIGHT_CMD.SOURCE] = float(NodeId.FIRMWARE)
            v[F.DROP_WEIGHT_CMD.ARM_KEY] = float(DROP_WEIGHT_ARM_KEY)
            self.tx_dw.emit()

    def _send_heartbeats(self, t_s: float) -> None:
        tm = self.fw.telemetry
        v = self.tx_hb.values
        v[F.FW_HEARTBEAT.MODE] = float(int(self.fw.mode))
        v[F.FW_HEARTBEAT.FAULTS] = float(tm.faults_latched & 0xFFFF)
        v[F.FW_HEARTBEAT.LEG] = float(min(max(tm.leg_index, 0), 255))
        # emit() fills COUNTER and SEQ: the freshness value the safety node's watchdog insists goes up, so a
        # loop of recorded heartbeats cannot stand in for a firmware that stopped
        self.tx_hb.emit()
        v = self.tx_node_hb.values
        v[0] = float(NodeId.FIRMWARE)
        v[1] = 1.0
        v[2] = float(int(t_s))
        n = self.rx.counts  # every frame refused, for whatever reason
        bad = n[BAD_LENGTH] + n[BAD_CRC] + n[OUT_OF_RANGE] + n[UNKNOWN_ID] + n[REPEATED] + n[REPLAYED]
        v[3] = float(min(bad + n[IMPLAUSIBLE], 65535))
        self.tx_node_hb.emit()

    def _send_done(self, step: int, ticks: int) -> None:
        v = self.tx_done.values
        v[F.STEP_DONE.STEP] = float(step)
        v[F.STEP_DONE.TICKS] = float(min(ticks, 255))
        v[F.STEP_DONE.NODE] = float(NodeId.FIRMWARE)
        self.tx_done.emit()
        self.steps += 1

"""The independent safety node: a watchdog on the firmware's heartbeat that releases the drop weight.

Like the emergency ejection system in the paper's tail fairing, it shares nothing with the flight software
but the bus. When FW_HEARTBEAT has not been seen for ``timeout_s`` (simulated time from SYNC, or a monotonic
clock on a bench), or the depth passes ``max_depth_m``, it sends SAFETY_DROP_WEIGHT_CMD with the arming key,
repeatedly, until DROP_WEIGHT_STATUS reports the release. It also answers every SYNC with STEP_DONE (node
SAFETY) so that the plant does not advance before the safety node has seen the step (lockstep determinism).
"""

from __future__ import annotations

import math

from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.status import accepted
from protocol.can.tx import SendFn, TxFrame
from protocol.enums import NodeId

STATE_MONITORING = 1
STATE_TRIPPED = 2
STATE_RELEASED = 3

_HB = CODECS["FW_HEARTBEAT"]
_SYNC = CODECS["SYNC"]
_DEPTH = CODECS["DEPTH"]
_DW_STATUS = CODECS["DROP_WEIGHT_STATUS"]


class SafetyNode:
    """Watchdog state machine; ``handle`` every received frame, it sends through ``send``."""

    def __init__(
        self, send: SendFn, *, timeout_s: float = 30.0, max_depth_m: float = 4000.0, heartbeat_s: float = 1.0
    ) -> None:
        self.timeout_s = timeout_s
        self.max_depth_dbar = max_depth_m * 1.02  # ~1.02 dbar per m of seawater at depth: a coarse margin
        self.heartbeat_s = heartbeat_s
        self.state = STATE_MONITORING
        self.t_s = 0.0
        self.t_last_fw_s = math.nan
        self.t_started_s = math.nan
        self.trip_reason = ""
        self._t_next_hb = 0.0
        self._rx = {c.frame_id: (c, c.new_values()) for c in (_HB, _SYNC, _DEPTH, _DW_STATUS)}
        self._tx_release = TxFrame("SAFETY_DROP_WEIGHT_CMD", send)
        self._tx_hb = TxFrame("SAFETY_HEARTBEAT", send)
        self._tx_done = TxFrame("STEP_DONE", send)
        self.lockstep = True

    def handle(self, frame_id: int, data: bytes | bytearray) -> None:
        """Process one received frame (anything not listened to is ignored)."""
        entry = self._rx.get(frame_id)
        if entry is None:
            return
        codec, vals = entry
        if not accepted(codec.decode_into(data, vals)):
            return
        if codec is _HB:
            self.t_last_fw_s = self.t_s
        elif codec is _DEPTH:
            if vals[F.DEPTH.PRESSURE] > self.max_depth_dbar:
                self._trip("depth limit")
        elif codec is _DW_STATUS:
            if vals[F.DROP_WEIGHT_STATUS.STATE] >= 2.0 and self.state == STATE_TRIPPED:
                self.state = STATE_RELEASED
        else:  # SYNC: the plant's clock
            self.advance(vals[F.SYNC.SIM_TIME])
            if self.lockstep:
                done = self._tx_done.values
                done[F.STEP_DONE.STEP] = vals[F.SYNC.STEP]
                done[F.STEP_DONE.NODE] = float(NodeId.SAFETY)
                self._tx_done.emit()

    def advance(self, t_s: float) -> None:
        """Move the clock to ``t_s`` and run the watchdog (called from SYNC, or by a real-time loop)."""
        self.t_s = t_s
        if math.isnan(self.t_started_s):
            self.t_started_s = t_s
        last = self.t_started_s if math.isnan(self.t_last_fw_s) else self.t_last_fw_s
        if self.state == STATE_MONITORING and t_s - last > self.timeout_s:
            self._trip("firmware silent")
        if self.state == STATE_TRIPPED:
            self._send_release()
        if t_s >= self._t_next_hb:
            self._t_next_hb = t_s + self.heartbeat_s
            hb = self._tx_hb.values
            hb[F.SAFETY_HEARTBEAT.STATE] = float(self.state)
            hb[F.SAFETY_HEARTBEAT.ARMED] = 1.0
            hb[F.SAFETY_HEARTBEAT.FW_SILENCE] = min(t_s - last, 655.35)
            self._tx_hb.emit()

    def _trip(self, reason: str) -> None:
        if self.state == STATE_MONITORING:
            self.state = STATE_TRIPPED
            self.trip_reason = reason

    def _send_release(self) -> None:
        cmd = self._tx_release.values
        cmd[F.SAFETY_DROP_WEIGHT_CMD.RELEASE] = 1.0
        cmd[F.SAFETY_DROP_WEIGHT_CMD.SOURCE] = float(NodeId.SAFETY)
        cmd[F.SAFETY_DROP_WEIGHT_CMD.ARM_KEY] = float(DROP_WEIGHT_ARM_KEY)
        self._tx_release.emit()

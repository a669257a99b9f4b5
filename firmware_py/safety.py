"""The independent safety node: a watchdog on the firmware's heartbeat that releases the drop weight.

Like the emergency ejection system in the paper's tail fairing, it shares nothing with the flight software
but the bus. When FW_HEARTBEAT has not been seen for ``timeout_s`` (simulated time from SYNC, or a monotonic
clock on a bench), or the depth passes ``max_depth_m``, it sends SAFETY_DROP_WEIGHT_CMD with the arming key,
repeatedly, until DROP_WEIGHT_STATUS reports the release. It also answers every SYNC with STEP_DONE (node
SAFETY) so that the plant does not advance before the safety node has seen the step (lockstep determinism).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.status import accepted
from protocol.enums import NodeId

SendFn = Callable[[int, bytearray], None]

STATE_MONITORING = 1
STATE_TRIPPED = 2
STATE_RELEASED = 3

_HB = CODECS["FW_HEARTBEAT"]
_SYNC = CODECS["SYNC"]
_DEPTH = CODECS["DEPTH"]
_DW_STATUS = CODECS["DROP_WEIGHT_STATUS"]
_CMD = CODECS["SAFETY_DROP_WEIGHT_CMD"]
_SHB = CODECS["SAFETY_HEARTBEAT"]
_DONE = CODECS["STEP_DONE"]


class SafetyNode:
    """Watchdog state machine; ``handle`` every received frame, it sends through ``send``."""

    def __init__(
        self, send: SendFn, *, timeout_s: float = 30.0, max_depth_m: float = 4000.0, heartbeat_s: float = 1.0
    ) -> None:
        self._send = send
        self.timeout_s = timeout_s
        self.max_depth_dbar = max_depth_m * 1.02  # ~1.02 dbar per m of seawater at depth: a coarse margin
        self.heartbeat_s = heartbeat_s
        self.state = STATE_MONITORING
        self.t_s = 0.0
        self.t_last_fw_s = math.nan
        self.t_started_s = math.nan
        self.trip_reason = ""
        self._t_next_hb = 0.0
        self._counter = 0
        self._rx = {c.frame_id: (c, c.new_values()) for c in (_HB, _SYNC, _DEPTH, _DW_STATUS)}
        self._cmd_vals = _CMD.new_values()
        self._cmd_buf = _CMD.new_buffer()
        self._shb_vals = _SHB.new_values()
        self._shb_buf = _SHB.new_buffer()
        self._done_vals = _DONE.new_values()
        self._done_buf = _DONE.new_buffer()
        self._i_release = _CMD.index("RELEASE")
        self._i_source = _CMD.index("SOURCE")
        self._i_key = _CMD.index("ARM_KEY")
        self._i_state = _SHB.index("STATE")
        self._i_armed = _SHB.index("ARMED")
        self._i_silence = _SHB.index("FW_SILENCE")
        self._i_done_step = _DONE.index("STEP")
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
            if vals[0] > self.max_depth_dbar:
                self._trip("depth limit")
        elif codec is _DW_STATUS:
            if vals[0] >= 2.0 and self.state == STATE_TRIPPED:
                self.state = STATE_RELEASED
        else:  # SYNC: the plant's clock
            self.advance(vals[1])
            if self.lockstep:
                self._done_vals[self._i_done_step] = vals[0]
                self._done_vals[F.STEP_DONE.NODE] = float(NodeId.SAFETY)
                _DONE.encode_into(self._done_vals, self._done_buf)
                self._send(_DONE.frame_id, self._done_buf)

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
            self._shb_vals[self._i_state] = float(self.state)
            self._shb_vals[self._i_armed] = 1.0
            self._shb_vals[self._i_silence] = min(t_s - last, 655.35)
            self._counter = (self._counter + 1) & 0xF
            _SHB.encode_into(self._shb_vals, self._shb_buf, self._counter)
            self._send(_SHB.frame_id, self._shb_buf)

    def _trip(self, reason: str) -> None:
        if self.state == STATE_MONITORING:
            self.state = STATE_TRIPPED
            self.trip_reason = reason

    def _send_release(self) -> None:
        self._cmd_vals[self._i_release] = 1.0
        self._cmd_vals[self._i_source] = float(NodeId.SAFETY)
        self._cmd_vals[self._i_key] = float(DROP_WEIGHT_ARM_KEY)
        self._counter = (self._counter + 1) & 0xF
        _CMD.encode_into(self._cmd_vals, self._cmd_buf, self._counter)
        self._send(_CMD.frame_id, self._cmd_buf)

"""The independent safety node: a watchdog on the firmware's heartbeat that releases the drop weight.

Like the emergency ejection system in the paper's tail fairing, it shares nothing with the flight software
but the bus. When FW_HEARTBEAT has not been seen for ``timeout_s`` (simulated time from SYNC, or a monotonic
clock on a bench), or the depth is over ``max_depth_m`` on persistent, plausible evidence, it sends
SAFETY_DROP_WEIGHT_CMD with the arming key, repeatedly, until DROP_WEIGHT_STATUS reports the release. It also
answers every SYNC with STEP_DONE (node SAFETY) so that the plant does not advance before the safety node has
seen the step (lockstep determinism).

Evidence discipline (a single bad frame must not release the weight):

* every frame goes through a protocol :class:`~protocol.can.health.CanReceiver` (length, CRC, range, rolling
  counter freshness; rejects counted by reason in :attr:`SafetyNode.rx`), SYNC also through
  :class:`~protocol.can.sync.SyncGuard` (no time leaps);
* the watchdog counts only a heartbeat whose freshness value (FW_HEARTBEAT.SEQ * 16 + COUNTER, 20 bits)
  moves forward past the last one taken: a firmware that stopped is "firmware silent" after ``timeout_s``
  however its recorded heartbeats are replayed (a loop of the last 16 keeps the 4-bit counter consecutive;
  each is REPLAYED here). DEPTH and DROP_WEIGHT_STATUS carry SEQ too: a looped DEPTH recording cannot
  stand in for a sensor that stopped, nor hide a real descent behind old samples. A firmware that restarts
  counts from 1 again (exactly what a replay of its boot looks like): it is followed once its count passes
  the last one taken, i.e. after as long as its previous run lasted; longer than ``timeout_s``, it trips;
* the depth trips only after :data:`DEPTH_TRIP_FRAMES` consecutive over-limit DEPTH frames spanning at least
  :data:`DEPTH_TRIP_S`, each plausible: within :data:`MAX_DEPTH_RATE_DBAR_S` of the last plausible sample
  for the time between them (a hull cannot move faster), implausible ones are counted and restart the run;
* cross-check: while the CTD (a second pressure sensor) is fresh and reads well below the limit, the trip
  waits until the over-limit evidence has lasted :data:`DISAGREE_TRIP_S`;
* stuck at depth: a firmware that keeps answering but stays in BOOT (FW_HEARTBEAT.MODE) while the plausible
  depth is below ``stuck_depth_m`` for ``stuck_s`` cannot bring the vehicle up: it rebooted under water and
  its pre-arm checks fail (a dead sensor is the likeliest reason for the reboot), so it stays DISARMED and
  holds its actuators, as arming requires. Nothing else would then release: its heartbeats are fresh and the
  depth is inside the limit. No bench sits 20 m deep; a pressure chamber test sets the bench inhibit.

Bench inhibit (``bench_inhibit=True``; ``duv hil safety --bench-inhibit``): what a real vehicle takes from a
physical jumper on the safety board. The node runs exactly the same watchdog and trips for the same reasons,
but goes to :data:`STATE_WOULD_RELEASE` instead of releasing and never sends SAFETY_DROP_WEIGHT_CMD; every
SAFETY_HEARTBEAT says so (ARMED 0, STATE WOULD_RELEASE, TRIP the reason), so the bench sees "would release:
firmware silent" without a weight on the desk. It is a constructor parameter only, fixed for the node's life:
no CAN frame can set or clear it. A frame that could inhibit would be forgeable by anything on the bus (the
CRC and counter protect integrity and freshness, not origin), and what it would push is the unsafe direction:
a real vehicle's release suppressed. Without a frame, nothing on the bus can make the node less safe; the
firmware's own disarmed state (the flight software's arming) never reaches this node either, so a vehicle
whose firmware dies disarmed or armed still releases (the node's independent path).
"""

from __future__ import annotations

import math
from typing import Final

from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.status import IMPLAUSIBLE, accepted
from protocol.can.sync import SyncGuard
from protocol.can.tx import SendFn, TxFrame
from protocol.enums import NodeId

STATE_MONITORING = 1
STATE_TRIPPED = 2
STATE_RELEASED = 3
#: Tripped while bench-inhibited: the release it would have sent is withheld (SAFETY_HEARTBEAT STATE 5).
STATE_WOULD_RELEASE = 5
#: SAFETY_HEARTBEAT.TRIP values (the DBC's VAL_ table).
TRIP_NONE = 0
TRIP_FIRMWARE_SILENT = 1
TRIP_DEPTH_LIMIT = 2
TRIP_STUCK_AT_DEPTH = 3
_TRIP_CODES: Final[dict[str, int]] = {
    "firmware silent": TRIP_FIRMWARE_SILENT,
    "depth limit": TRIP_DEPTH_LIMIT,
    "stuck at depth": TRIP_STUCK_AT_DEPTH,
}
#: FW_HEARTBEAT.MODE of a firmware that has not left its boot (DuvMode.BOOT; a disarmed one stays there).
MODE_BOOT: Final[float] = 0.0
#: Defaults of the stuck-at-depth rule: deeper than this [m] ... for this long in BOOT [s].
STUCK_DEPTH_M: Final[float] = 20.0
STUCK_S: Final[float] = 600.0

#: Consecutive plausible over-limit DEPTH frames needed to trip, and the time they must span [s].
DEPTH_TRIP_FRAMES: Final[int] = 10
DEPTH_TRIP_S: Final[float] = 1.0
#: Fastest plausible pressure change [dbar/s] (~5 m/s vertical; the DUV moves < 0.5 m/s) plus sensor noise.
MAX_DEPTH_RATE_DBAR_S: Final[float] = 5.0
DEPTH_NOISE_DBAR: Final[float] = 3.0
#: A CTD pressure this much below the limit disagrees with the depth sensor [dbar] ...
CTD_DISAGREE_DBAR: Final[float] = 50.0
#: ... while it is at most this old [s]; then the trip needs this long of over-limit evidence [s].
CTD_FRESH_S: Final[float] = 10.0
DISAGREE_TRIP_S: Final[float] = 30.0

_LISTENS = ("FW_HEARTBEAT", "SYNC", "DEPTH", "DROP_WEIGHT_STATUS", "CTD")


class SafetyNode:
    """Watchdog state machine; ``handle`` every received frame, it sends through ``send``."""

    def __init__(
        self,
        send: SendFn,
        *,
        timeout_s: float = 30.0,
        max_depth_m: float = 4000.0,
        heartbeat_s: float = 1.0,
        bench_inhibit: bool = False,
        stuck_depth_m: float = STUCK_DEPTH_M,
        stuck_s: float = STUCK_S,
    ) -> None:
        #: The bench jumper: trip and report, never release (fixed for the node's life; see the module doc).
        self.bench_inhibit = bench_inhibit
        #: SAFETY_DROP_WEIGHT_CMD frames sent (0 forever while inhibited).
        self.releases_sent = 0
        self.timeout_s = timeout_s
        self.max_depth_dbar = max_depth_m * 1.02  # ~1.02 dbar per m of seawater at depth: a coarse margin
        self.heartbeat_s = heartbeat_s
        self.stuck_depth_dbar = stuck_depth_m * 1.0  # shallow: ~1 dbar per m
        self.stuck_s = stuck_s
        self._t_stuck = math.nan  # since when the firmware is in BOOT below stuck_depth (NaN: it is not)
        self.state = STATE_MONITORING
        self.t_s = 0.0
        self.t_last_fw_s = math.nan
        self.t_started_s = math.nan
        self.trip_reason = ""
        self._t_next_hb = 0.0
        #: Every frame the node listens to, with per-reason reject counts.
        self.rx = CanReceiver(_LISTENS, timeouts_s=dict.fromkeys(_LISTENS))
        v = self.rx.values
        self._v_hb = v["FW_HEARTBEAT"]
        self._v_sync = v["SYNC"]
        self._v_depth = v["DEPTH"]
        self._v_dw = v["DROP_WEIGHT_STATUS"]
        self._v_ctd = v["CTD"]
        self._ids = {self.rx.health[n].codec.frame_id: i for i, n in enumerate(_LISTENS)}
        self.sync_guard = SyncGuard()
        # depth evidence
        self._p_ref = math.nan  # last plausible pressure [dbar] and when it arrived
        self._t_ref = math.nan
        self._run = 0  # consecutive plausible over-limit frames, since _t_run
        self._t_run = math.nan
        self._ctd_p = math.nan
        self._t_ctd = math.nan
        #: DEPTH frames refused as implausible (also in rx.counts[IMPLAUSIBLE], with SYNCs).
        self.depth_implausible = 0
        self._tx_release = TxFrame("SAFETY_DROP_WEIGHT_CMD", send)
        self._tx_hb = TxFrame("SAFETY_HEARTBEAT", send)
        self._tx_done = TxFrame("STEP_DONE", send)
        self.lockstep = True

    def handle(self, frame_id: int, data: bytes | bytearray) -> None:
        """Process one received frame (anything not listened to is ignored)."""
        which = self._ids.get(frame_id)
        if which is None:
            return
        if not accepted(self.rx.feed(frame_id, data, self.t_s)):
            return
        if which == 0:  # FW_HEARTBEAT
            self.t_last_fw_s = self.t_s
        elif which == 2:  # DEPTH
            self._depth(self._v_depth[F.DEPTH.PRESSURE])
        elif which == 3:  # DROP_WEIGHT_STATUS
            if self._v_dw[F.DROP_WEIGHT_STATUS.STATE] >= 2.0 and self.state == STATE_TRIPPED:
                self.state = STATE_RELEASED
        elif which == 4:  # CTD: the second pressure source
            self._ctd_p = self._v_ctd[F.CTD.PRESSURE]
            self._t_ctd = self.t_s
        else:  # SYNC: the plant's clock
            t_s = self._v_sync[F.SYNC.SIM_TIME]
            step = self.sync_guard.accept(self._v_sync[F.SYNC.STEP], t_s)
            if step < 0:
                self._implausible("SYNC")
                return
            self.advance(t_s)
            if self.lockstep:
                done = self._tx_done.values
                done[F.STEP_DONE.STEP] = float(step)
                done[F.STEP_DONE.NODE] = float(NodeId.SAFETY)
                self._tx_done.emit()

    def _implausible(self, frame: str) -> None:
        self.rx.counts[IMPLAUSIBLE] += 1
        self.rx.health[frame].counts[IMPLAUSIBLE] += 1

    def _depth(self, p_dbar: float) -> None:
        """One accepted DEPTH sample: plausibility, then the over-limit run."""
        t = self.t_s
        ref = self._p_ref
        if ref == ref and abs(p_dbar - ref) > MAX_DEPTH_RATE_DBAR_S * (t - self._t_ref) + DEPTH_NOISE_DBAR:
            self.depth_implausible += 1
            self._implausible("DEPTH")
            self._run = 0
            return
        self._p_ref = p_dbar
        self._t_ref = t
        if p_dbar <= self.max_depth_dbar:
            self._run = 0
            return
        if self._run == 0:
            self._t_run = t
        self._run += 1
        lasted = t - self._t_run
        if self._run < DEPTH_TRIP_FRAMES or lasted < DEPTH_TRIP_S:
            return
        ctd_fresh = self._t_ctd == self._t_ctd and t - self._t_ctd <= CTD_FRESH_S
        if ctd_fresh and self._ctd_p < self.max_depth_dbar - CTD_DISAGREE_DBAR and lasted < DISAGREE_TRIP_S:
            return  # the second sensor disagrees: wait for longer evidence
        self._trip("depth limit")

    def advance(self, t_s: float) -> None:
        """Move the clock to ``t_s`` and run the watchdog (called from SYNC, or by a real-time loop)."""
        self.t_s = t_s
        if math.isnan(self.t_started_s):
            self.t_started_s = t_s
        last = self.t_started_s if math.isnan(self.t_last_fw_s) else self.t_last_fw_s
        if self.state == STATE_MONITORING and t_s - last > self.timeout_s:
            self._trip("firmware silent")
        self._stuck_at_depth(t_s)
        if self.state == STATE_TRIPPED:
            self._send_release()
        if t_s >= self._t_next_hb:
            self._t_next_hb = t_s + self.heartbeat_s
            hb = self._tx_hb.values
            hb[F.SAFETY_HEARTBEAT.STATE] = float(self.state)
            hb[F.SAFETY_HEARTBEAT.ARMED] = 0.0 if self.bench_inhibit else 1.0
            hb[F.SAFETY_HEARTBEAT.FW_SILENCE] = min(t_s - last, 655.35)
            hb[F.SAFETY_HEARTBEAT.TRIP] = float(_TRIP_CODES.get(self.trip_reason, TRIP_NONE))
            self._tx_hb.emit()

    def _stuck_at_depth(self, t_s: float) -> None:
        """The stuck-at-depth rule (module docstring): BOOT below ``stuck_depth_m`` for ``stuck_s``."""
        heard = self.t_last_fw_s == self.t_last_fw_s  # a heartbeat was taken (its MODE is real)
        deep = self._p_ref == self._p_ref and self._p_ref > self.stuck_depth_dbar
        if not (heard and deep and self._v_hb[F.FW_HEARTBEAT.MODE] == MODE_BOOT):
            self._t_stuck = math.nan
            return
        if self._t_stuck != self._t_stuck:
            self._t_stuck = t_s
        elif self.state == STATE_MONITORING and t_s - self._t_stuck >= self.stuck_s:
            self._trip("stuck at depth")

    def _trip(self, reason: str) -> None:
        if self.state == STATE_MONITORING:
            # inhibited: the same detection, reported, with the release withheld (advance sends only TRIPPED)
            self.state = STATE_WOULD_RELEASE if self.bench_inhibit else STATE_TRIPPED
            self.trip_reason = reason

    @property
    def report(self) -> str:
        """One line for the bench: ``monitoring``, ``tripped: R``, ``released: R`` or ``would release: R``."""
        if self.state == STATE_WOULD_RELEASE:
            return f"would release: {self.trip_reason} (bench inhibit)"
        if self.state == STATE_TRIPPED:
            return f"tripped: {self.trip_reason}"
        if self.state == STATE_RELEASED:
            return f"released: {self.trip_reason}"
        return "monitoring" + (" (bench inhibit)" if self.bench_inhibit else "")

    def _send_release(self) -> None:
        if self.bench_inhibit:  # belt and braces: STATE_TRIPPED is unreachable while inhibited
            return
        self.releases_sent += 1
        cmd = self._tx_release.values
        cmd[F.SAFETY_DROP_WEIGHT_CMD.RELEASE] = 1.0
        cmd[F.SAFETY_DROP_WEIGHT_CMD.SOURCE] = float(NodeId.SAFETY)
        cmd[F.SAFETY_DROP_WEIGHT_CMD.ARM_KEY] = float(DROP_WEIGHT_ARM_KEY)
        self._tx_release.emit()

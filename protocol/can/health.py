"""The receiving side of the CAN contract (:class:`CanReceiver`): dispatch by id, decode, and keep per-frame
health.

A :class:`CanReceiver` owns one preallocated values list per subscribed frame. ``feed(frame_id, data, t_s)``
never raises on wire input: it returns a status code (:mod:`protocol.can.status`) and counts every reject by
reason, per frame and in total. ``poll(t_s)`` marks frames stale whose timeout (simulated time, passed in by
the caller) has run out. Rolling counters of end-to-end frames detect repeated frames (dropped) and
missing frames (accepted; the lost ones are counted).

Freshness (a replayed or delayed frame must not pass): a protected frame is accepted only when its counter is
1 to :data:`COUNTER_WINDOW` ahead of the last accepted one, and, for a jump of ``d > 1`` on a cyclic frame,
only when at least ``(d - 1) / 2`` periods have passed since that one (``d - 1`` frames were lost, so about
``d`` periods must have gone by). Anything else is REPLAYED: a copy of a frame 2 to 15 transmissions old,
replayed between two genuine frames, is refused. After a real gap longer than the window the receiver
resynchronises on :data:`RESYNC_FRAMES` consecutive frames whose counters follow each other, or once the
frame has gone stale.

The 4-bit counter repeats every 16 frames: it cannot tell a frame replayed exactly 15 transmissions late,
right before the genuine one, from that genuine one, and a loop of a sender's last 16 frames keeps it
consecutive forever. Frames that carry ``SEQ`` (the counter's wrap count; :mod:`protocol.can.codec`) are
also checked on their freshness value ``SEQ * 16 + COUNTER``: it must move forward (by less than half its
modulo) past the last accepted one, and by no more than the time since then allows (``ahead - 1`` frames
lost need ``(ahead - 1) / 2`` of the sender's shortest intervals); anything else is REPLAYED. The baseline
survives staleness (a replay cannot wait for a stale frame and start over); only a new CanReceiver forgets it.
A sender that restarts counts from 1 again, exactly what a replay of its boot looks like: it is followed
once its freshness value passes the last one taken (after as many frames as its previous run sent).

Usage on a hot path::

    rx = CanReceiver()                       # every frame of the DBC
    euler = rx.values["AHRS_EULER"]       # look up once
    ...
    rx.feed(msg.arbitration_id, msg.data, t_s)
    pitch_rad = euler[AHRS_EULER.PITCH]
"""

from __future__ import annotations

from collections.abc import Iterable

from protocol.can.codec import CODECS, COUNTER_MODULO, Buffer, DecodeFn, FrameCodec
from protocol.can.status import (
    MISSING,
    N_STATUS,
    OK,
    REPEATED,
    REPLAYED,
    SATURATED,
    STALE,
    UNKNOWN_ID,
)
from userinput.errors import ConfigError

#: Default timeout of a cyclic frame, in periods (a frame is stale after this many periods of silence).
TIMEOUT_PERIODS = 3.0
#: Largest counter jump accepted (up to 6 frames lost in a row); half the 4-bit counter's range less one.
COUNTER_WINDOW = 7
#: Consecutive out-of-window frames with consecutive counters after which the receiver follows them.
RESYNC_FRAMES = 3


class FrameHealth:
    """Health of one frame at one receiver: last arrival, last counter, counts by status."""

    __slots__ = (
        "codec",
        "timeout_s",
        "last_rx_s",
        "last_counter",
        "stale",
        "counts",
        "resync_counter",
        "resync_run",
        "last_fresh",
    )

    def __init__(self, codec: FrameCodec, timeout_s: float | None) -> None:
        self.codec = codec
        #: Silence after which the frame is stale (None: never, e.g. event frames).
        self.timeout_s = timeout_s
        #: Simulated time of the last accepted frame (None before the first).
        self.last_rx_s: float | None = None
        #: Counter of the last accepted frame (-1: none yet, or resynchronising after staleness).
        self.last_counter = -1
        #: True while the frame is timed out (set by CanReceiver.poll, cleared by the next accepted frame).
        self.stale = False
        #: Per-status counts, indexed by status code. counts[OK] = every accepted frame (also those returned
        #: as SATURATED or MISSING), counts[SATURATED] = accepted with a clamped value, counts[MISSING] =
        #: frames lost before an accepted one (not events), the rest = dropped frames by reason.
        self.counts = [0] * N_STATUS
        #: Counter of the last frame refused as REPLAYED, and how many in a row followed each other.
        self.resync_counter = -1
        self.resync_run = 0
        #: Freshness value SEQ * 16 + COUNTER of the last accepted frame (-1: none yet, or no SEQ).
        self.last_fresh = -1

    def age_s(self, t_s: float) -> float:
        """Time since the last accepted frame (inf before the first)."""
        return float("inf") if self.last_rx_s is None else t_s - self.last_rx_s


class CanReceiver:
    """Dispatch frames by id to their codecs and track health; see the module docstring."""

    def __init__(
        self,
        frames: Iterable[str] | None = None,
        timeouts_s: dict[str, float | None] | None = None,
        timeout_periods: float = TIMEOUT_PERIODS,
    ) -> None:
        names = list(CODECS) if frames is None else list(frames)
        overrides = timeouts_s or {}
        for name in list(names) + list(overrides):
            if name not in CODECS:
                raise ConfigError("Receiver", name, "must be a frame of protocol/duv.dbc")
        if not timeout_periods > 0.0:
            raise ConfigError("Receiver", "timeout_periods", f"must be > 0 (got {timeout_periods})")
        #: Decoded physical values per frame name (written only by accepted frames).
        self.values: dict[str, list[float]] = {}
        #: Health per frame name.
        self.health: dict[str, FrameHealth] = {}
        #: Totals per status over all frames, including UNKNOWN_ID and STALE.
        self.counts = [0] * N_STATUS
        # frame id -> (codec, its decoder, whether it is end-to-end protected, values, scratch for end-to-end
        # frames, health, SEQ index or -1, freshness modulo); the decoder and the flags read once: each read
        # of a codec's field is a dict lookup
        self._slots: dict[
            int, tuple[FrameCodec, DecodeFn, bool, list[float], list[float], FrameHealth, int, int]
        ] = {}
        for name in names:
            codec = CODECS[name]
            timeout = overrides.get(name, _default_timeout(codec, timeout_periods))
            health = FrameHealth(codec, timeout)
            values = codec.new_values()
            self.values[name] = values
            self.health[name] = health
            slot = (
                codec,
                codec.decode_into,
                codec.has_crc,
                values,
                codec.new_values(),
                health,
                codec.seq_index,
                codec.freshness_modulo,
            )
            self._slots[codec.frame_id] = slot
        self._polled = tuple(h for h in self.health.values() if h.timeout_s is not None)

    def feed(self, frame_id: int, data: Buffer, t_s: float) -> int:
        """Decode one frame received at simulated time ``t_s``; returns its status (never raises)."""
        slot = self._slots.get(frame_id)
        if slot is None:
            self.counts[UNKNOWN_ID] += 1
            return UNKNOWN_ID
        codec, decode, has_crc, values, scratch, health, seq_index, modulo = slot
        if has_crc:
            # Decode into scratch first: a repeated frame must not touch the values.
            status = decode(data, scratch)
            if status <= SATURATED:
                counter = codec.last_counter
                last = health.last_counter
                lost = 0
                if last >= 0:
                    delta = (counter - last) % COUNTER_MODULO
                    if delta == 0:
                        status = REPEATED
                    elif not self._fresh(codec, health, delta, t_s) and not self._resync(health, counter):
                        status = REPLAYED
                    else:
                        lost = delta - 1
                if seq_index >= 0 and status != REPEATED and status != REPLAYED:
                    fresh = int(scratch[seq_index]) * COUNTER_MODULO + counter
                    if health.last_fresh >= 0:
                        ahead = (fresh - health.last_fresh) % modulo
                        if ahead == 0 or 2 * ahead >= modulo or not self._in_time(codec, health, ahead, t_s):
                            status = REPLAYED
                        else:
                            lost = ahead - 1
                    if status != REPLAYED:
                        health.last_fresh = fresh
                if status != REPEATED and status != REPLAYED:
                    if lost > 0:
                        health.counts[MISSING] += lost
                        self.counts[MISSING] += lost
                        if status == OK:
                            status = MISSING
                    health.last_counter = counter
                    health.resync_run = 0
                    values[:] = scratch
        else:
            status = decode(data, values)
        if status > MISSING:
            health.counts[status] += 1
            self.counts[status] += 1
            return status
        if status == SATURATED:
            health.counts[SATURATED] += 1
            self.counts[SATURATED] += 1
        health.counts[OK] += 1
        self.counts[OK] += 1
        health.last_rx_s = t_s
        health.stale = False
        return status

    @staticmethod
    def _fresh(codec: FrameCodec, health: FrameHealth, delta: int, t_s: float) -> bool:
        """A counter ``delta`` ahead is plausible: inside the window and, for a jump, enough time passed."""
        if delta > COUNTER_WINDOW:
            return False
        period = codec.cycle_time_s
        if delta == 1 or period is None or health.last_rx_s is None:
            return True
        return t_s - health.last_rx_s >= 0.5 * (delta - 1) * period

    @staticmethod
    def _in_time(codec: FrameCodec, health: FrameHealth, ahead: int, t_s: float) -> bool:
        """A freshness value ``ahead`` of the last one is plausible for the time since it: ``ahead - 1``
        frames lost need ``(ahead - 1) / 2`` of the sender's shortest intervals (a leap no clock allows is
        refused: one frame must not lock out the genuine ones that follow)."""
        if ahead == 1 or health.last_rx_s is None:
            return True
        fastest = codec.min_interval_s if codec.min_interval_s is not None else codec.cycle_time_s
        if fastest is None:
            return True
        return t_s - health.last_rx_s >= 0.5 * (ahead - 1) * fastest

    @staticmethod
    def _resync(health: FrameHealth, counter: int) -> bool:
        """Track refused frames; True once RESYNC_FRAMES of them in a row had consecutive counters."""
        prev = health.resync_counter
        health.resync_counter = counter
        if prev >= 0 and (counter - prev) % COUNTER_MODULO == 1:
            health.resync_run += 1
        else:
            health.resync_run = 1
        return health.resync_run >= RESYNC_FRAMES

    def poll(self, t_s: float) -> int:
        """Mark frames whose timeout ran out at ``t_s`` stale; returns how many became stale now.

        A frame that never arrived counts as stale once its timeout has passed since ``t_s = 0``.
        """
        newly = 0
        for health in self._polled:
            if health.stale:
                continue
            last = 0.0 if health.last_rx_s is None else health.last_rx_s
            timeout = health.timeout_s
            if timeout is not None and t_s - last > timeout:
                health.stale = True
                health.last_counter = -1  # resynchronise on the next frame
                health.counts[STALE] += 1
                self.counts[STALE] += 1
                newly += 1
        return newly

    def node_counts(self, node: str) -> list[int]:
        """Per-status counts summed over the frames that ``node`` sends (DBC senders)."""
        total = [0] * N_STATUS
        for health in self.health.values():
            if node in health.codec.senders:
                for i, n in enumerate(health.counts):
                    total[i] += n
        return total

    def accepted(self) -> int:
        """Frames accepted so far (all frames)."""
        return self.counts[OK]


def freshness_value(name: str, data: Buffer) -> int:
    """The freshness value ``SEQ * 16 + COUNTER`` of one intact frame of ``name`` (-1: the frame has no SEQ,
    or it does not decode). For tools and tests (fuzz oracles, replay checks); it allocates."""
    codec = CODECS[name]
    if codec.seq_index < 0:
        return -1
    values = codec.new_values()
    if codec.decode_into(data, values) > SATURATED:
        return -1
    return int(values[codec.seq_index]) * COUNTER_MODULO + (data[len(data) - 2] & (COUNTER_MODULO - 1))


def _default_timeout(codec: FrameCodec, periods: float) -> float | None:
    return None if codec.cycle_time_s is None else periods * codec.cycle_time_s


__all__ = [
    "COUNTER_WINDOW",
    "RESYNC_FRAMES",
    "TIMEOUT_PERIODS",
    "CanReceiver",
    "FrameHealth",
    "freshness_value",
]

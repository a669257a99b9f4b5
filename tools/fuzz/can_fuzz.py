"""CAN fuzz target: random, mutated and replayed frames between a genuine plant stream, into the real nodes.

The firmware's :class:`~firmware_py.can_node.FirmwareCanNode` (with its flight software core ticking on each
genuine SYNC) and the :class:`~firmware_py.safety.SafetyNode` receive, per case, one fuzz frame: a random id
and length, a known id with a random payload (its CRC made right half the time, so the range, counter and
plausibility checks are reached), a mutated or replayed genuine frame. Every tenth case a genuine step goes
out first (sensors at 100 dbar, then SYNC), as the plant would send it.

Oracle (accepted-but-invalid): a received value outside its DBC range, an infinite input, the firmware's
clock going back or leaping ahead of the genuine one by more than a SYNC may, the safety node tripping on
depth (the genuine depth is 100 dbar, far from its limit).
"""

from __future__ import annotations

import math
import random

from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.inputs import SENSOR_INPUT_FIELDS
from firmware_py.core.mission import load_mission
from firmware_py.safety import SafetyNode
from protocol.can import CODECS, Status
from protocol.can.crc import frame_crc
from protocol.can.sync import MAX_TIME_JUMP_S
from protocol.can.tx import TxFrame
from tools.fuzz.paths import MISSION

#: Genuine frames per step, as the plant sends them (values set in :meth:`CanTarget._genuine_step`).
_GENUINE = (
    "DEPTH",
    "AHRS_QUAT",
    "AHRS_EULER",
    "AHRS_RATES",
    "CTD",
    "POWER",
    "LEAK",
    "BUOYANCY_STATUS",
    "MASS_STATUS",
    "DROP_WEIGHT_STATUS",
    "SYNC",
)
_IDS = sorted(c.frame_id for c in CODECS.values())
_BY_ID = {c.frame_id: c for c in CODECS.values()}
#: A fresh vehicle every this many cases (state from earlier cases must not mask later findings).
RESET_EVERY = 20_000


class CanTarget:
    """See the module docstring."""

    name = "can"

    def __init__(self) -> None:
        self._mission = load_mission(MISSION)
        self._totals: dict[str, int] = {}
        self._reset()

    def _reset(self) -> None:
        if hasattr(self, "node"):
            self._add_counts()
        self.fw: FlightSoftware = build_flight_software(self._mission, auto_start=False)
        self.safety = SafetyNode(lambda _i, _d: None)
        self.node = FirmwareCanNode(self.fw, self._fw_send)
        self._tx = {n: TxFrame(n, self._plant_send) for n in _GENUINE}
        self._history: list[tuple[int, bytes]] = []
        self.k = 0
        self.t_genuine = 0.0
        self.cases = 0

    def _fw_send(self, frame_id: int, data: bytearray) -> None:
        self.safety.handle(frame_id, data)  # FW_HEARTBEAT and the rest reach the safety node

    def _plant_send(self, frame_id: int, data: bytearray) -> None:
        frame = bytes(data)
        if len(self._history) >= 64:
            del self._history[0]
        self._history.append((frame_id, frame))
        self._deliver(frame_id, frame)

    def _deliver(self, frame_id: int, data: bytes) -> None:
        self.node.handle(frame_id, data)
        self.safety.handle(frame_id, data)

    def _genuine_step(self) -> None:
        tx = self._tx
        tx["DEPTH"].values[0] = 100.0
        q = tx["AHRS_QUAT"].values
        q[0], q[1], q[2], q[3] = 0.7071, 0.0, 0.7071, 0.0
        tx["CTD"].values[0], tx["CTD"].values[1], tx["CTD"].values[2] = 4.5, 12.0, 100.0
        p = tx["POWER"].values
        p[0], p[1], p[2] = 28.0, 1.0, 900.0
        for name in _GENUINE[:-1]:
            tx[name].emit()
        s = tx["SYNC"].values
        s[0], s[1] = float(self.k % 65536), self.k * 0.1
        self.t_genuine = self.k * 0.1
        self.k += 1
        tx["SYNC"].emit()

    def _fuzz_frame(self, rng: random.Random) -> tuple[int, bytes]:
        kind = rng.random()
        if kind < 0.25 or not self._history:
            return rng.randrange(0x800), rng.randbytes(rng.randrange(9))
        if kind < 0.65:
            fid = rng.choice(_IDS)
            codec = _BY_ID[fid]
            data = bytearray(rng.randbytes(codec.length))
            if codec.has_crc and rng.random() < 0.5:
                data[-1] = frame_crc(fid, data[:-1])
            return fid, bytes(data)
        fid, frame = rng.choice(self._history)
        if kind < 0.8:  # replayed as it was
            return fid, frame
        data = bytearray(frame)
        for _ in range(rng.randrange(1, 4)):
            if data:
                data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
        codec = _BY_ID[fid]
        if codec.has_crc and data and rng.random() < 0.5:
            data[-1] = frame_crc(fid, data[:-1])
        return fid, bytes(data)

    def case(self, rng: random.Random) -> str:
        """One fuzz frame (after a genuine step every tenth case); '' or what was wrongly accepted."""
        if self.cases >= RESET_EVERY:
            self._reset()
        if self.cases % 10 == 0:
            self._genuine_step()
        self.cases += 1
        t_before = self.node.t_s
        fid, data = self._fuzz_frame(rng)
        self._deliver(fid, data)
        return self._check(t_before, fid, data)

    def _check(self, t_before: float, fid: int, data: bytes) -> str:
        t = self.node.t_s
        if t < t_before or t > self.t_genuine + MAX_TIME_JUMP_S:
            return f"clock {t_before:g} -> {t:g} s by frame 0x{fid:03X} {data.hex()}"
        codec = _BY_ID.get(fid)
        values = self.node.rx.values.get(codec.name) if codec is not None else None
        if codec is not None and values is not None:
            for spec, v in zip(codec.signals, values, strict=True):
                half = 0.5 * spec.scale  # raw * scale rounds: 99.99000000000001 is the DBC's 99.99
                if not spec.minimum - half <= v <= spec.maximum + half:
                    return (
                        f"{codec.name}.{spec.name} = {v!r} outside its DBC range by 0x{fid:03X} {data.hex()}"
                    )
        si = self.fw.inputs
        for slot in SENSOR_INPUT_FIELDS:
            v = getattr(si, slot)
            if isinstance(v, float) and math.isinf(v):
                return f"inputs.{slot} = {v} by 0x{fid:03X} {data.hex()}"
        if self.safety.trip_reason == "depth limit":
            return f"safety node tripped on depth by 0x{fid:03X} {data.hex()}"
        return ""

    def _add_counts(self) -> None:
        for prefix, counts in (("firmware", self.node.rx.counts), ("safety", self.safety.rx.counts)):
            for status, n in enumerate(counts):
                if n:
                    key = f"{prefix}_{Status(status).name.lower()}"
                    self._totals[key] = self._totals.get(key, 0) + n

    def counters(self) -> dict[str, int]:
        """Frames each node accepted (ok) and refused, by reason, over the campaign."""
        self._add_counts()
        out = dict(self._totals)
        self._totals = {}
        self._reset_counts_only()
        return out

    def _reset_counts_only(self) -> None:
        for counts in (self.node.rx.counts, self.safety.rx.counts):
            for i in range(len(counts)):
                counts[i] = 0

"""Bus-load budget computed from the DBC: declared rates times worst-case (bit-stuffed) frame lengths.

Rates: cyclic frames at ``1 / GenMsgCycleTime``; event frames at their declared worst case
``1 / GenMsgDelayTime`` (the minimum interval between two transmissions); frames that are both add the two.
Worst-case bits of a standard 11-bit data frame with n data bytes, including stuff bits and the 3-bit
interframe space: ``47 + 8n + floor((34 + 8n - 1) / 4)`` (Davis, Burns, Bril, Lukkien 2007): 135 bits for
n = 8.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from protocol.can.codec import CODECS, FrameCodec

#: Bit rates the budget reports (bit/s).
BITRATES_BPS: tuple[int, ...] = (500_000, 1_000_000)
#: The nominal set must stay below this share of a 500 kbit/s bus.
MAX_LOAD_500K: float = 0.30


def worst_case_bits(n_bytes: int) -> int:
    """Worst-case length in bits of a standard-id data frame with ``n_bytes`` of data (with stuffing, IFS)."""
    if not 0 <= n_bytes <= 8:
        raise ValueError(f"classic CAN carries 0..8 data bytes, not {n_bytes}")
    return 47 + 8 * n_bytes + (34 + 8 * n_bytes - 1) // 4


@dataclass(frozen=True)
class FrameLoad:
    """One frame's share of the bus."""

    name: str
    frame_id: int
    length: int
    rate_hz: float  # cyclic + worst-case event rate
    bits: int
    load_bps: float


def frame_rate_hz(codec: FrameCodec) -> float:
    """Declared worst-case rate of a frame (cyclic rate plus worst-case event rate)."""
    rate = 0.0
    if codec.cycle_time_s is not None:
        rate += 1.0 / codec.cycle_time_s
    if codec.min_interval_s is not None:
        rate += 1.0 / codec.min_interval_s
    return rate


def frame_loads(codecs: Iterable[FrameCodec] | None = None) -> list[FrameLoad]:
    """Per-frame loads in id (priority) order."""
    items = sorted(CODECS.values() if codecs is None else codecs, key=lambda c: c.frame_id)
    loads = []
    for c in items:
        rate = frame_rate_hz(c)
        bits = worst_case_bits(c.length)
        loads.append(FrameLoad(c.name, c.frame_id, c.length, rate, bits, rate * bits))
    return loads


def total_bps(loads: Iterable[FrameLoad]) -> float:
    """Sum of the loads in bit/s."""
    return sum(f.load_bps for f in loads)


def budget_report() -> dict[str, object]:
    """The whole budget as plain data (what ``duv can budget --json`` prints)."""
    loads = frame_loads()
    total = total_bps(loads)
    return {
        "frames": [
            {
                "name": f.name,
                "id": f"0x{f.frame_id:03X}",
                "bytes": f.length,
                "rate_hz": f.rate_hz,
                "worst_case_bits": f.bits,
                "load_bps": f.load_bps,
            }
            for f in loads
        ],
        "total_bps": total,
        "frames_per_s": sum(f.rate_hz for f in loads),
        "load": {str(rate): total / rate for rate in BITRATES_BPS},
        "max_load_500k": MAX_LOAD_500K,
    }

"""Receive status codes: what a decoder or receiver made of one frame.

The codes are small ints, ordered: everything up to :data:`MISSING` means "accepted, values written";
everything above means "dropped, values untouched". Hot paths compare against the
module-level ints; :class:`Status` names them for logs and tools.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Final


class Status(IntEnum):
    """Outcome of decoding/receiving one frame (also the index into per-reason counters)."""

    OK = 0
    SATURATED = 1  # accepted; a signal was outside its DBC range and clamped (DuvRangePolicy "Saturate")
    MISSING = 2  # accepted; the counter jumped, frames before it were lost (counts[MISSING] = frames lost)
    BAD_LENGTH = 3  # dropped: DLC differs from the DBC length
    BAD_CRC = 4  # dropped: CRC-8 mismatch
    OUT_OF_RANGE = 5  # dropped: a raw value outside its DBC range (DuvRangePolicy "Reject", the default)
    UNKNOWN_ID = 6  # dropped: id not in the DBC (or not subscribed)
    REPEATED = 7  # dropped: same rolling counter as the last accepted frame
    STALE = 8  # not a frame outcome: a frame did not arrive within its timeout (counted once per episode)
    REPLAYED = 9  # dropped: counter outside the freshness window, or too far ahead for the time elapsed
    IMPLAUSIBLE = 10  # dropped by the node: intact, but its content cannot be true (e.g. a SYNC time jump)


OK: Final = 0
SATURATED: Final = 1
MISSING: Final = 2
BAD_LENGTH: Final = 3
BAD_CRC: Final = 4
OUT_OF_RANGE: Final = 5
UNKNOWN_ID: Final = 6
REPEATED: Final = 7
STALE: Final = 8
REPLAYED: Final = 9
IMPLAUSIBLE: Final = 10

#: Number of status codes (length of every per-reason counter list).
N_STATUS: Final = 11


def accepted(status: int) -> bool:
    """True when the frame's values were written (OK, SATURATED, MISSING)."""
    return status <= MISSING

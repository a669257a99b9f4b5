"""CRC-8 SAE J1850 (the AUTOSAR ``Crc_CalculateCRC8``): polynomial 0x1D, init 0xFF, xor-out 0xFF.

End-to-end protected frames carry ``CRC = crc8(id_lo, id_hi, payload[:-1])``: the frame id is folded in first
(AUTOSAR E2E profile 1 "data id both bytes") so a frame copied onto another id fails its check. The hot
codecs do not call :func:`crc8`; they start from :func:`frame_seed` (the register after the two id bytes,
computed once per frame) and step two bytes at a time through :data:`TABLE16`.
"""

from __future__ import annotations

from collections.abc import Iterable

POLY = 0x1D
INIT = 0xFF
XOR_OUT = 0xFF


def _table8() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        reg = byte
        for _ in range(8):
            reg = ((reg << 1) ^ POLY) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
        table.append(reg)
    return tuple(table)


#: One-byte step: ``reg = TABLE8[reg ^ byte]`` (the register is kept without the final xor).
TABLE8: tuple[int, ...] = _table8()

#: Two-byte step: ``reg = TABLE16[((reg ^ b0) << 8) | b1]`` equals two TABLE8 steps. A big-endian 16-bit
#: word w of (b0, b1) gives ``TABLE16[w ^ (reg << 8)]``.
#: 65,536 small ints (cached objects): 512 KiB of pointers.
TABLE16: tuple[int, ...] = tuple(TABLE8[TABLE8[hi] ^ lo] for hi in range(256) for lo in range(256))


def crc8_update(reg: int, data: Iterable[int]) -> int:
    """Advance the raw register ``reg`` (no final xor) over ``data``."""
    for byte in data:
        reg = TABLE8[reg ^ byte]
    return reg


def crc8(data: Iterable[int], seed: int = INIT) -> int:
    """CRC-8 SAE J1850 of ``data`` (check value: ``crc8(b"123456789") == 0x4B``)."""
    return crc8_update(seed, data) ^ XOR_OUT


def frame_seed(frame_id: int) -> int:
    """Raw register after the frame id's low and high byte: the start value for the payload."""
    return crc8_update(INIT, (frame_id & 0xFF, (frame_id >> 8) & 0xFF))


def frame_crc(frame_id: int, payload: Iterable[int]) -> int:
    """The CRC byte of an end-to-end protected frame over ``payload`` (every byte before the CRC byte)."""
    return crc8_update(frame_seed(frame_id), payload) ^ XOR_OUT

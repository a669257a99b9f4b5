"""Wire limits: the range of each MAVLink field and CAN signal that a mission or parameter value reaches.

A mission that ``duv mission check`` accepted used to kill the flight executable: 65,536 legs overflowed
MISSION_CURRENT's uint16 fields. The validators (:mod:`firmware_py.core.mission`,
:mod:`firmware_py.core.params`) now
bound every such value by the field it is sent in, and the bound is read here from the wire schema itself,
never typed a second time: pymavlink's generated dialect (``protocol/mavlink/_generated``) for MAVLink
fields, the DBC (``protocol/duv.dbc`` through :data:`protocol.can.CODECS`) for CAN signals. Widening or
narrowing a field in the schema moves the validator's limit with it; tests/test_hardening_wire_limits.py walks
the schema to check that every field the firmware sends is either listed here (with its limit) or carries
no configured value.

A reference to a wire field is ``(wire, message, field)``: ``("mavlink", "MISSION_CURRENT", "total")`` or
``("can", "FW_HEARTBEAT", "LEG")``. Host and vehicle side alike; nothing here runs per tick.
"""

from __future__ import annotations

from typing import Any, Final

import protocol.mavlink as pm
from protocol.can import CODECS

WireRef = tuple[str, str, str]

#: Range of each MAVLink integer type (the C types mavgen writes in ``fieldtypes``).
_MAVLINK_INT_RANGES: Final[dict[str, tuple[int, int]]] = {
    "uint8_t": (0, 2**8 - 1),
    "int8_t": (-(2**7), 2**7 - 1),
    "uint16_t": (0, 2**16 - 1),
    "int16_t": (-(2**15), 2**15 - 1),
    "uint32_t": (0, 2**32 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
    "uint64_t": (0, 2**64 - 1),
    "int64_t": (-(2**63), 2**63 - 1),
}
#: Largest finite float32 (a MAVLink ``float`` field).
FLOAT32_MAX: Final[float] = 3.4028234663852886e38
#: Integers up to this magnitude survive a float32 exactly (PARAM_VALUE carries an int parameter in a float).
FLOAT32_EXACT_INT: Final[int] = 2**24

#: The wire fields that carry a mission's leg index. The index runs from 0 to the number of legs (it equals
#: the number of legs once the mission is done), so the number of legs is bounded by each field's maximum.
LEG_INDEX_FIELDS: Final[tuple[WireRef, ...]] = (
    ("mavlink", "MISSION_CURRENT", "seq"),
    ("mavlink", "MISSION_CURRENT", "total"),
    ("mavlink", "DUV_MODE_DETAIL", "leg_index"),
    ("can", "FW_HEARTBEAT", "LEG"),
)
#: Values at the top of a field that mean something else: MISSION_CURRENT.total = UINT16_MAX is "no mission
#: on the vehicle" (MAVLink common.xml), so a mission may not have that many legs.
RESERVED_AT_MAX: Final[dict[WireRef, int]] = {("mavlink", "MISSION_CURRENT", "total"): 1}
#: The wire fields that carry a glide leg's yo count (the count within the leg).
YO_COUNT_FIELDS: Final[tuple[WireRef, ...]] = (("mavlink", "DUV_MODE_DETAIL", "yo_count"),)
#: PARAM_VALUE.param_value carries every parameter (float32); PARAM_VALUE.param_count and param_index the
#: number of parameters; param_id (char[16]) the name.
PARAM_VALUE_FIELD: Final[WireRef] = ("mavlink", "PARAM_VALUE", "param_value")
PARAM_COUNT_FIELDS: Final[tuple[WireRef, ...]] = (
    ("mavlink", "PARAM_VALUE", "param_count"),
    ("mavlink", "PARAM_VALUE", "param_index"),
)
PARAM_ID_FIELD: Final[WireRef] = ("mavlink", "PARAM_VALUE", "param_id")


def _mavlink_class(message: str) -> Any:
    cls = getattr(pm.mavlink_module(), f"MAVLink_{message.lower()}_message", None)
    if cls is None:
        raise KeyError(f"no MAVLink message {message}")
    return cls


def mavlink_field_type(message: str, field: str) -> str:
    """The C type of one MAVLink field as the generated dialect declares it (``uint16_t``, ``float``, ...)."""
    cls = _mavlink_class(message)
    return str(cls.fieldtypes[list(cls.fieldnames).index(field)])


def mavlink_array_length(message: str, field: str) -> int:
    """Array length of one MAVLink field (0 for a scalar); ``char[16]`` is 16."""
    cls = _mavlink_class(message)
    # array_lengths follows the wire order (ordered_fieldnames), not the declaration order
    return int(cls.array_lengths[list(cls.ordered_fieldnames).index(field)])


def mavlink_range(message: str, field: str) -> tuple[float, float]:
    """What one scalar MAVLink field can carry: its integer type's range, +-FLOAT32_MAX for ``float``."""
    ftype = mavlink_field_type(message, field)
    if ftype == "float":
        return -FLOAT32_MAX, FLOAT32_MAX
    if ftype == "double":
        return -1.7976931348623157e308, 1.7976931348623157e308
    lo, hi = _MAVLINK_INT_RANGES[ftype]
    return float(lo), float(hi)


def can_range(frame: str, signal: str) -> tuple[float, float]:
    """The physical range of one CAN signal as the DBC declares it (``[min|max]``)."""
    codec = CODECS[frame]
    spec = codec.signals[codec.index(signal)]
    return float(spec.minimum), float(spec.maximum)


def wire_range(ref: WireRef) -> tuple[float, float]:
    """The range of ``ref`` from the schema (less any value reserved at the top, :data:`RESERVED_AT_MAX`)."""
    wire, message, field = ref
    if wire == "mavlink":
        lo, hi = mavlink_range(message, field)
    elif wire == "can":
        lo, hi = can_range(message, field)
    else:
        raise KeyError(f"unknown wire {wire!r}")
    return lo, hi - RESERVED_AT_MAX.get(ref, 0)


def describe(ref: WireRef) -> str:
    """``MAVLink MISSION_CURRENT.total`` / ``CAN FW_HEARTBEAT.LEG``, for error messages and docs."""
    wire, message, field = ref
    return f"{'MAVLink' if wire == 'mavlink' else 'CAN'} {message}.{field}"


def tightest_max(refs: tuple[WireRef, ...]) -> tuple[float, WireRef]:
    """The smallest maximum among ``refs`` and the field that sets it."""
    best = min(refs, key=lambda r: wire_range(r)[1])
    return wire_range(best)[1], best


def max_legs() -> tuple[int, WireRef]:
    """The most legs a mission may have (every leg index, done included, fits its fields), and the field."""
    hi, ref = tightest_max(LEG_INDEX_FIELDS)
    return int(hi), ref


def max_yo_count() -> tuple[int, WireRef]:
    """The largest ``yo_count`` of a glide leg that fits its fields, and the field."""
    hi, ref = tightest_max(YO_COUNT_FIELDS)
    return int(hi), ref


def max_param_name_len() -> int:
    """PARAM_VALUE.param_id's length (a parameter name must fit it)."""
    return mavlink_array_length(PARAM_ID_FIELD[1], PARAM_ID_FIELD[2])


def max_param_count() -> int:
    """The most parameters PARAM_VALUE's count and index fields can number (index = count - 1 at most)."""
    return int(min(wire_range(r)[1] for r in PARAM_COUNT_FIELDS))

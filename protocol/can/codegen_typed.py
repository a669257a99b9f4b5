"""The frame codecs as generated Python: the source of protocol/can/codecs_typed.py, the one implementation.

Each DBC frame gets ``encode_<NAME>``/``decode_<NAME>`` with its constants folded in (scale, offset, raw
limits, CRC seed): each byte by shift and mask, the CRC over the bytes just made, and
:func:`round_half_even` in place of ``round()``. The code is typed, so the native build compiles it to plain C
arithmetic (mypyc would box every ``struct`` and ``round()`` argument); interpreted it runs as it stands.
protocol.can.codec binds these functions to its :class:`~protocol.can.codec.FrameCodec` objects at import
(no code is generated, exec'd or hashed there).

The generated module is committed. ``duv can docs`` rewrites it from protocol/duv.dbc; ``duv can docs
--check`` and tests/test_can_codegen.py fail when the committed file is not what this generator writes for
the DBC, so drift is caught in CI rather than at import. The rules of a frame (range policies, NaN,
saturation, wrap) are read from the :class:`~protocol.can.codec.SignalSpec` of each frame; this module
decides nothing itself.

Imports: this module reads protocol.can.codec's specs; codec imports the generated module, never this one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Final

from protocol.can import crc as _crc
from protocol.can.codec import FrameCodec, SignalSpec
from protocol.can.status import BAD_CRC, BAD_LENGTH, OK, OUT_OF_RANGE, SATURATED

_HEADER: Final = '''\
"""The frame codecs: GENERATED from protocol/duv.dbc by ``duv can docs``. Do not edit.

protocol.can.codegen_typed writes it; protocol.can.codec binds its functions to the frame codecs at
import; the native build compiles it. tests/test_can_codegen.py fails when this file is not what the
generator writes for the DBC.
"""
'''


def round_half_even(x: float) -> int:
    """``round(x)`` for a finite float: the nearest integer, ties to even.

    Exact: ``t`` is ``floor(x)`` and ``x - t`` is computed without rounding error (both have the exponent of
    ``x`` or smaller), so the comparison with 0.5 sees the float's exact fraction, as ``round()`` does.
    """
    t = int(x)
    if t > x:
        t -= 1
    d = x - t
    if d > 0.5:
        return t + 1
    if d < 0.5:
        return t
    return t + (t & 1)


def _float(x: float) -> str:
    return repr(float(x))


def _encode_signal(s: SignalSpec, i: int) -> list[str]:
    """Source lines giving ``r{i}``, the raw value of physical ``x{i}`` (saturate or wrap; NaN -> raw of 0.0),
    rounding half to even with ``_rhe``: :meth:`SignalSpec.to_raw <protocol.can.codec.SignalSpec.to_raw>`."""
    if s.offset == 0.0:
        scaled = f"x{i}" if s.scale == 1.0 else f"x{i} / {_float(s.scale)}"
    else:
        scaled = f"(x{i} - {_float(s.offset)}) / {_float(s.scale)}"
    if s.policy == "wrap":
        modulus = s.raw_max - s.raw_min + 1
        shift = "" if s.raw_min == 0 else f" - {s.raw_min}"
        back = "" if s.raw_min == 0 else f" + {s.raw_min}"
        return [
            f"    if -1e15 < x{i} < 1e15:",
            f"        r{i} = (_rhe({scaled}){shift}) % {modulus}{back}",
            "    else:",
            f"        r{i} = {s.raw_min}",
        ]
    return [
        f"    if {_float(s.minimum)} <= x{i} <= {_float(s.maximum)}:",
        f"        r{i} = _rhe({scaled})",
        f"    elif x{i} > {_float(s.maximum)}:",
        f"        r{i} = {s.raw_max}",
        f"    elif x{i} < {_float(s.minimum)}:",
        f"        r{i} = {s.raw_min}",
        "    else:",
        f"        r{i} = {s.raw_nan()}",
    ]


def _byte_exprs(codec: FrameCodec) -> list[str]:
    """Expression of each byte before the CRC byte, from the raw values (little-endian, two's complement)."""
    exprs: list[str] = []
    for i, s in enumerate(codec.signals):
        for k in range(s.bits // 8):
            exprs.append(f"r{i} & 255" if k == 0 else f"(r{i} >> {8 * k}) & 255")
    if codec.has_crc:
        exprs.append("counter & 15")
    return exprs


def _crc_lines(codec: FrameCodec, indent: str) -> list[str]:
    """``c`` = the CRC register over bytes ``b0..`` (the same table steps as protocol.can.codec's)."""
    covered = codec.length - 1
    seed = _crc.frame_seed(codec.frame_id)
    lines = []
    for w in range(covered // 2):
        reg = repr(seed << 8) if w == 0 else "(c << 8)"
        lines.append(f"{indent}c = _T16[((b{2 * w} << 8) | b{2 * w + 1}) ^ {reg}]")
    if covered % 2:
        lines.append(f"{indent}c = _T8[{'c' if covered // 2 else repr(seed)} ^ b{covered - 1}]")
    return lines


def _raw_from_bytes(s: SignalSpec, i: int) -> list[str]:
    parts = [f"b{s.start_byte}"] + [f"(b{s.start_byte + k} << {8 * k})" for k in range(1, s.bits // 8)]
    lines = [f"    r{i} = {' | '.join(parts)}"]
    if s.signed:
        lines += [f"    if r{i} >= {1 << (s.bits - 1)}:", f"        r{i} -= {1 << s.bits}"]
    return lines


def _decode_check(s: SignalSpec, i: int) -> list[str]:
    """Source lines applying the range policy to raw ``r{i}`` (may ``return`` a status)."""
    if s.full_range:
        return []
    lo, hi = s.raw_min, s.raw_max
    if s.policy == "reject":
        return [f"    if r{i} < {lo} or r{i} > {hi}:", f"        return {OUT_OF_RANGE}"]
    if s.policy == "saturate":
        return [
            f"    if r{i} > {hi}:",
            f"        r{i} = {hi}",
            f"        st = {SATURATED}",
            f"    elif r{i} < {lo}:",
            f"        r{i} = {lo}",
            f"        st = {SATURATED}",
        ]
    modulus = hi - lo + 1
    return [f"    if r{i} < {lo} or r{i} > {hi}:", f"        r{i} = (r{i} - {lo}) % {modulus} + {lo}"]


def _encoder(codec: FrameCodec) -> list[str]:
    n = len(codec.signals)
    out = [f"def encode_{codec.name}(values: Sequence[float], buf: bytearray, counter: int = 0) -> None:"]
    out += [f"    x{i}: float = values[{i}]" for i in range(n)]
    for i, s in enumerate(codec.signals):
        out.append(f"    r{i}: int")
        out += _encode_signal(s, i)
    exprs = _byte_exprs(codec)
    out += [f"    b{k} = {e}" for k, e in enumerate(exprs)]
    out += [f"    buf[{k}] = b{k}" for k in range(len(exprs))]
    if codec.has_crc:
        out += _crc_lines(codec, "    ")
        out.append(f"    buf[{codec.length - 1}] = c ^ {_crc.XOR_OUT}")
    return out


def _decoder(codec: FrameCodec) -> list[str]:
    name, length = codec.name, codec.length
    out = [
        f"def decode_{name}(data: Buffer, values: list[float]) -> int:",
        f"    return _decode_{name}(data if isinstance(data, bytes) else bytes(data), values)",
        "",
        "",
        f"def _decode_{name}(data: bytes, values: list[float]) -> int:",
        f"    if len(data) != {length}:",
        f"        return {BAD_LENGTH}",
    ]
    covered = length if not codec.has_crc else length - 1
    out += [f"    b{k} = data[{k}]" for k in range(covered)]
    if codec.has_crc:
        out += _crc_lines(codec, "    ")
        out += [f"    if c ^ {_crc.XOR_OUT} != data[{length - 1}]:", f"        return {BAD_CRC}"]
    out.append(f"    st = {OK}")
    for i, s in enumerate(codec.signals):
        out += _raw_from_bytes(s, i)
        out += _decode_check(s, i)
    for i, s in enumerate(codec.signals):
        off = "" if s.offset == 0.0 else f" + {_float(s.offset)}"
        out.append(f"    values[{i}] = r{i} * {_float(s.scale)}{off}")
    if codec.has_crc:
        out.append(f"    _CODEC_{name}.last_counter = b{length - 2} & 15")
    out.append("    return st")
    return out


def _round_source() -> list[str]:
    import inspect

    return ["def _rhe(x: float) -> int:", *inspect.getsource(round_half_even).splitlines()[1:]]


def render_body(codecs: Iterable[FrameCodec]) -> str:
    """Everything of the module after its header and digest line, for ``codecs`` (FrameCodec objects)."""
    ordered = sorted(codecs, key=lambda c: c.frame_id)
    protected = [c.name for c in ordered if c.has_crc]
    out = [
        "",
        "from __future__ import annotations",
        "",
        "from collections.abc import Mapping, Sequence",
        "from typing import Any",
        "",
        "from protocol.can.crc import TABLE8 as _T8",
        "from protocol.can.crc import TABLE16 as _T16",
        "",
        "Buffer = bytes | bytearray | memoryview",
        "",
    ]
    out += [f"_CODEC_{name}: Any = None" for name in protected]
    out += [
        "",
        "",
        "def bind(codecs: Mapping[str, Any]) -> None:",
        '    """Give each protected frame\'s decoder its codec: it keeps the rolling counter there."""',
        "    global " + ", ".join(f"_CODEC_{name}" for name in protected),
    ]
    out += [f'    _CODEC_{name} = codecs.get("{name}")' for name in protected]
    out += ["", "", *_round_source()]
    for c in ordered:
        out += ["", "", *_encoder(c), "", "", *_decoder(c)]
    return "\n".join(out) + "\n"


def render_module(codecs: Sequence[FrameCodec]) -> str:
    """The whole of protocol/can/codecs_typed.py for ``codecs``: its header, then :func:`render_body`."""
    return _HEADER + render_body(codecs)

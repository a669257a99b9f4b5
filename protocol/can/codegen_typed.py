"""The frame codecs as typed Python: the source of protocol/can/codecs_typed.py, compiled by the native build.

protocol.can.codec generates each frame's ``encode_into``/``decode_into`` as untyped Python around ``struct``
and ``round()`` and runs it with ``exec``: fast when interpreted. Compiled, that code is slower (mypyc boxes
every ``struct`` and ``round()`` argument). This generator writes the same functions for the same frames as
typed code that compiles to plain C arithmetic: each byte by shift and mask, the CRC over the bytes it has
just made, and :func:`round_half_even` in place of ``round()``. They give the same bytes, values and status
as the ``exec``'d functions for every input (tests/test_can_codec_typed.py checks it with Hypothesis for every
frame); protocol.can.codec runs them only when the native build is loaded, and only while the module on disk
is this generator's output for the DBC it loaded (:data:`BODY_SHA256 <protocol.can.codecs_typed>`).

The rules of a frame (range policies, NaN, saturation, wrap) are those of protocol.can.codec; this module
reads the :class:`~protocol.can.codec.SignalSpec` of each frame and does not decide anything itself.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from typing import Any, Final

from protocol.can import crc as _crc
from protocol.can.status import BAD_CRC, BAD_LENGTH, OK

_HEADER: Final = '''\
"""The frame codecs as typed Python: GENERATED from protocol/duv.dbc by ``duv can docs``. Do not edit.

protocol.can.codegen_typed writes this module; the native build compiles it, and protocol.can.codec runs its
functions instead of the ``exec``'d ones when the native build is loaded and ``BODY_SHA256`` is the digest of
what the generator writes for the DBC it loaded. Same bytes, values and status as the ``exec``'d functions.
"""
'''


#: The first line after the imports; the digest line goes before it.
_AFTER_IMPORTS: Final = "Buffer = bytes | bytearray | memoryview\n"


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


def _encode_signal(s: Any, i: int) -> list[str]:
    """The raw value ``r{i}`` of physical ``x{i}``: protocol.can.codec's rule, rounding with ``_rhe``."""
    from protocol.can.codec import _encode_signal as rule  # codec imports this module lazily: no cycle

    return rule(s, i, "_rhe")


def _byte_exprs(codec: Any) -> list[str]:
    """Expression of each byte before the CRC byte, from the raw values (little-endian, two's complement)."""
    exprs: list[str] = []
    for i, s in enumerate(codec.signals):
        for k in range(s.bits // 8):
            exprs.append(f"r{i} & 255" if k == 0 else f"(r{i} >> {8 * k}) & 255")
    if codec.has_crc:
        exprs.append("counter & 15")
    return exprs


def _crc_lines(codec: Any, indent: str) -> list[str]:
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


def _raw_from_bytes(s: Any, i: int) -> list[str]:
    parts = [f"b{s.start_byte}"] + [f"(b{s.start_byte + k} << {8 * k})" for k in range(1, s.bits // 8)]
    lines = [f"    r{i} = {' | '.join(parts)}"]
    if s.signed:
        lines += [f"    if r{i} >= {1 << (s.bits - 1)}:", f"        r{i} -= {1 << s.bits}"]
    return lines


def _decode_check(s: Any, i: int) -> list[str]:
    """The range rule of ``protocol.can.codec._decode_check`` (the same lines: raw values are ``r{i}``)."""
    from protocol.can.codec import _decode_check as rule

    return rule(s, i)


def _encoder(codec: Any) -> list[str]:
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


def _decoder(codec: Any) -> list[str]:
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


def render_body(codecs: Iterable[Any]) -> str:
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
        _AFTER_IMPORTS.rstrip("\n"),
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
    out += [f'    _CODEC_{name} = codecs["{name}"]' for name in protected]
    out += ["", "", *_round_source()]
    for c in ordered:
        out += ["", "", *_encoder(c), "", "", *_decoder(c)]
    return "\n".join(out) + "\n"


def body_digest(body: str) -> str:
    """SHA-256 of a rendered body: what protocol.can.codec compares with the module's ``BODY_SHA256``."""
    return hashlib.sha256(body.encode()).hexdigest()


def render_module(codecs: Sequence[Any]) -> str:
    """The whole of protocol/can/codecs_typed.py for ``codecs``: header, imports, digest line, the rest."""
    body = render_body(codecs)
    imports, marker, rest = body.partition(_AFTER_IMPORTS)
    return _HEADER + imports + f'BODY_SHA256 = "{body_digest(body)}"\n\n' + marker + rest

"""protocol/can/codecs_typed.py, the one CAN codec implementation: committed, current, and right by cantools.

The module is generated from protocol/duv.dbc (protocol.can.codegen_typed, ``duv can docs``) and committed;
protocol.can.codec binds its functions at import without generating, exec'ing or hashing anything. These
tests pin that the committed file is what the generator writes (drift is caught here, not at import), that
nothing imports in a circle, and that every frame's bytes, values, status and rolling counter are what an
independent reading of the DBC gives: cantools packs and unpacks the raw values, the range policies and
rounding are written out below. Under the native build these run the compiled functions; without it, the
same source interpreted.
"""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from protocol.can import codec as codec_mod
from protocol.can import codecs_typed as gen
from protocol.can.codec import CODECS, DATABASE, FrameCodec, SignalSpec
from protocol.can.codegen_typed import render_module, round_half_even
from protocol.can.crc import frame_crc
from protocol.can.docs import TYPED_PATH
from protocol.can.status import BAD_CRC, BAD_LENGTH, OK, OUT_OF_RANGE, SATURATED

FRAMES = sorted(CODECS.values(), key=lambda c: c.frame_id)
CAN_DIR = Path(codec_mod.__file__).resolve().parent

TIES = [k + 0.5 for k in range(-6, 6)] + [2.5e9, -2.5e9, 4503599627370495.5, -4503599627370495.5]


def test_the_committed_module_is_what_the_generator_writes() -> None:
    """Regenerating gives the committed file byte for byte (``duv can docs`` rewrites it when not)."""
    assert TYPED_PATH.read_text(encoding="utf-8") == render_module(FRAMES)


def test_a_changed_spec_changes_the_generated_module() -> None:
    """The comparison above can fail: one signal's scale changed in the specs gives another module."""
    c = FRAMES[0]
    s = c.signals[0]
    changed = FrameCodec.__new__(FrameCodec)
    changed.__dict__.update(c.__dict__)
    changed.signals = (dataclasses.replace(s, scale=s.scale * 2), *c.signals[1:])
    assert render_module([changed, *FRAMES[1:]]) != TYPED_PATH.read_text(encoding="utf-8")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            out |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


def test_no_generation_at_import_and_no_circle() -> None:
    """codec binds the generated functions (no exec, no hashing) and never imports the generator; the
    generated module imports only the CRC tables."""
    codec_imports = _imports(CAN_DIR / "codec.py")
    assert not any("codegen" in m for m in codec_imports), codec_imports
    assert "hashlib" not in codec_imports and "struct" not in codec_imports
    assert "exec(" not in (CAN_DIR / "codec.py").read_text(encoding="utf-8")
    ours = {m for m in _imports(CAN_DIR / "codecs_typed.py") if m.startswith(("protocol", "firmware", "sim"))}
    assert ours == {"protocol.can.crc", "protocol.can.crc.TABLE8", "protocol.can.crc.TABLE16"}
    for c in FRAMES:
        assert c.encode_into is getattr(gen, f"encode_{c.name}")
        assert c.decode_into is getattr(gen, f"decode_{c.name}")


@given(st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.sampled_from(TIES)))
def test_round_half_even_is_round(x: float) -> None:
    assert round_half_even(x) == round(x)
    assert gen._rhe(x) == round(x)  # the module's copy (compiled under the native build)


def test_round_half_even_ties_and_signs() -> None:
    """Ties go to even, either sign; -0.0 is 0; the fraction of a large float is seen exactly."""
    cases = {0.5: 0, 1.5: 2, 2.5: 2, -0.5: 0, -1.5: -2, -2.5: -2, -0.0: 0, 0.49999999999999994: 0}
    for x, want in cases.items():
        assert round_half_even(x) == want == gen._rhe(x), x
    assert round_half_even(2.0**53 + 2.0) == 2**53 + 2


def _signal_values(c: FrameCodec) -> st.SearchStrategy[list[float]]:
    per_signal = []
    for s in c.signals:
        span = max(s.maximum - s.minimum, 1.0)
        edges = [s.minimum, s.maximum, s.minimum - s.scale / 2, s.maximum + s.scale / 2, 0.0, -0.0]
        per_signal.append(
            st.one_of(
                st.floats(min_value=s.minimum - span / 4, max_value=s.maximum + span / 4),
                st.sampled_from(edges),
                st.floats(),  # NaN, infinities, huge values
            )
        )
    return st.tuples(*per_signal).map(list)


def _raw(s: SignalSpec, x: float) -> int:
    """The DBC's raw value of physical ``x``: saturate at the limits (or wrap), NaN -> raw of 0.0."""
    if s.policy == "wrap":
        if not -1e15 < x < 1e15:
            return s.raw_min
        return (round((x - s.offset) / s.scale) - s.raw_min) % (s.raw_max - s.raw_min + 1) + s.raw_min
    if math.isnan(x):
        return round((min(max(0.0, s.minimum), s.maximum) - s.offset) / s.scale)
    if x > s.maximum:
        return s.raw_max
    if x < s.minimum:
        return s.raw_min
    return round((x - s.offset) / s.scale)


@pytest.mark.parametrize("c", FRAMES, ids=[c.name for c in FRAMES])
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_encode_is_what_cantools_reads(c: FrameCodec, data: st.DataObject) -> None:
    values = data.draw(_signal_values(c))
    counter = data.draw(st.integers(min_value=-40, max_value=300))
    buf = c.new_buffer()
    c.encode_into(values, buf, counter)
    raw = DATABASE.get_message_by_frame_id(c.frame_id).decode(bytes(buf), scaling=False, decode_choices=False)
    want = {s.name: _raw(s, x) for s, x in zip(c.signals, values, strict=True)}
    assert {s.name: raw[s.name] for s in c.signals} == want, (values, counter)
    if c.has_crc:
        assert raw["COUNTER"] == counter & 15
        assert buf[-1] == frame_crc(c.frame_id, bytes(buf[:-1]))


def _frame_bytes(c: FrameCodec) -> st.SearchStrategy[bytes]:
    exact = st.binary(min_size=c.length, max_size=c.length)
    if not c.has_crc:
        return st.one_of(exact, _in_range(c), _in_range(c), st.binary(max_size=c.length + 1))

    def with_crc(payload: bytes) -> bytes:
        return payload + bytes([frame_crc(c.frame_id, payload)])

    valid = st.binary(min_size=c.length - 1, max_size=c.length - 1).map(with_crc)
    return st.one_of(valid, _in_range(c), _in_range(c), exact, st.binary(max_size=c.length + 1))


def _in_range(c: FrameCodec) -> st.SearchStrategy[bytes]:
    """Frames cantools packs from raw values mostly inside each signal's range (random bytes rarely are:
    a signal of range 1..10 in a byte passes 4 % of the time), with a valid CRC."""
    message = DATABASE.get_message_by_frame_id(c.frame_id)
    lo_hi = {s.name: (s.raw_min, s.raw_max) for s in c.signals}
    width = {s.name: s.bits for s in c.signals}

    def raw(name: str) -> st.SearchStrategy[int]:
        lo, hi = lo_hi[name]
        sig = message.get_signal_by_name(name)
        t_lo, t_hi = (
            (-(1 << (width[name] - 1)), (1 << (width[name] - 1)) - 1)
            if sig.is_signed
            else (0, (1 << width[name]) - 1)
        )
        return st.one_of(st.integers(lo, hi), st.integers(lo, hi), st.integers(t_lo, t_hi))

    def pack(raws: dict[str, int]) -> bytes:
        if c.has_crc:
            raws = {**raws, "CRC": 0}
        data = bytes(message.encode(raws, scaling=False, strict=False))
        return data[:-1] + bytes([frame_crc(c.frame_id, data[:-1])]) if c.has_crc else data

    fields = {s.name: raw(s.name) for s in c.signals}
    if c.has_crc:
        fields["COUNTER"] = st.integers(0, 255)
    return st.fixed_dictionaries(fields).map(pack)


def _decode(c: FrameCodec, wire: bytes) -> tuple[int, list[float] | None, int | None]:
    """(status, values or None when dropped, rolling counter or None) by cantools and the DBC's policies."""
    if len(wire) != c.length:
        return BAD_LENGTH, None, None
    if c.has_crc and wire[-1] != frame_crc(c.frame_id, wire[:-1]):
        return BAD_CRC, None, None
    raw = DATABASE.get_message_by_frame_id(c.frame_id).decode(wire, scaling=False, decode_choices=False)
    status, values = OK, []
    for s in c.signals:
        r = raw[s.name]
        if not s.raw_min <= r <= s.raw_max:
            if s.policy == "reject":
                return OUT_OF_RANGE, None, None
            if s.policy == "saturate":
                r, status = min(max(r, s.raw_min), s.raw_max), SATURATED
            else:
                r = (r - s.raw_min) % (s.raw_max - s.raw_min + 1) + s.raw_min
        values.append(r * s.scale + s.offset)
    return status, values, (raw["COUNTER"] & 15) if c.has_crc else None


@pytest.mark.parametrize("c", FRAMES, ids=[c.name for c in FRAMES])
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_decode_is_what_cantools_reads(c: FrameCodec, data: st.DataObject) -> None:
    wire = data.draw(_frame_bytes(c))
    kind = data.draw(st.sampled_from([bytes, bytearray, memoryview]))
    want_status, want_values, want_counter = _decode(c, wire)
    c.last_counter = 99  # an accepted protected frame must overwrite it; a dropped one must leave it
    got = [math.pi] * len(c.signals)
    status = c.decode_into(kind(wire), got)
    assert status == want_status, wire.hex()
    assert got == (want_values if want_values is not None else [math.pi] * len(c.signals)), wire.hex()
    assert c.last_counter == (want_counter if want_counter is not None else 99), wire.hex()

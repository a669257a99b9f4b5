"""protocol/can/codecs_typed.py (compiled by the native build) against the ``exec``'d codecs it replaces.

The typed functions must give the same bytes, values, status and rolling counter as the ``exec``'d ones for
every input, or a mission under the native build would not be the same mission. Under the native build these
tests run the compiled functions; without it, the same source interpreted.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import duv_native
from protocol.can import codec as codec_mod
from protocol.can import codecs_typed as gen
from protocol.can.codec import CODECS, FrameCodec
from protocol.can.codegen_typed import body_digest, render_body, round_half_even
from protocol.can.crc import frame_crc

FRAMES = sorted(CODECS.values(), key=lambda c: c.frame_id)
gen.bind(CODECS)  # interpreted, nothing bound the module's decoders to the codecs (compiled, this is a no-op)

TIES = [k + 0.5 for k in range(-6, 6)] + [2.5e9, -2.5e9, 4503599627370495.5, -4503599627370495.5]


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


@pytest.mark.parametrize("c", FRAMES, ids=[c.name for c in FRAMES])
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_typed_encode_is_the_exec_encode(c: FrameCodec, data: st.DataObject) -> None:
    values = data.draw(_signal_values(c))
    counter = data.draw(st.integers(min_value=-40, max_value=300))
    want, got = c.new_buffer(), c.new_buffer()
    c.exec_encode_into(values, want, counter)
    getattr(gen, f"encode_{c.name}")(values, got, counter)
    assert got == want, (values, counter)


def _frame_bytes(c: FrameCodec) -> st.SearchStrategy[bytes]:
    exact = st.binary(min_size=c.length, max_size=c.length)
    if not c.has_crc:
        return st.one_of(exact, st.binary(max_size=c.length + 1))

    def with_crc(payload: bytes) -> bytes:
        return payload + bytes([frame_crc(c.frame_id, payload)])

    valid = st.binary(min_size=c.length - 1, max_size=c.length - 1).map(with_crc)
    return st.one_of(valid, valid, exact, st.binary(max_size=c.length + 1))


@pytest.mark.parametrize("c", FRAMES, ids=[c.name for c in FRAMES])
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_typed_decode_is_the_exec_decode(c: FrameCodec, data: st.DataObject) -> None:
    wire = data.draw(_frame_bytes(c))
    kind = data.draw(st.sampled_from([bytes, bytearray, memoryview]))
    c.last_counter = 99  # neither decoder may leave it alone on an accepted protected frame
    want_vals = [math.pi] * len(c.signals)
    want = c.exec_decode_into(kind(wire), want_vals)
    want_counter = c.last_counter
    c.last_counter = 99
    got_vals = [math.pi] * len(c.signals)
    got = getattr(gen, f"decode_{c.name}")(kind(wire), got_vals)
    assert (got, got_vals, c.last_counter) == (want, want_vals, want_counter), wire.hex()


def test_bound_exactly_when_the_native_build_runs() -> None:
    """Compiled, the typed codecs run; interpreted, the exec'd ones (the faster of the two there)."""
    if duv_native.STATUS.active:
        assert codec_mod.TYPED_UNBOUND_REASON == ""
        for c in FRAMES:
            assert c.encode_into is getattr(gen, f"encode_{c.name}")
            assert c.decode_into is getattr(gen, f"decode_{c.name}")
    else:
        assert codec_mod.TYPED_UNBOUND_REASON == "the native build is not loaded"
        assert all(c.encode_into is c.exec_encode_into for c in FRAMES)


def test_the_module_on_disk_is_current() -> None:
    assert body_digest(render_body(CODECS.values())) == gen.BODY_SHA256


def _copies() -> dict[str, FrameCodec]:
    out = {}
    for c in FRAMES:
        twin = FrameCodec.__new__(FrameCodec)
        twin.__dict__.update(c.__dict__)
        twin.encode_into, twin.decode_into = twin.exec_encode_into, twin.exec_decode_into
        out[c.name] = twin
    return out


def test_a_stale_module_is_not_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    """A module the generator would no longer write (DBC or generator changed) leaves the exec'd codecs;
    the current one is bound (the control)."""
    monkeypatch.setattr(duv_native, "STATUS", duv_native.NativeStatus(True, "test", ""))
    try:
        current = _copies()
        assert codec_mod._bind_typed(current) == ""
        assert all(c.encode_into is getattr(gen, f"encode_{n}") for n, c in current.items())
        monkeypatch.setattr(gen, "BODY_SHA256", "0" * 64)
        stale = _copies()
        assert codec_mod._bind_typed(stale) == "protocol/can/codecs_typed.py is not current (duv can docs)"
        assert all(c.encode_into is c.exec_encode_into for c in stale.values())
    finally:
        gen.bind(CODECS)  # the decoders keep the real codecs' counters again

"""STATUSTEXT in chunks (MAVLink 2 ``id`` / ``chunk_seq``): the vehicle splits, ``duv gcs`` reassembles.

GIVEN the endpoint on a memory link (simulated time), WHEN it sends texts of 50, 51, 100 and 300 characters,
THEN pymavlink (its own common dialect) decodes one message with ``id`` 0 for 50 characters and otherwise
50-character chunks sharing a non-zero id, ``chunk_seq`` 0.., the last one shorter than 50 (an empty one
after an exact multiple), cut at STATUSTEXT_MAX_CHUNKS; the ground station's TextChunks gives back the
whole text, in order or not; a lost chunk shows after the timeout with " ... " in its place; a lone text
(id 0) shows at once. The ground station end to end: a 120-character text arrives whole in
``statustexts``. MAVProxy's reassembly is checked in tests/test_mavproxy_modes.py (a 52-character refusal).
"""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common

from firmware_py.mavlink.endpoint import STATUSTEXT_MAX_CHARS, STATUSTEXT_MAX_CHUNKS
from firmware_py.udp_link import memory_link_pair
from protocol.enums import Severity
from tests.helpers.mavlink_bench import Bench
from tools.gcs.station import STATUSTEXT_CHUNK_TIMEOUT_S, GroundStation, TextChunks


def _sent(bench: Bench, text: str) -> list[Any]:
    bench.endpoint.statustext(Severity.INFO, text)
    mav = common.MAVLink(None)
    mav.robust_parsing = True
    out: list[Any] = []
    while (data := bench.ground_link.recv()) is not None:
        out.extend(m for m in mav.parse_buffer(data) or [] if m.get_type() == "STATUSTEXT")
    return out


def _text(i: int) -> str:
    return "".join(chr(ord("a") + (k % 26)) for k in range(i))


def test_a_short_text_is_one_message_with_id_zero() -> None:
    (m,) = _sent(Bench(), _text(STATUSTEXT_MAX_CHARS))
    assert (m.id, m.chunk_seq, m.text) == (0, 0, _text(50))


def test_long_texts_go_in_chunks_ending_short() -> None:
    b = Bench()
    for n, chunks in ((51, 2), (100, 3), (120, 3)):
        got = _sent(b, _text(n))
        assert len(got) == chunks
        assert len({m.id for m in got}) == 1 and got[0].id != 0
        assert [m.chunk_seq for m in got] == list(range(chunks))
        assert all(len(m.text) == 50 for m in got[:-1]) and len(got[-1].text) < 50
        assert "".join(m.text for m in got) == _text(n)
    ids = [_sent(b, _text(60))[0].id for _ in range(3)]
    assert ids[1] == ids[0] + 1 and ids[2] == ids[1] + 1  # each text its own id


def test_a_very_long_text_is_cut_at_the_chunk_limit() -> None:
    got = _sent(Bench(), _text(1000))
    assert len(got) == STATUSTEXT_MAX_CHUNKS
    assert "".join(m.text for m in got) == _text(STATUSTEXT_MAX_CHARS * STATUSTEXT_MAX_CHUNKS - 1)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(0, 249), order=st.randoms(use_true_random=False))
def test_chunks_reassemble_in_any_order(n: int, order: Any) -> None:
    text = _text(n)
    b = Bench()
    got = _sent(b, text)
    order.shuffle(got)
    tc = TextChunks()
    results = [tc.add(0.0, m.id, m.chunk_seq, m.severity, m.text) for m in got]
    assert [r for r in results if r is not None] == [text]
    assert results[-1] == text and not tc.pending


def test_a_lost_chunk_shows_after_the_timeout_with_a_gap() -> None:
    tc = TextChunks()
    assert tc.add(10.0, 7, 0, 6, "A" * 50) is None
    assert tc.add(10.1, 7, 2, 6, "end") is None  # chunk 1 lost
    assert tc.expire(10.0 + STATUSTEXT_CHUNK_TIMEOUT_S) == []  # not yet
    assert tc.expire(10.0 + STATUSTEXT_CHUNK_TIMEOUT_S + 0.1) == [(6, "A" * 50 + " ... " + "end")]
    assert not tc.pending and tc.timed_out == 1
    assert tc.add(20.0, 8, 0, 4, "B" * 50) is None  # the last chunk lost
    assert tc.expire(30.0) == [(4, "B" * 50 + " ...")]


def test_the_ground_station_shows_the_whole_text() -> None:
    b = Bench()
    b.boot_to_surface()
    vehicle_link, ground_link = memory_link_pair()
    b.endpoint.link = vehicle_link
    b.endpoint._mav.file.link = vehicle_link  # the endpoint's writer: to the station's link from now on
    gs = GroundStation(ground_link)
    b.endpoint.statustext(Severity.WARNING, _text(120))
    b.endpoint.statustext(Severity.INFO, "short")
    gs.poll()
    assert [t for _, _, t in gs.statustexts] == [_text(120), "short"]

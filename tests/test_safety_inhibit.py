"""The safety node's bench inhibit: it trips and reports, never releases; without it the release still goes.

GIVEN the independent safety node clocked by SYNC at 10 Hz, WHEN the firmware's heartbeat stops (or the depth
goes over the limit on persistent evidence), THEN an inhibited node (the bench jumper, a constructor
parameter) goes to WOULD_RELEASE with the reason, says so in every SAFETY_HEARTBEAT (ARMED 0, STATE 5, TRIP
the reason; decoded with cantools, not our codec) and sends no SAFETY_DROP_WEIGHT_CMD; a node that is not
inhibited (the vehicle default) releases as before. No CAN frame can inhibit: whatever validly encoded
frames of the DBC arrive (FW_HEARTBEAT aside: a live firmware's heartbeat is what the watchdog exists to
see), a vehicle's node whose firmware falls silent still releases.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cantools
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.safety import (
    STATE_MONITORING,
    STATE_TRIPPED,
    STATE_WOULD_RELEASE,
    TRIP_DEPTH_LIMIT,
    TRIP_FIRMWARE_SILENT,
    SafetyNode,
)
from protocol.can import CODECS
from protocol.can.codec import DROP_WEIGHT_ARM_KEY

DBC: Any = cantools.database.load_file(str(Path(__file__).resolve().parents[1] / "protocol" / "duv.dbc"))
_RELEASE_ID = CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id
_HB_ID = CODECS["SAFETY_HEARTBEAT"].frame_id


def _frame(name: str, counter: int = 0, **signals: float) -> tuple[int, bytes]:
    codec = CODECS[name]
    return codec.frame_id, codec.encode(signals, counter)


class _Bench:
    """One safety node; ``step`` sends the firmware's heartbeat (while alive), a DEPTH sample and SYNC."""

    def __init__(self, inhibit: bool, timeout_s: float = 30.0, max_depth_m: float = 4000.0) -> None:
        self.sent: list[tuple[int, bytes]] = []
        self.node = SafetyNode(
            lambda i, d: self.sent.append((i, bytes(d))),
            timeout_s=timeout_s,
            max_depth_m=max_depth_m,
            bench_inhibit=inhibit,
        )
        self.k = 0

    def step(self, fw_alive: bool, depth_dbar: float = 10.0, extra: Sequence[tuple[int, bytes]] = ()) -> None:
        k = self.k
        if fw_alive:
            self.node.handle(*_frame("FW_HEARTBEAT", k % 16, MODE=2, SEQ=k // 16))
        self.node.handle(*_frame("DEPTH", k % 16, PRESSURE=depth_dbar, STATUS=0, SEQ=k // 16))
        for frame_id, data in extra:
            self.node.handle(frame_id, data)
        self.node.handle(*_frame("SYNC", k % 16, STEP=k % 65536, SIM_TIME=k * 0.1))
        self.k += 1

    def releases(self) -> list[bytes]:
        return [d for i, d in self.sent if i == _RELEASE_ID]

    def last_heartbeat(self) -> dict[str, object]:
        data = [d for i, d in self.sent if i == _HB_ID][-1]
        return dict(DBC.decode_message(_HB_ID, data, decode_choices=True))


def test_an_inhibited_node_trips_on_firmware_silence_reports_it_and_never_releases() -> None:
    bench = _Bench(inhibit=True)
    for k in range(900):  # 90 s; the heartbeat stops at 10 s, the trip is due at ~40 s
        bench.step(fw_alive=k < 100)
        if k == 300:
            assert bench.node.state == STATE_MONITORING
            hb = bench.last_heartbeat()
            assert hb["ARMED"] == "INHIBITED" and hb["STATE"] == "MONITORING" and hb["TRIP"] == "NONE"
    node = bench.node
    assert node.state == STATE_WOULD_RELEASE and node.trip_reason == "firmware silent"
    assert node.report == "would release: firmware silent (bench inhibit)"
    assert bench.releases() == [] and node.releases_sent == 0
    hb = bench.last_heartbeat()
    assert (hb["STATE"], hb["ARMED"], hb["TRIP"]) == ("WOULD_RELEASE", "INHIBITED", "FIRMWARE_SILENT")
    assert float(hb["FW_SILENCE"]) > 70.0  # type: ignore[arg-type]


def test_an_inhibited_node_reports_a_depth_trip_without_releasing() -> None:
    bench = _Bench(inhibit=True, max_depth_m=100.0)
    p = 10.0
    for _ in range(600):  # a live firmware, a hull going down at 3 dbar/s to well past the 102 dbar limit
        p = min(p + 0.3, 150.0)
        bench.step(fw_alive=True, depth_dbar=p)
    assert bench.node.state == STATE_WOULD_RELEASE and bench.node.trip_reason == "depth limit"
    assert bench.releases() == []
    hb = bench.last_heartbeat()
    assert (hb["STATE"], hb["TRIP"]) == ("WOULD_RELEASE", "DEPTH_LIMIT")
    assert int(
        CODECS["SAFETY_HEARTBEAT"].decode([d for i, d in bench.sent if i == _HB_ID][-1])[1]["TRIP"]
    ) == (TRIP_DEPTH_LIMIT)


def test_a_node_that_is_not_inhibited_releases_and_says_it_is_armed() -> None:
    bench = _Bench(inhibit=False)
    for k in range(900):
        bench.step(fw_alive=k < 100)
    assert bench.node.state == STATE_TRIPPED and bench.node.report == "tripped: firmware silent"
    releases = bench.releases()
    assert len(releases) >= 400 and bench.node.releases_sent == len(releases)
    vals = DBC.decode_message(_RELEASE_ID, releases[0], decode_choices=False)
    assert vals["RELEASE"] == 1 and int(vals["ARM_KEY"]) == DROP_WEIGHT_ARM_KEY
    hb = bench.last_heartbeat()
    assert (hb["STATE"], hb["ARMED"], hb["TRIP"]) == ("RELEASING", "ARMED", "FIRMWARE_SILENT")
    assert TRIP_FIRMWARE_SILENT == 1


# every DBC frame but the watchdog's own input, validly encoded (CRC, counter) by an attacker on the bus
_FORGEABLE = sorted(n for n in CODECS if n not in ("FW_HEARTBEAT", "SYNC"))


@st.composite
def _forged_frames(draw: st.DrawFn) -> list[tuple[int, bytes]]:
    out: list[tuple[int, bytes]] = []
    for _ in range(draw(st.integers(1, 12))):
        codec = CODECS[draw(st.sampled_from(_FORGEABLE))]
        values = {
            s.name: draw(st.floats(s.minimum, s.maximum, allow_nan=False))
            for s in DBC.get_message_by_frame_id(codec.frame_id).signals
            if s.name not in ("COUNTER", "CRC") and s.minimum is not None and s.maximum is not None
        }
        try:
            data = codec.encode(values, draw(st.integers(0, 15)))
        except (ValueError, KeyError):
            continue
        out.append((codec.frame_id, bytes(data)))
    out.append((draw(st.integers(0, 0x7FF)), draw(st.binary(min_size=0, max_size=8))))  # and raw junk
    return out


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(forged=st.lists(_forged_frames(), min_size=1, max_size=5))
def test_no_frame_on_the_bus_can_inhibit_a_vehicles_release(forged: list[list[tuple[int, bytes]]]) -> None:
    bench = _Bench(inhibit=False, timeout_s=5.0)
    for k in range(200):  # the firmware dies at 2 s; the trip is due at ~7 s, forged frames all along
        bench.step(fw_alive=k < 20, extra=forged[k % len(forged)])
        assert not bench.node.bench_inhibit
    assert bench.node.state == STATE_TRIPPED and bench.releases()
    assert bench.last_heartbeat()["ARMED"] == "ARMED"

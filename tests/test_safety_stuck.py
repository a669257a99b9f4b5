"""The safety node's stuck-at-depth rule: a firmware that reboots under water and cannot arm still comes up.

GIVEN the independent safety node clocked by SYNC at 10 Hz, a firmware whose heartbeat is fresh and a
plausible depth, WHEN the firmware stays in BOOT (FW_HEARTBEAT.MODE 0: what a firmware that rebooted at depth
and fails its pre-arm checks does, disarmed, holding its actuators) deeper than ``stuck_depth_m`` for
``stuck_s``, THEN the node trips "stuck at depth" and releases the drop weight (SAFETY_HEARTBEAT TRIP
STUCK_AT_DEPTH, decoded with cantools), or with the bench inhibit only reports it; a firmware that leaves
BOOT, a BOOT at the surface or on a bench, and a short BOOT at depth (a restart that resumes) never trip it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cantools
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.core.mission import load_mission
from firmware_py.safety import (
    STATE_MONITORING,
    STATE_TRIPPED,
    STATE_WOULD_RELEASE,
    STUCK_DEPTH_M,
    STUCK_S,
    TRIP_STUCK_AT_DEPTH,
    SafetyNode,
)
from hil.faults import FaultSpec, schedule
from hil.harness import Harness, RunConfig
from protocol.can import CODECS
from protocol.enums import DuvMode
from sim.plant import InitialCondition

DBC: Any = cantools.database.load_file(str(Path(__file__).resolve().parents[1] / "protocol" / "duv.dbc"))
_RELEASE_ID = CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id
_HB_ID = CODECS["SAFETY_HEARTBEAT"].frame_id


class _Bus:
    """One safety node fed a live firmware's heartbeat (``mode``), a DEPTH sample and SYNC every 0.1 s."""

    def __init__(self, inhibit: bool = False) -> None:
        self.sent: list[tuple[int, bytes]] = []
        self.node = SafetyNode(lambda i, d: self.sent.append((i, bytes(d))), bench_inhibit=inhibit)
        self.k = 0

    def _send(self, name: str, **signals: float) -> None:
        codec = CODECS[name]
        self.node.handle(codec.frame_id, codec.encode(signals, self.k % 16))

    def run(self, seconds: float, mode: int, depth_dbar: float) -> None:
        for _ in range(round(seconds * 10)):
            self._send("FW_HEARTBEAT", MODE=mode, SEQ=self.k // 16)
            self._send("DEPTH", PRESSURE=depth_dbar, STATUS=0, SEQ=self.k // 16)
            self._send("SYNC", STEP=self.k % 65536, SIM_TIME=self.k * 0.1)
            self.k += 1

    def releases(self) -> int:
        return sum(1 for i, _ in self.sent if i == _RELEASE_ID)

    def heartbeat(self) -> dict[str, object]:
        data = [d for i, d in self.sent if i == _HB_ID][-1]
        return dict(DBC.decode_message(_HB_ID, data, decode_choices=True))


BOOT = int(DuvMode.BOOT)


def test_a_firmware_stuck_in_boot_at_depth_gets_the_weight_released_after_stuck_s() -> None:
    bus = _Bus()
    bus.run(STUCK_S - 5.0, BOOT, 200.0)
    assert bus.node.state == STATE_MONITORING and bus.releases() == 0  # not before stuck_s
    bus.run(10.0, BOOT, 200.0)
    assert bus.node.state == STATE_TRIPPED and bus.node.trip_reason == "stuck at depth"
    assert bus.releases() > 0
    hb = bus.heartbeat()
    assert (hb["STATE"], hb["ARMED"], hb["TRIP"]) == ("RELEASING", "ARMED", "STUCK_AT_DEPTH")
    assert int(CODECS["SAFETY_HEARTBEAT"].decode([d for i, d in bus.sent if i == _HB_ID][-1])[1]["TRIP"]) == (
        TRIP_STUCK_AT_DEPTH
    )


def test_the_bench_inhibit_reports_it_and_releases_nothing() -> None:
    bus = _Bus(inhibit=True)
    bus.run(STUCK_S + 10.0, BOOT, 200.0)
    assert (
        bus.node.state == STATE_WOULD_RELEASE
        and bus.node.report == "would release: stuck at depth (bench inhibit)"
    )
    assert bus.releases() == 0


@pytest.mark.parametrize("mode", [m for m in DuvMode if m is not DuvMode.BOOT])
def test_a_firmware_that_left_boot_is_never_stuck(mode: DuvMode) -> None:
    bus = _Bus()
    bus.run(STUCK_S * 2, int(mode), 200.0)  # e.g. a long ARGO_PARK: flying, not stuck
    assert bus.node.state == STATE_MONITORING and bus.releases() == 0


def test_boot_on_a_bench_or_at_the_surface_is_never_stuck() -> None:
    bus = _Bus()
    bus.run(STUCK_S * 2, BOOT, STUCK_DEPTH_M - 5.0)  # a disarmed vehicle on a desk (or a harbour test)
    assert bus.node.state == STATE_MONITORING and bus.releases() == 0


@settings(max_examples=20, deadline=None)
@given(st.floats(min_value=1.0, max_value=STUCK_S - 5.0), st.floats(min_value=25.0, max_value=1000.0))
def test_a_restart_at_depth_that_leaves_boot_in_time_restarts_the_count(boot_s: float, depth: float) -> None:
    bus = _Bus()
    for _ in range(3):  # three reboots at depth, each leaving BOOT (resumed or recovering) before stuck_s
        bus.run(boot_s, BOOT, depth)
        bus.run(5.0, int(DuvMode.ARGO_ASCENT), depth)
    assert bus.node.state == STATE_MONITORING and bus.releases() == 0


@pytest.mark.slow
def test_a_vehicle_that_reboots_at_150_m_with_its_ctd_silent_comes_up_through_the_safety_node() -> None:
    """End to end in lockstep: the firmware boots at 150 m, refuses to arm (CTD silent), stays in BOOT."""
    root = Path(__file__).resolve().parents[1]
    silent_ctd = schedule((FaultSpec(kind="silence_node", node="CTD", endpoint="plant", t_s=0.0),), 0)
    h = Harness(
        RunConfig(
            mission=load_mission(root / "missions" / "paper_dual_mode.toml"),
            initial=InitialCondition(depth_m=150.0),
            actions=silent_ctd,
            max_duration_s=900.0,
        )
    )
    try:
        h.run()
    finally:
        h.close()
    texts = [(e["t_s"], e["text"]) for e in h.events]
    assert h.modes == []  # never left BOOT: disarmed, as arming requires ...
    assert sum("arm refused: CTD silent" in x for _, x in texts) == 1
    assert sum("boot depth" in x for _, x in texts) == 1  # told once, not every tick of the stuck BOOT
    trip = [t for t, x in texts if x == "safety node: stuck at depth"]
    assert len(trip) == 1 and STUCK_S <= trip[0] <= STUCK_S + 5.0  # ... until the safety node released
    t = np.asarray(h.trace.col("t_s"))
    d = np.asarray(h.trace.col("depth_m"))
    assert d[t < trip[0]].min() > STUCK_DEPTH_M  # still down there when it tripped
    assert d[-1] < 2.0  # and at the surface by the end

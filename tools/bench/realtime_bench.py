"""Real-time tick latency with and without the GC discipline, and the CAN-node tick's allocations.

``realtime_*``: a 10 Hz loop on the monotonic clock as the firmware process runs it on a bench: genuine sensor
frames encoded and handed to the CAN node, the core's tick (``run_tick``), the actuator frames encoded, then
the MAVLink endpoint serviced (a ground station asking for the parameter list every 5 s and sending a
heartbeat a second), then the idle slot. ``realtime_worst_late_us`` is the worst lateness of a tick's *end*
against its slot (start lateness + execution), ``realtime_gc_in_tick`` the collections that ran inside a
tick; ``_gc`` names are with :class:`firmware_py.gc_discipline.GcDiscipline`, ``_nogc`` without (CPython's
automatic collector). ``--quick``: 5 s each; else 60 s each (docs/security.md has a 10-minute run).

``tick_alloc_*``: the same tick without the clock (frames decoded and encoded, no toy vehicle): net
``sys.getallocatedblocks()`` change over 10,000 ticks after warm-up (``tick_alloc_net_blocks``), and with
tracemalloc the bytes still held after them (``tick_alloc_net_bytes``) and the largest transient peak of
one tick (``tick_alloc_peak_bytes``): net zero, but every tick allocates transiently (float objects).
"""

from __future__ import annotations

import gc
import sys
import time
import tracemalloc
from typing import Any

import protocol.mavlink as pm
from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.gc_discipline import GcDiscipline
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from protocol.can.tx import TxFrame
from tools.fuzz.paths import MISSION

PERIOD_S = 0.1
_SENSORS = ("DEPTH", "AHRS_QUAT", "AHRS_EULER", "AHRS_RATES", "POWER", "LEAK")
_ACTUATORS = ("BUOYANCY_STATUS", "MASS_STATUS", "DROP_WEIGHT_STATUS")


class _Rig:
    """The firmware's CAN node fed by encoded frames, its endpoint and a ground station's requests."""

    def __init__(self) -> None:
        self.fw = build_flight_software(load_mission(MISSION), auto_start=False)
        self.node = FirmwareCanNode(self.fw, lambda _i, _d: None)
        vehicle, self.ground = memory_link_pair()
        self.ep = MavlinkEndpoint(self.fw, vehicle)
        self.gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        self.tx = [TxFrame(n, self.node.handle) for n in _SENSORS + _ACTUATORS]
        q = self.tx[1].values
        q[0], q[2] = 0.7071, 0.7071
        self.tx[0].values[0] = 0.5
        p = self.tx[4].values
        p[0], p[1], p[2] = 28.0, 1.0, 900.0
        self.k = 0

    def frames(self) -> None:
        for f in self.tx:
            f.emit()

    def tick(self, t_s: float) -> None:
        self.frames()
        self.node.run_tick(t_s)

    def telemetry(self, t_s: float) -> None:
        k = self.k
        self.k += 1
        if k % 10 == 0:
            self.ground.send(bytes(self.gcs.heartbeat_encode(6, 8, 0, 0, 4).pack(self.gcs)))
        if k % 50 == 0:
            self.ground.send(bytes(self.gcs.param_request_list_encode(1, 1).pack(self.gcs)))
        self.ep.service(t_s)
        self.ground.inbox.clear()


def measure(duration_s: float, discipline: bool) -> dict[str, float]:
    """Run the loop for ``duration_s`` of wall time; worst lateness and GC counts (see the module doc)."""
    rig = _Rig()
    in_tick = [False]
    gc_in_tick = [0]
    gc_pause_max = [0.0]
    gc_t0 = [0.0]

    def watch(phase: str, _info: dict[str, Any]) -> None:
        if phase == "start":
            gc_t0[0] = time.perf_counter()
            if in_tick[0]:
                gc_in_tick[0] += 1
        else:
            gc_pause_max[0] = max(gc_pause_max[0], time.perf_counter() - gc_t0[0])

    gcd = GcDiscipline()
    if discipline:
        gcd.start()
    gc.callbacks.append(watch)
    worst = 0.0
    late_sum = 0.0
    n = 0
    try:
        t0 = time.monotonic()
        due = t0
        while due - t0 < duration_s:
            now = time.monotonic()
            if now < due:
                time.sleep(due - now)
            in_tick[0] = True
            rig.tick(due - t0)
            end = time.monotonic()
            in_tick[0] = False
            late = end - due
            worst = max(worst, late)
            late_sum += late
            n += 1
            rig.telemetry(due - t0)  # the endpoint after the tick, never inside it
            due += PERIOD_S
            if end > due:  # overran a whole period: restart the schedule from now
                due = end
            if discipline:
                gcd.idle(due)
    finally:
        gc.callbacks.remove(watch)
        gcd.stop()
    tag = "gc" if discipline else "nogc"
    return {
        f"realtime_ticks_{tag}": float(n),
        f"realtime_worst_late_us_{tag}": worst * 1e6,
        f"realtime_mean_late_us_{tag}": late_sum / max(n, 1) * 1e6,
        f"realtime_gc_in_tick_{tag}": float(gc_in_tick[0]),
        f"realtime_gc_pause_max_us_{tag}": gc_pause_max[0] * 1e6,
        f"realtime_idle_collections_{tag}": float(gcd.collections),
    }


def tick_allocations(ticks: int = 10_000) -> dict[str, float]:
    """Net blocks and bytes over ``ticks`` CAN-node ticks after warm-up, and one tick's transient peak."""
    rig = _Rig()
    for k in range(200):
        rig.tick(k * PERIOD_S)
    gc.collect()
    before = sys.getallocatedblocks()
    for k in range(200, 200 + ticks):
        rig.tick(k * PERIOD_S)
    gc.collect()
    net_blocks = sys.getallocatedblocks() - before
    tracemalloc.start()
    try:
        for k in range(200 + ticks, 400 + ticks):
            rig.tick(k * PERIOD_S)
        base, _ = tracemalloc.get_traced_memory()
        peak = 0
        for k in range(400 + ticks, 400 + 2 * ticks):
            start, _ = tracemalloc.get_traced_memory()
            tracemalloc.reset_peak()
            rig.tick(k * PERIOD_S)
            _, p = tracemalloc.get_traced_memory()
            peak = max(peak, p - start)
        gc.collect()
        end, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return {
        "tick_alloc_net_blocks": float(net_blocks),
        "tick_alloc_net_bytes": float(end - base),
        "tick_alloc_peak_bytes": float(peak),
    }


def run(quick: bool) -> dict[str, float]:
    duration = 5.0 if quick else 60.0
    out = tick_allocations(1000 if quick else 10_000)
    out.update(measure(duration, discipline=False))
    out.update(measure(duration, discipline=True))
    return out

"""Fault injection, scheduled in simulated time: on the bus and in the vehicle.

Each fault is a frozen :class:`FaultSpec` from a scenario file; :func:`schedule` turns the list into
harness actions ``(t_s, name, apply)``. Bus faults act at the sender (the node's endpoint), as a faulty
transceiver would, with a seeded RNG so that a scenario replays identically. Vehicle faults use the plant's
and the sensors' own hooks (jam, leak, battery sag, sensor stuck/bias/noise/dropout).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from protocol.can import BY_ID, CODECS

if TYPE_CHECKING:
    from hil.harness import Endpoint, Harness

BUS_KINDS = (
    "bus_drop",
    "bus_duplicate",
    "bus_corrupt_crc",
    "bus_delay",
    "silence_node",
    "bus_off",
    "drop_sync",
)
VEHICLE_KINDS = (
    "leak",
    "pump_jam",
    "shifter_stuck",
    "rotator_stuck",
    "sensor_stuck",
    "sensor_bias",
    "sensor_noise",
    "sensor_dropout",
    "battery_sag",
    "kill_firmware",
)
KINDS = BUS_KINDS + VEHICLE_KINDS
#: Endpoints a bus fault can sit on.
ENDPOINTS = ("plant", "firmware", "safety")
#: CAN nodes whose frames silence_node can cut (DBC sender names).
NODES = ("BUOYANCY", "MASS", "DEPTH", "AHRS", "CTD", "GPS", "POWER", "SAFETY", "FIRMWARE")
SENSORS = ("pressure", "ahrs", "ctd", "gps", "leak", "power", "actuators")
#: SYNC and STEP_DONE exist only in simulation; bus faults other than drop_sync leave them alone, so that a
#: noisy bus tests the vehicle's frames, not the harness's clock.
_LOCKSTEP_IDS = frozenset((CODECS["SYNC"].frame_id, CODECS["STEP_DONE"].frame_id))


@dataclass(frozen=True)
class FaultSpec:
    """One scheduled fault (fields used depend on ``kind``; the scenario loader validates them)."""

    kind: str
    t_s: float
    until_t_s: float = float("inf")
    endpoint: str = "plant"
    node: str = ""
    sensor: str = ""
    percent: float = 0.0
    value: float = 0.0
    steps: int = 0


class _BusFault:
    """A sender-side filter on one endpoint; several faults chain."""

    def __init__(self, harness: Harness, ep: Endpoint, spec: FaultSpec, seed: int) -> None:
        self.h = harness
        self.ep = ep
        self.spec = spec
        self.rng = random.Random(seed)
        self.held: list[tuple[int, int, bytes]] = []  # (release step, id, payload) for bus_delay
        self.node_ids = frozenset(c.frame_id for c in CODECS.values() if spec.node in c.senders)
        self.sync_id = CODECS["SYNC"].frame_id

    def active(self) -> bool:
        return self.spec.t_s <= self.h.plant.t_s < self.spec.until_t_s

    def __call__(self, frame_id: int, data: bytes) -> bytes | None:
        if not self.active():
            return data
        s = self.spec
        k = s.kind
        if k == "drop_sync":
            return None if frame_id == self.sync_id else data
        if frame_id in _LOCKSTEP_IDS:  # the simulator's clock frames are not vehicle traffic: spare them
            return data
        if k == "bus_drop":
            return None if self.rng.random() * 100.0 < s.percent else data
        if k == "silence_node":
            return None if frame_id in self.node_ids else data
        if k == "bus_off":
            return None
        if k == "bus_corrupt_crc":
            codec = BY_ID.get(frame_id)
            if codec is not None and codec.has_crc and self.rng.random() * 100.0 < s.percent:
                return data[:-1] + bytes([data[-1] ^ 0x5A])
            return data
        if k == "bus_duplicate":
            if self.rng.random() * 100.0 < s.percent:
                self.ep.duplicate_next = True
            return data
        if k == "bus_delay":
            self.held.append((self.h.step_index + s.steps, frame_id, data))
            return None
        return data


def _chain(ep: Endpoint, fault: _BusFault) -> None:
    previous = ep.tx_filter
    if previous is None:
        ep.tx_filter = fault
        return

    def both(frame_id: int, data: bytes) -> bytes | None:
        first = previous(frame_id, data)
        return None if first is None else fault(frame_id, first)

    ep.tx_filter = both


def _vehicle_action(spec: FaultSpec) -> Callable[[Harness], None]:
    k = spec.kind

    def apply(h: Harness) -> None:
        p = h.plant
        if k == "leak":
            p.leak = True
        elif k == "pump_jam":
            p.buoyancy.jam()
        elif k == "shifter_stuck":
            p.shifter.jam()
        elif k == "rotator_stuck":
            p.rotator.jam()
        elif k == "battery_sag":
            p.battery.sag_factor = spec.value
        elif k == "kill_firmware":
            h.kill_firmware()
        else:
            f = h.sensors.faults.get(spec.sensor)
            if k == "sensor_stuck":
                f.stuck = True
            elif k == "sensor_bias":
                f.bias = spec.value
            elif k == "sensor_noise":
                f.noise_scale = spec.value
            else:
                f.dropout = True

    return apply


def schedule(faults: tuple[FaultSpec, ...], seed: int) -> list[tuple[float, str, Callable[[Harness], None]]]:
    """Harness actions for ``faults`` (bus faults are installed at their start time and stay until
    ``until_t_s``)."""
    actions: list[tuple[float, str, Callable[[Harness], None]]] = []
    for i, spec in enumerate(faults):
        label = spec.kind + (f":{spec.endpoint}" if spec.kind in BUS_KINDS else "")
        label += f":{spec.node}" if spec.node else ""
        label += f":{spec.sensor}" if spec.sensor else ""
        if spec.kind in BUS_KINDS:

            def install(h: Harness, spec: FaultSpec = spec, i: int = i) -> None:
                ep = h.endpoint(spec.endpoint)
                if ep is None:  # that node runs in another process: its transceiver is not ours to break
                    return
                fault = _BusFault(h, ep, spec, seed * 1000 + i)
                _chain(ep, fault)
                if spec.kind == "bus_delay":
                    h.delayed.append((ep, fault))
                if spec.kind == "bus_off" and spec.endpoint == "firmware":
                    h.firmware_reachable = False

            actions.append((spec.t_s, label, install))
        else:
            actions.append((spec.t_s, label, _vehicle_action(spec)))
    return actions

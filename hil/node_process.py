"""The firmware and safety nodes as their own OS processes on a real bus (``duv hil firmware|safety``).

Each process opens the bus by name, announces itself with one boot heartbeat (the plant waits for it before
the first SYNC), then serves frames until the plant falls silent. Pointed at ``socketcan:can0`` the firmware
process talks to a bench bus unchanged: in lockstep it follows SYNC; with ``--realtime`` it ticks on its own
monotonic clock (10 Hz) and reports tick jitter and overruns. With ``--mavlink udpout:HOST:PORT`` (or
``udp:HOST:PORT`` to listen) the firmware process also runs its MAVLink endpoint, serviced after every tick,
so ``duv gcs`` (or MAVProxy, QGroundControl) can watch and command a firmware on a bench bus.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import can

from firmware_py.can_node import FirmwareCanNode
from firmware_py.flight import FlightSoftware, build_flight_software
from firmware_py.mavlink_endpoint import MavlinkEndpoint
from firmware_py.mission import load_mission
from firmware_py.realtime import GcDiscipline
from firmware_py.safety import SafetyNode
from firmware_py.udp_link import open_udp_link
from hil.bus import SharedMessage, open_bus
from protocol.can import CODECS
from protocol.enums import NodeId
from protocol.mavlink.signing import load_key

_SYNC_ID = CODECS["SYNC"].frame_id


def _sender(bus: can.BusABC) -> Callable[[int, bytearray], None]:
    def send(frame_id: int, data: bytearray) -> None:
        bus.send(SharedMessage(arbitration_id=frame_id, data=bytes(data), is_extended_id=False))

    return send


def _boot_heartbeat(bus: can.BusABC, node: NodeId) -> None:
    codec = CODECS[f"NODE_HB_{node.name}"]
    vals = codec.new_values()
    vals[0] = float(node)
    vals[1] = 0.0  # BOOT
    buf = codec.new_buffer()
    codec.encode_into(vals, buf)
    bus.send(SharedMessage(arbitration_id=codec.frame_id, data=bytes(buf), is_extended_id=False))


def _serve(
    bus: can.BusABC,
    name: str,
    node: NodeId,
    handle: Callable[[int, bytes | bytearray], None],
    idle_timeout_s: float,
) -> int:
    """Announce the node every second until the first SYNC, then feed frames to ``handle`` until the plant
    has been silent ``idle_timeout_s``."""
    seen_sync = False
    start = time.monotonic()
    next_hb = start
    while True:
        if not seen_sync and time.monotonic() >= next_hb:
            _boot_heartbeat(bus, node)  # once a second until the first SYNC: the plant may start after us
            next_hb += 1.0
        msg = bus.recv(1.0 if not seen_sync else idle_timeout_s)
        if msg is None:
            if seen_sync:
                print(
                    f"[{name}] no frame for {idle_timeout_s:g} s: the plant stopped; exiting", file=sys.stderr
                )
                return 0
            if time.monotonic() - start > 300.0:
                print(f"[{name}] no SYNC within 300 s of start: is the plant running?", file=sys.stderr)
                return 1
            continue
        seen_sync = seen_sync or msg.arbitration_id == _SYNC_ID
        handle(msg.arbitration_id, msg.data)


class GroundLink:
    """The firmware process's MAVLink endpoint on UDP (``--mavlink``), serviced after every tick."""

    def __init__(self, fw: FlightSoftware, spec: str, key_path: str | None = None) -> None:
        key = load_key(key_path) if key_path else None
        self.link = open_udp_link(spec, "--mavlink")
        # time_boot_ms is the firmware's own time: simulated in lockstep, monotonic since start in real time
        self.endpoint = MavlinkEndpoint(fw, self.link, key=key, t_boot_s=0.0)

    def service(self, t_s: float) -> None:
        self.endpoint.service(t_s)

    def close(self) -> None:
        self.link.close()


def run_firmware(
    bus_spec: str,
    mission_path: str,
    idle_timeout_s: float = 10.0,
    *,
    mavlink: str | None = None,
    key_path: str | None = None,
) -> int:
    """The firmware node process in lockstep (follows SYNC); ``mavlink``: its ground link (UDP)."""
    mission = load_mission(mission_path)
    fw = build_flight_software(mission)
    ground = GroundLink(fw, mavlink, key_path) if mavlink else None
    bus = open_bus(bus_spec)
    try:
        node = FirmwareCanNode(fw, _sender(bus))
        handle = node.handle
        if ground is not None:

            def handle(frame_id: int, data: bytes | bytearray) -> None:
                node.handle(frame_id, data)
                if frame_id == _SYNC_ID:
                    ground.service(node.t_s)

        print(f"[firmware] up on {bus_spec}, mission {mission.name}", file=sys.stderr, flush=True)
        return _serve(bus, "firmware", NodeId.FIRMWARE, handle, idle_timeout_s)
    finally:
        bus.shutdown()
        if ground is not None:
            ground.close()


def run_firmware_realtime(
    bus_spec: str,
    mission_path: str,
    duration_s: float,
    *,
    mavlink: str | None = None,
    key_path: str | None = None,
) -> int:
    """The firmware node on its own monotonic clock (a bench with real hardware, or a real-time plant)."""
    mission = load_mission(mission_path)
    fw = build_flight_software(mission)
    ground = GroundLink(fw, mavlink, key_path) if mavlink else None
    bus = open_bus(bus_spec)
    try:
        node = FirmwareCanNode(fw, _sender(bus))
        gcd = GcDiscipline()  # no garbage collection inside a control tick (docs/security.md)
        gcd.start()
        t0 = time.monotonic()
        period = 0.1
        next_tick = t0
        while True:
            now = time.monotonic()
            if now - t0 >= duration_s:
                break
            timeout = max(0.0, next_tick - now)
            msg = bus.recv(timeout)
            if msg is not None and msg.arbitration_id != _SYNC_ID:
                node.handle(msg.arbitration_id, msg.data)
                continue
            if time.monotonic() >= next_tick:
                t = time.monotonic() - t0
                node.run_tick(t)
                if ground is not None:
                    ground.service(t)  # the endpoint after the tick: its allocations stay off it
                next_tick += period
                gcd.idle(next_tick)  # collect in the idle slot, if there is time before the next tick
        gcd.stop()
        g = fw.ctl_group
        print(
            f"[firmware] real time: {g.runs} control ticks, {g.overruns} overruns, {g.slips} slips, "
            f"max jitter {g.max_jitter_us:.0f} us, max exec {g.max_exec_us:.0f} us, "
            f"{gcd.collections} idle-slot collections (max {gcd.max_pause_s * 1e6:.0f} us)",
            file=sys.stderr,
        )
        return 0
    finally:
        bus.shutdown()
        if ground is not None:
            ground.close()


def run_safety(bus_spec: str, max_depth_m: float, timeout_s: float, idle_timeout_s: float = 10.0) -> int:
    """The safety node process (watchdog on FW_HEARTBEAT, depth limit; drop weight)."""
    bus = open_bus(bus_spec)
    try:
        node = SafetyNode(_sender(bus), timeout_s=timeout_s, max_depth_m=max_depth_m)
        print(f"[safety] up on {bus_spec}", file=sys.stderr, flush=True)
        code = _serve(bus, "safety", NodeId.SAFETY, node.handle, idle_timeout_s)
        if node.trip_reason:
            print(f"[safety] tripped: {node.trip_reason}", file=sys.stderr)
        return code
    finally:
        bus.shutdown()

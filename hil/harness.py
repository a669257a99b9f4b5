"""The lockstep harness: plant, firmware and safety nodes exchanging frames over a python-can bus.

The lockstep contract (docs/hil.md): the plant owns simulated time. Each 0.1 s step the plant node publishes
the sensor frames fresh at that instant and SYNC; the firmware node runs every tick due and answers with its
actuator frames and STEP_DONE; the safety node answers STEP_DONE too; the plant advances only once it holds
both. Two topologies share this loop:

- ``inprocess``: the three nodes in this process, one Bus each on one channel (``lockstep`` by default,
  hil/lockstep_bus.py; python-can's ``virtual`` gives the same frames); the harness pumps each node's bus in
  a fixed order, so the run is deterministic by construction.
- ``plant``: only the plant here, on any bus (``socketcan:vcan0``); the firmware and safety nodes are other
  processes (``duv hil firmware|safety``). The plant waits for both STEP_DONEs up to ``sync_timeout_s``
  of wall time, then fails with a clear message instead of hanging.

Every frame the plant sends or receives goes to the CAN log in candump format stamped with simulated time
(hil/canlog.py, written in batches), so two runs with one seed give identical logs.
"""

from __future__ import annotations

import io
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import IO, Any

import can
import numpy as np

from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.events import event_severity
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import Mission
from firmware_py.core.scheduler import modelled_exec_clock
from firmware_py.events_text import event_text
from firmware_py.flight_loop import FlightLoop
from firmware_py.safety import SafetyNode
from hil.bus import IN_PROCESS, SharedMessage, open_bus, parse_bus_spec
from hil.canlog import CandumpLog
from hil.lockstep_bus import LockstepBus
from hil.trace import COLUMNS, Trace
from protocol.can import CODECS
from protocol.enums import DuvMode, NodeId
from sim.can_node import PlantCanNode
from sim.ocean import Ocean
from sim.parameters import VehicleParams, load_params
from sim.plant import InitialCondition, Plant
from sim.sensors import SensorSuite
from sim.variation import Variation
from userinput.errors import ConfigError

#: Lockstep period: one SYNC per firmware control tick.
STEP_S = 0.1
#: Trace decimation: one row per this many steps (1 Hz).
TRACE_EVERY = 10
#: After the mission is done and the vehicle is at the surface, keep running this long (GPS, SAFE mode).
TAIL_S = 60.0
_NODE_HB_FW = CODECS["NODE_HB_FIRMWARE"].frame_id
_NODE_HB_SAFETY = CODECS["NODE_HB_SAFETY"].frame_id


# Exception, not RuntimeError: a compiled class may subclass only a few built-ins (docs/architecture.md).
class LockstepError(Exception):
    """The lockstep broke (a node did not answer a SYNC): the run fails with this message."""

    def __reduce__(self) -> tuple[type[LockstepError], tuple[object, ...]]:
        # Compiled, the class has no instance __dict__; tblib's exception pickling (Dask's, when a campaign's
        # worker sends the failure back) reads it unless the class says how it reduces.
        return (type(self), self.args)


@dataclass
class RunConfig:
    """What one harness run needs; validated by the command line before it gets here."""

    mission: Mission
    seed: int = 0
    params: str = "consistent"
    topology: str = "inprocess"  # or "plant"
    bus: str = "lockstep"  # in-process: lockstep or virtual (frame-identical); else e.g. socketcan:vcan0
    #: python-can's config file for ``bus`` (topology "plant"; see hil/bus.py).
    bus_config: str | None = None
    can_log: IO[str] | None = None
    max_duration_s: float | None = None  # default: the mission's limit
    sync_timeout_s: float = 5.0  # wall time the plant waits for STEP_DONE (topology "plant")
    progress: Callable[[float, str], None] | None = None
    #: Scheduled actions in simulated time: (t_s, name, callable(harness)), applied before that step.
    actions: list[tuple[float, str, Callable[[Harness], None]]] = field(default_factory=list)
    #: Real-time mode (bench): pace each step to the wall clock and measure the tick jitter and overruns.
    realtime: bool = False
    #: With ``realtime``: run at ``speed`` x real time (a 0.1 s step every 0.1 / speed s of wall time).
    speed: float = 1.0
    wall_clock: Callable[[], float] = time.monotonic
    sleep: Callable[[float], None] = time.sleep
    #: Where the vehicle starts (None: floating at the surface at the origin, vertical, slightly buoyant).
    initial: InitialCondition | None = None
    #: Called after every lockstep step (e.g. the firmware's MAVLink endpoint and a ground station).
    step_hooks: list[Callable[[Harness], None]] = field(default_factory=list)
    #: The plant, ocean and sensors flown against (sim/variation.py); the firmware's constants never change.
    variation: Variation = field(default_factory=Variation.none)
    #: Mixed bench: plant nodes that are real hardware on the bus (sim/can_node.py PLANT_NODES); the plant
    #: sends none of their frames and takes the real actuators' feedback from the bus.
    real_nodes: frozenset[str] = frozenset()


class Endpoint:
    """One node's python-can bus and its send function (fault filter, CAN log, then a shared frame)."""

    def __init__(self, harness: Harness, bus: can.BusABC, name: str) -> None:
        self.name = name
        self.bus = bus
        self._h = harness
        #: Bus-fault hook: return None to drop the frame, else the payload to send (possibly altered).
        self.tx_filter: Callable[[int, bytes], bytes | None] | None = None
        self.silenced = False
        #: Set by a bus_duplicate fault: the next frame goes out twice.
        self.duplicate_next = False
        self.sent = 0
        self.dropped = 0
        # The lockstep bus takes (id, data, time) without a can.Message; any other bus gets a shared message.
        self._put: Callable[[int, bytes, float], None] = (
            bus.send_frame if isinstance(bus, LockstepBus) else self._put_message
        )

    def send(self, frame_id: int, data: bytearray) -> None:
        payload: bytes | None = bytes(data)
        if self.silenced:
            payload = None
        elif self.tx_filter is not None:
            payload = self.tx_filter(frame_id, payload)  # type: ignore[arg-type]
        if payload is None:
            self.dropped += 1
            return
        self.raw_send(frame_id, payload)
        if self.duplicate_next:
            self.duplicate_next = False
            self.raw_send(frame_id, payload)

    def raw_send(self, frame_id: int, payload: bytes) -> None:
        """Log and send one frame, bypassing the fault filter."""
        h = self._h
        t = h.plant.t_s
        if h.candump is not None:
            h.candump.write(t, frame_id, payload)
        self._put(frame_id, payload, t)
        self.sent += 1

    def _put_message(self, frame_id: int, payload: bytes, t_s: float) -> None:
        self.bus.send(
            SharedMessage(timestamp=t_s, arbitration_id=frame_id, data=payload, is_extended_id=False)
        )

    def pump(self, handle: Callable[[int, bytes | bytearray], None]) -> int:
        """Hand every frame waiting on this bus to ``handle``; returns how many."""
        bus = self.bus
        if isinstance(bus, LockstepBus):
            return bus.drain(handle)
        n = 0
        recv = bus.recv
        while True:
            msg = recv(0.0)
            if msg is None:
                return n
            handle(msg.arbitration_id, msg.data)
            n += 1


class Harness:
    """One lockstep run; see the module docstring for the two topologies."""

    def __init__(self, cfg: RunConfig, vehicle: VehicleParams | None = None) -> None:
        self.cfg = cfg
        self.mission = cfg.mission
        self.can_log = cfg.can_log
        #: can.log's writer (batched; flushed by :meth:`run` and :meth:`close`).
        self.candump: CandumpLog | None = CandumpLog(cfg.can_log) if cfg.can_log is not None else None
        var = cfg.variation
        self.vehicle = var.vehicle(vehicle if vehicle is not None else load_params(cfg.params))
        self.ocean = Ocean(config=var.ocean_config(), seed=cfg.seed)
        self.sensors = SensorSuite(config=var.sensor_config(), seed=cfg.seed)
        self.plant = Plant(
            self.vehicle,
            self.ocean,
            self.sensors,
            dt_s=STEP_S,
            seed=cfg.seed,
            initial=cfg.initial if cfg.initial is not None else InitialCondition(),
        )
        self.inprocess = cfg.topology == "inprocess"
        self.fw: FlightSoftware | None = None
        self.endpoints: list[Endpoint] = []
        if self.inprocess:
            channel = f"duv-{id(self)}"
            interface, _ = parse_bus_spec(cfg.bus)
            if interface not in IN_PROCESS:
                raise ConfigError("--bus", cfg.bus, "the in-process topology runs on virtual or lockstep")
            buses = [open_bus(f"{interface}:{channel}") for _ in range(3)]
            self.ep_plant = Endpoint(self, buses[0], "plant")
            self.ep_fw = Endpoint(self, buses[1], "firmware")
            self.ep_safety = Endpoint(self, buses[2], "safety")
            self.endpoints = [self.ep_plant, self.ep_fw, self.ep_safety]
            # The vehicle's flash: the onboard log (CTD samples, events, progress), CRC-framed.
            self.onboard_log: io.BytesIO | None = io.BytesIO()
            # The tick timer: the wall clock only when paced to it; in lockstep an execution-time model, so
            # a descheduled process cannot log an overrun that changes the run
            # (firmware_py/core/scheduler.py).
            self.fw = build_flight_software(
                cfg.mission,
                log_file=self.onboard_log,
                perf_counter_ns=None if cfg.realtime else modelled_exec_clock(),
            )
            self.fw_node: FirmwareCanNode | None = FirmwareCanNode(self.fw, self.ep_fw.send)
            # the flight executable's step (firmware_py/flight_loop.py), stepped here over the firmware's
            # bus: the harness has no firmware-side step of its own
            self.fw_loop: FlightLoop | None = FlightLoop(self.fw_node)
            self.safety: SafetyNode | None = SafetyNode(
                self.ep_safety.send, max_depth_m=cfg.mission.limits.max_depth_m + 200.0
            )
            if isinstance(buses[2], LockstepBus):
                # The safety node's acceptance filter: the frames it listens to, as its CAN controller
                # would hold; it ignores the rest anyway, and on the lockstep bus they are never queued for
                # it. Not on ``virtual``: python-can's recv(0) there gives up at the first rejected frame.
                buses[2].set_filters(
                    [
                        {"can_id": h.codec.frame_id, "can_mask": 0x7FF, "extended": False}
                        for h in self.safety.rx.health.values()
                    ]
                )
        else:
            self.ep_plant = Endpoint(self, open_bus(cfg.bus, config_file=cfg.bus_config), "plant")
            self.endpoints = [self.ep_plant]
            self.fw_node = None
            self.fw_loop = None
            self.safety = None
            self.onboard_log = None
        self.plant_node = PlantCanNode(self.plant, self.sensors, self.ep_plant.send, real=cfg.real_nodes)
        self.firmware_alive = True
        #: Topology "plant": kills the firmware process (set by whoever started it).
        self.kill_hook: Callable[[], None] | None = None
        #: False after a bus-off of the firmware's transceiver: it runs on, but nothing it sends arrives.
        self.firmware_reachable = True
        #: (endpoint, bus_delay fault) pairs whose held frames are released as their step comes.
        self.delayed: list[tuple[Endpoint, Any]] = []
        self.trace = Trace(capacity=int(cfg.mission.limits.max_duration_s / (STEP_S * TRACE_EVERY)) + 64)
        self._row = np.zeros(len(COLUMNS))
        self.events: list[dict[str, Any]] = []
        self.modes: list[dict[str, Any]] = []
        self.faults_injected: list[dict[str, Any]] = []
        self._ev_cursor = 0
        self._last_mode = -1
        self._release_reported = False
        self._trip_reported = False
        self.step_index = 0
        self.end_reason = ""
        #: Real-time mode: steps late by more than one period, and the worst lateness of a step start [s].
        self.rt_overruns = 0
        self.rt_max_jitter_s = 0.0
        #: Real-time mode: each step's lateness [s] (0 when on time) and the wall time of the loop [s].
        self.rt_late_s = np.zeros(0)
        self.rt_wall_s = 0.0

    # ------------------------------------------------------------------ fault hooks and logging
    def kill_firmware(self) -> None:
        """The firmware node dies: it stops answering and sending (the safety node must notice)."""
        self.firmware_alive = False
        if self.inprocess:
            self.ep_fw.silenced = True
        elif self.kill_hook is not None:
            self.kill_hook()  # the firmware's OS process: SIGKILL, it is idle waiting for the next SYNC

    def endpoint(self, name: str) -> Endpoint | None:
        """The endpoint of node ``name`` ("plant", "firmware", "safety") when it runs in this process."""
        for ep in self.endpoints:
            if ep.name == name:
                return ep
        return None

    def note_fault(self, t_s: float, name: str) -> None:
        self.faults_injected.append({"t_s": round(t_s, 3), "fault": name})

    def log_frame(self, t_s: float, frame_id: int, data: bytes | bytearray) -> None:
        if self.candump is not None:
            self.candump.write(t_s, frame_id, data)

    # ------------------------------------------------------------------ the loop
    def wait_for_nodes(self, timeout_s: float) -> None:
        """Topology "plant": wait until the firmware and safety processes have announced themselves."""
        seen_fw = seen_safety = False
        deadline = time.monotonic() + timeout_s
        while not (seen_fw and seen_safety):
            left = deadline - time.monotonic()
            if left <= 0.0:
                missing = [n for n, s in (("firmware", seen_fw), ("safety", seen_safety)) if not s]
                raise LockstepError(
                    f"lockstep: no boot heartbeat from {', '.join(missing)} in {timeout_s:g} s"
                )
            msg = self.ep_plant.bus.recv(left)
            if msg is None:
                continue
            seen_fw = seen_fw or msg.arbitration_id == _NODE_HB_FW
            seen_safety = seen_safety or msg.arbitration_id == _NODE_HB_SAFETY

    def _exchange(self, k: int, t: float) -> None:
        """Deliver this step's frames and make sure every live node answered SYNC ``k``."""
        pn = self.plant_node
        if self.inprocess:
            assert self.fw_loop is not None and self.safety is not None
            for ep, fault in self.delayed:
                due = [f for f in fault.held if f[0] <= k]
                if due:
                    fault.held = [f for f in fault.held if f[0] > k]
                    for _, frame_id, payload in due:
                        ep.raw_send(frame_id, payload)
            if self.firmware_alive:
                self.fw_loop.step(self.ep_fw.pump)
            self.ep_safety.pump(self.safety.handle)
            self.ep_plant.pump(self._plant_rx)
        else:
            deadline = time.monotonic() + self.cfg.sync_timeout_s
            recv = self.ep_plant.bus.recv
            while (self._fw_expected() and pn.fw_done_step != k) or pn.safety_done_step != k:
                left = deadline - time.monotonic()
                if left <= 0.0:
                    break
                msg = recv(left)
                if msg is not None:
                    self._plant_rx(msg.arbitration_id, msg.data)
            self.ep_plant.pump(self._plant_rx)
        if self._fw_expected() and pn.fw_done_step != k:
            raise LockstepError(
                f"lockstep: no STEP_DONE from the firmware for step {k} (t = {t:.1f} s): SYNC lost or the "
                "firmware node is not answering"
            )
        if pn.safety_done_step != k:
            raise LockstepError(f"lockstep: no STEP_DONE from the safety node, step {k} (t = {t:.1f} s)")

    def _fw_expected(self) -> bool:
        return self.firmware_alive and self.firmware_reachable

    def _plant_rx(self, frame_id: int, data: bytes | bytearray) -> None:
        if not self.inprocess:  # in-process, the senders logged it already
            self.log_frame(self.plant.t_s, frame_id, data)
        self.plant_node.handle(frame_id, data)

    def run(self) -> None:
        """Run until the mission is over and the vehicle has surfaced, or the duration limit."""
        cfg = self.cfg
        if not self.inprocess:
            # generous: two Python node processes boot in minutes under a software-emulated VM on a busy host
            self.wait_for_nodes(max(cfg.sync_timeout_s, 600.0))
        limit_s = cfg.max_duration_s if cfg.max_duration_s is not None else cfg.mission.limits.max_duration_s
        n_steps = round(limit_s / STEP_S)
        actions = sorted(cfg.actions, key=lambda a: a[0])
        next_action = 0
        plant = self.plant
        fresh = self.sensors.update(plant.truth)
        t_done = math.nan
        progress_every = max(1, round(600.0 / STEP_S))
        self.end_reason = "duration limit"
        wall0 = cfg.wall_clock()
        period_s = STEP_S / cfg.speed
        if cfg.realtime:
            self.rt_late_s = np.zeros(n_steps)
        for k in range(n_steps):
            self.step_index = k
            t = plant.t_s
            if cfg.realtime:
                self.rt_late_s[k] = self._pace(wall0 + k * period_s, period_s)
            while next_action < len(actions) and actions[next_action][0] <= t + 1e-9:
                _, name, act = actions[next_action]
                act(self)
                self.note_fault(t, name)
                next_action += 1
            self.plant_node.publish(k, fresh)
            self._exchange(k, t)
            for hook in cfg.step_hooks:
                hook(self)
            if k % TRACE_EVERY == 0:
                self._record()
                if k % progress_every == 0 and cfg.progress is not None:
                    cfg.progress(t, self._mode_name())
            fresh = plant.step()
            if math.isnan(t_done) and self._finished():
                t_done = plant.t_s
            if not math.isnan(t_done) and plant.t_s - t_done >= TAIL_S:
                self.end_reason = "mission done, at the surface"
                break
        if cfg.realtime:
            self.rt_wall_s = cfg.wall_clock() - wall0
            self.rt_late_s = self.rt_late_s[: self.step_index + 1]
        self._record()
        if self.candump is not None:
            self.candump.flush()

    def _pace(self, due: float, period_s: float = STEP_S) -> float:
        """Real time: wait for the step's wall-clock instant; returns how late it starts [s]."""
        now = self.cfg.wall_clock()
        if now < due:
            self.cfg.sleep(due - now)
            now = self.cfg.wall_clock()
        late = max(0.0, now - due)
        self.rt_max_jitter_s = max(self.rt_max_jitter_s, late)
        if late > period_s:
            self.rt_overruns += 1
        return late

    def _mode_value(self) -> int:
        if self.fw is not None:
            return int(self.fw.mode) if self.firmware_alive else -1
        return self.plant_node.fw_mode

    def _mode_name(self) -> str:
        m = self._mode_value()
        return DuvMode(m).name if m >= 0 else "FIRMWARE DEAD"

    def _finished(self) -> bool:
        truth = self.plant.truth
        at_surface = bool(truth.at_surface)
        if not self.firmware_alive:
            return at_surface and bool(truth.drop_weight_released)
        if self.fw is not None:
            return at_surface and (self.fw.sequencer.done or self.fw.mode is DuvMode.SAFE)
        return at_surface and self.plant_node.fw_mode == int(DuvMode.SAFE)

    def _record(self) -> None:
        tr = self.plant.truth
        fw = self.fw
        nan = math.nan
        if fw is not None:
            tg, sp = fw.targets, fw.setpoint
            targets = (tg.m_b_kg, tg.gamma_rad, tg.r_mrx_m)
            setpoints = (sp.theta_d, sp.psi_d, sp.u_d)
        else:
            pn = self.plant_node
            targets = (pn.target_m_b_kg, pn.target_gamma_rad, pn.target_r_mrx_m)
            setpoints = (nan, nan, nan)
        self._row[:] = (
            tr.t_s,
            tr.x_m,
            tr.y_m,
            tr.z_m,
            tr.roll_rad,
            tr.pitch_rad,
            tr.heading_rad,
            tr.u_mps,
            tr.speed_through_water_mps,
            tr.vz_mps,
            tr.m_b_kg,
            tr.gamma_rad,
            tr.r_mrx_m,
            *targets,
            float(self._mode_value()),
            *setpoints,
            tr.battery_energy_wh,
            1.0 if tr.drop_weight_released else 0.0,
            float(fw.sequencer.leg_index) if fw is not None else nan,
            float(self.plant.shifter.saturated_steps),
            float(self.plant.rotator.saturated_steps),
            float(self.plant.buoyancy.saturated_steps),
            self.plant.body.surge_through_water_mps,
        )
        self.trace.append(self._row)
        self._drain_events()

    def _drain_events(self) -> None:
        t_s = self.plant.t_s
        source = self.plant_node.drop_weight_source
        if source and not self._release_reported:  # what the plant saw on the bus, in either topology
            self._release_reported = True
            who = "the safety node" if source == int(NodeId.SAFETY) else NodeId(source).name.lower()
            self.events.append(
                {"t_s": round(t_s, 3), "severity": "emergency", "text": f"drop weight released by {who}"}
            )
        if self.fw is None:  # another process: follow its mode through FW_HEARTBEAT
            mode = self.plant_node.fw_mode
            if mode != self._last_mode and mode >= 0:
                self._last_mode = mode
                self.modes.append({"t_s": round(t_s, 3), "mode": DuvMode(mode).name})
            return
        ring = self.fw.events
        for te, eid, a0, a1 in ring.since(self._ev_cursor):
            text = event_text(eid, a0, a1)
            self.events.append(
                {"t_s": round(te, 3), "severity": event_severity(eid).name.lower(), "text": text}
            )
            if text.startswith("mode "):
                self.modes.append({"t_s": round(te, 3), "mode": text.rsplit(" ", 1)[1]})
        self._ev_cursor = ring.total
        if self.safety is not None and self.safety.trip_reason and not self._trip_reported:
            self._trip_reported = True
            self.events.append(
                {
                    "t_s": round(t_s, 3),
                    "severity": "emergency",
                    "text": f"safety node: {self.safety.trip_reason}",
                }
            )

    def close(self) -> None:
        if self.candump is not None:
            self.candump.flush()
        for ep in self.endpoints:
            ep.bus.shutdown()

"""The in-process lockstep harness: plant, firmware and safety nodes on python-can's ``virtual`` bus.

The lockstep contract (DESIGN.md): the plant owns simulated time. Each 0.1 s step the plant node publishes the
sensor frames fresh at that instant and SYNC; the firmware node runs every tick due, answers with its actuator
frames and STEP_DONE; the safety node answers STEP_DONE too; the plant advances only once it holds both.
Every frame crosses a real python-can bus (one Bus object per node on one virtual channel), and every frame
sent is written to the CAN log in candump format stamped with simulated time, so two runs with one seed give
identical logs. A missing STEP_DONE fails the run with a clear message instead of hanging.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import IO, Any

import can
import numpy as np

from firmware_py.can_node import FirmwareCanNode
from firmware_py.events import event_severity, event_text
from firmware_py.flight import FlightSoftware, build_flight_software
from firmware_py.mission import Mission
from firmware_py.safety import SafetyNode
from hil.bus import SharedMessage
from hil.trace import COLUMNS, Trace
from protocol.can.candump import format_candump_line
from protocol.enums import DuvMode
from sim.can_node import PlantCanNode
from sim.ocean import Ocean
from sim.parameters import VehicleParams, load_params
from sim.plant import InitialCondition, Plant
from sim.sensors import SensorSuite

#: Lockstep period: one SYNC per firmware control tick.
STEP_S = 0.1
#: Trace decimation: one row per this many steps (1 Hz).
TRACE_EVERY = 10
#: After the mission is done and the vehicle is at the surface, keep running this long (GPS, SAFE mode).
TAIL_S = 60.0


class LockstepError(RuntimeError):
    """The lockstep broke (a node did not answer a SYNC): the run fails with this message."""


@dataclass
class RunConfig:
    """What one harness run needs; validated by the command line before it gets here."""

    mission: Mission
    seed: int = 0
    params: str = "consistent"
    channel: str = "duv"
    can_log: IO[str] | None = None
    max_duration_s: float | None = None  # default: the mission's limit
    progress: Callable[[float, str], None] | None = None
    #: Scheduled actions in simulated time: (t_s, name, callable(harness)), applied before that step.
    actions: list[tuple[float, str, Callable[[Harness], None]]] = field(default_factory=list)


class _Endpoint:
    """One node's python-can bus plus its send function (log, then send a shared frame)."""

    def __init__(self, harness: Harness, channel: str, name: str) -> None:
        self.name = name
        self.bus = can.Bus(interface="virtual", channel=channel, preserve_timestamps=True)
        self._h = harness
        #: Frame filter for bus-fault injection: return False to drop the frame (None: pass all).
        self.tx_filter: Callable[[int, bytes], bool] | None = None
        self.silenced = False
        self.sent = 0
        self.dropped = 0

    def send(self, frame_id: int, data: bytearray) -> None:
        payload = bytes(data)
        if self.silenced or (self.tx_filter is not None and not self.tx_filter(frame_id, payload)):
            self.dropped += 1
            return
        t = self._h.plant.t_s
        log = self._h.can_log
        if log is not None:
            log.write(format_candump_line(t, "vcan0", frame_id, payload))
            log.write("\n")
        self.bus.send(SharedMessage(timestamp=t, arbitration_id=frame_id, data=payload, is_extended_id=False))
        self.sent += 1

    def pump(self, handle: Callable[[int, bytes | bytearray], None]) -> int:
        n = 0
        recv = self.bus.recv
        while True:
            msg = recv(0.0)
            if msg is None:
                return n
            handle(msg.arbitration_id, msg.data)
            n += 1

    def shutdown(self) -> None:
        self.bus.shutdown()


class Harness:
    """Plant + firmware + safety node in one process, in lockstep over the virtual bus."""

    def __init__(self, cfg: RunConfig, vehicle: VehicleParams | None = None) -> None:
        self.cfg = cfg
        self.mission = cfg.mission
        self.can_log = cfg.can_log
        self.vehicle = vehicle if vehicle is not None else load_params(cfg.params)
        self.ocean = Ocean(seed=cfg.seed)
        self.sensors = SensorSuite(seed=cfg.seed)
        self.plant = Plant(
            self.vehicle, self.ocean, self.sensors, dt_s=STEP_S, seed=cfg.seed, initial=InitialCondition()
        )
        channel = f"{cfg.channel}-{id(self)}"
        self.ep_plant = _Endpoint(self, channel, "plant")
        self.ep_fw = _Endpoint(self, channel, "firmware")
        self.ep_safety = _Endpoint(self, channel, "safety")
        self.fw: FlightSoftware = build_flight_software(cfg.mission)
        self.plant_node = PlantCanNode(self.plant, self.sensors, self.ep_plant.send)
        self.fw_node = FirmwareCanNode(self.fw, self.ep_fw.send)
        self.safety = SafetyNode(self.ep_safety.send, max_depth_m=cfg.mission.limits.max_depth_m + 200.0)
        self.firmware_alive = True
        self.trace = Trace(capacity=int(cfg.mission.limits.max_duration_s / (STEP_S * TRACE_EVERY)) + 64)
        self._row = np.zeros(len(COLUMNS))
        self.events: list[dict[str, Any]] = []
        self.modes: list[dict[str, Any]] = []
        self.faults_injected: list[dict[str, Any]] = []
        self._ev_cursor = 0
        self.step_index = 0
        self.end_reason = ""

    # ------------------------------------------------------------------ fault hooks
    def kill_firmware(self) -> None:
        """The firmware node dies: it stops answering and sending (the safety node must notice)."""
        self.firmware_alive = False
        self.ep_fw.silenced = True

    def note_fault(self, t_s: float, name: str) -> None:
        self.faults_injected.append({"t_s": round(t_s, 3), "fault": name})

    # ------------------------------------------------------------------ the loop
    def run(self) -> None:
        """Run until the mission is over and the vehicle has surfaced, or the duration limit."""
        cfg = self.cfg
        limit_s = cfg.max_duration_s if cfg.max_duration_s is not None else cfg.mission.limits.max_duration_s
        n_steps = round(limit_s / STEP_S)
        actions = sorted(cfg.actions, key=lambda a: a[0])
        next_action = 0
        plant = self.plant
        fresh = self.sensors.update(plant.truth)
        t_done = math.nan
        progress_every = max(1, round(600.0 / STEP_S))
        for k in range(n_steps):
            self.step_index = k
            t = plant.t_s
            while next_action < len(actions) and actions[next_action][0] <= t + 1e-9:
                _, name, act = actions[next_action]
                act(self)
                self.note_fault(t, name)
                next_action += 1
            self.plant_node.publish(k, fresh)
            if self.firmware_alive:
                self.ep_fw.pump(self.fw_node.handle)
            self.ep_safety.pump(self.safety.handle)
            self.ep_plant.pump(self.plant_node.handle)
            if self.firmware_alive and self.plant_node.fw_done_step != k:
                raise LockstepError(
                    f"lockstep: no STEP_DONE from the firmware for step {k} (t = {t:.1f} s): SYNC lost or "
                    "the firmware node is not answering"
                )
            if self.plant_node.safety_done_step != k:
                raise LockstepError(
                    f"lockstep: no STEP_DONE from the safety node for step {k} (t = {t:.1f} s)"
                )
            if k % TRACE_EVERY == 0:
                self._record()
            fresh = plant.step()
            if k % progress_every == 0 and cfg.progress is not None:
                cfg.progress(t, self.fw.mode.name if self.firmware_alive else "FIRMWARE DEAD")
            if math.isnan(t_done) and self._finished():
                t_done = plant.t_s
            if not math.isnan(t_done) and plant.t_s - t_done >= TAIL_S:
                self.end_reason = "mission done, at the surface"
                break
        else:
            self.end_reason = "duration limit"
        self._record()
        self._drain_events()

    def _finished(self) -> bool:
        at_surface = self.plant.truth.z_m < 1.0
        if not self.firmware_alive:
            return at_surface and bool(self.plant.truth.drop_weight_released)
        mode = self.fw.mode
        done = self.fw.sequencer.done or mode in (DuvMode.SAFE,)
        return done and at_surface

    def _record(self) -> None:
        tr = self.plant.truth
        fw = self.fw
        tg = fw.targets
        sp = fw.setpoint
        row = self._row
        row[:] = (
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
            tg.m_b_kg,
            tg.gamma_rad,
            tg.r_mrx_m,
            float(int(fw.mode)) if self.firmware_alive else -1.0,
            sp.theta_d,
            sp.psi_d,
            sp.u_d,
            tr.battery_energy_wh,
            1.0 if tr.drop_weight_released else 0.0,
        )
        self.trace.append(row)
        self._drain_events()

    def _drain_events(self) -> None:
        ring = self.fw.events
        for t_s, eid, a0, a1 in ring.since(self._ev_cursor):
            text = event_text(eid, a0, a1)
            self.events.append(
                {"t_s": round(t_s, 3), "severity": event_severity(eid).name.lower(), "text": text}
            )
            if text.startswith("mode "):
                self.modes.append({"t_s": round(t_s, 3), "mode": text.rsplit(" ", 1)[1]})
        self._ev_cursor = ring.total

    def close(self) -> None:
        for ep in (self.ep_plant, self.ep_fw, self.ep_safety):
            ep.shutdown()

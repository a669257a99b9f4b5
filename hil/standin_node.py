"""A stand-in "real" node for the mixed bench: a buoyancy engine that speaks only its own frames.

``duv hil node buoyancy --bus SPEC`` is what a real buoyancy-engine node does on the bus, no more: it accepts
BUOYANCY_CMD (the set-point, acted on while ENABLE is set) and the drop-weight commands (DROP_WEIGHT_CMD and
SAFETY_DROP_WEIGHT_CMD with the arm key: the DBC puts the release on this node), and sends BUOYANCY_STATUS
(100 ms), DROP_WEIGHT_STATUS (1 s, and at once when the release fires) and NODE_HB_BUOYANCY (1 s), each with
its own COUNTER, SEQ and CRC through :class:`~protocol.can.tx.TxFrame`. It never sends a frame the plant
sends: with ``duv hil plant --real buoyancy`` the plant listens to it instead (sim/can_node.py).

Its dynamics are its own, so a test can tell whose feedback the plant used: the simulated engine's model
(sim/actuators.py) with the pump and bleed rates scaled by ``rate_scale`` (0.5 by default: half as fast)
and at bench pressure (0 dbar: the node sits on a desk, not at depth).

Two clocks, as the flight executable has: ``monotonic`` (default, a real node) ticks every 0.1 s on the wall
clock; ``sync`` follows the plant's SYNC frames (the node listens to SYNC's simulated time and answers
nothing, so the lockstep runs as fast as the firmware answers: a bench demo and the tests, not a timing
claim). :class:`InProcessStandin` runs the same node inside a lockstep harness as a step hook (deterministic).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from typing import Any

import can

from firmware_py.main_loop import StopFlag
from hil.bus import SharedMessage, open_bus, open_node_bus_from
from hil.stop_signals import stop_signals
from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.status import accepted
from protocol.can.tx import SendFn, TxFrame
from protocol.enums import NodeId
from sim.actuators import BuoyancyEngine
from sim.parameters import VehicleParams, load_params
from sim.plant import InitialCondition
from userinput.errors import ConfigError

#: Nodes this module can stand in for.
NODES = ("buoyancy",)
#: Status period (BUOYANCY_STATUS's DBC cycle time) and heartbeat / drop-weight status period [s].
STATUS_S = 0.1
SLOW_S = 1.0
_SYNC_ID = CODECS["SYNC"].frame_id
_CMD_ID = CODECS["BUOYANCY_CMD"].frame_id
_DW_ID = CODECS["DROP_WEIGHT_CMD"].frame_id
_SDW_ID = CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id


class StandinBuoyancyNode:
    """The buoyancy-engine node's behaviour on the bus (see the module docstring); time is passed in."""

    def __init__(
        self,
        send: SendFn,
        params: VehicleParams | None = None,
        *,
        rate_scale: float = 0.5,
        m_b0_kg: float | None = None,
    ) -> None:
        if not 0.01 <= rate_scale <= 10.0:
            raise ConfigError(
                "--rate-scale", str(rate_scale), "must be in [0.01, 10] (x the simulated engine's)"
            )
        vp = params if params is not None else load_params("consistent")
        be = vp.buoyancy_engine
        scaled = dataclasses.replace(
            be,
            pump_rate_surface=be.pump_rate_surface * rate_scale,
            pump_rate_rated=be.pump_rate_rated * rate_scale,
            bleed_rate=be.bleed_rate * rate_scale,
        )
        m_b0 = InitialCondition().m_b_kg if m_b0_kg is None else m_b0_kg  # where the plant starts, by default
        self.engine = BuoyancyEngine(
            scaled, vp.mass.m_b_min, vp.mass.m_b_max, vp.hull.rho_oil_conversion, m_b0
        )
        self.rate_scale = rate_scale
        self.tx_status = TxFrame("BUOYANCY_STATUS", send)
        self.tx_dw = TxFrame("DROP_WEIGHT_STATUS", send)
        self.tx_hb = TxFrame("NODE_HB_BUOYANCY", send)
        self.rx = CanReceiver(("BUOYANCY_CMD", "DROP_WEIGHT_CMD", "SAFETY_DROP_WEIGHT_CMD", "SYNC"))
        self._cmd = self.rx.values["BUOYANCY_CMD"]
        self.t_s = float("nan")  # the node's own time of the last advance (NaN before the first)
        self._t_status = 0.0
        self._t_slow = 0.0
        self._t0 = float("nan")
        self.released = False
        self.release_source = 0
        #: Frames sent (by kind) and commands acted on, for tests and the exit line.
        self.sent_status = 0
        self.commands = 0

    def handle(self, frame_id: int, data: bytes | bytearray, t_s: float) -> None:
        """Take one received frame at the node's time ``t_s`` (wire input never raises)."""
        status = self.rx.feed(frame_id, data, t_s)
        if not accepted(status):
            return
        if frame_id == _CMD_ID:
            if self._cmd[F.BUOYANCY_CMD.ENABLE] >= 0.5:  # disabled: hold where it is (the safe target)
                self.engine.set_target(self._cmd[F.BUOYANCY_CMD.TARGET_M_B])
                self.commands += 1
        elif frame_id in (_DW_ID, _SDW_ID):
            vals = self.rx.values["DROP_WEIGHT_CMD" if frame_id == _DW_ID else "SAFETY_DROP_WEIGHT_CMD"]
            if vals[0] >= 0.5 and int(vals[2]) == DROP_WEIGHT_ARM_KEY and not self.released:
                self.released = True
                self.release_source = int(vals[1])
                self._send_drop_weight()  # an event: reported at once, then every second

    def advance(self, t_s: float) -> None:
        """Move the engine to time ``t_s`` and send whatever is due (status 10 Hz, heartbeat 1 Hz)."""
        if self.t_s != self.t_s:
            self.t_s = self._t0 = t_s
            self._t_status = self._t_slow = t_s
        dt = t_s - self.t_s
        if dt > 0.0:
            self.engine.advance(dt, 0.0)  # on the bench: atmospheric pressure
            self.t_s = t_s
        if t_s + 1e-9 >= self._t_status:
            self._t_status += STATUS_S * (1 + int((t_s - self._t_status) / STATUS_S))
            self._send_status()
        if t_s + 1e-9 >= self._t_slow:
            self._t_slow += SLOW_S * (1 + int((t_s - self._t_slow) / SLOW_S))
            self._send_drop_weight()
            hb = self.tx_hb.values
            hb[F.NODE_HB_BUOYANCY.NODE] = float(NodeId.BUOYANCY)
            hb[F.NODE_HB_BUOYANCY.STATE] = 1.0
            hb[F.NODE_HB_BUOYANCY.UPTIME] = float(int(t_s - self._t0))
            self.tx_hb.emit()

    def _send_status(self) -> None:
        e = self.engine
        v = self.tx_status.values
        v[F.BUOYANCY_STATUS.M_B] = e.m_b_kg
        v[F.BUOYANCY_STATUS.OIL_VOLUME] = e.oil_volume_m3 * 1000.0  # litres on the wire
        rate = e.rate_kg_per_s
        v[F.BUOYANCY_STATUS.PUMP_STATE] = 1.0 if rate < 0.0 else (2.0 if rate > 0.0 else 0.0)
        v[F.BUOYANCY_STATUS.FAULT_FLAGS] = 0.0
        self.tx_status.emit()
        self.sent_status += 1

    def _send_drop_weight(self) -> None:
        v = self.tx_dw.values
        v[F.DROP_WEIGHT_STATUS.STATE] = 2.0 if self.released else 0.0
        v[F.DROP_WEIGHT_STATUS.SOURCE] = float(self.release_source)
        self.tx_dw.emit()


class InProcessStandin:
    """The stand-in on the harness's in-process bus, stepped as a step hook after every lockstep exchange.

    ``attach(harness)`` opens its own bus on the harness's channel and appends itself to the step hooks:
    each step it takes the frames sent so far and advances to the plant's time, so its status frames reach
    the plant and the firmware at the next step, the same order every run.
    """

    def __init__(self, harness: Any, *, rate_scale: float = 0.5) -> None:
        plant_bus = harness.ep_plant.bus
        interface = "lockstep" if type(plant_bus).__name__ == "LockstepBus" else "virtual"
        self.bus = open_bus(f"{interface}:{plant_bus.channel_id}")
        self.node = StandinBuoyancyNode(self._send, harness.vehicle, rate_scale=rate_scale)
        self._t = 0.0
        harness.cfg.step_hooks.append(self)

    def _send(self, frame_id: int, data: bytearray) -> None:
        self.bus.send(
            SharedMessage(timestamp=self._t, arbitration_id=frame_id, data=bytes(data), is_extended_id=False)
        )

    def close(self) -> None:
        """Shut its bus down (after the harness's run)."""
        self.bus.shutdown()

    def __call__(self, harness: Any) -> None:
        t = harness.plant.t_s
        self._t = t
        while (msg := self.bus.recv(0.0)) is not None:
            self.node.handle(msg.arbitration_id, msg.data, t)
        self.node.advance(t)


def run_standin(
    bus_spec: str | None,
    node: str = "buoyancy",
    *,
    clock: str = "monotonic",
    rate_scale: float = 0.5,
    duration_s: float = float("inf"),
    idle_timeout_s: float = 10.0,
    bus_config: str | None = None,
    wall_clock: Callable[[], float] = time.monotonic,
    open_node_bus: Callable[[str | None, str | None], can.BusABC] = open_node_bus_from,
) -> int:
    """``duv hil node``: the stand-in node as its own process until ``duration_s``, SIGTERM/SIGINT or, with
    ``clock="sync"``, ``idle_timeout_s`` without a frame once SYNC has been seen.

    The stop signals are taken as the flight executable takes them (:class:`~firmware_py.main_loop.StopFlag`:
    blocked, polled between frames), because this node too may sit on an slcan adapter, whose ``send`` ends
    in ``termios.tcdrain``: a signal delivered there ends it with EINTR, which python-can raises. The signal
    handling is restored on return. ``open_node_bus(spec, config_file)`` opens the bus (tests pass their own).
    """
    if node not in NODES:
        raise ConfigError("node", node, f"must be one of {', '.join(NODES)}")
    if clock not in ("monotonic", "sync"):
        raise ConfigError("--clock", clock, "must be monotonic or sync")
    with stop_signals() as stop:
        return _run_on_bus(
            open_node_bus(bus_spec, bus_config),
            bus_spec,
            clock,
            rate_scale,
            duration_s,
            idle_timeout_s,
            stop,
            wall_clock,
        )


def _run_on_bus(
    bus: can.BusABC,
    bus_spec: str | None,
    clock: str,
    rate_scale: float,
    duration_s: float,
    idle_timeout_s: float,
    stop: StopFlag,
    wall_clock: Callable[[], float],
) -> int:
    def send(frame_id: int, data: bytearray) -> None:
        bus.send(SharedMessage(arbitration_id=frame_id, data=bytes(data), is_extended_id=False))

    try:
        sn = StandinBuoyancyNode(send, rate_scale=rate_scale)
        where = bus_spec or "the configured bus"
        print(
            f"[node buoyancy] up on {where} (clock {clock}, rates x{rate_scale:g})",
            file=sys.stderr,
            flush=True,
        )
        code = (
            _serve_sync(bus, sn, idle_timeout_s, stop, wall_clock)
            if clock == "sync"
            else _serve_wall(bus, sn, duration_s, stop, wall_clock)
        )
        why = f" by signal {stop.signal}" if stop.signal else ""
        print(
            f"[node buoyancy] stopped{why}: {sn.sent_status} status frames, {sn.commands} commands, "
            f"m_b {sn.engine.m_b_kg:.4f} kg, drop weight {'released' if sn.released else 'held'}",
            file=sys.stderr,
            flush=True,
        )
        return code
    finally:
        bus.shutdown()


def _serve_wall(
    bus: can.BusABC, sn: StandinBuoyancyNode, duration_s: float, stop: StopFlag, clock: Callable[[], float]
) -> int:
    t0 = clock()
    t_next = 0.0
    while not stop:
        t = clock() - t0
        if t >= duration_s:
            break
        if t >= t_next:
            sn.advance(t)
            t_next += STATUS_S * (1 + int((t - t_next) / STATUS_S))
        msg = bus.recv(max(0.0, min(t_next - t, 0.1)))
        if msg is not None:
            sn.handle(msg.arbitration_id, msg.data, clock() - t0)
    return 0


def _serve_sync(
    bus: can.BusABC,
    sn: StandinBuoyancyNode,
    idle_timeout_s: float,
    stop: StopFlag,
    clock: Callable[[], float],
) -> int:
    sync = sn.rx.values["SYNC"]
    seen = False
    last = clock()
    t_sim = 0.0
    while not stop:
        msg = bus.recv(0.5)
        now = clock()
        if msg is None:
            if seen and now - last > idle_timeout_s:
                break  # the plant has gone quiet: the run is over
            continue
        last = now
        status = sn.rx.feed(msg.arbitration_id, msg.data, t_sim) if msg.arbitration_id == _SYNC_ID else -1
        if msg.arbitration_id == _SYNC_ID:
            if accepted(status):
                seen = True
                t_sim = sync[F.SYNC.SIM_TIME]
                sn.advance(t_sim)
            continue
        sn.handle(msg.arbitration_id, msg.data, t_sim)
    return 0

"""One flight loop (issue 31 item 2): the executable's drivers and the harness step one firmware step.

* the firmware side of a step is :class:`firmware_py.flight_loop.FlightLoop` and nothing else: the harness
  and the host runners hold no firmware-side tick code (no ``run_tick``, no CAN node ``handle`` of their
  own), the harness's exchange steps ``fw_loop.step``, and ``main_loop``'s two drivers go through the loop's
  ``handler``/``frame``/``tick`` (AST checks);
* the flight executable's lockstep driver (``main_loop.serve_lockstep`` handing each received frame to
  ``FlightLoop.handler``), fed the frames the in-process harness's firmware received, sends byte for byte
  the frames that firmware sent: the two run one loop, not two that happen to agree;
* after a SYNC, and after a real-time tick, the MAVLink service runs once with the firmware's time; a SYNC
  between real-time ticks is ignored.
"""

from __future__ import annotations

import ast
import io
from collections import deque
from collections.abc import Callable
from pathlib import Path

import can

from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.scheduler import modelled_exec_clock
from firmware_py.flight_loop import FlightLoop
from firmware_py.main_loop import serve_lockstep
from hil.harness import Harness, RunConfig
from protocol.can import BY_ID, CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.candump import parse_candump_line
from protocol.can.tx import TxFrame
from protocol.enums import NodeId

ROOT = Path(__file__).resolve().parents[1]
SHORT = ROOT / "missions" / "hil_short_argo.toml"
_SYNC = CODECS["SYNC"]
_STEP_DONE = CODECS["STEP_DONE"]
_NODE_BYTE = _STEP_DONE.signals[F.STEP_DONE.NODE].start_byte
_BOOT_HB = CODECS["NODE_HB_FIRMWARE"].frame_id
#: The firmware-side step's vocabulary: who calls one of these runs a firmware step of its own.
_STEP_CALLS = {"run_tick", "on_time", "_send_targets", "_send_done"}


def _tree(rel: str) -> ast.Module:
    return ast.parse((ROOT / rel).read_text(encoding="utf-8"))


def _attr_calls(node: ast.AST) -> list[str]:
    """``a.b.name(...)`` calls under ``node``, as dotted text (``self.fw_loop.step``)."""
    out = []
    for n in ast.walk(node):
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute):
            out.append(ast.unparse(n.func))
    return out


def _function(tree: ast.Module, name: str) -> ast.FunctionDef:
    for n in ast.walk(tree):
        if isinstance(n, ast.FunctionDef) and n.name == name:
            return n
    raise AssertionError(f"no function {name}")


def _firmware_step_uses(tree: ast.Module) -> list[str]:
    """Every use of the CAN node's step members, and of its ``handle`` reached through a node attribute."""
    hits = []
    for n in ast.walk(tree):
        if isinstance(n, ast.Attribute):
            text = ast.unparse(n)
            if n.attr in _STEP_CALLS or text in ("node.handle", "fw_node.handle", "self.fw_node.handle"):
                hits.append(text)
    return hits


def test_the_harness_and_the_runners_have_no_firmware_step_of_their_own() -> None:
    for rel in ("hil/harness.py", "tools/run_mission.py", "tools/gcs/lockstep.py"):
        assert _firmware_step_uses(_tree(rel)) == [], rel
    exchange = _function(_tree("hil/harness.py"), "_exchange")
    assert "self.fw_loop.step" in _attr_calls(exchange)


def test_the_executables_drivers_go_through_the_flight_loop() -> None:
    tree = _tree("firmware_py/main_loop.py")
    assert _firmware_step_uses(tree) == []
    realtime = _attr_calls(_function(tree, "serve_realtime"))
    assert "loop.frame" in realtime and "loop.tick" in realtime
    run = _function(tree, "run")
    lockstep = [
        c for c in ast.walk(run) if isinstance(c, ast.Call) and ast.unparse(c.func) == "serve_lockstep"
    ]
    assert len(lockstep) == 1 and ast.unparse(lockstep[0].args[3]) == "loop.handler"


def _is_firmware_frame(frame_id: int, data: bytes) -> bool:
    codec = BY_ID.get(frame_id)
    if codec is _STEP_DONE:  # the firmware and the safety node both answer SYNC; NODE tells them apart
        return data[_NODE_BYTE] == NodeId.FIRMWARE
    return codec is not None and "FIRMWARE" in codec.senders


class _ScriptBus:
    """A bus whose ``recv`` gives a fixed list of frames, then nothing; ``send`` records."""

    def __init__(self, frames: list[tuple[int, bytes]]) -> None:
        self.rx = deque(can.Message(arbitration_id=i, data=d, is_extended_id=False) for i, d in frames)
        self.sent: list[tuple[int, bytes]] = []

    def recv(self, timeout: float | None = None) -> can.Message | None:
        return self.rx.popleft() if self.rx else None

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.sent.append((msg.arbitration_id, bytes(msg.data)))


def _harness_frames(duration_s: float) -> tuple[list[tuple[int, bytes]], list[tuple[int, bytes]]]:
    """(frames the in-process firmware received, frames it sent), in order, from a harness run's CAN log."""
    log = io.StringIO()
    h = Harness(RunConfig(mission=load_mission(SHORT), seed=3, can_log=log, max_duration_s=duration_s))
    try:
        h.run()
    finally:
        h.close()
    into: list[tuple[int, bytes]] = []
    out: list[tuple[int, bytes]] = []
    for line in log.getvalue().splitlines():
        parsed = parse_candump_line(line)
        assert parsed is not None
        _, _, frame_id, data = parsed
        # in process every node's frames are logged as sent; the firmware's bus delivers the others' in
        # that order (each step: the plant's, then after the firmware's answer the safety node's)
        (out if _is_firmware_frame(frame_id, data) else into).append((frame_id, data))
    return into, out


def test_the_executables_lockstep_driver_sends_what_the_harness_firmware_sent() -> None:
    into, expected = _harness_frames(40.0)
    assert sum(1 for i, _ in into if i == _SYNC.frame_id) == 400
    bus = _ScriptBus(into)
    # built as the executable builds it in lockstep (main_loop.run: the modelled tick timer), without a
    # ground link, as in the harness
    fw = build_flight_software(
        load_mission(str(SHORT)), log_file=io.BytesIO(), perf_counter_ns=modelled_exec_clock()
    )
    node = FirmwareCanNode(fw, lambda i, d: bus.send(can.Message(arbitration_id=i, data=bytes(d))))
    ticks = iter(range(10**9))
    code = serve_lockstep(
        bus,  # type: ignore[arg-type]
        "firmware",
        NodeId.FIRMWARE,
        FlightLoop(node).handler,
        idle_timeout_s=1.0,
        clock=lambda: next(ticks) * 1e-3,
    )
    assert code == 0
    sent = bus.sent
    assert sent[0][0] == _BOOT_HB and sent[0][1][1] == 0  # the executable's BOOT heartbeat before SYNC
    assert len(sent) - 1 == len(expected) > 1000
    assert sent[1:] == expected


class _SyncSource:
    """SYNC frames as the plant sends them (counter and CRC by :class:`protocol.can.tx.TxFrame`)."""

    def __init__(self) -> None:
        self.last = b""
        self.tx = TxFrame("SYNC", self._keep)

    def _keep(self, frame_id: int, data: bytearray) -> None:
        self.last = bytes(data)

    def frame(self, step: int, t_s: float) -> bytes:
        self.tx.values[F.SYNC.STEP] = float(step)
        self.tx.values[F.SYNC.SIM_TIME] = t_s
        self.tx.emit()
        return self.last


def test_the_mavlink_service_runs_after_each_sync_and_each_real_time_tick() -> None:
    fw = build_flight_software(load_mission(str(SHORT)), perf_counter_ns=modelled_exec_clock())
    sent: list[int] = []
    node = FirmwareCanNode(fw, lambda i, d: sent.append(i))
    served: list[tuple[float, int, int]] = []
    sync = _SyncSource()
    loop = FlightLoop(node, lambda t: served.append((t, node.steps, node.ticks)))
    depth = CODECS["DEPTH"]
    dbuf = depth.new_buffer()
    depth.encode_into(depth.new_values(), dbuf)
    loop.handle(depth.frame_id, dbuf)
    assert served == []  # a sensor frame runs no step
    loop.handle(_SYNC.frame_id, sync.frame(1, 0.1))
    # once, after the step (its ticks run, STEP_DONE sent), with the firmware's time
    assert len(served) == 1 and served[0][:2] == (node.t_s, 1) and served[0][2] >= 1
    assert _STEP_DONE.frame_id in sent
    # real time: a SYNC between ticks is ignored, a sensor frame is handed over, the tick then the service
    assert loop.frame(_SYNC.frame_id, sync.frame(2, 0.2)) is False
    assert node.steps == 1
    assert loop.frame(depth.frame_id, dbuf) is True
    ticks_before = node.ticks
    loop.tick(0.3)
    assert len(served) == 2 and served[1][0] == 0.3 and served[1][2] > ticks_before

    # a lockstep step through a drain: the SYNC in it runs the step, then the service
    def drain(handle: Callable[[int, bytes | bytearray], None]) -> int:
        handle(_SYNC.frame_id, sync.frame(3, 0.4))
        return 1

    assert loop.step(drain) == 1
    assert len(served) == 3 and node.steps == 2
    assert FlightLoop(node).step(lambda handle: 0) == 0  # no ground link: nothing to service


def test_the_harness_ground_links_are_services_of_the_flight_loop() -> None:
    """In the harness the in-process MAVLink endpoints (``duv run``'s ground station, ``--mavlink``) are
    serviced by the firmware's own flight loop (``FlightLoop.add_service``), as the executable's GroundLink
    is: once per step, after the SYNC's tick, with the firmware's (SYNC's) time, in the order attached; a
    killed firmware is not stepped, so its endpoints are not serviced."""
    h = Harness(RunConfig(mission=load_mission(SHORT), seed=3, max_duration_s=3.0))
    assert h.fw_loop is not None and h.fw_node is not None
    node = h.fw_node
    served: list[tuple[str, float, float, int, int]] = []
    h.fw_loop.add_service(lambda t: served.append(("a", t, node.t_s, node.steps, h.step_index)))
    h.fw_loop.add_service(lambda t: served.append(("b", t, node.t_s, node.steps, h.step_index)))

    def kill(harness: Harness) -> None:
        if harness.step_index == 19:
            harness.firmware_alive = False

    h.cfg.step_hooks.append(kill)
    try:
        h.run()
    finally:
        h.close()
    assert [s[0] for s in served] == ["a", "b"] * 20  # steps 0..19, then the firmware is dead
    for i, (_, t, t_sync, steps, k) in enumerate(served):
        assert k == i // 2 and steps == k + 1  # after this step's SYNC was taken
        assert t == t_sync and abs(t - 0.1 * k) < 1e-9  # SYNC's SIM_TIME (ms on the wire), the firmware's


def test_the_runners_attach_their_endpoints_to_the_flight_loop() -> None:
    """No runner services a vehicle endpoint in a step hook of its own: the endpoint services are called
    only from the methods the flight loop runs (``service``), and duv run attaches them."""
    for rel in ("tools/run_mission.py", "tools/gcs/lockstep.py"):
        tree = _tree(rel)
        for fn in [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]:
            calls = _attr_calls(fn)
            serviced = [c for c in calls if c.endswith((".service", "run_service"))]
            if serviced:
                assert fn.name == "service", (rel, fn.name, serviced)
    run_into = _attr_calls(_function(_tree("tools/run_mission.py"), "_run_into"))
    assert "gcs.attach" in run_into and "live.attach" in run_into
    assert "harness.cfg.step_hooks.append" not in run_into

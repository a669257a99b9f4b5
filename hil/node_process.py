"""The firmware and safety nodes as their own OS processes on a real bus (``duv hil firmware|safety``).

The firmware node is the flight executable itself, ``python -m firmware_py`` (:mod:`firmware_py.main_loop`):
the harness only starts it and connects it. With ``--clock sync`` it follows the plant's SYNC
(lockstep); with ``--clock monotonic`` it ticks on its own clock at 10 Hz, as on the vehicle.
:func:`firmware_command` builds its command line, :func:`run_firmware` runs the same loop in this process
(``duv hil firmware``, tests on python-can's thread-safe virtual bus).

The safety node stands for the independent safety MCU: :func:`run_safety` announces it with a boot
heartbeat, then serves frames until the plant falls silent.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import can

from firmware_py.main_loop import FswConfig, run, serve_lockstep
from firmware_py.safety import SafetyNode
from hil.bus import SharedMessage, open_node_bus_from, parse_bus
from hil.stop_signals import stop_signals
from protocol.enums import NodeId


def _sender(bus: can.BusABC) -> Callable[[int, bytearray], None]:
    def send(frame_id: int, data: bytearray) -> None:
        bus.send(SharedMessage(arbitration_id=frame_id, data=bytes(data), is_extended_id=False))

    return send


def firmware_command(
    bus_spec: str | None,
    mission_path: str,
    *,
    bus_config: str | None = None,
    clock: str = "sync",
    mavlink: str | None = None,
    key_path: str | None = None,
    log_dir: str | None = None,
    duration_s: float | None = None,
    signing_store: str | None = None,
) -> list[str]:
    """The argv that starts the flight executable as the firmware node."""
    argv = [sys.executable, "-m", "firmware_py", "--mission", mission_path, "--clock", clock]
    for flag, value in (
        ("--bus", bus_spec),
        ("--bus-config", bus_config),
        ("--mavlink", mavlink),
        ("--key", key_path),
        ("--signing-store", signing_store),
        ("--log-dir", log_dir),
        ("--duration", None if duration_s is None else repr(duration_s)),
    ):
        if value is not None:
            argv += [flag, value]
    return argv


def run_firmware(
    bus_spec: str | None,
    mission_path: str,
    idle_timeout_s: float = 10.0,
    *,
    mavlink: str | None = None,
    key_path: str | None = None,
    bus_config: str | None = None,
    log_dir: str | None = None,
    realtime_s: float | None = None,
    signing_store: str | None = None,
    reset_signing_store: bool = False,
) -> int:
    """The flight executable's loop in this process: lockstep (SYNC), or ``realtime_s`` on the wall clock.

    With ``key_path`` the signing store is ``signing_store`` or, by default, beside the key (as the
    executable's ``--signing-store`` / ``--reset-signing-store``). SIGTERM and SIGINT stop it between two
    ticks with its onboard log closed, as they stop ``python -m firmware_py``
    (:func:`~hil.stop_signals.stop_signals`); the signal handling is restored on return.
    """
    cfg = FswConfig(
        mission=mission_path,
        bus=parse_bus(bus_spec) if bus_spec is not None else None,
        bus_config=bus_config,
        mavlink=mavlink,
        key=key_path,
        signing_store=signing_store,
        reset_signing_store=reset_signing_store,
        log_dir=log_dir,
        clock="sync" if realtime_s is None else "monotonic",
        duration_s=float("inf") if realtime_s is None else realtime_s,
        idle_timeout_s=idle_timeout_s,
        arm_at_start="auto",  # a HIL node against a simulated plant flies unattended, as `duv run` does
    )
    with stop_signals() as stop:
        return run(cfg, stop)


def run_safety(
    bus_spec: str | None,
    max_depth_m: float,
    timeout_s: float,
    idle_timeout_s: float = 10.0,
    *,
    bus_config: str | None = None,
    bench_inhibit: bool = False,
    open_node_bus: Callable[[str | None, str | None], can.BusABC] = open_node_bus_from,
) -> int:
    """The safety node process (watchdog on FW_HEARTBEAT, depth limit; drop weight).

    ``bench_inhibit``: the bench jumper (:class:`~firmware_py.safety.SafetyNode`): it trips and reports
    ("would release: firmware silent") but never sends SAFETY_DROP_WEIGHT_CMD. SIGTERM and SIGINT stop it
    between two frames with its bus shut down, as they stop the flight executable
    (:func:`~hil.stop_signals.stop_signals`); the signal handling is restored on return.
    ``open_node_bus(spec, config_file)`` opens the bus (tests pass their own).
    """
    with stop_signals() as stop:
        bus = open_node_bus(bus_spec, bus_config)
        try:
            node = SafetyNode(
                _sender(bus), timeout_s=timeout_s, max_depth_m=max_depth_m, bench_inhibit=bench_inhibit
            )
            inhibit = " (bench inhibit: no release will be sent)" if bench_inhibit else ""
            print(f"[safety] up on {bus_spec or 'the configured bus'}{inhibit}", file=sys.stderr, flush=True)
            code = serve_lockstep(bus, "safety", NodeId.SAFETY, node.handle, idle_timeout_s, stop)
            if stop:
                print(f"[safety] stopped by signal {stop.signal}", file=sys.stderr)
            if node.trip_reason:
                print(f"[safety] {node.report}", file=sys.stderr)
            return code
        finally:
            bus.shutdown()

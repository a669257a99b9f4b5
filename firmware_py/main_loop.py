"""The flight software's main loop: what ``python -m firmware_py`` runs on the vehicle computer.

One process: the :class:`~firmware_py.core.flight.FlightSoftware` core behind its CAN node on a bus named like
python-can's (``socketcan:can0``, ``pcan:PCAN_USBBUS1@500000``, ...; :mod:`firmware_py.can_bus`), its
parameters file, its mission, the onboard log in a directory (``onboard.log``, appended, fsync'd per
``LOG_FSYNC_S``), and optionally its MAVLink endpoint on UDP. Two clocks:

- ``monotonic`` (the vehicle, a bench): the loop ticks the core at 10 Hz on ``time.monotonic`` and reports
  tick jitter and overruns at exit.
- ``sync`` (lockstep, like a SITL binary): the plant owns time; the node announces itself once a second with
  a boot heartbeat until the first SYNC, then runs the core on every SYNC (the frame carries the simulated
  time) and answers STEP_DONE. It exits when the plant has been silent ``idle_timeout_s``. Its tick timer is
  the scheduler's execution-time model, not the wall clock, so the run does not depend on the host's load.

The MAVLink service runs in the control slot after each tick, timed by the scheduler
(:meth:`~firmware_py.core.scheduler.Scheduler.run_service`): a slow service call is an overrun like a slow
tick.
The onboard log's index (what LOG_REQUEST_LIST answers) is recovered from an existing ``onboard.log`` once,
before the loop, and kept by the writer after that; the log service reads the file in bounded slices.

SIGTERM or SIGINT (systemd's stop, Ctrl-C) ends the loop between two ticks: the onboard log is flushed,
fsync'd and closed (a reader finds every record intact), the MAVLink socket and the bus are closed, and the
process exits 0. Both signals are blocked and polled between ticks (:class:`StopFlag`), so neither lands
inside a system call a driver does not retry on EINTR. The harness starts this same entry point as its
firmware node process.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import IO, Final

import can

from firmware_py.can_bus import BusSpec, open_can_bus
from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import LogView, recover_index
from firmware_py.core.params import ParamStore
from firmware_py.core.scheduler import modelled_exec_clock
from firmware_py.flight_loop import FlightLoop
from firmware_py.gc_discipline import GcDiscipline
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.signing_storage import default_store_path
from firmware_py.udp_link import UdpLink, open_udp_link
from protocol.can import CODECS
from protocol.enums import NodeId
from protocol.mavlink.signing import load_key
from userinput.errors import ConfigError

CLOCKS: Final[tuple[str, ...]] = ("monotonic", "sync")
#: ``--arm-at-start``: auto, operator, or mission (what the file's ``[arming] at_start`` says; the flight
#: executable's default, and "operator" when the file does not say: a bench is the place it starts alone).
ARM_AT_START: Final[tuple[str, ...]] = ("auto", "operator", "mission")
#: The onboard log's file name inside ``--log-dir``.
LOG_NAME: Final[str] = "onboard.log"
#: Longest single wait on the bus [s]: bounds how long a stop request waits.
MAX_WAIT_S: Final[float] = 0.1
#: Give up when no SYNC comes this long after start (clock "sync") [s].
NO_SYNC_LIMIT_S: Final[float] = 300.0
_SYNC_ID: Final[int] = CODECS["SYNC"].frame_id


@dataclass(frozen=True)
class FswConfig:
    """Everything the executable needs; built from the command line (:mod:`firmware_py.__main__`)."""

    mission: str
    bus: BusSpec | None = None  # None: python-can's configuration (CAN_INTERFACE, ~/.canrc, --bus-config)
    bus_config: str | None = None
    params: str | None = None
    log_dir: str | None = None
    mavlink: str | None = None
    key: str | None = None
    system_id: int = 1
    signing_store: str | None = None  # None with a key: beside it (signing_storage.default_store_path)
    reset_signing_store: bool = False
    gcs_system_id: int = 255
    clock: str = "monotonic"
    duration_s: float = float("inf")
    idle_timeout_s: float = 10.0
    period_s: float = 0.1
    arm_at_start: str = "mission"  # ARM_AT_START; "mission" without [arming]: "operator"

    def __post_init__(self) -> None:
        if self.arm_at_start not in ARM_AT_START:
            allowed = ", ".join(ARM_AT_START)
            raise ConfigError("--arm-at-start", self.arm_at_start, f"must be one of {allowed}")
        if self.clock not in CLOCKS:
            raise ConfigError("--clock", self.clock, f"must be one of {', '.join(CLOCKS)}")
        if not self.duration_s > 0.0:
            raise ConfigError("--duration", str(self.duration_s), "must be a positive number of seconds")
        if self.key is not None and self.mavlink is None:
            raise ConfigError("--key", self.key, "signs the MAVLink link: give --mavlink too")
        if not 1 <= self.system_id <= 255:
            raise ConfigError("--system-id", str(self.system_id), "must be in [1, 255]")
        if not 1 <= self.gcs_system_id <= 255 or self.gcs_system_id == self.system_id:
            raise ConfigError(
                "--gcs-system-id", str(self.gcs_system_id), "must be in [1, 255] and not --system-id"
            )
        if (self.signing_store is not None or self.reset_signing_store) and self.key is None:
            raise ConfigError(
                "--signing-store", str(self.signing_store), "keeps signing timestamps: give --key"
            )


#: The signals that stop the executable: SIGTERM (systemd's stop) and SIGINT (Ctrl-C).
STOP_SIGNALS: Final[tuple[int, ...]] = (signal.SIGTERM, signal.SIGINT)
#: A previous signal disposition, as ``signal.signal`` returns it (None: set from C, not restorable).
_Handler = Callable[[int, FrameType | None], object] | int | None


class StopFlag:
    """Set by SIGTERM/SIGINT; the loop checks it between ticks (a handler never runs flight code).

    :meth:`install` also *blocks* both signals (``pthread_sigmask``) and the flag polls them when read
    (``sigtimedwait`` with no wait): a stop signal then stays pending until the loop looks, and never lands
    inside a system call. It must not: the kernel ends some calls with EINTR whenever a signal is delivered
    during them, and Python does not retry them all (PEP 475 does not cover termios). python-can's slcan
    ``send`` ends with pyserial's ``flush``, ``termios.tcdrain``, an ioctl the tty layer ends with plain EINTR
    (not restartable: ``signal.siginterrupt(sig, False)``, SA_RESTART, does not help); a SIGTERM landing in it
    raised ``CanOperationError`` out of the tick and the executable exited 1. Blocking covers every call of
    every driver, vendor libraries included. The handler stays installed for a thread that does not block
    them (one started before :meth:`install`), and where ``pthread_sigmask`` or ``sigtimedwait`` is missing
    (not Linux: macOS has no ``sigtimedwait``).
    :meth:`uninstall` restores the mask and the handlers (a signal still pending sets the flag first).
    """

    def __init__(self) -> None:
        self.signal = 0
        self._blocked = False
        self._mask_before: set[int] = set()
        self._previous: list[tuple[int, _Handler]] = []

    def __bool__(self) -> bool:
        if self.signal == 0 and self._blocked:
            self.poll()
        return self.signal != 0

    def poll(self) -> None:
        """Take a pending (blocked) stop signal, if any, into the flag; never waits."""
        info = signal.sigtimedwait(STOP_SIGNALS, 0.0)
        if info is not None:
            self.signal = info.si_signo

    def handle(self, signum: int, frame: FrameType | None) -> None:
        self.signal = signum

    def install(self) -> None:
        """Handle SIGTERM and SIGINT and block them in this thread (main thread only; see the class)."""
        for sig in STOP_SIGNALS:
            self._previous.append((sig, signal.signal(sig, self.handle)))
        # both or neither: macOS has pthread_sigmask but not sigtimedwait (poll would raise there)
        if hasattr(signal, "pthread_sigmask") and hasattr(signal, "sigtimedwait"):
            self._mask_before = set(signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS))
            self._blocked = True

    def uninstall(self) -> None:
        """Undo :meth:`install` (idempotent): the mask as it was, then the previous handlers.

        A stop signal still pending is delivered when unblocked, to :meth:`handle` (``signal.signal`` runs
        pending handlers before it changes one), so it sets the flag instead of killing the process."""
        if self._blocked:
            self._blocked = False
            signal.pthread_sigmask(signal.SIG_SETMASK, self._mask_before)
        for sig, previous in reversed(self._previous):
            if previous is not None:
                signal.signal(sig, previous)
        self._previous.clear()


class GroundLink:
    """The MAVLink endpoint on UDP (``--mavlink udpout:HOST:PORT`` or ``udp:HOST:PORT``), serviced often."""

    def __init__(
        self,
        fw: FlightSoftware,
        spec: str,
        *,
        key_path: str | None = None,
        system_id: int = 1,
        log_source: Callable[[], bytes] | None = None,
        signing_store: str | None = None,
        reset_signing_store: bool = False,
        gcs_system_id: int = 255,
    ) -> None:
        self.fw = fw
        key = load_key(key_path) if key_path else None
        # with a key, always a signing store (a restart must not reopen the replay window): beside the key
        store: str | Path | None = None
        if key_path:
            store = signing_store if signing_store else default_store_path(key_path, system_id)
        self.link: UdpLink = open_udp_link(spec, "--mavlink")
        # time_boot_ms is the firmware's own time: simulated in lockstep, monotonic since start in real time
        try:
            self.endpoint = MavlinkEndpoint(
                fw,
                self.link,
                key=key,
                t_boot_s=0.0,
                system_id=system_id,
                log_source=log_source,
                signing_store=store,
                reset_signing_store=reset_signing_store,
                gcs_system_ids=(gcs_system_id,),
            )
        except ConfigError:
            self.link.close()
            raise

    @staticmethod
    def from_config(
        fw: FlightSoftware, cfg: FswConfig, log_source: Callable[[], bytes] | None = None
    ) -> GroundLink:
        """The ground link ``cfg`` asks for (``--mavlink``, ``--key``, the signing store, the system ids)."""
        assert cfg.mavlink is not None
        return GroundLink(
            fw,
            cfg.mavlink,
            key_path=cfg.key,
            system_id=cfg.system_id,
            log_source=log_source,
            signing_store=cfg.signing_store,
            reset_signing_store=cfg.reset_signing_store,
            gcs_system_id=cfg.gcs_system_id,
        )

    def service(self, t_s: float) -> None:
        """Service the endpoint in the control slot, timed by the scheduler (over budget: an overrun)."""
        self.fw.scheduler.run_service(self.endpoint.service, t_s)

    def close(self) -> None:
        self.link.close()


class OnboardLogFile:
    """``onboard.log`` in the log directory: appended, flushed per record, fsync'd when the core asks."""

    def __init__(self, log_dir: str) -> None:
        d = Path(log_dir)
        try:
            d.mkdir(parents=True, exist_ok=True)
            self.path = d / LOG_NAME
            self.fh: IO[bytes] = open(self.path, "ab")  # noqa: SIM115 - closed by close()
            # a second descriptor for positional reads: the log service reads slices, never the whole file
            self._rfd = os.open(self.path, os.O_RDONLY)
        except OSError as exc:
            raise ConfigError("--log-dir", log_dir, f"cannot open {LOG_NAME} for appending: {exc}") from None

    def sync(self) -> None:
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def read(self) -> bytes:
        """What is on disk so far (the whole file: tests and tools; the log service reads slices)."""
        self.fh.flush()
        return self.path.read_bytes()

    def read_at(self, offset: int, n: int) -> bytes:
        """Up to ``n`` bytes at ``offset`` (fewer at the end of the file)."""
        return os.pread(self._rfd, n, offset)

    def file_size(self) -> int:
        """Bytes in the file now."""
        return os.fstat(self._rfd).st_size

    def close(self) -> None:
        """Flush, fsync and close (idempotent)."""
        if not self.fh.closed:
            self.sync()
            self.fh.close()
            os.close(self._rfd)


def _sender(bus: can.BusABC) -> Callable[[int, bytearray], None]:
    def send(frame_id: int, data: bytearray) -> None:
        bus.send(can.Message(arbitration_id=frame_id, data=bytes(data), is_extended_id=False))

    return send


def boot_heartbeat(bus: can.BusABC, node: NodeId) -> None:
    """One NODE_HB_<node> with state BOOT: tells a plant waiting for its nodes that this one is up."""
    codec = CODECS[f"NODE_HB_{node.name}"]
    vals = codec.new_values()
    vals[0] = float(node)
    vals[1] = 0.0  # BOOT
    buf = codec.new_buffer()
    codec.encode_into(vals, buf)
    bus.send(can.Message(arbitration_id=codec.frame_id, data=bytes(buf), is_extended_id=False))


def serve_lockstep(
    bus: can.BusABC,
    name: str,
    node: NodeId,
    handle: Callable[[int, bytes | bytearray], None],
    idle_timeout_s: float,
    stop: StopFlag | None = None,
    clock: Callable[[], float] = time.monotonic,
) -> int:
    """Announce ``node`` every second until the first SYNC, then feed frames to ``handle`` until the plant
    has been silent ``idle_timeout_s`` (exit 0), a stop request (exit 0) or no SYNC in 300 s (exit 1)."""
    seen_sync = False
    start = clock()
    next_hb = start
    last_rx = start
    while not stop:
        now = clock()
        if not seen_sync and now >= next_hb:
            boot_heartbeat(bus, node)  # once a second until the first SYNC: the plant may start after us
            next_hb += 1.0
        msg = bus.recv(MAX_WAIT_S)
        if msg is None:
            now = clock()
            if seen_sync and now - last_rx >= idle_timeout_s:
                print(
                    f"[{name}] no frame for {idle_timeout_s:g} s: the plant stopped; exiting", file=sys.stderr
                )
                return 0
            if not seen_sync and now - start > NO_SYNC_LIMIT_S:
                print(
                    f"[{name}] no SYNC within {NO_SYNC_LIMIT_S:g} s of start: is the plant running?",
                    file=sys.stderr,
                )
                return 1
            continue
        last_rx = clock()
        seen_sync = seen_sync or msg.arbitration_id == _SYNC_ID
        handle(msg.arbitration_id, msg.data)
    return 0


def serve_realtime(
    bus: can.BusABC,
    loop: FlightLoop,
    cfg: FswConfig,
    stop: StopFlag | None = None,
    clock: Callable[[], float] = time.monotonic,
) -> int:
    """Tick the core every ``cfg.period_s`` on ``clock`` (:meth:`FlightLoop.tick`); frames in between
    (:meth:`FlightLoop.frame`: a SYNC is ignored).

    The garbage collector is frozen and disabled after start-up and collects only in idle slots
    (:class:`~firmware_py.gc_discipline.GcDiscipline`, docs/security.md), so no collection lands inside a
    tick; the ground link is serviced after the tick, off its path.
    """
    gcd = GcDiscipline(clock=clock)
    gcd.start()
    t0 = clock()
    next_tick = t0
    while not stop:
        now = clock()
        if now - t0 >= cfg.duration_s:
            break
        msg = bus.recv(min(MAX_WAIT_S, max(0.0, next_tick - now)))
        if msg is not None and loop.frame(msg.arbitration_id, msg.data):
            continue  # a frame between ticks (a SYNC is ignored: it falls through to the tick check)
        if clock() >= next_tick:
            loop.tick(clock() - t0)  # the tick, its frames, then the ground link's service
            next_tick += cfg.period_s
            behind = clock() - next_tick
            if behind >= cfg.period_s:
                # a stall longer than a period: go on from the latest slot boundary rather than run the
                # missed slots back to back (the scheduler counts them as slips at the next tick)
                next_tick += math.floor(behind / cfg.period_s) * cfg.period_s
            gcd.idle(next_tick)  # collect in the idle slot if it leaves time before the next tick
    gcd.stop()
    g = loop.node.fw.ctl_group
    sc = loop.node.fw.scheduler
    print(
        f"[firmware] real time: {g.runs} control ticks, {g.overruns} overruns, {g.slips} slips, "
        f"max jitter {g.max_jitter_us:.0f} us, max exec {g.max_exec_us:.0f} us, "
        f"max late {g.max_late_us:.0f} us, "
        f"service max {sc.service_max_exec_us:.0f} us ({sc.service_overruns} over budget), "
        f"{gcd.collections} idle-slot collections (max {gcd.max_pause_s * 1e6:.0f} us)",
        file=sys.stderr,
    )
    return 0


def resolve_arm_at_start(flag: str, in_mission: str | None) -> str:
    """The arming policy the executable flies: the flag, or with "mission" the file's, else "operator"."""
    if flag != "mission":
        return flag
    return in_mission if in_mission is not None else "operator"


def run(
    cfg: FswConfig,
    stop: StopFlag | None = None,
    open_bus: Callable[[BusSpec | None, str | None], can.BusABC] = open_can_bus,
) -> int:
    """Build the flight software from ``cfg`` and run it until done or stopped; returns the exit code.

    ``open_bus(spec, config_file)`` opens the bus (:func:`~firmware_py.can_bus.open_can_bus`; tests pass an
    adapter of their own). The bus, the ground link and the onboard log are closed whatever happens, the log
    last and even when closing the others fails: its records are flushed and fsync'd in every case.
    """
    mission = load_mission(cfg.mission)
    store = ParamStore()
    if cfg.params is not None:
        store.load_toml(cfg.params)
    # the bus first: a bad --bus (or adapter) is one line and exit 2 with nothing written, no onboard log
    # opened, no BOOT record appended, no signing store created (each of those comes after it)
    bus = open_bus(cfg.bus, cfg.bus_config)
    log: OnboardLogFile | None = None
    ground: GroundLink | None = None
    try:
        log = OnboardLogFile(cfg.log_dir) if cfg.log_dir is not None else None
        fw = build_flight_software(
            mission,
            store,
            log_file=log.fh if log is not None else None,
            log_sync=log.sync if log else None,
            # lockstep: the tick timer is modelled, so a loaded host cannot log overruns (scheduler.py)
            perf_counter_ns=None if cfg.clock == "monotonic" else modelled_exec_clock(),
            arm_at_start=resolve_arm_at_start(cfg.arm_at_start, mission.arm_at_start),
        )
        source: LogView | None = None
        if log is not None and fw.log is not None:
            # once, before the loop: index what the file already held (with the BOOT just written); from
            # here on the writer keeps the index as it appends
            fw.log.index = recover_index(log.read_at, log.file_size())
            source = LogView(fw.log, log.read_at, log.file_size)
        if cfg.mavlink is not None:
            ground = GroundLink.from_config(fw, cfg, source)
        # arming needs the signing store when a key is set; opening it above refuses a damaged one, so a
        # link that came up has its store
        fw.set_link_security(key_set=cfg.key is not None, store_ok=cfg.key is None or ground is not None)
        node = FirmwareCanNode(fw, _sender(bus))
        where = cfg.bus.text if cfg.bus is not None else "python-can's configured bus"
        print(
            f"[firmware] up on {where}, mission {mission.name}, clock {cfg.clock}",
            file=sys.stderr,
            flush=True,
        )
        # the one firmware step (firmware_py/flight_loop.py), the same the in-process harness steps
        loop = FlightLoop(node, ground.service if ground is not None else None)
        if cfg.clock == "monotonic":
            code = serve_realtime(bus, loop, cfg, stop)
        else:
            code = serve_lockstep(bus, "firmware", NodeId.FIRMWARE, loop.handler, cfg.idle_timeout_s, stop)
        if stop:
            print(f"[firmware] stopped by signal {stop.signal} at t = {node.t_s:.1f} s", file=sys.stderr)
        return code
    finally:
        try:
            try:
                bus.shutdown()
            finally:
                if ground is not None:
                    ground.close()
        finally:
            if log is not None:
                log.close()
                print(f"[firmware] onboard log closed: {log.path}", file=sys.stderr, flush=True)

"""Sequence fuzz: Hypothesis state machines that record, replay, reorder, restart and combine inputs.

A single random input finds the crashes; the failures of issue 27 need a *sequence*: a frame captured now and
replayed after a restart, a heartbeat loop after the firmware died, one spoofed fix after a dive, sixty-four
expensive requests in one tick. Two :class:`hypothesis.stateful.RuleBasedStateMachine` s drive the real code:

* :class:`MavlinkMachine`: the vehicle's MAVLink endpoint built *as the flight executable builds it*
  (:class:`firmware_py.main_loop.GroundLink` from the parsed ``python -m firmware_py`` options, so whatever
  the entry point wires, a signing store above all, is what is fuzzed), signed or unsigned, over an in-memory
  link or a :class:`~firmware_py.udp_link.UdpLink` in ``udp:`` listen mode on loopback, with a ground station
  and an attacker (on UDP: its own socket). Rules: ground commands and requests (captured), replay one (at
  once, late, in a loop), reorder two, restart the firmware and its endpoint, echo one of the vehicle's own
  frames back, ``LOG_REQUEST_LIST`` x N against a large onboard log, ``PARAM_SET`` of every parameter, a
  mission whose leg count overflows MISSION_CURRENT's uint16.
* :class:`CanMachine`: the firmware's CAN node (its core ticking on each SYNC), the safety node and a
  scripted plant (every sensor frame the plant sends, GPS at the surface only) on one bus in simulated time.
  Rules: plant steps, a dive with a GPS_POS injected while submerged or a spoofed first fix at the surfacing,
  kill the firmware, replay captured FW_HEARTBEAT frames (once, late, the last 16 in a loop), replay and
  reorder captured frames, restart the firmware.

Oracles (each a key, see :data:`ORACLES`), written against behaviour that every version exposes:

* ``watchdog``: the firmware dead, the safety node trips within its timeout (plus two heartbeat periods),
  whatever is replayed;
* ``replay``: on a signed link a captured command (COMMAND_*, PARAM_SET) replayed after a restart, and any
  captured frame replayed in the same boot, is not accepted (the endpoint's ``rx_ok`` does not move);
* ``peer``: the reply address never moves to the sender of a frame bearing the vehicle's own system id;
* ``bounded``: one service call reads at most one snapshot of the onboard log (bytes counted by wrapping the
  log source) and uses at most :data:`SERVICE_CPU_S` of CPU time;
* ``params``: after PARAM_SET the PARAM_VALUE sent equals the value in force (the store, and for the
  scheduler's periods the rate group's period), or a STATUSTEXT saying "reboot" was sent;
* ``current``: the current estimate stays within :data:`PLAUSIBLE_CURRENT_MPS` (the plant's water is still);
* ``raises``: no service call, tick or frame raises (MISSION_CURRENT packing among them).

:func:`run_sequence_campaign` runs one machine for N examples from a seed (``hypothesis.seed``, no database:
the same seed gives the same campaign) into the :class:`~tools.fuzz.FuzzReport` of the other targets. After a
finding it disables that oracle and goes on with the remaining examples, so one campaign reports every class.
"""

from __future__ import annotations

import argparse
import inspect
import io
import math
import os
import select
import socket
import tempfile
import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, ClassVar, Final

from hypothesis import HealthCheck, Phase, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from hypothesis.reporting import with_reporter
from hypothesis.stateful import RuleBasedStateMachine, initialize, rule, run_state_machine_as_test

import protocol.mavlink as pm
from firmware_py import main_loop
from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.events import EventRing
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import Mission, load_mission
from firmware_py.core.onboard_log import OnboardLog
from firmware_py.core.params import ParamStore
from firmware_py.core.scheduler import modelled_exec_clock
from firmware_py.safety import STATE_MONITORING, SafetyNode
from protocol.can import CODECS
from protocol.can.tx import TxFrame
from protocol.enums import DuvMode
from protocol.mavlink.signing import LinkId, SigningClock, configure_signing, format_key, refresh_timestamp
from tools.fuzz import KEEP_FINDINGS, Finding, FuzzReport
from tools.fuzz.paths import MISSION

_mod = pm.mavlink_module()

#: Every oracle key, with what it encodes (the issue's failure classes).
ORACLES: Final[dict[str, str]] = {
    "watchdog": "the safety node trips within its timeout whenever the firmware is dead",
    "replay": "a signed frame captured earlier (a command before a restart) is not accepted again",
    "peer": "the reply address never moves to a sender of the vehicle's own system id",
    "bounded": "one service call reads at most one log snapshot and uses bounded CPU",
    "params": "PARAM_VALUE is the value in force, or a reboot-required STATUSTEXT was sent",
    "current": "the current estimate stays below a plausible ocean current (no GPS attack)",
    "current-submerged-fix": "a GPS_POS heard while submerged does not make the current estimate implausible",
    "current-spoofed-fix": "one spoofed fix at the surfacing does not make the current estimate implausible",
    "raises": "no service call, tick or frame raises",
}
#: The signing key of the signed links (a test key; never a real vehicle's).
FUZZ_KEY: Final[bytes] = bytes(range(1, 33))
#: CPU time one MAVLink service call may use [s]: generous (a 10 Hz tick has 0.1 s), so a busy machine
#: does not make a finding; a request that re-reads a one-day log 64 times uses seconds.
SERVICE_CPU_S: Final[float] = 0.5
#: Fastest depth-averaged current the estimate may show [m/s]: the plant's water is still, any plausible
#: navigation error stays far below this, and the strongest ocean currents averaged over a dive do too.
PLAUSIBLE_CURRENT_MPS: Final[float] = 1.0
#: The watchdog may take this much longer than its timeout [s]: the heartbeat period and a SYNC of slack.
WATCHDOG_SLACK_S: Final[float] = 2.0
#: Simulated time of one plant step [s] (SYNC at the control rate).
STEP_S: Final[float] = 0.1
#: Leg count of the overflowing mission (MISSION_CURRENT's ``total`` is a uint16).
MANY_LEGS: Final[int] = 65_536
#: The large onboard log: this many hours of 1 Hz CTD samples with a progress record every 10 s.
BIG_LOG_HOURS: Final[float] = 24.0


class OracleFailure(AssertionError):  # noqa: N818 - a failure of the code under test, not of the fuzzer
    """An oracle saw the code under test misbehave: ``key`` (one of :data:`ORACLES`) and what it saw."""

    def __init__(self, key: str, detail: str) -> None:
        super().__init__(f"[{key}] {detail}")
        self.key = key
        self.detail = detail


# ---------------------------------------------------------------------------------------------- shared inputs
_CACHE: dict[str, Any] = {}


def big_log_bytes(hours: float = BIG_LOG_HOURS) -> bytes:
    """An onboard log of ``hours`` of flight (CTD at 1 Hz, progress every 10 s), built once per process."""
    key = f"log{hours}"
    if key not in _CACHE:
        buf = io.BytesIO()
        log = OnboardLog(buf, EventRing())
        log.boot(0.0, 1)
        for k in range(int(hours * 3600)):
            t = float(k)
            log.ctd(t, 4.2, 10.0 + 0.001 * (k % 1000), 100.0, 99.0)
            if k % 10 == 0:
                log.progress(t, t, 0, k // 600, int(DuvMode.ARGO_PARK), t, 1)
        _CACHE[key] = buf.getvalue()
    data: bytes = _CACHE[key]
    return data


def many_legs_mission(directory: Path, legs: int = MANY_LEGS) -> Path:
    """A mission file of ``legs`` surface legs (what ``duv mission check`` accepted before issue 27)."""
    path = directory / f"many_legs_{legs}.toml"
    if not path.exists():
        head = f'name = "many_legs"\ndescription = "{legs} legs"\n\n[limits]\nmax_depth_m = 400.0\n'
        head += f"max_duration_s = {legs * 20.0 + 3600.0}\n"
        path.write_text(head + '\n[[leg]]\nkind = "surface"\ninterval_s = 10.0\n' * legs)
    return path


def _mission(kind: str, directory: Path) -> Mission | None:
    """The stock short mission, or the many-legs one (None when the firmware refuses to load it)."""
    key = f"mission:{kind}"
    if key not in _CACHE:
        if kind == "short":
            _CACHE[key] = load_mission(MISSION)
        else:
            try:
                _CACHE[key] = load_mission(many_legs_mission(directory))
            except Exception:  # refused (ConfigError) by a loader that checks wire limits: a fine outcome
                _CACHE[key] = None
    m: Mission | None = _CACHE[key]
    return m


def _fsw_options(argv: list[str]) -> Any:
    """The flight executable's configuration from its command line (what ``duv fsw`` would run with)."""
    from firmware_py.__main__ import add_arguments, config_from_args

    p = argparse.ArgumentParser()
    add_arguments(p)
    return config_from_args(p.parse_args(argv))


def _ground_link(fw: FlightSoftware, cfg: Any, log_source: Callable[[], bytes]) -> Any:
    """``GroundLink`` as ``firmware_py.main_loop.run`` builds it: every option it takes, from ``cfg``."""
    names = inspect.signature(main_loop.GroundLink.__init__).parameters
    given = {"key_path": cfg.key, "system_id": cfg.system_id, "log_source": log_source}
    extra = {
        n: getattr(cfg, n)
        for n in names
        if n not in given and n not in ("self", "fw", "spec") and hasattr(cfg, n)
    }
    return main_loop.GroundLink(fw, cfg.mavlink, **given, **extra)


class TaggedMemoryLink:
    """An in-memory link in listen mode: each datagram carries its sender's tag; the peer moves on a confirmed
    sender (as :class:`~firmware_py.udp_link.UdpLink` does with ``learn_peer="latest"``)."""

    def __init__(self) -> None:
        self.inbox: deque[tuple[str, bytes]] = deque()
        self.sent: list[bytes] = []
        self.peer: str | None = None
        self._last: str | None = None
        self._confirm = False

    def deliver(self, tag: str, data: bytes) -> None:
        """A datagram from ``tag`` arrives."""
        self.inbox.append((tag, data))

    def require_confirmation(self) -> None:
        self._confirm = True

    def confirm_sender(self) -> None:
        self.peer = self._last

    def send(self, data: bytes) -> None:
        self.sent.append(bytes(data))

    def recv(self) -> bytes | None:
        if not self.inbox:
            return None
        tag, data = self.inbox.popleft()
        self._last = tag
        if not self._confirm:
            self.peer = tag
        return data

    def close(self) -> None:
        self.inbox.clear()


@contextmanager
def _patched_open_udp_link(link: TaggedMemoryLink) -> Iterator[None]:
    # main_loop imports open_udp_link from udp_link; the executable's builder looks it up in main_loop's
    # namespace, so that is where the in-memory link goes in
    space = vars(main_loop)
    original = space["open_udp_link"]
    space["open_udp_link"] = lambda _spec, _source="--mavlink": link
    try:
        yield
    finally:
        space["open_udp_link"] = original


class _OracleMixin:
    """Oracle bookkeeping shared by the machines: disabled keys (set per campaign round), example counts."""

    disabled: ClassVar[frozenset[str]] = frozenset()
    stats: ClassVar[dict[str, int]] = {}
    on_example: ClassVar[Callable[[], None] | None] = None

    def _start_example(self) -> None:
        s = type(self).stats
        s["examples"] = s.get("examples", 0) + 1
        hook = type(self).on_example
        if hook is not None:
            hook()

    def check(self, key: str, ok: bool, detail: Callable[[], str]) -> None:
        """Fail oracle ``key`` unless ``ok`` (a disabled oracle is only counted)."""
        if ok:
            return
        s = type(self).stats
        s[f"seen_{key}"] = s.get(f"seen_{key}", 0) + 1
        if key not in type(self).disabled:
            s.setdefault("first_failure_example", s.get("examples", 0))
            raise OracleFailure(key, detail())

    def count(self, key: str, n: int = 1) -> None:
        s = type(self).stats
        s[key] = s.get(key, 0) + n


# ---------------------------------------------------------------------------------------------- MAVLink
_CMD_REQUEST_MESSAGE: Final[int] = int(_mod.MAV_CMD_REQUEST_MESSAGE)
_CMD_SET_INTERVAL: Final[int] = int(_mod.MAV_CMD_SET_MESSAGE_INTERVAL)
_MSG_MISSION_CURRENT: Final[int] = int(_mod.MAVLINK_MSG_ID_MISSION_CURRENT)
_ACTING: Final[frozenset[str]] = frozenset({"COMMAND_LONG", "COMMAND_INT", "PARAM_SET"})
#: The scheduler parameters whose value in force is a rate group's period (the rest: the parameter store).
_GROUP_OF_PARAM: Final[dict[str, str]] = {
    "SCH_CTL_PER_S": "ctl_group",
    "SCH_HK_PER_S": "hk_group",
    "SCH_CTD_PER_S": "ctd_group",
}


def in_force(fw: FlightSoftware, name: str) -> float:
    """The value of parameter ``name`` the flight software is using (not only the one it stores)."""
    group = _GROUP_OF_PARAM.get(name)
    if group is not None and hasattr(fw, group):
        return float(getattr(fw, group).period_us) / 1e6
    return float(fw.params.get(name))


class MavlinkMachine(_OracleMixin, RuleBasedStateMachine):
    """See the module docstring."""

    STEPS: ClassVar[int] = 25

    def __init__(self) -> None:
        super().__init__()
        self._start_example()
        self._tmp = tempfile.TemporaryDirectory(prefix="duv-seqfuzz-")
        self.dir = Path(self._tmp.name)
        self.ground_link: Any = None
        self.mem: TaggedMemoryLink | None = None
        self.sockets: list[socket.socket] = []
        self.booted = False

    # ------------------------------------------------------------------ building the vehicle
    @initialize(
        transport=st.sampled_from(("memory", "udp")),
        signed=st.booleans(),
        mission=st.sampled_from(("short", "short", "short", "many")),
        log_hours=st.sampled_from((0.0, 1.0, BIG_LOG_HOURS)),
    )
    def boot(self, transport: str, signed: bool, mission: str, log_hours: float) -> None:
        self.transport = transport
        self.signed = signed
        m = _mission(mission, Path(tempfile.gettempdir()))
        self.mission = m if m is not None else _mission("short", self.dir)
        self.log_dir = self.dir / "log"
        self.log_dir.mkdir()
        if log_hours > 0.0:
            (self.log_dir / main_loop.LOG_NAME).write_bytes(big_log_bytes(log_hours))
        self.key_path: Path | None = None
        if signed:
            self.key_path = self.dir / "fuzz.key"
            self.key_path.write_text(format_key(FUZZ_KEY) + "\n")
            os.chmod(self.key_path, 0o600)
        self.epoch = 0
        self.t_s = 0.0
        self.ground = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        self.ground_clock = SigningClock(time.time)
        if signed:
            configure_signing(self.ground, FUZZ_KEY, LinkId.RADIO, self.ground_clock)
        self.reader = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        if signed:  # reads the vehicle's signed frames (its own stream id, so no timestamp clash)
            configure_signing(self.reader, FUZZ_KEY, LinkId.RADIO + 1, SigningClock(time.time))
        #: Ground frames delivered: (epoch, kind, datagram).
        self.captured: list[tuple[int, str, bytes]] = []
        #: The vehicle's own frames received by the ground, newest last.
        self.vehicle_frames: deque[bytes] = deque(maxlen=32)
        self.replies: list[Any] = []
        if transport == "udp":
            self.ground_sock = self._socket()
            self.attacker_sock = self._socket()
            self.echo_sock = self._socket()
        self._start_vehicle()
        self.booted = True

    def _socket(self) -> socket.socket:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        s.setblocking(False)
        self.sockets.append(s)
        return s

    def _start_vehicle(self, hello: bool = True) -> None:
        """Boot the flight software and its endpoint as ``python -m firmware_py`` does (a restart too)."""
        assert self.mission is not None
        spec = "udp:127.0.0.1:0"
        argv = ["--mission", str(MISSION), "--mavlink", spec, "--log-dir", str(self.log_dir)]
        if self.key_path is not None:
            argv += ["--key", str(self.key_path)]
        cfg = _fsw_options(argv)
        self.log = main_loop.OnboardLogFile(str(self.log_dir))
        self.fw = build_flight_software(
            self.mission,
            ParamStore(),
            log_file=self.log.fh,
            log_sync=self.log.sync,
            perf_counter_ns=modelled_exec_clock(),
        )
        self.log_bytes_read = 0

        def source() -> bytes:
            data = self.log.read()
            self.log_bytes_read += len(data)
            return data

        if self.transport == "memory":
            self.mem = TaggedMemoryLink()
            with _patched_open_udp_link(self.mem):
                self.ground_link = _ground_link(self.fw, cfg, source)
        else:
            self.ground_link = _ground_link(self.fw, cfg, source)
            self.vehicle_addr = self.ground_link.link.local_address
        self.ep = self.ground_link.endpoint
        self.t_boot = self.t_s
        self._tick(2)
        if hello:  # a ground station says hello (in listen mode the vehicle learns where to send from it)
            self._ground_send("HEARTBEAT", self.ground.heartbeat_encode(6, 8, 0, 0, 4))
            self._tick(2)

    def _stop_vehicle(self) -> None:
        if self.ground_link is not None:
            self.ground_link.close()
            self.log.close()
            self.ground_link = None

    def teardown(self) -> None:
        self._stop_vehicle()
        for s in self.sockets:
            s.close()
        self._tmp.cleanup()

    # ------------------------------------------------------------------ the wire
    def _peer(self) -> object:
        if self.mem is not None and self.transport == "memory":
            return self.mem.peer
        return self.ground_link.link.peer

    def _echoer_id(self) -> object:
        return "echoer" if self.transport == "memory" else self.echo_sock.getsockname()[:2]

    def _deliver(self, who: str, data: bytes) -> None:
        if self.transport == "memory":
            assert self.mem is not None
            self.mem.deliver(who, data)
            return
        sock = {"ground": self.ground_sock, "attacker": self.attacker_sock, "echoer": self.echo_sock}[who]
        sock.sendto(data, self.vehicle_addr)
        # loopback delivers at once on Linux; wait (bounded) in case it does not
        select.select([self.ground_link.link._sock], [], [], 0.05)

    def _pack(self, msg: Any) -> bytes:
        if self.signed:
            refresh_timestamp(self.ground, self.ground_clock)
        data = bytes(msg.pack(self.ground))
        self.ground.seq = (self.ground.seq + 1) % 256
        return data

    def _ground_send(self, kind: str, msg: Any) -> bytes:
        data = self._pack(msg)
        self._deliver("ground", data)
        self.captured.append((self.epoch, kind, data))
        return data

    def _drain(self) -> None:
        """What the vehicle sent: kept (its own frames) and parsed (PARAM_VALUE, STATUSTEXT)."""
        datagrams: list[bytes] = []
        if self.transport == "memory":
            assert self.mem is not None
            datagrams, self.mem.sent = self.mem.sent, []
        else:
            for s in (self.ground_sock, self.attacker_sock, self.echo_sock):
                while True:
                    try:
                        data, _addr = s.recvfrom(65535)
                    except BlockingIOError:
                        break
                    datagrams.append(data)
        for data in datagrams:
            self.vehicle_frames.append(data)
            try:
                msgs = self.reader.parse_buffer(data) or []
            except Exception:
                msgs = []
            for m in msgs:
                if m.get_type() in ("PARAM_VALUE", "STATUSTEXT"):
                    self.replies.append(m)

    def _service(self) -> None:
        """One control tick and one endpoint service call (bytes read, CPU and raises checked)."""
        self.t_s += STEP_S
        read0 = self.log_bytes_read
        cpu0 = time.process_time()
        try:
            self.fw.tick(self.t_s)
            self.ep.service(self.t_s)
        except Exception as exc:
            msg = f"service at t={self.t_s:.1f} s raised {type(exc).__name__}: {exc}"
            self.check("raises", False, lambda: msg)
            return  # found before (the oracle is off): the next call tries again
        cpu = time.process_time() - cpu0
        read = self.log_bytes_read - read0
        size = (self.log_dir / main_loop.LOG_NAME).stat().st_size
        self.check(
            "bounded",
            read <= size + 65_536,
            lambda: (
                f"one service call read {read} bytes of a {size}-byte onboard log "
                f"({read / max(size, 1):.1f} x)"
            ),
        )
        self.check("bounded", cpu <= SERVICE_CPU_S, lambda: f"one service call used {cpu:.2f} s of CPU")
        self._drain()

    def _tick(self, n: int) -> None:
        for _ in range(n):
            self._service()

    # ------------------------------------------------------------------ rules
    @rule(n=st.integers(1, 30))
    def tick(self, n: int) -> None:
        self._tick(n)

    @rule(what=st.sampled_from(("heartbeat_interval", "request_heartbeat", "request_mission_current")))
    def ground_command(self, what: str) -> None:
        g = self.ground
        if what == "heartbeat_interval":
            msg = g.command_long_encode(1, 1, _CMD_SET_INTERVAL, 0, 0.0, 1e6, 0, 0, 0, 0, 0)
        elif what == "request_heartbeat":
            msg = g.command_long_encode(1, 1, _CMD_REQUEST_MESSAGE, 0, 0.0, 0, 0, 0, 0, 0, 0)
        else:
            msg = g.command_long_encode(
                1, 1, _CMD_REQUEST_MESSAGE, 0, float(_MSG_MISSION_CURRENT), 0, 0, 0, 0, 0, 0
            )
        self._ground_send("COMMAND_LONG", msg)
        self._service()

    @rule(what=st.sampled_from(("heartbeat", "param_read", "param_list")))
    def ground_request(self, what: str) -> None:
        g = self.ground
        if what == "heartbeat":
            self._ground_send("HEARTBEAT", g.heartbeat_encode(6, 8, 0, 0, 4))
        elif what == "param_read":
            self._ground_send("PARAM_REQUEST_READ", g.param_request_read_encode(1, 1, b"", 0))
        else:
            self._ground_send("PARAM_REQUEST_LIST", g.param_request_list_encode(1, 1))
        self._service()

    def _replay(self, epoch: int, kind: str, data: bytes) -> None:
        ok0 = self.ep.counters.rx_ok
        self._deliver("attacker", data)
        self._service()
        if not self.signed:
            return
        accepted = self.ep.counters.rx_ok - ok0
        self.count("replays")
        if epoch < self.epoch:
            self.check(
                "replay",
                not (kind in _ACTING and accepted),
                lambda: (
                    f"signed {kind} captured before a restart was accepted after it ({data.hex()[:40]}...)"
                ),
            )
        else:
            self.check(
                "replay", not accepted, lambda: f"signed {kind} replayed in the same boot was accepted"
            )

    @rule(which=st.integers(0, 10_000), late=st.integers(0, 20))
    def replay_one(self, which: int, late: int) -> None:
        """Replay a captured ground frame (``late``: after that many ticks)."""
        if not self.captured:
            return
        self._tick(late)
        self._replay(*self.captured[which % len(self.captured)])

    @rule(which=st.integers(0, 10_000))
    def replay_command_after_restart(self, which: int) -> None:
        """Replay a command captured in an earlier boot (restart first when there was none)."""
        if not any(kind in _ACTING for _e, kind, _d in self.captured):
            self.ground_command("heartbeat_interval")
        self.restart(0, ground_first=False)  # the attacker replays before the ground station speaks again
        old = [c for c in self.captured if c[0] < self.epoch and c[1] in _ACTING]
        if old:
            self._replay(*old[which % len(old)])

    @rule(loops=st.integers(1, 4))
    def replay_loop(self, loops: int) -> None:
        """Replay the last 16 captured ground frames in order, ``loops`` times."""
        for _ in range(loops):
            for item in self.captured[-16:]:
                self._replay(*item)

    @rule()
    def reorder(self) -> None:
        """Two fresh ground frames delivered newest first."""
        a = self._pack(self.ground.heartbeat_encode(6, 8, 0, 0, 4))
        b = self._pack(self.ground.param_request_read_encode(1, 1, b"", 0))
        self._deliver("ground", b)
        self._deliver("ground", a)
        self.captured += [(self.epoch, "PARAM_REQUEST_READ", b), (self.epoch, "HEARTBEAT", a)]
        self._service()

    @rule(ticks_before=st.integers(0, 5), ground_first=st.booleans())
    def restart(self, ticks_before: int, ground_first: bool = True) -> None:
        """The firmware process dies and starts again (no clean shutdown of the endpoint); the ground station
        speaks first, or the attacker gets there before it."""
        self._tick(ticks_before)
        self._stop_vehicle()
        self.epoch += 1
        self._start_vehicle(hello=ground_first)

    @rule(which=st.integers(0, 10_000))
    def echo_own(self, which: int) -> None:
        """An attacker (its own address) sends one of the vehicle's own frames back to it."""
        if not self.vehicle_frames:
            return
        data = self.vehicle_frames[which % len(self.vehicle_frames)]
        self._deliver("echoer", data)
        self._service()
        self.count("echoes")
        echoer = self._echoer_id()
        self.check(
            "peer",
            self._peer() != echoer,
            lambda: (
                f"reply address moved to the sender of our own {self.transport} frame {data.hex()[:32]}..."
            ),
        )

    @rule(n=st.integers(1, 64))
    def log_request_list_burst(self, n: int) -> None:
        """``n`` LOG_REQUEST_LIST at once, served in one call (the oracle is in ``_service``)."""
        for _ in range(n):
            self._ground_send("LOG_REQUEST_LIST", self.ground.log_request_list_encode(1, 1, 0, 0xFFFF))
        self._service()
        self._tick(2)

    @rule(frac=st.floats(0.0, 1.0))
    def param_set_all(self, frac: float) -> None:
        """PARAM_SET of every parameter to a value in its range, then observe what the vehicle says."""
        for d in list(self.fw.params.defs.values()):
            new = d.min + frac * (d.max - d.min)
            if d.type is int:
                new = float(round(new))
            if not math.isfinite(new):
                continue
            self.replies.clear()
            ptype = _mod.MAV_PARAM_TYPE_INT32 if d.type is int else _mod.MAV_PARAM_TYPE_REAL32
            self._ground_send("PARAM_SET", self.ground.param_set_encode(1, 1, d.name.encode(), new, ptype))
            self._tick(2)
            values = [
                m.param_value for m in self.replies if m.get_type() == "PARAM_VALUE" and m.param_id == d.name
            ]
            texts = [str(m.text) for m in self.replies if m.get_type() == "STATUSTEXT"]
            if not values:
                continue
            self.count("params_set")
            echoed = float(values[0])
            now = in_force(self.fw, d.name)
            rebooted = any("reboot" in t.lower() for t in texts)
            close = abs(echoed - now) <= 1e-6 * max(1.0, abs(now))
            self.check(
                "params",
                close or rebooted,
                lambda d=d, new=new, echoed=echoed, now=now: (  # type: ignore[misc]
                    f"PARAM_SET {d.name}={new:g}: PARAM_VALUE says {echoed:g}, in force {now:g}, "
                    "no reboot text"
                ),
            )


# ---------------------------------------------------------------------------------------------- CAN
_PLANT: Final[tuple[str, ...]] = (
    "DEPTH",
    "AHRS_QUAT",
    "AHRS_EULER",
    "AHRS_RATES",
    "CTD",
    "POWER",
    "LEAK",
    "BUOYANCY_STATUS",
    "MASS_STATUS",
    "DROP_WEIGHT_STATUS",
)
_FW_HB_ID: Final[int] = CODECS["FW_HEARTBEAT"].frame_id
_GPS_ID: Final[int] = CODECS["GPS_POS"].frame_id
#: Surface pressure the plant reports [dbar] and the dive's depth [dbar], its rate [dbar per step].
_SURFACE_DBAR: Final[float] = 0.3
_DIVE_DBAR: Final[float] = 30.0
_RATE_DBAR: Final[float] = 0.05


class CanMachine(_OracleMixin, RuleBasedStateMachine):
    """See the module docstring."""

    STEPS: ClassVar[int] = 12

    def __init__(self) -> None:
        super().__init__()
        self._start_example()
        self.mission = _mission("short", Path(tempfile.gettempdir()))
        assert self.mission is not None
        self.safety = SafetyNode(lambda _i, _d: None)
        self._tx = {n: TxFrame(n, self._plant_send) for n in (*_PLANT, "SYNC", "GPS_POS", "GPS_STATUS")}
        self.k = 0
        self.t_s = 0.0
        self.pressure = _SURFACE_DBAR
        self.history: deque[tuple[int, bytes]] = deque(maxlen=64)
        self.fw_hb: deque[bytes] = deque(maxlen=64)
        self.replay_loop: list[bytes] = []
        self.replay_i = 0
        self.gps_override: tuple[float, float] | None = None
        self.attack = ""  # the GPS attack of the last dive ('', 'submerged', 'surfacing')
        self.t_dead = math.nan
        self._boot_firmware()
        self.lat0, self.lon0 = 30.0, 10.0  # where the vehicle is (and stays: the water is still)
        self._steps(30)

    def _boot_firmware(self) -> None:
        assert self.mission is not None
        self.fw: FlightSoftware = build_flight_software(self.mission, auto_start=False)
        self.node = FirmwareCanNode(self.fw, self._fw_send)
        self.alive = True
        self.t_last_hb = math.nan  # simulated time of the last genuine FW_HEARTBEAT
        self.replay_loop = []

    def _fw_send(self, frame_id: int, data: bytearray) -> None:
        frame = bytes(data)
        if frame_id == _FW_HB_ID:
            self.fw_hb.append(frame)
            self.t_last_hb = self.t_s
        self.history.append((frame_id, frame))
        self.safety.handle(frame_id, frame)

    def _plant_send(self, frame_id: int, data: bytearray) -> None:
        frame = bytes(data)
        self.history.append((frame_id, frame))
        self._bus(frame_id, frame)

    def _bus(self, frame_id: int, data: bytes) -> None:
        """A frame on the bus: every live node hears it."""
        try:
            if self.alive:
                self.node.handle(frame_id, data)
            self.safety.handle(frame_id, data)
        except Exception as exc:
            msg = f"frame 0x{frame_id:03X} {data.hex()} raised {exc!r}"
            self.check("raises", False, lambda: msg)
            raise

    # ------------------------------------------------------------------ the plant
    def _step(self) -> None:
        tx = self._tx
        tx["DEPTH"].values[0] = self.pressure
        q = tx["AHRS_QUAT"].values
        q[0], q[1], q[2], q[3] = 0.7071, 0.0, 0.7071, 0.0
        c = tx["CTD"].values
        c[0], c[1], c[2] = 4.5, 12.0, self.pressure
        p = tx["POWER"].values
        p[0], p[1], p[2] = 28.0, 1.0, 900.0
        for name in _PLANT:
            tx[name].emit()
        if self.k % 10 == 0 and self.pressure <= 1.0:  # the GPS antenna is out of the water: 1 Hz fixes
            lat, lon = (self.lat0, self.lon0) if self.gps_override is None else self.gps_override
            if self.fw.estimator.at_surface:  # the spoofer keeps at it until the vehicle takes a fix
                self.gps_override = None
            self._gps(lat, lon)
        if self.replay_loop and self.k % 10 == 5:  # the attacker's loop, at the heartbeat's own rate
            self._bus(_FW_HB_ID, self.replay_loop[self.replay_i % len(self.replay_loop)])
            self.replay_i += 1
        s = tx["SYNC"].values
        s[0], s[1] = float(self.k % 65536), self.k * STEP_S
        self.t_s = self.k * STEP_S
        self.k += 1
        tx["SYNC"].emit()
        self._invariants()

    def _gps(self, lat: float, lon: float) -> None:
        g = self._tx["GPS_POS"].values
        g[0], g[1] = lat, lon
        st_ = self._tx["GPS_STATUS"].values
        st_[0], st_[1], st_[2] = 3.0, 9.0, 0.9
        self._tx["GPS_STATUS"].emit()
        self._tx["GPS_POS"].emit()

    def _steps(self, n: int) -> None:
        for _ in range(n):
            self._step()

    def _invariants(self) -> None:
        if not self.alive:
            last = self.t_last_hb if self.t_last_hb == self.t_last_hb else self.t_dead
            limit = last + self.safety.timeout_s + WATCHDOG_SLACK_S
            self.check(
                "watchdog",
                self.t_s <= limit or self.safety.state != STATE_MONITORING,
                lambda: (
                    f"firmware dead since t={self.t_dead:.1f} s (last heartbeat {last:.1f} s): no trip at "
                    f"t={self.t_s:.1f} s ({len(self.replay_loop)} heartbeats replayed in a loop)"
                ),
            )
        cur = self.fw.estimator.current
        speed = math.hypot(cur.north_mps, cur.east_mps)
        self.check(
            {"": "current", "submerged": "current-submerged-fix", "surfacing": "current-spoofed-fix"}[
                self.attack
            ],
            speed <= PLAUSIBLE_CURRENT_MPS,
            lambda: (
                f"current estimate {speed:.2f} m/s (n {cur.north_mps:.2f}, e {cur.east_mps:.2f}) "
                "in still water"
            ),
        )

    # ------------------------------------------------------------------ rules
    @rule(n=st.integers(1, 400))
    def steps(self, n: int) -> None:
        self._steps(n)

    @rule(
        minutes=st.integers(6, 12),
        attack=st.sampled_from(("", "submerged", "surfacing")),
        offset_deg=st.one_of(st.floats(0.02, 0.1), st.floats(-0.1, -0.02)),
    )
    def dive(self, minutes: int, attack: str, offset_deg: float) -> None:
        """Down to 30 dbar and back; the attack: a GPS_POS injected at depth, or a spoofed first fix on
        surfacing (``offset_deg`` of latitude from where the vehicle is)."""
        total = minutes * 600
        ramp = int((_DIVE_DBAR - _SURFACE_DBAR) / _RATE_DBAR)
        if attack:  # an implausible estimate stays: it is the first attack's doing
            self.attack = self.attack or attack
        for i in range(total):
            if i < ramp:
                self.pressure = min(_DIVE_DBAR, self.pressure + _RATE_DBAR)
            elif i >= total - ramp:
                self.pressure = max(_SURFACE_DBAR, self.pressure - _RATE_DBAR)
            if attack == "submerged" and i == total // 2:
                self._gps(self.lat0 + offset_deg, self.lon0)
                self.count("gps_injected_submerged")
            if attack == "surfacing" and i == total - ramp:  # the ascent starts: spoof the first fix
                self.gps_override = (self.lat0 + offset_deg, self.lon0)
                self.count("gps_spoofed_surfacing")
            self._step()
        self.pressure = _SURFACE_DBAR
        self._steps(300)

    @rule(count=st.integers(1, 16), seconds=st.integers(35, 60))
    def kill_and_replay_heartbeats(self, count: int, seconds: int) -> None:
        """The attack of issue 27: kill the firmware, loop its last ``count`` heartbeats for ``seconds``."""
        self.kill_firmware()
        self.replay_heartbeats_in_a_loop(count)
        self._steps(seconds * 10)

    @rule()
    def kill_firmware(self) -> None:
        if self.alive:
            self.alive = False
            self.t_dead = self.t_s

    @rule(count=st.integers(1, 16))
    def replay_heartbeats_in_a_loop(self, count: int) -> None:
        """The attacker replays the last ``count`` FW_HEARTBEAT frames, round and round, from now on."""
        if self.fw_hb:
            self.replay_loop = list(self.fw_hb)[-count:]
            self.replay_i = 0

    @rule(which=st.integers(0, 10_000), late=st.integers(0, 200))
    def replay_one(self, which: int, late: int) -> None:
        """One captured frame (any node's) replayed ``late`` steps later."""
        if not self.history:
            return
        fid, data = self.history[which % len(self.history)]
        self._steps(late)
        self._bus(fid, data)

    @rule(a=st.integers(0, 10_000), b=st.integers(0, 10_000))
    def reorder(self, a: int, b: int) -> None:
        """Two captured frames delivered in the opposite order."""
        if len(self.history) < 2:
            return
        h = list(self.history)
        first, second = h[a % len(h)], h[b % len(h)]
        self._bus(*second)
        self._bus(*first)

    @rule()
    def restart_firmware(self) -> None:
        """The firmware process starts again (a new core and node; the bus and the safety node go on)."""
        self._boot_firmware()


# ---------------------------------------------------------------------------------------------- campaigns
MACHINES: Final[dict[str, type[_OracleMixin]]] = {"mavlink": MavlinkMachine, "can": CanMachine}


def run_sequence_campaign(
    name: str,
    cases: int,
    seed: int,
    progress: Callable[[FuzzReport], None] | None = None,
    *,
    shrink: bool = True,
    oracles: frozenset[str] | None = None,
) -> FuzzReport:
    """``cases`` examples of machine ``name`` (``mavlink`` or ``can``) from ``seed``; a finding per oracle.

    Each round runs the remaining examples under ``hypothesis.seed``; an oracle failure (shrunk to a short
    sequence unless ``shrink`` is False) becomes an ``invalid_accepted`` finding (a ``crash`` when the
    machine itself raised), the oracle is disabled and the next round goes on. ``oracles``: only these.
    """
    base = MACHINES[name]
    report = FuzzReport(f"sequence-{name}", seed)
    disabled = set(ORACLES) - set(oracles) if oracles is not None else set()
    remaining = cases
    round_seed = seed
    t0 = time.perf_counter()
    t_progress = [t0 + 10.0]
    totals: dict[str, int] = {}
    done = 0

    def on_example() -> None:
        now = time.perf_counter()
        if progress is not None and now >= t_progress[0]:
            report.cases = done + stats.get("examples", 0)
            report.elapsed_s = now - t0
            progress(report)
            t_progress[0] = now + 10.0

    while remaining > 0 and len(disabled) < len(ORACLES):
        stats: dict[str, int] = {}
        machine = type(
            base.__name__,
            (base,),
            {"disabled": frozenset(disabled), "stats": stats, "on_example": staticmethod(on_example)},
        )
        phases = (Phase.generate, Phase.shrink) if shrink else (Phase.generate,)
        cfg = settings(
            max_examples=remaining,
            database=None,
            deadline=None,
            stateful_step_count=base.STEPS,  # type: ignore[attr-defined]
            suppress_health_check=list(HealthCheck),
            phases=phases,
            print_blob=False,
            report_multiple_bugs=False,
        )
        cpu0 = time.process_time()
        failure: BaseException | None = None
        try:
            with with_reporter(lambda _text: None):
                run_state_machine_as_test(hypothesis_seed(round_seed)(machine), settings=cfg)
        except OracleFailure as exc:
            failure = exc
        except Exception as exc:  # the machine itself, or something no oracle names
            failure = exc
        report.worst_cpu_s = max(report.worst_cpu_s, time.process_time() - cpu0)
        for k, v in stats.items():
            if k != "first_failure_example":
                totals[k] = totals.get(k, 0) + v
        if failure is None:
            done += remaining
            break
        used = max(1, stats.get("first_failure_example", stats.get("examples", 1)))
        done += min(used, remaining)
        remaining -= used
        steps = " | ".join(
            line.strip()
            for line in getattr(failure, "__notes__", [])
            if "state." in line and "teardown" not in line
        )
        if isinstance(failure, OracleFailure):
            report.invalid_accepted += 1
            detail = f"{failure.key} (seed {round_seed}): {failure.detail}; steps: {steps}"
            disabled.add(failure.key)
            kind = "invalid_accepted"
        else:
            report.crashes += 1
            detail = f"{type(failure).__name__}: {failure} (seed {round_seed}); steps: {steps}"
            kind = "crash"
            remaining = 0
        if sum(1 for f in report.findings if f.kind == kind) < KEEP_FINDINGS:
            report.findings.append(Finding(kind, done, detail[:1500]))
        round_seed += 1
    report.cases = done
    report.elapsed_s = time.perf_counter() - t0
    report.counters = totals
    return report

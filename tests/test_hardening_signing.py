"""Signing wired end to end (issue 27, item 5) and telemetry packing that never raises (item 7's wire part).

Each test is an attack that worked on the command line as shipped: no entry point passed a signing store, so
a signed command captured before a restart was accepted after it; a damaged store started silently; a signed
HEARTBEAT of the vehicle's own, echoed back by anyone, moved the reply address in ``udp:`` listen mode; weak
keys and world-readable key files were used without a word; a mission of 65,536 legs made MISSION_CURRENT's
uint16 fields raise ``struct.error`` out of the telemetry path.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import firmware_py.main_loop as main_loop
import protocol.mavlink as pm
from firmware_py.__main__ import add_arguments, config_from_args
from firmware_py.__main__ import main as fsw_main
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.main_loop import FswConfig, GroundLink
from firmware_py.mavlink import telemetry
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.fastpack import StreamPacker
from firmware_py.udp_link import UdpLink, memory_link_pair, open_udp_link
from protocol.mavlink.signing import generate_key, load_key
from tests.helpers.mavlink_bench import KEY, MISSION, MOD, T0_UNIX_S, Bench, Ground, paper_flight_software

ROOT = Path(__file__).resolve().parents[1]
SHORT_MISSION = str(ROOT / "missions" / "hil_short_argo.toml")


# --- helpers ------------------------------------------------------------------------------------------------


def _keyfile(tmp_path: Path) -> Path:
    path = tmp_path / "duv.key"
    generate_key(path)  # mode 0600, random: no warning
    return path


def _wall_ground(link: Any, key: bytes) -> Ground:
    """A signing ground station on the wall clock (the executable's endpoint signs with time.time)."""
    return Ground(link, key, [time.time() - T0_UNIX_S])


def _service_until(ep: MavlinkEndpoint, done: Callable[[], bool], tries: int = 2000) -> None:
    """Service until ``done()``: loopback UDP delivers within microseconds (a bounded loop, no sleeping)."""
    for _ in range(tries):
        ep.service(0.0)
        if done():
            return
        time.sleep(0)  # yield the GIL only
    raise AssertionError("the endpoint never got there")


def _build_ground_link(cfg: FswConfig) -> GroundLink:
    """What the executable's run() builds from its configuration (on /work/base: the call it made then)."""
    fw = paper_flight_software()
    from_config = getattr(GroundLink, "from_config", None)
    if from_config is not None:
        return from_config(fw, cfg)  # type: ignore[no-any-return]
    assert cfg.mavlink is not None
    return GroundLink(fw, cfg.mavlink, key_path=cfg.key, system_id=cfg.system_id)


def _cfg_python_m(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> FswConfig:
    p = argparse.ArgumentParser()
    add_arguments(p)
    return config_from_args(p.parse_args(argv))


def _cfg_duv_fsw(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> FswConfig:
    return _captured_config(["fsw", *argv], monkeypatch, main_loop)


def _cfg_duv_hil_firmware(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> FswConfig:
    import hil.node_process

    return _captured_config(["hil", "firmware", *argv], monkeypatch, hil.node_process)


def _captured_config(argv: list[str], monkeypatch: pytest.MonkeyPatch, where: Any) -> FswConfig:
    """Run ``duv ARGV`` up to the point it hands its FswConfig to the main loop, and return that config."""
    from tools.cli import main as duv_main

    seen: list[FswConfig] = []

    def fake_run(cfg: FswConfig, stop: Any = None) -> int:
        seen.append(cfg)
        return 0

    monkeypatch.setattr(where, "run", fake_run)
    monkeypatch.setattr(main_loop.StopFlag, "install", lambda self: None)  # leave pytest's handlers alone
    assert duv_main(argv) == 0
    (cfg,) = seen
    return cfg


ENTRY_POINTS = {
    "python -m firmware_py": _cfg_python_m,
    "duv fsw": _cfg_duv_fsw,
    "duv hil firmware": _cfg_duv_hil_firmware,
}


# --- 1. a signed command captured before a restart is refused after it ------------------------------------


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
def test_a_signed_command_captured_before_a_restart_is_refused_after_it(
    entry: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    keyfile = _keyfile(tmp_path)
    argv = ["--mission", SHORT_MISSION, "--mavlink", "udp:127.0.0.1:0", "--key", str(keyfile)]
    cfg = ENTRY_POINTS[entry](argv, monkeypatch)
    key = load_key(keyfile)
    sender = open_udp_link("udp:127.0.0.1:0")
    ground = _wall_ground(sender, key)
    captured = ground.pack(ground.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, *[0] * 5))
    try:
        first = _build_ground_link(cfg)
        try:
            sender.peer = first.link.local_address
            sender.send(captured)
            c = first.endpoint.counters
            _service_until(first.endpoint, lambda: c.rx_ok + c.rx_bad_signature >= 1)
            assert c.rx_ok == 1  # the genuine command, heard once
        finally:
            first.close()
        restarted = _build_ground_link(cfg)  # the same command line again: a restart
        try:
            sender.peer = restarted.link.local_address
            sender.send(captured)
            c = restarted.endpoint.counters
            _service_until(restarted.endpoint, lambda: c.rx_ok + c.rx_bad_signature >= 1)
            assert c.rx_ok == 0 and c.rx_bad_signature == 1  # before the fix: accepted again
        finally:
            restarted.close()
    finally:
        sender.close()
    assert (tmp_path / "duv.key.sys1.store").is_file()  # beside the key, named for the vehicle's system id


def _free_udp_port() -> int:
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = int(probe.getsockname()[1])
    probe.close()
    return port


@contextmanager
def _executable(argv: list[str], tmp_path: Path, channel: str) -> Iterator[subprocess.Popen[str]]:
    """``python -m firmware_py ARGV`` on python-can's virtual bus, up (its socket bound) when entered."""
    env = dict(os.environ, HOME=str(tmp_path), CAN_INTERFACE="virtual", CAN_CHANNEL=channel)
    env.pop("CAN_CONFIG", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "firmware_py", *argv], cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stderr is not None
        for line in proc.stderr:  # "[firmware] up on ..." comes after the MAVLink socket is bound
            if "up on" in line:
                break
        else:
            raise AssertionError(f"the executable did not come up (exit {proc.wait()})")
        yield proc
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def _acks_until(ground: Ground, command: int, timeout_s: float = 30.0) -> list[int]:
    """The COMMAND_ACK commands received until one for ``command`` (a real process: waiting is the test)."""
    deadline = time.monotonic() + timeout_s
    seen: list[int] = []
    while time.monotonic() < deadline:
        for m in ground.poll():
            if m.get_type() == "COMMAND_ACK":
                seen.append(int(m.command))
                if int(m.command) == command:
                    return seen
        time.sleep(0.01)
    raise AssertionError(f"no COMMAND_ACK for {command} (got {seen})")


def _received(ground: Ground, kind: str, timeout_s: float) -> bool:
    """True once a message of ``kind`` arrives within ``timeout_s`` (a real process on the wall clock)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if any(m.get_type() == kind for m in ground.poll()):
            return True
        time.sleep(0.01)
    return False


def _hello(ground: Ground, timeout_s: float = 30.0) -> None:
    """A fresh signed GCS HEARTBEAT until the vehicle answers with its own (it has learnt the peer)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        ground.clock_s[0] = time.time() - T0_UNIX_S
        ground.send(ground.mav.heartbeat_encode(6, 8, 0, 0, 4))
        for _ in range(20):
            if any(m.get_type() == "HEARTBEAT" for m in ground.poll()):
                return
            time.sleep(0.01)
    raise AssertionError("the vehicle never answered")


def test_the_executable_refuses_a_command_captured_before_its_restart(tmp_path: Path) -> None:
    """The real command line, started twice: ``python -m firmware_py --mavlink udp:... --key K``."""
    keyfile = _keyfile(tmp_path)
    key = load_key(keyfile)
    port = _free_udp_port()
    argv = ["--mission", SHORT_MISSION, "--mavlink", f"udp:127.0.0.1:{port}", "--key", str(keyfile)]
    link = open_udp_link(f"udpout:127.0.0.1:{port}")
    ground = _wall_ground(link, key)
    set_interval = int(MOD.MAV_CMD_SET_MESSAGE_INTERVAL)
    attitude = int(MOD.MAVLINK_MSG_ID_ATTITUDE)
    try:
        with _executable(argv, tmp_path, "sign-1"):
            _hello(ground)
            # the command an attacker records: ATTITUDE off (-1)
            off = ground.mav.command_long_encode(1, 1, set_interval, 0, attitude, -1, *[0] * 5)
            captured = ground.pack(off)
            link.send(captured)
            assert _acks_until(ground, set_interval) == [set_interval]  # genuine: accepted and answered
        with _executable(argv, tmp_path, "sign-2"):  # the restarted vehicle streams ATTITUDE at 4 Hz again
            link.send(captured)  # the recording, replayed first (before the ground station speaks)
            _hello(ground)
            # before the fix the replay was accepted and ATTITUDE stayed off: this waited in vain
            assert _received(ground, "ATTITUDE", 15.0)
    finally:
        link.close()
    store = (tmp_path / "duv.key.sys1.store").read_text()
    assert store.startswith("own ") and "stream 0 255 190 " in store and store.endswith("end 1\n")


# --- 2. a damaged store refuses to start (one line, exit 2); a flag resets it ------------------------------

DAMAGED = {
    "empty": b"",
    "whitespace": b"  \n\t\n",
    "cut short": b"own 123456789\nstream 0 255 190 1234",
    "cut at a line": b"own 123456789\nstream 0 255 190 123456700\n",
    "garbage": b"\x00\x01\x02 not a store\n",
}


@pytest.fixture
def keep_signal_handlers() -> Iterator[None]:
    """The executable's main() installs SIGTERM/SIGINT handlers: give pytest its own back."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
    yield
    for s, h in saved.items():
        signal.signal(s, h)


@pytest.mark.parametrize("damage", sorted(DAMAGED))
def test_a_damaged_signing_store_refuses_to_start_with_one_line(
    damage: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    keep_signal_handlers: None,
) -> None:
    keyfile = _keyfile(tmp_path)
    store = tmp_path / "duv.key.sys1.store"
    store.write_bytes(DAMAGED[damage])
    monkeypatch.setenv("CAN_INTERFACE", "virtual")  # so that on /work/base it runs (and exits 0)
    monkeypatch.setenv("CAN_CHANNEL", f"damaged-{damage}")
    argv = ["--mission", SHORT_MISSION, "--mavlink", "udp:127.0.0.1:0", "--key", str(keyfile)]
    code = fsw_main([*argv, "--duration", "0.3"])
    err = capsys.readouterr().err
    assert code == 2, err  # before the fix: 0, the run went on without its replay history
    lines = err.strip().splitlines()
    assert len(lines) == 1 and str(store) in lines[0] and "--reset-signing-store" in lines[0]
    assert store.read_bytes() == DAMAGED[damage]  # nothing half-written


def test_reset_signing_store_starts_afresh_deliberately(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, keep_signal_handlers: None
) -> None:
    keyfile = _keyfile(tmp_path)
    store = tmp_path / "vehicle.store"
    store.write_bytes(b"")
    monkeypatch.setenv("CAN_INTERFACE", "virtual")
    monkeypatch.setenv("CAN_CHANNEL", "reset-store")
    argv = ["--mission", SHORT_MISSION, "--mavlink", "udp:127.0.0.1:0", "--key", str(keyfile)]
    argv += ["--signing-store", str(store), "--duration", "0.3"]
    assert fsw_main(argv) == 2
    assert fsw_main([*argv, "--reset-signing-store"]) == 0
    assert store.read_text().startswith("own ") and fsw_main(argv) == 0  # a sound store from now on
    assert not (tmp_path / "duv.key.sys1.store").exists()  # the named store, not the default


def test_the_ground_station_keeps_a_store_too(tmp_path: Path) -> None:
    """``duv gcs --key K``: a recorded vehicle frame replayed to a restarted station is refused."""
    from tools.cli import build_parser
    from tools.cli.gcs_cmd import _make_client

    keyfile = _keyfile(tmp_path)
    key = load_key(keyfile)
    bench = Bench(key=key)
    bench.clock_s[0] = time.time() - T0_UNIX_S
    bench.endpoint.service(0.0)
    frames = []
    while (data := bench.ground_link.recv()) is not None:
        frames.append(data)
    heartbeat = next(f for f in frames if f[7:10] == bytes(3))  # message id 0
    args = build_parser().parse_args(["gcs", "--connect", "udp:127.0.0.1:0", "--key", str(keyfile)])
    first = _make_client(args).station
    try:
        assert first.feed(heartbeat) == 1
        first.poll()
    finally:
        first.link.close()
    again = _make_client(args).station
    try:
        assert again.feed(heartbeat) == 0  # before the fix: accepted (no store on the ground either)
        assert again.counters.rx_bad_signature == 1
    finally:
        again.link.close()
    assert (tmp_path / "duv.key.sys255.store").is_file()


def test_a_damaged_ground_store_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tools.cli import main as duv_main

    keyfile = _keyfile(tmp_path)
    (tmp_path / "duv.key.sys255.store").write_bytes(b"   ")
    argv = ["gcs", "--connect", "udp:127.0.0.1:0", "--key", str(keyfile), "--timeout", "0.2"]
    code = duv_main([*argv, "param", "get", "EST_KD"])
    err = capsys.readouterr().err
    assert code == 2, err  # before the fix: 1 (a timeout), having ignored the store
    assert len(err.strip().splitlines()) == 1 and "duv.key.sys255.store" in err


# --- 3. the reply address: only a ground station's accepted frame moves it ---------------------------------


@contextmanager
def _listening_vehicle(**endpoint: Any) -> Iterator[tuple[MavlinkEndpoint, UdpLink, UdpLink, UdpLink]]:
    """A vehicle in ``udp:`` listen mode (signed), its ground station (which has spoken) and an attacker."""
    vehicle = open_udp_link("udp:127.0.0.1:0")
    ground_link = open_udp_link(f"udpout:127.0.0.1:{vehicle.local_address[1]}")
    attacker = open_udp_link(f"udpout:127.0.0.1:{vehicle.local_address[1]}")
    try:
        ep = MavlinkEndpoint(
            paper_flight_software(), vehicle, key=KEY, clock_unix_s=lambda: T0_UNIX_S, **endpoint
        )
        ground = Ground(ground_link, KEY)
        ground.send(ground.mav.heartbeat_encode(6, 8, 0, 0, 4))
        _service_until(ep, lambda: vehicle.peer is not None)
        assert vehicle.peer == ground_link.local_address
        yield ep, vehicle, ground_link, attacker
    finally:
        for link in (vehicle, ground_link, attacker):
            link.close()


def test_an_echoed_own_heartbeat_does_not_take_the_telemetry() -> None:
    with _listening_vehicle() as (ep, vehicle, ground_link, attacker):
        ep.service(1.0)  # the vehicle's signed HEARTBEAT goes to the ground station...
        echoed = None
        for _ in range(2000):
            data = ground_link.recv()
            if data is not None and data[7:10] == bytes(3):  # message id 0: HEARTBEAT
                echoed = data
                break
            time.sleep(0)
        assert echoed is not None
        attacker.send(echoed)  # ...and an attacker without the key sends it back from its own address
        c = ep.counters
        _service_until(ep, lambda: c.rx_ok + getattr(c, "rx_own_sysid", 0) >= 2)
        assert vehicle.peer == ground_link.local_address  # before the fix: the attacker's address
        assert c.rx_own_sysid == 1 and c.rx_ok == 1  # refused and counted, not handled


def test_only_a_ground_station_system_id_moves_the_reply_address() -> None:
    with _listening_vehicle() as (ep, vehicle, ground_link, attacker):
        relay = Ground(attacker, KEY)
        relay.mav.srcSystem = 42  # validly signed, but not a ground station
        relay.send(relay.mav.heartbeat_encode(6, 8, 0, 0, 4))
        _service_until(ep, lambda: ep.counters.rx_ok >= 2)
        assert vehicle.peer == ground_link.local_address  # accepted, yet the telemetry stays
    with _listening_vehicle(gcs_system_ids=(255, 42)) as (ep, vehicle, ground_link, attacker):
        relay = Ground(attacker, KEY)
        relay.mav.srcSystem = 42  # now a configured ground station
        relay.send(relay.mav.heartbeat_encode(6, 8, 0, 0, 4))
        _service_until(ep, lambda: ep.counters.rx_ok >= 2)
        assert vehicle.peer == attacker.local_address


def test_the_first_command_in_listen_mode_is_answered() -> None:
    """The peer is learnt before the frame is handled, so the very first command's ACK is not lost."""
    vehicle = open_udp_link("udp:127.0.0.1:0")
    ground_link = open_udp_link(f"udpout:127.0.0.1:{vehicle.local_address[1]}")
    try:
        ep = MavlinkEndpoint(paper_flight_software(), vehicle, key=KEY, clock_unix_s=lambda: T0_UNIX_S)
        ground = Ground(ground_link, KEY)
        ground.command(MOD.MAV_CMD_REQUEST_MESSAGE, 0)
        _service_until(ep, lambda: ep.counters.cmds_accepted == 1)
        assert vehicle.tx_errors == 0  # before: the ACK went nowhere (no peer yet), counted as an error
    finally:
        vehicle.close()
        ground_link.close()


# --- 4. weak keys and loose key files: a warning, not a refusal --------------------------------------------

WEAK = {
    "all zero (hex)": (b"00" * 32 + b"\n", "all 32 bytes are 0x00"),
    "all 0xff (raw)": (b"\xff" * 32, "all 32 bytes are 0xff"),
    "few values (hex)": ((b"0102" * 16) + b"\n", "only 2 distinct"),
    "a password (raw)": (b"correct horse battery staple!!!!", "password"),
}


@pytest.mark.parametrize("kind", sorted(WEAK))
def test_a_weak_key_is_used_with_one_warning_line(
    kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data, why = WEAK[kind]
    path = tmp_path / "weak.key"
    path.write_bytes(data)
    path.chmod(0o600)
    key = load_key(path)
    assert len(key) == 32  # used, not refused
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and str(path) in err and why in err and "keygen" in err


def test_a_world_readable_key_file_warns(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _keyfile(tmp_path)
    assert load_key(path) and capsys.readouterr().err == ""  # keygen's file: no warning
    path.chmod(0o666)
    load_key(path)
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "mode 0666" in err and f"chmod 600 {path}" in err


def test_the_executable_warns_about_its_key(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "zero.key"
    path.write_bytes(b"00" * 32 + b"\n")
    path.chmod(0o644)
    cfg = _cfg_python_m(
        ["--mission", SHORT_MISSION, "--mavlink", "udp:127.0.0.1:0", "--key", str(path)], monkeypatch
    )
    _build_ground_link(cfg).close()
    err = capsys.readouterr().err
    assert "weak key" in err and "mode 0644" in err and len(err.splitlines()) == 1


# --- 5. telemetry packing never raises (MISSION_CURRENT with 65,536 legs) ----------------------------------


def test_mission_current_of_65536_legs_does_not_raise() -> None:
    base = load_mission(MISSION)
    mission = dataclasses.replace(base, legs=(base.legs * (65536 // len(base.legs) + 1))[:65536])
    fw = build_flight_software(mission, auto_start=False)
    vehicle_link, ground_link = memory_link_pair(1 << 16)
    ep = MavlinkEndpoint(fw, vehicle_link)
    ep.service(0.0)  # before the fix: struct.error ('H' format requires 0 <= number <= 65535)
    fw.sequencer.leg_index = 70_000  # a leg past the field too: MISSION_CURRENT on change
    ep.service(0.1)
    rx = pm.new_mavlink(255, 190)
    current: list[Any] = []
    while (data := ground_link.recv()) is not None:
        current += [m for m in pm.parse_bytes(rx, data) if m.get_type() == "MISSION_CURRENT"]
    # seq is the item of the leg flown (leg 0's item is 1, item 0 the limits), total the item count: both
    # saturated, not "unknown"
    assert [(m.seq, m.total) for m in current] == [(1, 65534), (65534, 65534)]


_KINDS = [p for p in vars(telemetry).values() if isinstance(p, StreamPacker)]
_ANY = st.one_of(
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([2**64, -(2**64), 1e39, -1e39, 1e308]),
)


@pytest.mark.parametrize("packer", _KINDS, ids=[p.cls.msgname for p in _KINDS])
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_any_value_packs_saturated_never_raises(packer: StreamPacker, data: st.DataObject) -> None:
    lengths = dict(zip(packer.cls.ordered_fieldnames, packer.cls.array_lengths, strict=True))
    fields = tuple(
        data.draw(st.lists(_ANY, min_size=lengths[n], max_size=lengths[n]) if lengths[n] else _ANY)
        for n in packer.cls.fieldnames
    )
    mav = pm.new_mavlink(1, 1)
    frames: list[bytes] = []
    mav.file = type("W", (), {"write": lambda self, b: frames.append(bytes(b))})()
    packer.send(mav, *fields)  # before the fix: struct.error or OverflowError for most draws
    (msg,) = pm.parse_bytes(pm.new_mavlink(255, 190), frames[0])
    assert msg.get_type() == packer.cls.msgname

"""--bus INTERFACE[:CHANNEL][@BITRATE] passes through to python-can, with its configuration; a second real
interface (slcan over a pseudo-terminal, :mod:`hil.slcan_device` on the other end) carries protocol frames."""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from pathlib import Path

import can
import pytest

from firmware_py.can_bus import known_interfaces
from hil.bus import open_bus, parse_bus
from hil.slcan_device import SlcanDevice, open_pty
from protocol.can import CODECS
from userinput.errors import ConfigError


@pytest.fixture(autouse=True)
def _no_user_can_config(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """python-can reads ~/.canrc, ./can.ini and CAN_* variables: none of the machine's may leak in."""
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    for var in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG"):
        monkeypatch.delenv(var, raising=False)


def test_any_python_can_interface_parses_with_channel_and_bitrate() -> None:
    assert "pcan" in known_interfaces() and "gs_usb" in known_interfaces()  # python-can's list, not ours
    pcan = parse_bus("pcan:PCAN_USBBUS1@500000")
    assert (pcan.interface, pcan.channel, pcan.bitrate) == ("pcan", "PCAN_USBBUS1", 500000)
    slcan = parse_bus("slcan:/dev/ttyACM0@250000")
    assert (slcan.interface, slcan.channel, slcan.bitrate) == ("slcan", "/dev/ttyACM0", 250000)
    tcp = parse_bus("socketcand:can0")  # a channel with no bitrate; host/port come from --bus-config
    assert (tcp.interface, tcp.channel, tcp.bitrate) == ("socketcand", "can0", None)
    assert parse_bus("kvaser").channel == ""  # python-can's configuration supplies the channel


def test_unknown_interface_names_python_cans_list() -> None:
    with pytest.raises(ConfigError, match=r"kvaser.*lockstep.*socketcan.*\(got 'loopback'\)"):
        parse_bus("loopback:x")
    with pytest.raises(ConfigError, match=r"BITRATE must be in \[1000, 8000000\]"):
        parse_bus("pcan:PCAN_USBBUS1@10")


def test_udp_multicast_is_refused_with_the_reason_from_any_source(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="udp_multicast is refused: sends every frame to the real network"):
        parse_bus("udp_multicast:239.74.163.2")
    ini = tmp_path / "mc.ini"
    ini.write_text("[default]\ninterface = udp_multicast\nchannel = 239.74.163.2\n")
    with pytest.raises(ConfigError, match="udp_multicast is refused"):
        open_bus(None, config_file=str(ini))


def test_open_failure_names_interface_channel_and_python_cans_reason() -> None:
    with pytest.raises(ConfigError) as err:
        open_bus("slcan:/nonexistent/ttyACM9@500000")
    text = str(err.value)
    assert "interface 'slcan' channel '/nonexistent/ttyACM9'" in text
    assert "No such file or directory" in text  # python-can's (pyserial's) own words


def test_no_bus_and_no_configuration_says_what_to_give() -> None:
    with pytest.raises(ConfigError, match="no interface: give --bus INTERFACE"):
        open_bus(None)


def test_environment_variables_choose_the_bus(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CAN_INTERFACE", "virtual")
    monkeypatch.setenv("CAN_CHANNEL", "from-env")
    bus = open_bus(None)
    peer = can.Bus(interface="virtual", channel="from-env")
    try:
        bus.send(can.Message(arbitration_id=0x42, data=b"\x01", is_extended_id=False))
        got = peer.recv(1.0)
        assert got is not None and got.arbitration_id == 0x42  # the env's channel, not a default one
    finally:
        bus.shutdown()
        peer.shutdown()


@pytest.fixture()
def device() -> Iterator[tuple[SlcanDevice, str, can.BusABC]]:
    """An SLCAN adapter on a pty whose far side is a virtual bus; yields (device, tty path, far bus)."""
    master, path = open_pty()
    far = can.Bus(interface="virtual", channel=f"slcan-far-{os.getpid()}-{time.monotonic_ns()}")
    mirror = can.Bus(interface="virtual", channel=far.channel_info.split()[-1])
    dev = SlcanDevice(master, far).start()
    try:
        yield dev, path, mirror
    finally:
        dev.stop()
        far.shutdown()
        mirror.shutdown()


def _slcan_ini(tmp_path: Path, path: str, bitrate: int) -> Path:
    ini = tmp_path / "can.ini.test"
    # sleep_after_open: python-can waits 2 s for a USB adapter to boot; the pty is there at once
    ini.write_text(
        f"[default]\ninterface = slcan\nchannel = {path}\nbitrate = {bitrate}\nsleep_after_open = 0\n"
    )
    return ini


def _frames() -> list[can.Message]:
    """Real protocol frames (SYNC and DEPTH), encoded by the codecs, 50 of each."""
    out = []
    for k in range(50):
        for name, vals in (("SYNC", [float(k), 0.1 * k]), ("DEPTH", [12.5 + k, 3.0])):
            codec = CODECS[name]
            v = codec.new_values()
            v[: len(vals)] = vals[: len(v)]
            buf = codec.new_buffer()
            codec.encode_into(v, buf)
            out.append(can.Message(arbitration_id=codec.frame_id, data=bytes(buf), is_extended_id=False))
    return out


def _recv_all(bus: can.BusABC, n: int, timeout_s: float = 10.0) -> list[can.Message]:
    got: list[can.Message] = []
    deadline = time.monotonic() + timeout_s
    while len(got) < n and time.monotonic() < deadline:
        msg = bus.recv(0.05)
        if msg is not None:
            got.append(msg)
    return got


def test_slcan_over_a_pty_carries_protocol_frames_both_ways(
    device: tuple[SlcanDevice, str, can.BusABC], tmp_path: Path
) -> None:
    dev, path, far = device
    bus = open_bus(None, config_file=str(_slcan_ini(tmp_path, path, 500000)))  # --bus-config alone
    try:
        assert type(bus).__name__ == "slcanBus"
        assert dev.opened.wait(5.0)
        assert dev.bitrate == 500000 and dev.is_open  # python-can sent S6 then O
        assert dev.commands[:3] == ["C", "S6", "O"]  # close, set the rate, open
        frames = _frames()
        for m in frames:
            bus.send(m)
        got = _recv_all(far, len(frames))
        assert [(m.arbitration_id, bytes(m.data)) for m in got] == [
            (m.arbitration_id, bytes(m.data)) for m in frames
        ]
        for m in frames:  # and back: the device reports what it hears on its CAN side
            far.send(m)
        back = _recv_all(bus, len(frames))
        assert [(m.arbitration_id, bytes(m.data)) for m in back] == [
            (m.arbitration_id, bytes(m.data)) for m in frames
        ]
        assert dev.errors == 0
    finally:
        bus.shutdown()
    assert dev.closed.wait(5.0) and not dev.is_open  # python-can closed the channel (C) on shutdown


def test_bus_spec_bitrate_wins_over_the_config_file(
    device: tuple[SlcanDevice, str, can.BusABC], tmp_path: Path
) -> None:
    dev, path, _ = device
    bus = open_bus(f"slcan:{path}@250000", config_file=str(_slcan_ini(tmp_path, path, 500000)))
    try:
        assert dev.opened.wait(5.0)
        assert dev.bitrate == 250000 and dev.commands[:3] == ["C", "S5", "O"]
    finally:
        bus.shutdown()


@pytest.mark.socketcan
@pytest.mark.skipif(not os.environ.get("DUV_SOCKETCAN"), reason="no vcan here: set DUV_SOCKETCAN=vcan0")
def test_socketcan_carries_protocol_frames_between_two_buses() -> None:
    """The same exchange on a real SocketCAN interface (CI's vcan0, the VM's here)."""
    channel = os.environ["DUV_SOCKETCAN"]
    a, b = open_bus(f"socketcan:{channel}"), open_bus(f"socketcan:{channel}")
    try:
        frames = _frames()
        for m in frames:
            a.send(m)
        got = _recv_all(b, len(frames))
        assert [(m.arbitration_id, bytes(m.data)) for m in got] == [
            (m.arbitration_id, bytes(m.data)) for m in frames
        ]
    finally:
        a.shutdown()
        b.shutdown()

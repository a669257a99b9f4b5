"""Clear bench errors: every adapter failure is one line naming the spec, interface, channel and the adapter's
own reason, exit 2, from every command that opens a bus.

GIVEN interfaces python-can ships whose vendor libraries are absent here (kvaser, pcan, vector, ixxat,
gs_usb),
slcan on a missing serial port and on the emulated adapter at a bitrate it refuses, socketcan on a missing
interface, a bad bitrate and malformed specs, WHEN ``duv hil plant``, ``duv hil firmware``, ``duv hil node``,
``duv run --bus`` or ``python -m firmware_py`` opens it, THEN stderr is exactly one line
``...: --bus SPEC: cannot open: interface 'I' channel 'C': REASON`` (or the spec's own error), exit 2, and no
output directory is left behind. The reasons are python-can's (its drivers' words), not ours.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import can
import pytest

import firmware_py.__main__ as fsw_main
from hil.bus import open_bus
from hil.slcan_device import SlcanDevice, open_pty
from tools.cli import main as duv_main
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "argo_shallow.toml")

#: spec -> (interface, channel as python-can takes it, words of the adapter's own reason)
ABSENT = {
    "kvaser:0": ("kvaser", "0", "the vendor library is not installed"),
    "pcan:PCAN_USBBUS1": ("pcan", "PCAN_USBBUS1", "pcanbasic library not found"),
    "vector:0": ("vector", "0", "only supported on Windows"),
    "ixxat:0": ("ixxat", "0", "Cannot import module can.interfaces.ixxat"),
    "gs_usb:0": ("gs_usb", "0", "No module named 'usb'"),
    "slcan:/dev/duv-no-such-tty@500000": ("slcan", "/dev/duv-no-such-tty", "No such file or directory"),
    # no SocketCAN in this kernel (errno 97), or SocketCAN without that interface (errno 19)
    "socketcan:duvnosuch0": ("socketcan", "duvnosuch0", "Address family not supported|No such device"),
}
#: malformed specs -> what the one line says
MALFORMED = {
    "pcan:PCAN_USBBUS1@10": "BITRATE must be in [1000, 8000000] bit/s (got 10)",
    "kvaser:0@fast": "BITRATE is an integer in bit/s",
    "loopback:x": "INTERFACE one of python-can's",
    "socketcan": "socketcan needs a channel",
}


@pytest.fixture(autouse=True)
def _no_user_can_config(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """python-can reads ~/.canrc, ./can.ini and CAN_* variables: none of the machine's may leak in."""
    monkeypatch.setenv("HOME", str(tmp_path))
    for var in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG"):
        monkeypatch.delenv(var, raising=False)


def _commands(spec: str, out: Path) -> dict[str, list[str]]:
    return {
        "hil plant": ["hil", "plant", MISSION, "--bus", spec, "--out", str(out)],
        "hil firmware": ["hil", "firmware", "--mission", MISSION, "--bus", spec],
        "hil node": ["hil", "node", "buoyancy", "--bus", spec],
        "run": ["run", MISSION, "--bus", spec, "--out", str(out)],
    }


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("spec", sorted(ABSENT))
def test_an_adapter_that_cannot_open_is_one_line_with_its_reason(
    spec: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import re

    interface, channel, reason = ABSENT[spec]
    head = f"--bus {spec}: cannot open: interface '{interface}' channel '{channel}': "
    out = tmp_path / "o"
    for name, argv in _commands(spec, out).items():
        assert duv_main(argv) == 2, name
        line = _one_line(capsys.readouterr().err)
        assert line.startswith("duv: error: " + head), (name, line)
        assert re.search(reason, line), (name, line)
        assert "(none)" not in line  # kvaser:0's channel is 0, not "none"
        assert not out.exists(), name  # nothing half-written
    assert fsw_main.main(["--mission", MISSION, "--bus", spec]) == 2
    assert _one_line(capsys.readouterr().err).startswith("firmware_py: error: " + head)


@pytest.mark.parametrize("spec", sorted(MALFORMED))
def test_a_malformed_spec_is_one_line_naming_it(
    spec: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name, argv in _commands(spec, tmp_path / "o").items():
        assert duv_main(argv) == 2, name
        line = _one_line(capsys.readouterr().err)
        assert line.startswith("duv: error: --bus") and spec in line and MALFORMED[spec] in line, (name, line)
    assert fsw_main.main(["--mission", MISSION, "--bus", spec]) == 2
    assert MALFORMED[spec] in _one_line(capsys.readouterr().err)


def test_a_bitrate_the_emulated_slcan_adapter_refuses_is_its_own_reason() -> None:
    master, tty = open_pty()
    far = can.Bus(interface="virtual", channel=f"bench-errors-{os.getpid()}")
    dev = SlcanDevice(master, far).start()
    try:
        with pytest.raises(ConfigError) as err:
            open_bus(f"slcan:{tty}@123456")
        assert str(err.value).startswith(f"--bus slcan:{tty}@123456: cannot open: interface 'slcan'")
        assert "Invalid bitrate, choose one of" in str(err.value)  # python-can's slcan driver's words
        open_bus(f"slcan:{tty}@500000").shutdown()  # the same adapter at a rate it has: opens
    finally:
        dev.stop()
        far.shutdown()


def test_kvaser_from_a_fresh_process_prints_only_the_line(tmp_path: Path) -> None:
    """A fresh interpreter: the drivers' import-time log lines ("Kvaser canlib is unavailable.") stay out."""
    env = dict(os.environ, HOME=str(tmp_path))
    for argv in (
        [sys.executable, "-m", "firmware_py", "--mission", MISSION, "--bus", "kvaser:0"],
        [
            sys.executable,
            "-m",
            "tools",
            "hil",
            "plant",
            MISSION,
            "--bus",
            "kvaser:0",
            "--out",
            str(tmp_path / "o"),
        ],
    ):
        proc = subprocess.run(
            argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120, check=False
        )
        assert proc.returncode == 2, proc.stderr
        line = _one_line(proc.stderr)
        assert "--bus kvaser:0: cannot open: interface 'kvaser' channel '0': the vendor library" in line

"""The multi-process lockstep over a second real interface: slcan adapters on pseudo-terminals.

GIVEN two SLCAN adapters (:mod:`hil.slcan_device`) whose CAN side is one python-can virtual channel, the plant
on that channel in this process, the flight executable ``python -m firmware_py --clock sync`` and the safety
node as their own processes, each opening its adapter through python-can's ``slcan`` interface from a
``--bus-config`` file (as a bench would open a CANable), WHEN the plant runs 60 s of ``hil_short_argo``,
THEN every SYNC is answered by both nodes over the serial links, the firmware flies the vehicle (it dives
under its commands), and SIGTERM stops the firmware with exit 0.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import can

from firmware_py.core.mission import load_mission
from hil.harness import Harness, RunConfig
from hil.slcan_device import SlcanDevice, open_pty
from protocol.enums import DuvMode

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "hil_short_argo.toml")


def _ini(path: Path, tty: str) -> str:
    path.write_text(
        f"[default]\ninterface = slcan\nchannel = {tty}\nbitrate = 500000\nsleep_after_open = 0\n"
    )
    return str(path)


def test_plant_firmware_and_safety_in_lockstep_over_slcan(tmp_path: Path) -> None:
    channel = f"slcan-run-{os.getpid()}"
    devices = []
    far_buses = []
    ttys = []
    for _ in range(2):
        master, tty = open_pty()
        far = can.Bus(interface="virtual", channel=channel)
        devices.append(SlcanDevice(master, far).start())
        far_buses.append(far)
        ttys.append(tty)
    env = dict(os.environ, HOME=str(tmp_path))
    fw = subprocess.Popen(
        [
            # the executable waits for the operator by default (docs/firmware.md, "Arming"); unattended here
            *(
                sys.executable,
                "-m",
                "firmware_py",
                "--mission",
                MISSION,
                "--clock",
                "sync",
                "--arm-at-start",
                "auto",
            ),
            *("--bus-config", _ini(tmp_path / "fw.ini", ttys[0]), "--log-dir", str(tmp_path / "log")),
        ],
        cwd=ROOT,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    safety = subprocess.Popen(
        [sys.executable, "-m", "tools", "hil", "safety", "--bus-config", _ini(tmp_path / "s.ini", ttys[1])],
        cwd=ROOT,
        env=env,
        stderr=subprocess.DEVNULL,
    )
    h = Harness(
        RunConfig(
            mission=load_mission(MISSION), topology="plant", bus=f"virtual:{channel}", max_duration_s=60.0
        )
    )
    try:
        t0 = time.monotonic()
        h.run()
        wall = time.monotonic() - t0
    finally:
        h.close()
        fw.send_signal(signal.SIGTERM)
        safety.terminate()
        _, fw_err = fw.communicate(timeout=20)
        safety.wait(timeout=20)
        for dev in devices:
            dev.stop()
        for bus in far_buses:
            bus.shutdown()
    assert h.plant.t_s >= 59.9 and h.plant_node.fw_done_step == h.step_index  # every SYNC answered
    assert h.plant_node.safety_done_step == h.step_index
    assert DuvMode.ARGO_DESCENT.name in {m["mode"] for m in h.modes}, h.modes
    assert h.plant.truth.z_m > 3.0  # it dove: the firmware's commands reached the buoyancy engine
    assert all(d.errors == 0 for d in devices) and all(d.to_host > 1000 and d.to_bus > 500 for d in devices)
    assert fw.returncode == 0, fw_err[-2000:]
    assert "stopped by signal 15" in fw_err
    print(f"60 s simulated over slcan in {wall:.1f} s of wall time")

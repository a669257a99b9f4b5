"""`duv hil firmware --mavlink`: the firmware as its own node, on a bus, with its MAVLink endpoint on UDP.

The plant runs the lockstep here; the firmware and safety nodes serve in threads on python-can's virtual bus
(which is thread-safe, as a process on socketcan would be), and a ground station listens on 127.0.0.1.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission
from firmware_py.udp_link import open_udp_link
from hil.harness import Harness, RunConfig
from hil.node_process import run_firmware, run_safety
from protocol.enums import DuvMode
from tools.cli import main
from tools.gcs.station import GroundStation
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "hil_short_argo.toml")


def test_firmware_node_process_serves_mavlink_to_a_ground_station() -> None:
    gcs_link = open_udp_link("udp:127.0.0.1:0")
    port = gcs_link.local_address[1]
    station = GroundStation(gcs_link)
    bus = "virtual:fw-mavlink-test"
    codes: dict[str, int] = {}

    def fw() -> None:
        codes["fw"] = run_firmware(bus, MISSION, idle_timeout_s=2.0, mavlink=f"udpout:127.0.0.1:{port}")

    def safety() -> None:
        codes["safety"] = run_safety(bus, max_depth_m=4000.0, timeout_s=30.0, idle_timeout_s=2.0)

    threads = [threading.Thread(target=fw, daemon=True), threading.Thread(target=safety, daemon=True)]
    for t in threads:
        t.start()

    def listen(_h: Harness) -> None:
        station.poll()  # as a ground station would, while the vehicle runs (a socket buffer is finite)

    h = Harness(
        RunConfig(
            mission=load_mission(MISSION),
            topology="plant",
            bus=bus,
            max_duration_s=30.0,
            can_log=None,
            step_hooks=[listen],
        )
    )
    try:
        h.run()
    finally:
        h.close()
    for t in threads:
        t.join(timeout=20.0)
    assert codes == {"fw": 0, "safety": 0}
    station.poll()
    gcs_link.close()
    st = station.state
    # 30 s simulated: HEARTBEAT at 1 Hz on the firmware's (simulated) time, the mode it flies, its depth
    assert st.heartbeats >= 25
    assert 29.0 <= st.t_s <= 30.0
    assert st.mode_name in {m.name for m in DuvMode}
    assert st.depth_m == st.depth_m  # a number: GLOBAL_POSITION_INT arrived
    assert station.counters.seq_lost == 0


def test_key_without_mavlink_is_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["hil", "firmware", "--bus", "virtual:x", "--mission", MISSION, "--key", "k.key"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "--mavlink" in err


def test_bad_mavlink_endpoint_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="udpout:HOST:PORT"):
        open_udp_link("tcp:127.0.0.1:5760", "--mavlink")

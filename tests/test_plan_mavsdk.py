"""Our QGroundControl ``.plan`` files read by MAVSDK's own QGC importer (issue 29 item 8, "a .plan file
written by us parsed as QGC's schema documents it", by a tool nobody here wrote).

QGroundControl itself is not installed and PyPI offers no validator of QGC's documented plan schema (looked
up: none). MAVSDK (``pip install mavsdk``; its C++ core ships inside the wheel) has
``MissionRaw.import_qgroundcontrol_mission``, QGC's plan format as the Dronecode SDK reads it. Pins: for every
stock mission, ``duv mission export --format plan`` is imported by MAVSDK item for item equal (command,
frame, params, x/y, z; float32) to the items the vehicle serves. MAVSDK's plugin needs a connected system, so
a MavlinkEndpoint runs on UDP beside it. Skipped without mavsdk.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission, mission_to_items, tidy_float32
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import open_udp_link
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tools.mission_convert import to_plan

mavsdk = pytest.importorskip("mavsdk.mavsdk")
ROOT = Path(__file__).resolve().parents[1]
MISSIONS = sorted((ROOT / "missions").glob("*.toml"))


@pytest.fixture(scope="module")
def mission_raw() -> object:
    import socket

    from mavsdk.component_type import ComponentType
    from mavsdk.plugins.mission_raw.mission_raw import MissionRaw

    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    fw = paper_flight_software()
    ep = MavlinkEndpoint(fw, open_udp_link(f"udpout:127.0.0.1:{port}", "--mavlink"), t_boot_s=0.0)
    stop = threading.Event()

    def loop() -> None:
        k = 0
        while not stop.is_set():
            t = k * 0.1
            feed_sensors(fw, t)
            fw.tick(t)
            ep.service(t)
            k += 1
            stop.wait(0.01)

    th = threading.Thread(target=loop, daemon=True)
    th.start()
    m = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    m.add_any_connection(f"udpin://127.0.0.1:{port}")
    system = m.first_autopilot(10.0)
    assert system is not None, "MAVSDK did not discover the endpoint"
    yield MissionRaw(system)
    stop.set()
    th.join(2.0)


def _f32(v: float) -> float:
    return tidy_float32(v) if v == v else v


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_mavsdk_imports_our_plan_item_for_item(mission_raw: object, path: Path, tmp_path: Path) -> None:
    try:
        mission = load_mission(path)
    except Exception:  # a fleet file, not a mission
        pytest.skip("not a single-vehicle mission")
    plan = tmp_path / "m.plan"
    import json

    plan.write_text(json.dumps(to_plan(mission)))
    got = mission_raw.import_qgroundcontrol_mission(str(plan)).mission_items  # type: ignore[attr-defined]
    want = mission_to_items(mission)
    assert len(got) == len(want)
    for i, (g, w) in enumerate(zip(got, want, strict=True)):
        assert (g.seq, g.command, g.frame, g.x, g.y) == (i, w.command, w.frame, w.x, w.y), i
        for a, b in ((g.param1, w.param1), (g.param2, w.param2), (g.param3, w.param3), (g.param4, w.param4)):
            assert (a != a and b != b) or _f32(a) == pytest.approx(_f32(b), rel=1e-6, abs=1e-6), (i, a, b)
        assert _f32(g.z) == pytest.approx(_f32(w.z), rel=1e-6, abs=1e-6), i

"""A live fleet: every vehicle on its own system id through one hub to one ground station, which commands one.

GIVEN MAVProxy headless on 127.0.0.1:PORT with target system 2 and ``repeat add 1 long DO_SET_MODE 1 4``
(ARGO_ASCENT), WHEN ``run_fleet`` runs the two vehicles of network_trial_short (worker processes, 150 s
simulated, paced at 20 x) with ``mavlink=udpout:127.0.0.1:PORT``, THEN MAVProxy detects both vehicles (1:1
and 2:1) and holds HEARTBEATs of both in its tlog; vehicle 2 accepts the mode change and turns to ARGO_ASCENT,
vehicle 1 hears the command too but leaves it to vehicle 2 (not addressed to it) and flies on.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from hil.fleet import load_fleet
from protocol.enums import DuvMode
from tests.helpers.mavproxy import start_mavproxy, vehicle_messages
from tools.run_fleet import run_fleet

ROOT = Path(__file__).resolve().parents[1]
FLEET = str(ROOT / "missions" / "network_trial_short.toml")

pytestmark = pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed")


def test_one_ground_station_sees_both_vehicles_live_and_commands_one(tmp_path: Path) -> None:
    ascent = int(DuvMode.ARGO_ASCENT)
    repeats = f"--cmd=repeat add 1 long DO_SET_MODE 1 {ascent}"
    with start_mavproxy(tmp_path, "misc,cmdlong", "--target-system=2", repeats) as gcs:
        meta = run_fleet(
            load_fleet(FLEET),
            tmp_path / "run",
            max_duration_s=150.0,
            workers=2,
            quiet=True,
            mavlink=gcs.url,
            speed=20.0,
        )
    text = gcs.text()
    assert "Detected vehicle 1:1" in text and "Detected vehicle 2:1" in text, text[-2000:]
    hbs = {s: vehicle_messages(gcs.tlog, s).get("HEARTBEAT", []) for s in (1, 2)}
    assert len(hbs.get(1, [])) >= 5 and len(hbs.get(2, [])) >= 5
    assert meta["live"]["vehicles"] == 2 and meta["live"]["to_vehicles"] > 0
    v = {s["system_id"]: s for s in meta["vehicles"]}
    assert v[2]["live"]["cmds_accepted"] >= 1
    assert "ARGO_ASCENT" in {m["mode"] for m in v[2]["modes"]}
    assert any(hb.custom_mode == int(DuvMode.ARGO_DESCENT) for hb in hbs[1])
    assert v[1]["live"]["cmds_accepted"] == 0 and v[1]["live"]["rx_not_for_us"] >= 1
    assert "ARGO_ASCENT" not in {m["mode"] for m in v[1]["modes"]}

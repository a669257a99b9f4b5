"""MAVProxy 1.8.75 (nobody here wrote it) against the vehicle's mission protocol: ``wp list``, ``wp load``.

GIVEN ``duv run missions/hil_short_argo.toml --mavlink udpout:127.0.0.1:PORT --speed 5`` (armed, diving) and
MAVProxy headless with its ``wp`` module, repeating ``wp list`` every 3 s and ``wp load FILE`` (our waypoint
file of missions/shallow_yo.toml, ``duv mission export --format waypoints``) every 8 s, THEN MAVProxy first
downloads the mission flying (3 items), its upload is ACCEPTED and staged (the vehicle is armed and
submerged: it flies at the next surfacing), the next ``wp list`` downloads the staged plan, and the file
MAVProxy saves of it (``way.txt``, written by pymavlink's mavwp) imports to the very legs of shallow_yo.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission, mission_to_items, tidy_items
from tests.helpers.mavproxy import duv_run_argv, start_mavproxy, vehicle, vehicle_messages, wait_until
from tests.helpers.mission_compare import same
from tools.mission_convert import load_plan_file, to_waypoints

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed"),
]


def _uploaded_and_saved(text: str) -> bool:
    return "flies at the surfacing" in text and "Saved 4 waypoints" in text


def test_mavproxy_wp_list_and_wp_load_round_trip(tmp_path: Path) -> None:
    new = load_mission(ROOT / "missions" / "shallow_yo.toml")
    wpfile = tmp_path / "shallow.waypoints"
    wpfile.write_text(to_waypoints(new), encoding="utf-8")
    repeats = f"--cmd=repeat add 3 wp list;repeat add 8 wp load {wpfile}"
    with start_mavproxy(tmp_path, "wp,misc", repeats) as gcs:
        run = duv_run_argv(ROOT / "missions" / "hil_short_argo.toml", tmp_path / "run", gcs.url, 5)
        with vehicle(run):
            wait_until(lambda: _uploaded_and_saved(gcs.text()), 120.0)
    text = gcs.text()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    assert "Requesting 3 waypoints" in text, text[-3000:]  # the mission flying ...
    assert text.index("Requesting 3 waypoints") < text.index("flies at the surfacing")  # ... before ours
    assert "Got MISSION_ACK: TYPE_MISSION: ACCEPTED" in text
    assert "staged: flies at the surfacing" in text  # armed and submerged: staged, not swapped
    seen = vehicle_messages(gcs.tlog)
    assert any(a.type == 0 and a.mission_type == 0 for a in seen["MISSION_ACK"])
    staged = [m for m in seen["MISSION_ITEM_INT"] if m.seq < 4]
    want = tidy_items(mission_to_items(new))
    for it in staged[-4:]:
        w = want[it.seq]
        assert (it.command, it.frame) == (w.command, w.frame)
    # MAVProxy's own save of the downloaded plan imports to shallow_yo's legs
    back = load_plan_file(tmp_path / "way.txt")
    assert same(back.legs, new.legs, rel=1e-6) and back.limits == new.limits

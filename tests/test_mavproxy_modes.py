"""Interop: MAVProxy 1.8.75 with tools/mavproxy_duv.py names our modes, sets them by name, reads our dialect.

GIVEN the paper mission's flight software (force-armed) behind the MAVLink endpoint on a UdpLink, stepped in
simulated time, and MAVProxy headless (modules misc, mode, fence) with ``module load tools.mavproxy_duv``,
repeating ``mode ARGO_ASCENT`` every 7 s, ``mode ARGO_DESCENT`` every 11 s and ``status DUV_MODE_DETAIL``
every 3 s, WHEN the module has learnt the modes (AVAILABLE_MODES) and the test starts the mission right after
an ascent request (so the dive lasts until the next one), THEN MAVProxy's console announces "Mode SURFACE",
"Mode ARGO_DESCENT", "Mode ARGO_ASCENT" and SURFACE again (the operator's ascent ends there, not in SAFE),
never ArduSub's ACRO / ALT_HOLD / GUIDED nor "Mode(n)" once the names are learnt; its ``mode NAME``
commands carry our numbers (DO_SET_MODE p2 = 4 and 2) and the ascent is ACCEPTED; ``status`` prints
DUV_MODE_DETAIL by name; a 54-character STATUSTEXT (two chunks) shows whole; it never says "fence breach".
Without the module the same MAVProxy announces "Mode(1)" and prints no DUV_MODE_DETAIL (the second test;
with the GEOFENCE health bit clear it says "fence breach", as the issue saw). Bounded at 60 s of wall time
each.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from typing import Any

import pytest

import protocol.mavlink as pm
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import UdpLink
from protocol.enums import DuvMode, Severity
from tests.helpers.mavlink_bench import MISSION, feed_sensors
from tests.helpers.mavproxy import start_mavproxy, vehicle_messages

ROOT = Path(__file__).resolve().parents[1]
WALL_LIMIT_S = 60.0
DO_SET_MODE = 176
#: The text the issue saw cut at 50 characters (a current-estimate event's wording).
LONG_TEXT = "current estimate 0.07863 m/s north, 0.0756132 m/s east"

pytestmark = [
    pytest.mark.slow,  # an external ground-station process, up to WALL_LIMIT_S of wall time
    pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy is not installed"),
]


class _SpyLink:
    """A UdpLink whose received datagrams are also decoded here (to see MAVProxy's mode requests)."""

    def __init__(self, link: UdpLink) -> None:
        self.link = link
        self.mav = pm.new_mavlink(200, 1)
        self.out = pm.new_mavlink(200, 1)
        self.set_mode_targets: list[int] = []
        #: what the vehicle sent (MAVProxy's tlog is not reliably flushed when stopped on a loaded machine)
        self.sent: dict[str, list[Any]] = {}

    def recv(self) -> bytes | None:
        data = self.link.recv()
        if data is not None:
            msgs: list[Any] = pm.parse_bytes(self.mav, data)
            for m in msgs:
                if m.get_type() == "COMMAND_LONG" and m.command == DO_SET_MODE:
                    self.set_mode_targets.append(int(m.param2))
        return data

    def send(self, data: bytes) -> None:
        for m in pm.parse_bytes(self.out, data):
            if m.get_type() in ("COMMAND_ACK", "AVAILABLE_MODES", "CURRENT_MODE"):
                self.sent.setdefault(m.get_type(), []).append(m)
        self.link.send(data)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.link, name)


def _run(tmp_path: Path, modules: str, extra: str, with_mission: bool) -> tuple[str, _SpyLink, Any]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    fw = build_flight_software(load_mission(MISSION), auto_start=False)
    t_s = 0.0
    depth = 0.3
    started = False
    t_ascent = -1.0
    with start_mavproxy(tmp_path, modules, extra, env=env) as gcs, gcs.link() as udp:
        spy = _SpyLink(udp)
        endpoint = MavlinkEndpoint(fw, spy)
        fw.command_arm(0.0, force=True)  # the bench feeds no CTD: force past "CTD silent"
        for _ in gcs.rounds(WALL_LIMIT_S):
            for _ in range(10):  # one simulated second per round
                t_s = round(t_s + 0.1, 6)
                feed_sensors(fw, t_s, depth)
                fw.tick(t_s)
                n_req = len(spy.set_mode_targets)
                endpoint.service(t_s)
                asked_up = spy.set_mode_targets[n_req:].count(int(DuvMode.ARGO_ASCENT)) > 0
                text = gcs.text()
                if with_mission and not started and asked_up and "11 modes" in text:
                    started = True  # right after an ascent request: the dive lasts until the next one
                    assert fw.command_start_mission(t_s).name == "ACCEPTED"
                    endpoint.statustext(Severity.NOTICE, LONG_TEXT)  # 2 chunks: MAVProxy joins them
                    depth = 20.0
                if started and t_ascent < 0.0 and fw.mode is DuvMode.ARGO_ASCENT:
                    t_ascent = t_s
                if t_ascent >= 0.0 and t_s - t_ascent > 40.0:
                    depth = 0.3  # back at the surface after a visible ascent
            text = gcs.text()
            if not with_mission and "Mode(" in text and t_s > 60.0:  # several `status` rounds
                break
            i_up = text.find("Mode ARGO_ASCENT\n")
            back = t_ascent >= 0.0 and depth < 1.0 and i_up >= 0 and "Mode SURFACE\n" in text[i_up:]
            if back and int(DuvMode.ARGO_DESCENT) in spy.set_mode_targets and "DUV_MODE_DETAIL {" in text:
                break
        gcs.assert_running()
    return gcs.text(), spy, vehicle_messages(gcs.tlog)


def test_mavproxy_with_our_module_names_and_sets_our_modes(tmp_path: Path) -> None:
    repeats = (
        "module load tools.mavproxy_duv; repeat add 7 mode ARGO_ASCENT; repeat add 11 mode ARGO_DESCENT; "
        "repeat add 3 status DUV_MODE_DETAIL"
    )
    text, spy, seen = _run(tmp_path, "misc,mode,fence", f"--cmd={repeats}", with_mission=True)
    assert "Loaded module tools.mavproxy_duv" in text, text[-3000:]
    assert "11 modes: BOOT, SURFACE, ARGO_DESCENT" in text, text[-3000:]
    learnt = text[text.find("11 modes") :]
    i_down, i_up = learnt.find("Mode ARGO_DESCENT\n"), learnt.find("Mode ARGO_ASCENT\n")
    assert 0 <= learnt.find("Mode SURFACE\n") < i_down < i_up, text[-3000:]
    assert "Mode SURFACE\n" in learnt[i_up:], text[-3000:]  # the operator's ascent ends in SURFACE, not SAFE
    assert "Mode SAFE" not in learnt
    for ardusub in ("ACRO", "ALT_HOLD", "GUIDED"):
        assert ardusub not in text, text[-3000:]
    assert "Mode(" not in learnt  # before the module had the names: "Mode(1)", MAVProxy's own fallback
    assert "fence breach" not in text
    assert int(DuvMode.ARGO_ASCENT) in spy.set_mode_targets  # `mode ARGO_ASCENT` by name: our number
    assert int(DuvMode.ARGO_DESCENT) in spy.set_mode_targets
    acks = [(int(a.command), int(a.result)) for a in spy.sent.get("COMMAND_ACK", [])]
    assert (DO_SET_MODE, 0) in acks and (DO_SET_MODE, 2) in acks  # the ascent ACCEPTED, the descent DENIED
    assert "DUV_MODE_DETAIL {" in text and "UNKNOWN_58" not in text  # our dialect, by name
    assert f"AP: {LONG_TEXT}\n" in text  # the chunked STATUSTEXT, whole
    assert spy.sent.get("AVAILABLE_MODES") and spy.sent.get("CURRENT_MODE")
    assert seen.get("HEARTBEAT")  # and MAVProxy's own log holds the vehicle's stream


def test_mavproxy_without_the_module_has_no_names_for_us(tmp_path: Path) -> None:
    # the baseline the module fixes: MAV_TYPE_GENERIC has no pymavlink table (no ArduSub names either)
    text, _spy, seen = _run(
        tmp_path, "misc,fence", "--cmd=repeat add 1 status DUV_MODE_DETAIL", with_mission=False
    )
    assert "Mode(1)" in text and "ACRO" not in text, text[-3000:]
    assert "fence breach" not in text
    assert seen.get("HEARTBEAT") and "DUV_MODE_DETAIL {" not in text  # unknown to MAVProxy's own dialect

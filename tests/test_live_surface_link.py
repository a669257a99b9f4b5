"""``duv run --mavlink ... --link surface --loss P``: a live ground station sees the lossy surface link.

Pins: the vehicle's end of the live link (tools/gcs/live_surface.py) holds both directions while the hull is
submerged and delivers them at the surface within the budget (the uplink queue stands where the lockstep
path's ground-end queue stands); ``loss`` loses that share each way (seeded, counted); ``duv run``'s
LiveLink hook puts it in front of the endpoint for ``--link surface``; a re-tasking uploaded at a surfacing
through it (real UDP, MissionTransfer on the run's simulated clock) flies within the 120 s surface leg; a
bad ``--loss`` is one line and exit 2 before anything runs.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from firmware_py.udp_link import memory_link_pair
from tools.gcs.live_surface import LiveSurfaceLink
from tools.run_mission import run_mission
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]


def _frame(n: int) -> bytes:
    # a MAVLink 2 frame header's shape is enough for the classifier: STX, len, flags, seq, sys, comp, id(3)
    return bytes([0xFD, n, 0, 0, 1, 1, 0x2C, 0, 0]) + bytes(n) + b"\x00\x00"  # msg id 44: MISSION_COUNT


def test_both_directions_wait_for_the_surface_and_lose_their_share() -> None:
    clock = [0.0]
    up = [False]
    vehicle_udp, ground = memory_link_pair(1 << 16)
    link = LiveSurfaceLink(vehicle_udp, lambda: up[0], lambda: clock[0], loss=0.3, seed=7)
    sent_down = sent_up = 0
    got_down = got_up = 0
    for k in range(3000):
        clock[0] = k * 0.1
        up[0] = (k // 500) % 2 == 1  # 50 s down, 50 s up
        if k % 10 == 0:  # one frame each way per second, different payloads (none superseded)
            link.send(_frame(4 + k % 7) + bytes([k % 251]))
            ground.send(_frame(4 + k % 5) + bytes([k % 241]))
            sent_down += 1
            sent_up += 1
        link.pump()
        d = link.recv()
        while d is not None:
            assert up[0], "an uplink datagram arrived while submerged"
            got_up += 1
            d = link.recv()
        d = ground.recv()
        while d is not None:
            assert up[0], "a downlink datagram arrived while submerged"
            got_down += 1
            d = ground.recv()
    st = link.stats()
    for got, sent, key in ((got_down, sent_down, "downlink"), (got_up, sent_up, "uplink")):
        lost = st[key]["lost"]  # type: ignore[index]
        assert got + lost + st[key]["pending"] + st[key]["superseded"] == sent, st  # type: ignore[index]
        assert 0.2 < lost / (got + lost) < 0.4, (key, lost, got)


def test_without_loss_nothing_is_lost() -> None:
    clock = [0.0]
    vehicle_udp, ground = memory_link_pair(1 << 16)
    link = LiveSurfaceLink(vehicle_udp, lambda: True, lambda: clock[0], loss=0.0)
    ground.send(_frame(5))
    assert link.recv() is None  # the budget starts empty: bytes need time to cross
    clock[0] = 1.0
    assert link.recv() is not None and link.stats()["uplink"]["lost"] == 0  # type: ignore[index]


@pytest.mark.parametrize(("loss", "mavlink"), [(0.95, "udpout:127.0.0.1:14999"), (0.3, None), (-0.1, None)])
def test_bad_loss_is_refused_before_anything_runs(tmp_path: Path, loss: float, mavlink: str | None) -> None:
    out = tmp_path / "out"
    with pytest.raises(ConfigError) as exc:
        mission = str(ROOT / "missions" / "hil_short_argo.toml")
        run_mission(mission, out, loss=loss, mavlink=mavlink, quiet=True)
    assert exc.value.field == "--loss" or "--loss" in str(exc.value)
    assert not out.exists()


@pytest.mark.slow
def test_a_retasking_at_a_surfacing_over_the_live_lossy_link_flies_within_the_window() -> None:
    from tests.helpers.live_retask import live_retask

    r = live_retask(seed=1, loss=0.3)
    assert r.flying_s == r.flying_s and 0.0 < r.flying_s <= 120.0, r
    st = r.stats["model"]
    assert st["downlink"]["lost"] > 0 and st["uplink"]["lost"] > 0, st  # type: ignore[index]

"""Re-tasking over the live ``duv run --mavlink ... --link surface --loss P`` link, in simulated time.

``python -m tests.helpers.live_retask [LOSS] [SEEDS]``: for each seed, a Harness flies
missions/current_crossing.toml (an Argo profile to 100 m, then a 120 s surface leg) with ``duv run``'s own
live link hook (:class:`tools.run_mission.LiveLink`: the endpoint on real UDP, behind
:class:`tools.gcs.live_surface.LiveSurfaceLink`) and a ground station on a UDP socket running
:class:`tools.gcs.mission_client.MissionTransfer` (the code ``duv gcs mission upload`` runs), both on the
run's simulated clock. The operator starts the upload of missions/shallow_yo.toml as the vehicle surfaces
from the first profile (the first datagram after the dive). Measured from the surfacing: the new plan
flying (the swap) and the ground's MISSION_ACK. Prints one line per seed and the median and range.
"""

from __future__ import annotations

import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

import protocol.mavlink as pm
from firmware_py.core.mission import load_mission, mission_id_of, mission_to_items
from hil.harness import Harness, RunConfig
from protocol.enums import DuvMode
from tests.helpers.udp_ground import open_ground
from tools.gcs.mission_client import MissionTransfer
from tools.run_mission import LiveLink

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "current_crossing.toml"
NEW_MISSION = ROOT / "missions" / "shallow_yo.toml"


@dataclass
class LiveRetask:
    seed: int
    flying_s: float  # surfacing -> the new plan swapped in (NaN: not within the run)
    ack_s: float  # surfacing -> MISSION_ACK ACCEPTED at the ground (NaN: none)
    surface_s: (
        float  # surfacing -> the vehicle dives again (the old plan's next leg, or the new plan's first)
    )
    sent: int  # ground datagrams of the transfer
    stats: dict[str, object]


class _Ground:
    """pymavlink on a UDP socket, the vehicle's peer; driven by the run's step hook with simulated time."""

    def __init__(self, items: tuple[object, ...]) -> None:
        self.sock, self.port, self.mav = open_ground()
        self.addr: tuple[str, int] | None = None
        self.tr = MissionTransfer(self._send, self.mav, items, retries=10**6, attempts=10**6)  # type: ignore[arg-type]
        self.t_heard = -1.0

    def _send(self, msg: object) -> None:
        if self.addr is not None:
            self.sock.sendto(bytes(msg.pack(self.mav)), self.addr)  # type: ignore[attr-defined]

    def poll(self, t: float) -> bool:
        """Handle what arrived; True when something did."""
        got = False
        while True:
            try:
                data, addr = self.sock.recvfrom(65536)
            except BlockingIOError:
                return got
            self.addr = addr
            got = True
            self.t_heard = t
            for m in pm.parse_bytes(self.mav, data):
                if m.get_type() != "BAD_DATA" and self.tr.t_start_s == self.tr.t_start_s:
                    self.tr.handle(m, t)


def live_retask(seed: int, loss: float = 0.3) -> LiveRetask:
    mission = load_mission(MISSION)
    items = mission_to_items(load_mission(NEW_MISSION))
    new_id = mission_id_of(items)
    g = _Ground(items)
    box: dict[str, LiveLink] = {}
    mark = {"dived": False, "t_up": float("nan"), "t_fly": float("nan"), "t_down": float("nan")}

    def hook(h: Harness) -> None:  # after the exchange: the endpoint was serviced in the firmware's step
        fw = h.fw
        assert fw is not None
        t = float(h.plant.t_s)
        surf = bool(h.plant.truth.at_surface)
        if fw.estimator.nav.depth_m > 10.0:
            mark["dived"] = True  # the first profile is under way (the hull bobs at the surface before)
        if mark["dived"] and surf and mark["t_up"] != mark["t_up"]:
            mark["t_up"] = t  # the antenna is out (the hull bobs: the link model follows every wave)
        window_over = fw.mode is not DuvMode.SURFACE and fw.mode is not DuvMode.ARGO_ASCENT
        if mark["t_up"] == mark["t_up"] and mark["t_down"] != mark["t_down"] and window_over:
            mark["t_down"] = t  # the surface window is over: the next leg dives (old plan or new)
        heard = g.poll(t)
        if heard and mark["t_up"] == mark["t_up"] and g.tr.t_start_s != g.tr.t_start_s:
            g.tr.start(t)  # the operator sees the vehicle up again and uploads
        if g.tr.t_start_s == g.tr.t_start_s:
            g.tr.poll(t)
        if fw.mission_id == new_id and mark["t_fly"] != mark["t_fly"]:
            mark["t_fly"] = t

    h = Harness(RunConfig(mission=mission, seed=seed, max_duration_s=1500.0, step_hooks=[hook]))
    assert h.fw is not None
    box["live"] = LiveLink(h.fw, f"udpout:127.0.0.1:{g.port}", link="surface", loss=loss, seed=seed)
    box["live"].attach(h)
    try:
        h.run()
    finally:
        g.sock.close()
        if "live" in box:
            box["live"].close()
    t_up = mark["t_up"]
    tr = g.tr
    ack = tr.t_done_s - t_up if tr.done and tr.result == 0 else float("nan")
    stats = box["live"].stats() if "live" in box else {}
    return LiveRetask(seed, mark["t_fly"] - t_up, ack, mark["t_down"] - t_up, tr.sent, stats)


def main() -> None:
    loss = float(sys.argv[1]) if len(sys.argv) > 1 else 0.3
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    runs = []
    for s in range(1, seeds + 1):
        r = live_retask(s, loss)
        runs.append(r)
        print(
            f"seed {s:2d}: new plan flying {r.flying_s:6.1f} s after the surfacing, ACK {r.ack_s:6.1f} s, "
            f"dives again at {r.surface_s:6.1f} s, {r.sent} ground datagrams",
            flush=True,
        )
    fly = [r.flying_s for r in runs if r.flying_s == r.flying_s]
    ack = [r.ack_s for r in runs if r.ack_s == r.ack_s]
    window = sum(1 for r in runs if r.flying_s <= 120.0)
    print(
        f"loss {loss:.0%}, {len(runs)} seeds: flying within the 120 s surface leg in {window}; "
        f"median {statistics.median(fly):.1f} s "
        f"({min(fly):.1f}-{max(fly):.1f} s); ACK median {statistics.median(ack):.1f} s "
        f"({min(ack):.1f}-{max(ack):.1f} s)"
    )


if __name__ == "__main__":
    main()

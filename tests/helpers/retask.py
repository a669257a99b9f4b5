"""Re-tasking at a surfacing over the surface link model with loss, in simulated time (deterministic).

The paper mission flies (armed, started); the vehicle dives for ``dive_s`` with CTD samples every 2 s (the
link is down below 1 m: the samples queue up, as in a real dive), the ground starts uploading
``missions/shallow_yo.toml`` while the vehicle is still down, the operator calls it up, and we measure from
the moment the link comes up to the moment the new mission flies (``FlightSoftware.mission_id``). Both link
directions: :class:`~tools.gcs.linkmodel.SurfaceLink` (300 B/s, only at the surface) over a
:class:`~tools.gcs.lossy.LossyLink` dropping ``loss`` of the datagrams (seeded).

``python -m tests.helpers.retask`` prints the figures for seeds 1-20.
"""

from __future__ import annotations

import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

from firmware_py.core.mission import load_mission, mission_id_of, mission_to_items
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import Ground, feed_sensors, paper_flight_software
from tools.gcs.linkmodel import SurfaceLink
from tools.gcs.lossy import LossyLink
from tools.gcs.mission_client import MissionTransfer

ROOT = Path(__file__).resolve().parents[2]
NEW_MISSION = ROOT / "missions" / "shallow_yo.toml"
DT_S = 0.1


@dataclass
class Retask:
    """One re-tasking: seconds from link up to the new mission flying (NaN: not within ``max_s``)."""

    seconds: float
    #: seconds from link up to the MISSION_ACK at the ground (NaN: none)
    ack_seconds: float
    ground_messages: int
    result: int
    staged_before_surfacing: bool
    #: the vehicle's science waiting at the surfacing (the dive's CTD samples and events), bytes
    backlog_bytes: int = 0


def retask(
    seed: int, loss: float = 0.3, dive_s: float = 600.0, max_s: float = 900.0, priority: bool = True
) -> Retask:
    """One re-tasking (see the module docstring); ``priority`` False: the link model without its control
    class (the mission protocol queued behind the dive's science backlog, as before it existed)."""
    import tools.gcs.linkmodel as lm

    saved = (lm.CONTROL_MSG_IDS, lm.IDEMPOTENT_MSG_IDS)
    if not priority:  # the module's constants, swapped for this call only
        lm.__dict__.update(CONTROL_MSG_IDS=frozenset(), IDEMPOTENT_MSG_IDS=saved[1] - saved[0])
    try:
        return _retask(seed, loss, dive_s, max_s)
    finally:
        lm.__dict__.update(CONTROL_MSG_IDS=saved[0], IDEMPOTENT_MSG_IDS=saved[1])


def _retask(seed: int, loss: float, dive_s: float, max_s: float) -> Retask:
    fw = paper_flight_software()
    v_mem, g_mem = memory_link_pair(1 << 16)
    clock = [0.0]
    depth = [0.3]

    def up() -> bool:
        return depth[0] < 1.0

    def now() -> float:
        return clock[0]

    v_link = SurfaceLink(LossyLink(v_mem, loss, seed=seed), up, now)
    g_link = SurfaceLink(LossyLink(g_mem, loss, seed=seed + 1000), up, now)
    ep = MavlinkEndpoint(fw, v_link)
    ground = Ground(g_link, clock_s=clock)
    items = mission_to_items(load_mission(NEW_MISSION))
    new_id = mission_id_of(items)
    tr = MissionTransfer(ground.send, ground.mav, items, timeout_s=1.5, retries=10**6, attempts=10**6)
    k = 0

    def step() -> None:
        nonlocal k
        t = k * DT_S
        clock[0] = t
        feed_sensors(fw, t, depth[0])
        if k % 20 == 0:  # a CTD sample every 2 s
            si = fw.inputs
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5, 20.0, depth[0], t
        fw.tick(t)
        ep.service(t)
        for m in ground.poll():
            tr.handle(m, t)
        tr.poll(t)
        k += 1

    fw.command_arm(0.0, force=True)
    while k * DT_S < 2.0:
        step()
    fw.command_start_mission(k * DT_S)
    depth[0] = 30.0
    t_dive = k * DT_S
    started = False
    while k * DT_S < t_dive + dive_s:
        step()
        if not started and k * DT_S >= t_dive + 60.0:
            tr.start(k * DT_S)  # the operator uploads while the vehicle is still down
            started = True
    fw.command_set_mode(k * DT_S, DuvMode.ARGO_ASCENT)
    depth[0] = 0.3
    t_up = k * DT_S
    staged = fw.staged_mission_id == new_id
    backlog = sum(len(data) for _, data in v_link._science)
    while k * DT_S < t_up + max_s and fw.mission_id != new_id:
        step()
    took = k * DT_S - t_up if fw.mission_id == new_id else float("nan")
    while k * DT_S < t_up + max_s and not tr.done:
        step()
    ack = tr.t_done_s - t_up if tr.done and tr.result == 0 else float("nan")
    return Retask(took, ack, tr.sent, tr.result, staged, backlog)


def main() -> int:
    loss = float(sys.argv[1]) if len(sys.argv) > 1 else 0.3
    for priority in (True, False):
        runs = [retask(seed, loss, priority=priority) for seed in range(1, 21)]
        secs = sorted(r.seconds for r in runs)
        acks = sorted(r.ack_seconds for r in runs)
        print(
            f"loss {loss:.0%}, control class {'on' if priority else 'off'}, 20 seeds: new mission flying "
            f"{statistics.median(secs):.1f} s after the link came up "
            f"(min {secs[0]:.1f}, max {secs[-1]:.1f}); "
            f"MISSION_ACK at the ground median {statistics.median(acks):.1f} s (max {acks[-1]:.1f})"
        )
        print("  seconds:", " ".join(f"{s:.1f}" for s in secs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

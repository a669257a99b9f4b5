"""Command answers at each surfacing over the live ``--link surface``, with and without replies first out.

``python -m tests.helpers.ack_surface [MISSION] [LOSS] [SEED]`` (default missions/current_crossing.toml, 0,
0): a Harness flies the mission with ``duv run``'s own live link hook (:class:`tools.run_mission.LiveLink`:
the endpoint on real UDP on 127.0.0.1 behind :class:`tools.gcs.live_surface.LiveSurfaceLink`), once with the
link model as it is and once with the direct replies (:data:`tools.gcs.linkmodel.REPLY_MSG_IDS`) back in
the science FIFO, as before. A ground station on a UDP socket (our dialect, on the run's simulated clock)
hears the vehicle again after at least 30 s of silence (a surfacing) and at once sends, as a ground station
connecting would: REQUEST_MESSAGE AUTOPILOT_VERSION (COMMAND_LONG, accepted: COMMAND_ACK then the
message), DO_SET_MODE SURFACE (the mode the vehicle is in: refused, the flight unchanged), a
PARAM_REQUEST_READ of FS_LINK_TO_S, and a mission download (MISSION_REQUEST_LIST -> every item, the code
of ``duv gcs mission download``). Each is sent once (the download retries as it always does); printed:
seconds from the send to each answer at the ground (``-``: none before the run ended), and how long the
vehicle was heard in that surfacing.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.mission import load_mission
from hil.harness import Harness, RunConfig
from protocol.enums import DuvMode
from tests.helpers.udp_ground import open_ground
from tools.gcs.mission_client import MissionTransfer

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "current_crossing.toml"
SILENCE_S = 30.0
_mod = pm.mavlink_module()
#: what each surfacing's requests are answered by (the column names)
ANSWERS = ("ACK_VERSION", "AUTOPILOT_VERSION", "ACK_SET_MODE", "PARAM_VALUE", "MISSION_DOWNLOAD")


@dataclass
class Surfacing:
    """One surfacing: when the ground heard the vehicle again, and each answer's arrival (NaN: none)."""

    t_heard: float
    t_last: float = math.nan  # the last datagram heard before the next silence
    answers: dict[str, float] = field(default_factory=lambda: dict.fromkeys(ANSWERS, math.nan))


class _Ground:
    def __init__(self) -> None:
        self.sock, self.port, self.mav = open_ground()
        self.addr: tuple[str, int] | None = None
        self.t_heard = -math.inf
        self.surfacings: list[Surfacing] = []
        self.dl: MissionTransfer | None = None

    def _send(self, msg: Any) -> None:
        if self.addr is not None:
            self.sock.sendto(bytes(msg.pack(self.mav)), self.addr)

    def _ask(self, t: float) -> None:
        cmd = self.mav.command_long_encode
        self._send(
            cmd(
                1,
                1,
                int(_mod.MAV_CMD_REQUEST_MESSAGE),
                0,
                int(_mod.MAVLINK_MSG_ID_AUTOPILOT_VERSION),
                0,
                0,
                0,
                0,
                0,
                0,
            )
        )
        custom = float(_mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
        self._send(cmd(1, 1, int(_mod.MAV_CMD_DO_SET_MODE), 0, custom, float(DuvMode.SURFACE), 0, 0, 0, 0, 0))
        self._send(self.mav.param_request_read_encode(1, 1, b"FS_LINK_TO_S", -1))
        self.dl = MissionTransfer(self._send, self.mav, None)
        self.dl.start(t)

    def poll(self, t: float) -> None:
        while True:
            try:
                data, addr = self.sock.recvfrom(65536)
            except BlockingIOError:
                break
            self.addr = addr
            if t - self.t_heard >= SILENCE_S and self.t_heard > -math.inf:
                self.surfacings.append(Surfacing(t))
                self._ask(t)
            self.t_heard = t
            if self.surfacings:
                self.surfacings[-1].t_last = t
            for m in pm.parse_bytes(self.mav, data):
                self._handle(t, m)
        if self.dl is not None:
            self.dl.poll(t)  # (a no-op once done)
            if self.dl.done and self.dl.result == 0:  # this surfacing's download (each has its own)
                self.surfacings[-1].answers["MISSION_DOWNLOAD"] = self.dl.t_done_s

    def _mark(self, name: str, t: float) -> None:
        # the oldest surfacing still waiting for this answer: the link keeps the vehicle's order, so a late
        # answer belongs to the oldest request (it may come a surfacing or more later)
        for s in self.surfacings:
            if math.isnan(s.answers[name]):
                s.answers[name] = t
                return

    def _handle(self, t: float, m: Any) -> None:
        kind = m.get_type()
        if not self.surfacings or kind == "BAD_DATA":
            return
        if kind == "COMMAND_ACK" and int(m.command) == int(_mod.MAV_CMD_REQUEST_MESSAGE):
            self._mark("ACK_VERSION", t)
        elif kind == "COMMAND_ACK" and int(m.command) == int(_mod.MAV_CMD_DO_SET_MODE):
            self._mark("ACK_SET_MODE", t)
        elif kind == "AUTOPILOT_VERSION":
            self._mark("AUTOPILOT_VERSION", t)
        elif kind == "PARAM_VALUE" and str(m.param_id) == "FS_LINK_TO_S":
            self._mark("PARAM_VALUE", t)
        if self.dl is not None and not self.dl.done:
            self.dl.handle(m, t)


def ack_surface(
    mission: Path = MISSION, loss: float = 0.0, seed: int = 0, replies_first: bool = True
) -> list[Surfacing]:
    """One flight (see the module docstring); ``replies_first`` False: the replies in the science FIFO."""
    import tools.gcs.linkmodel as lm

    saved = (lm.CONTROL_MSG_IDS, lm.IDEMPOTENT_MSG_IDS)
    if not replies_first:  # as before: science, and only the log list's replies idempotent
        old_idem = saved[1] - (
            lm.REPLY_MSG_IDS - {int(_mod.MAVLINK_MSG_ID_LOG_ENTRY), pm.MSG_ID_DUV_LOG_SUMMARY}
        )
        lm.__dict__.update(CONTROL_MSG_IDS=saved[0] - lm.REPLY_MSG_IDS, IDEMPOTENT_MSG_IDS=old_idem)
    try:
        return _fly(mission, loss, seed)
    finally:
        lm.__dict__.update(CONTROL_MSG_IDS=saved[0], IDEMPOTENT_MSG_IDS=saved[1])


def _fly(mission: Path, loss: float, seed: int) -> list[Surfacing]:
    from tools.run_mission import LiveLink

    g = _Ground()

    def hook(h: Harness) -> None:
        g.poll(float(h.plant.t_s))

    h = Harness(RunConfig(mission=load_mission(mission), seed=seed, step_hooks=[hook]))
    assert h.fw is not None
    live = LiveLink(h.fw, f"udpout:127.0.0.1:{g.port}", link="surface", loss=loss, seed=seed)
    live.attach(h)
    try:
        h.run()
    finally:
        g.sock.close()
        live.close()
    return g.surfacings


def main() -> None:
    mission = Path(sys.argv[1]) if len(sys.argv) > 1 else MISSION
    loss = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    for first in (False, True):
        print(
            f"{mission.name}, loss {loss:.0%}, seed {seed}, "
            f"replies {'first out' if first else 'in the science FIFO'}:"
        )
        print("  heard at   heard for  " + "  ".join(f"{a:>17}" for a in ANSWERS))
        for s in ack_surface(mission, loss, seed, first):
            cells = ["-" if math.isnan(v) else f"{v - s.t_heard:.1f}" for v in s.answers.values()]
            print(
                f"  {s.t_heard:8.1f} s {s.t_last - s.t_heard:7.1f} s  "
                + "  ".join(f"{c:>17}" for c in cells),
                flush=True,
            )


if __name__ == "__main__":
    main()

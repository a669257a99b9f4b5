"""A pymavlink ground station's log of one re-tasking at a surfacing over ``duv run``'s live lossy link.

``python -m tests.helpers.retask_log PORT PLAN [TIMEOUT_S]`` listens on udpin:127.0.0.1:PORT (start
``duv run MISSION --mavlink udpout:127.0.0.1:PORT --link surface --loss 0.3 --speed N`` beside it), and when
the vehicle is heard again after a dive (its time_boot jumps by over 60 s) uploads PLAN (a mission TOML) with
:class:`tools.gcs.mission_client.MissionTransfer` (the code of ``duv gcs mission upload``) on the wall clock.
It prints, stamped with the vehicle's time_boot, every mode change, STATUSTEXT, the mission protocol's frames,
MISSION_CURRENT and DUV_MISSION_STATE on change, and the distance to PLAN's first waypoint once a minute,
until the uploaded plan's last leg is reached or TIMEOUT_S of wall time pass. docs/gcs.md shows one log.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from pymavlink import mavutil

import protocol.mavlink as pm
from firmware_py.core.mission import GlideLeg, load_mission, mission_id_of, mission_to_items
from protocol.enums import DuvMode
from tools.gcs.mission_client import MissionTransfer


def main() -> int:
    port, plan = int(sys.argv[1]), sys.argv[2]
    timeout_s = float(sys.argv[3]) if len(sys.argv) > 3 else 900.0
    mission = load_mission(plan)
    items = mission_to_items(mission)
    new_id = mission_id_of(items)
    wp = next(
        (
            (leg.heading.waypoint_lat_deg, leg.heading.waypoint_lon_deg)
            for leg in mission.legs
            if isinstance(leg, GlideLeg) and leg.heading.has_waypoint
        ),
        None,
    )
    conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", dialect="common", source_system=255)
    conn.mav = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)  # our dialect (DUV_* by name)
    conn.mav.file = conn  # the connection writes what the codec sends
    conn.mav.robust_parsing = True
    tr = MissionTransfer(conn.mav.send, conn.mav, items, retries=10**6, attempts=10**6)
    t_boot = 0.0
    t_last = 0.0  # vehicle time of the last stamped message (boot): a long silence is a dive
    mode: DuvMode | None = None
    chunks: dict[int, list[str]] = {}
    last: dict[str, Any] = {}
    t_pos = -math.inf
    end = time.monotonic() + timeout_s

    def say(text: str) -> None:
        print(f"[{t_boot:8.1f} s] {text}", flush=True)

    while time.monotonic() < end:
        m = conn.recv_msg()
        now = time.monotonic()
        if tr.t_start_s == tr.t_start_s and not tr.done:
            tr.poll(now)
        if m is None:
            time.sleep(0.005)
            continue
        kind = m.get_type()
        if hasattr(m, "time_boot_ms"):
            t_boot = m.time_boot_ms / 1000.0
            if t_boot - t_last > 60.0 and tr.t_start_s != tr.t_start_s:
                say(f"ground: the vehicle is back after {t_boot - t_last:.0f} s silent (a dive)")
                say(f"ground: uploading {plan} ({len(items)} items, id {new_id:08x})")
                tr.start(now)
            t_last = t_boot
        if tr.t_start_s == tr.t_start_s:
            tr.handle(m, now)
        if kind in ("HEARTBEAT", "DUV_MODE_DETAIL"):
            v = int(m.custom_mode if kind == "HEARTBEAT" else m.mode)
            if 0 <= v < len(DuvMode) and DuvMode(v) is not mode:
                mode = DuvMode(v)
                say(f"mode {mode.name}")
        elif kind == "STATUSTEXT":  # MAVLink 2 chunks (id, chunk_seq) joined: the last chunk is short
            parts = chunks.setdefault(int(m.id), [])
            parts.append(str(m.text))
            if not m.id or len(m.text) < 50:
                say(f"STATUSTEXT {''.join(chunks.pop(int(m.id)))}")
        elif kind in ("MISSION_REQUEST_INT", "MISSION_ACK", "MISSION_ITEM_REACHED", "MISSION_COUNT"):
            say(f"{kind} {', '.join(f'{k}={getattr(m, k)}' for k in m.get_fieldnames()[:4])}")
        elif kind in ("MISSION_CURRENT", "DUV_MISSION_STATE"):
            key = (
                (m.seq, m.total, m.mission_state)
                if kind == "MISSION_CURRENT"
                else (m.running_id, m.staged_id, m.last_result)
            )
            if last.get(kind) != key:
                last[kind] = key
                if kind == "MISSION_CURRENT":
                    say(f"MISSION_CURRENT seq={m.seq} total={m.total} state={m.mission_state}")
                else:
                    say(f"DUV_MISSION_STATE running={m.running_id:08x} staged={m.staged_id:08x}")
        elif (
            kind == "GLOBAL_POSITION_INT" and wp is not None and t_boot - t_pos >= 60.0 and m.lat != 2**31 - 1
        ):
            t_pos = t_boot
            lat, lon = m.lat / 1e7, m.lon / 1e7
            dn = (wp[0] - lat) * 111_320.0
            de = (wp[1] - lon) * 111_320.0 * math.cos(math.radians(lat))
            dist, depth = math.hypot(dn, de), -m.relative_alt / 1000
            say(f"position {lat:.5f} N {lon:.5f} E, depth {depth:.0f} m, {dist:.0f} m to the waypoint")
        if tr.done and kind == "STATUSTEXT" and m.text.startswith("mission done"):
            break
    say(f"ground: transfer result {tr.result}, {tr.sent} datagrams sent")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""MAVProxy's log of one re-tasking at a surfacing over ``duv run``'s live lossy link, flown to its waypoint.

``python -m tests.helpers.retask_log [PORT] [SPEED] [TIMEOUT_S]`` (defaults 14744, 10, 900) starts

* MAVProxy 1.8.75 as the ground station (``python -m MAVProxy.mavproxy --master=udpin:127.0.0.1:PORT``, the
  ``wp`` and ``misc`` modules, ``module load tools.mavproxy_duv`` for our mode names and messages), its
  commands typed on its standard input as an operator would, and ``--out udpout:127.0.0.1:PORT+1`` handing
  every message it gets on to this helper, which stamps them with the vehicle's time_boot;
* ``duv run missions/current_crossing.toml --mavlink udpout:127.0.0.1:PORT --link surface --loss 0.3
  --speed SPEED`` (seed 0): two Argo profiles (the second gives the current estimate, 0.15 m/s east), then
  current_crossing's own glide leg, which the upload replaces.

When the vehicle is heard again after its second dive (time_boot jumps by over 60 s), the helper types
``wp load PLAN`` (PLAN: :data:`PLAN_TOML` as a waypoint file, ``duv mission export --format waypoints``) and
types it again every :data:`RETYPE_S` of wall time until MAVProxy prints ``Got MISSION_ACK``: MAVProxy sends
MISSION_COUNT and answers the vehicle's item requests, the vehicle repeats a lost request itself. It prints
MAVProxy's console lines (``mavproxy>``) and, from the stream MAVProxy hands on, every mode change,
STATUSTEXT, the mission protocol's frames, MISSION_CURRENT and DUV_MISSION_STATE on change, DUV_MODE_DETAIL's
``eta`` when it becomes 0 (the vehicle within the 50 m arrival radius), and the distance of each
GLOBAL_POSITION_INT to the plan's waypoint when it moved by 25 m, until ``mission done`` or TIMEOUT_S.
docs/gcs.md shows one log. The run's own checks fail (exit 1) by design: the re-tasked vehicle never flies
current_crossing's waypoint leg.
"""

from __future__ import annotations

import math
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.mission import GlideLeg, load_mission, mission_id_of, mission_to_items
from protocol.enums import DuvMode
from tests.helpers.mavproxy import stop
from tools.mission_convert import to_waypoints

ROOT = Path(__file__).resolve().parents[2]
#: Messages that are always the newest of their kind on the surface link: their time_boot is "now".
_NOW_KINDS = frozenset({"ATTITUDE", "GLOBAL_POSITION_INT", "DUV_MODE_DETAIL", "DUV_MISSION_STATE"})
#: Retype ``wp load`` this often [s of wall time] until the ACK (a MISSION_COUNT restarts a transfer, so not
#: more often than one transfer takes: 13-26 s simulated at 30 % loss, 1.3-2.6 s at --speed 10).
RETYPE_S = 4.0
#: The plan uploaded: one glide leg (20-80 m) to a waypoint ~90 m north and ~70 m east of where the second
#: profile surfaces (the navigator crabs it against the estimated current), then 60 s at the surface. The
#: surface link's queue is first in, first out behind the control frames (MISSION_ITEM_REACHED among them),
#: so the STATUSTEXTs that arrive are hours-old ones of earlier dives; the state snapshots are current.
PLAN_TOML = """\
name = "retask_wp"
description = "Re-tasking demo: yos to a waypoint ~110 m north-east of the second profile's surfacing"

[limits]
max_depth_m = 400.0
max_duration_s = 6000.0

[controller]
kind = "backstepping"

[[leg]]
kind = "glide"
pitch_down_deg = -25.0
pitch_up_deg = 25.0
waypoint = { lat_deg = 18.0009, lon_deg = 116.00406 }
top_m = 20.0
bottom_m = 80.0
speed_mps = 0.35
yo_count = 1
pitch_min_deg = 20.0
max_speed_mps = 0.4
on_unreachable = "continue"

[[leg]]
kind = "surface"
interval_s = 60.0
"""


def main() -> int:
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # stopped: still stop both processes (finally)
    port = int(sys.argv[1]) if len(sys.argv) > 1 else 14744
    speed = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    timeout_s = float(sys.argv[3]) if len(sys.argv) > 3 else 900.0
    tmp = Path(tempfile.mkdtemp(prefix="duv-retask-"))
    plan = tmp / "retask_wp.toml"
    plan.write_text(PLAN_TOML, encoding="utf-8")
    mission = load_mission(plan)
    wpfile = tmp / "retask_wp.waypoints"
    wpfile.write_text(to_waypoints(mission), encoding="utf-8")
    new_id = mission_id_of(mission_to_items(mission))
    leg = mission.legs[0]
    assert isinstance(leg, GlideLeg)
    wp = (leg.heading.waypoint_lat_deg, leg.heading.waypoint_lon_deg)

    tap = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tap.bind(("127.0.0.1", port + 1))
    tap.setblocking(False)
    mav = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)  # our dialect: DUV_* by name
    console = tmp / "mavproxy.out"
    mp_argv = [
        sys.executable, "-m", "MAVProxy.mavproxy", f"--master=udpin:127.0.0.1:{port}",
        f"--out=udpout:127.0.0.1:{port + 1}", "--default-modules=wp,misc",
        "--cmd=module load tools.mavproxy_duv", f"--logfile={tmp / 'mavproxy.tlog'}",
        f"--state-basedir={tmp}",
    ]  # fmt: skip
    run_argv = [
        sys.executable, "-m", "tools", "run", str(ROOT / "missions" / "current_crossing.toml"),
        "--out", str(tmp / "run"), "--quiet", "--mavlink", f"udpout:127.0.0.1:{port}",
        "--link", "surface", "--loss", "0.3", "--speed", f"{speed:g}", "--seed", "0",
    ]  # fmt: skip
    print(f"ground: {' '.join(mp_argv[1:])}", flush=True)
    print(f"vehicle: duv {' '.join(run_argv[3:])}", flush=True)
    with open(console, "w") as fh:
        gcs = subprocess.Popen(mp_argv, cwd=tmp, stdin=subprocess.PIPE, stdout=fh, stderr=subprocess.STDOUT)
        time.sleep(3.0)  # MAVProxy binds its port before the vehicle's first datagram
        vehicle = subprocess.Popen(run_argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            _log(gcs, vehicle, console, tap, mav, wpfile, new_id, wp, timeout_s)
        finally:
            stop(vehicle)
            stop(gcs)  # MAVProxy at its prompt may ignore SIGTERM: stop() kills it after 10 s
    return 0


def _log(
    gcs: subprocess.Popen[Any],
    vehicle: subprocess.Popen[Any],
    console: Path,
    tap: socket.socket,
    mav: Any,
    wpfile: Path,
    new_id: int,
    wp: tuple[float, float],
    timeout_s: float,
) -> None:
    t_boot = 0.0
    t_last = 0.0  # vehicle time of the last stamped message: a long silence is a dive
    dives = 0
    mode: DuvMode | None = None
    last: dict[str, Any] = {}
    out = open(console, errors="replace")  # noqa: SIM115 (read as MAVProxy writes it, closed below)
    pending = ""
    t_typed = -math.inf  # wall time of the last `wp load` typed (-inf: not yet; nan: ACKed, stop)
    pos_last = (math.nan, math.nan)
    end = time.monotonic() + timeout_s

    def say(text: str) -> None:
        print(f"[{t_boot:8.1f} s] {text}", flush=True)

    def type_cmd(cmd: str) -> None:
        assert gcs.stdin is not None
        gcs.stdin.write((cmd + "\n").encode())
        gcs.stdin.flush()
        say(f"operator types: {cmd}")

    done = False
    t_exit = math.inf  # wall time the run ended (mission done): what is on its way still comes for 2 s
    while time.monotonic() < min(end, t_exit + 2.0) and not done:
        if t_exit == math.inf and vehicle.poll() is not None:
            t_exit = time.monotonic()
            say(f"vehicle: duv run exited ({vehicle.returncode})")
        pending += out.read()
        *lines, pending = pending.split("\n")
        for line in lines:
            line = line.strip()
            # left out: MAVProxy's tlog-clock notes on the backlog, and "no link" every second while submerged
            if line and "Time has wrapped" not in line and line != "no link":
                say(f"mavproxy> {line}")
            if "Got MISSION_ACK: TYPE_MISSION: ACCEPTED" in line:
                t_typed = math.nan
        now = time.monotonic()
        if dives >= 2 and t_typed == t_typed and now - t_typed >= RETYPE_S:
            t_typed = now
            type_cmd(f"wp load {wpfile}")
        try:
            data = tap.recv(65536)
        except BlockingIOError:
            time.sleep(0.005)
            continue
        for m in pm.parse_bytes(mav, data):
            kind = m.get_type()
            if kind in _NOW_KINDS and m.time_boot_ms:
                # only state snapshots tell the time now: the burst after a surfacing also carries the dive's
                # queued CTD samples and events with their own (older) stamps
                t_boot = max(t_boot, m.time_boot_ms / 1000.0)
                if t_boot - t_last > 60.0:
                    dives += 1
                    say(f"ground: the vehicle is back after {t_boot - t_last:.0f} s silent (dive {dives})")
                    if dives == 2:
                        say(f"ground: uploading the plan ({wpfile.name}, id {new_id:08x})")
                t_last = t_boot
            if kind in ("HEARTBEAT", "DUV_MODE_DETAIL"):
                v = int(m.custom_mode if kind == "HEARTBEAT" else m.mode)
                if 0 <= v < len(DuvMode) and DuvMode(v) is not mode:
                    mode = DuvMode(v)
                    say(f"mode {mode.name}")
                if kind == "DUV_MODE_DETAIL":
                    arrived = m.eta == 0.0
                    if last.get("eta0") != arrived:
                        last["eta0"] = arrived
                        if arrived:
                            say("DUV_MODE_DETAIL eta=0 (within the arrival radius)")
            elif kind == "STATUSTEXT":  # MAVProxy's console prints it ("AP: ..."), stamped as it comes
                if m.text.startswith("mission done"):
                    done = True
            elif kind in ("MISSION_ACK", "MISSION_ITEM_REACHED", "MISSION_COUNT"):
                say(f"{kind} {', '.join(f'{k}={getattr(m, k)}' for k in m.get_fieldnames()[:4])}")
            elif kind == "MISSION_CURRENT":
                key = (m.seq, m.total, m.mission_state)
                if last.get(kind) != key:
                    last[kind] = key
                    say(f"MISSION_CURRENT seq={m.seq} total={m.total} state={m.mission_state}")
            elif kind == "DUV_MISSION_STATE":
                key = (m.running_id, m.staged_id, m.leg_index)
                if last.get(kind) != key:
                    last[kind] = key
                    say(
                        f"DUV_MISSION_STATE running={m.running_id:08x} staged={m.staged_id:08x} "
                        f"leg_index={m.leg_index}"
                    )
            elif kind == "GLOBAL_POSITION_INT" and m.lat != 2**31 - 1:
                lat, lon = m.lat / 1e7, m.lon / 1e7
                moved = 111_320.0 * math.hypot(lat - pos_last[0], (lon - pos_last[1]) * math.cos(0.314))
                if not moved < 25.0:
                    pos_last = (lat, lon)
                    dn = (wp[0] - lat) * 111_320.0
                    de = (wp[1] - lon) * 111_320.0 * math.cos(math.radians(lat))
                    depth = -m.relative_alt / 1000
                    say(
                        f"position {lat:.5f} N {lon:.5f} E, depth {depth:.0f} m, "
                        f"{math.hypot(dn, de):.0f} m to the waypoint"
                    )
    out.close()


if __name__ == "__main__":
    raise SystemExit(main())

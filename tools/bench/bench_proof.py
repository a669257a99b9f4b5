"""Issue 28's bench proof: what the flight executable does on an emulated slcan adapter, counted on the bus.

Two runs, each on the project's emulated SLCAN adapter (:mod:`hil.slcan_device`: a pseudo-terminal that
python-can's own ``slcan`` driver opens, ``--bus slcan:/dev/pts/N@500000``):

``alone``
    ``python -m firmware_py --mission MISSION --bus slcan:/dev/pts/N@500000`` by itself (its default: boots
    disarmed and waits for the operator) for ``--minutes`` of real time, its MAVLink sent to this script. A
    listener on the adapter's far side decodes every frame with cantools against protocol/duv.dbc and counts
    actuator-enable frames (ENABLE = 1 in BUOYANCY_CMD, SHIFTER_CMD, ROTATOR_CMD) and drop-weight commands
    (DROP_WEIGHT_CMD and SAFETY_DROP_WEIGHT_CMD, and those with RELEASE = 1). Every ``--arm-every`` seconds
    the script asks the vehicle to arm (MAV_CMD_COMPONENT_ARM_DISARM, param1 = 1, not forced) as a ground
    station would; each answer must be DENIED with its "PreArm: ..." STATUSTEXTs, and no HEARTBEAT may carry
    MAV_MODE_FLAG_SAFETY_ARMED. Exit 0 when every count is as required, 1 otherwise.

``mixed``
    The flight executable (``--clock sync``), the safety node and the stand-in buoyancy node
    (``duv hil node buoyancy``) each on its own emulated adapter, the plant (what ``duv hil plant --real
    buoyancy`` runs: :class:`hil.harness.Harness` with ``real_nodes={"BUOYANCY"}``) on the adapters' far side.
    The plant is paced to the wall clock until the ground station has armed the vehicle (``--arm gcs``: ``duv
    gcs cmd arm``; ``--arm mavproxy``: MAVProxy's ``arm throttle``) and ``duv can check`` (listen-only, on a
    fourth adapter) has listened for ``--check-seconds``; then it runs as fast as the nodes answer until the
    mission is over. Arming starts the mission (the core starts it at the surface once armed). Exit 0 when the
    arm was accepted and the mission flew to the end.

``python -m tools.bench.bench_proof alone --minutes 10 --out DIR`` / ``... mixed --arm gcs --out DIR``; the
figures go to stdout and ``DIR/summary.json`` (DIR follows the output-directory rule, tools/output_dir.py).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import can
import cantools

from hil.slcan_device import SlcanDevice, open_pty

ROOT = Path(__file__).resolve().parents[2]
DBC_PATH = ROOT / "protocol" / "duv.dbc"
DEFAULT_MISSION = "missions/argo_shallow.toml"
ARM_DISARM = 400  # MAV_CMD_COMPONENT_ARM_DISARM
MAV_MODE_FLAG_SAFETY_ARMED = 128
MAV_RESULT_ACCEPTED = 0
#: The longest the executable may take to put its first frame on the bus [s].
STARTUP_S = 120.0
ENABLE_FRAMES = ("BUOYANCY_CMD", "SHIFTER_CMD", "ROTATOR_CMD")
DROP_FRAMES = ("DROP_WEIGHT_CMD", "SAFETY_DROP_WEIGHT_CMD")


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 nothing is bound to right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class BusCounts:
    """What a listener on the bus saw, decoded against the DBC."""

    frames: int = 0
    by_name: dict[str, int] = field(default_factory=dict)
    enable_frames: dict[str, int] = field(default_factory=lambda: dict.fromkeys(ENABLE_FRAMES, 0))
    drop_weight_cmds: dict[str, int] = field(default_factory=lambda: dict.fromkeys(DROP_FRAMES, 0))
    release_frames: int = 0
    undecodable: int = 0

    def take(self, db: Any, msg: can.Message) -> None:
        """Count one frame; an ENABLE or RELEASE that does not decode counts as set (the unsafe reading)."""
        self.frames += 1
        try:
            spec = db.get_message_by_frame_id(msg.arbitration_id)
        except KeyError:
            self.by_name["unknown"] = self.by_name.get("unknown", 0) + 1
            return
        name = spec.name
        self.by_name[name] = self.by_name.get(name, 0) + 1
        if name not in ENABLE_FRAMES and name not in DROP_FRAMES:
            return
        try:
            sig = spec.decode(bytes(msg.data), decode_choices=False, scaling=False)
        except Exception:  # a frame the DBC cannot read: count it against the vehicle
            self.undecodable += 1
            sig = {"ENABLE": 1, "RELEASE": 1}
        if name in ENABLE_FRAMES and int(sig.get("ENABLE", 1)) != 0:
            self.enable_frames[name] += 1
        if name in DROP_FRAMES:
            self.drop_weight_cmds[name] += 1
            if int(sig.get("RELEASE", 1)) != 0:
                self.release_frames += 1


@dataclass
class LinkSeen:
    """What the ground side heard over MAVLink."""

    heartbeats: int = 0
    armed_heartbeats: int = 0
    arm_requests: int = 0
    arm_answers: dict[str, int] = field(default_factory=dict)
    prearm_texts: dict[str, int] = field(default_factory=dict)
    other_texts: dict[str, int] = field(default_factory=dict)
    _chunks: dict[int, str] = field(default_factory=dict, repr=False)

    def take(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "HEARTBEAT" and msg.get_srcSystem() == 1:
            self.heartbeats += 1
            if msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED:
                self.armed_heartbeats += 1
        elif kind == "STATUSTEXT":
            text = str(msg.text).rstrip("\x00")
            chunk_id = int(getattr(msg, "id", 0) or 0)
            if chunk_id:  # MAVLink 2 chunks of a longer text: whole once a chunk is short of 50 characters
                text = self._chunks.pop(chunk_id, "") + text
                if len(str(msg.text).rstrip("\x00")) >= 50:
                    self._chunks[chunk_id] = text
                    return
            bucket = self.prearm_texts if text.startswith("PreArm:") else self.other_texts
            bucket[text] = bucket.get(text, 0) + 1
        elif kind == "COMMAND_ACK" and msg.command == ARM_DISARM:
            key = "ACCEPTED" if msg.result == MAV_RESULT_ACCEPTED else f"result {msg.result}"
            if msg.result == 2:
                key = "DENIED"
            self.arm_answers[key] = self.arm_answers.get(key, 0) + 1


def _adapter(channel: str) -> tuple[SlcanDevice, can.BusABC, str]:
    master, tty = open_pty()
    far = can.Bus(interface="virtual", channel=channel)
    return SlcanDevice(master, far).start(), far, tty


def run_alone(mission: str, seconds: float, arm_every_s: float, out: Path) -> dict[str, Any]:
    """The flight executable alone on one emulated adapter for ``seconds`` of wall time."""
    from pymavlink import mavutil

    channel = f"bench-proof-{os.getpid()}"
    dev, far, tty = _adapter(channel)
    listener = can.Bus(interface="virtual", channel=channel)
    db = cantools.database.load_file(str(DBC_PATH))
    port = free_udp_port()
    mav = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, dialect="common")
    counts, link = BusCounts(), LinkSeen()
    err_path = out / "firmware.stderr"
    argv = [
        *(sys.executable, "-m", "firmware_py", "--mission", mission, "--bus", f"slcan:{tty}@500000"),
        *("--mavlink", f"udpout:127.0.0.1:{port}", "--log-dir", str(out / "log")),
    ]
    started = time.monotonic()
    with open(err_path, "w") as err:
        fw = subprocess.Popen(argv, cwd=ROOT, stderr=err, stdout=subprocess.DEVNULL)
        # the window starts at the executable's first frame on the bus (its start-up, imports on a loaded
        # host, is not bench time), at most STARTUP_S after the start
        t0 = started + STARTUP_S
        next_arm = math.inf
        try:
            while time.monotonic() - t0 < seconds and fw.poll() is None:
                msg = listener.recv(0.02)
                if msg is not None and counts.frames == 0:
                    t0 = time.monotonic()
                    next_arm = t0 + min(5.0, arm_every_s)
                while msg is not None:
                    counts.take(db, msg)
                    msg = listener.recv(0.0)
                while (m := mav.recv_match(blocking=False)) is not None:
                    link.take(m)
                if time.monotonic() >= next_arm and link.heartbeats > 0:
                    mav.mav.command_long_send(1, 1, ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
                    link.arm_requests += 1
                    next_arm += arm_every_s
        finally:
            wall = time.monotonic() - t0
            fw.send_signal(signal.SIGTERM)
            try:
                fw.wait(timeout=30)
            except subprocess.TimeoutExpired:
                fw.kill()
                fw.wait(timeout=30)
            end = time.monotonic() + 0.5
            while time.monotonic() < end:  # the last frames and answers in flight
                msg = listener.recv(0.05)
                if msg is not None:
                    counts.take(db, msg)
                while (m := mav.recv_match(blocking=False)) is not None:
                    link.take(m)
            mav.close()
            dev.stop()
            listener.shutdown()
            far.shutdown()
    stderr = err_path.read_text()
    enables = sum(counts.enable_frames.values())
    drops = sum(counts.drop_weight_cmds.values())
    ok = (
        enables == 0
        and drops == 0
        and link.armed_heartbeats == 0
        and link.heartbeats > 0
        and bool(link.prearm_texts)
        and link.arm_answers.get("ACCEPTED", 0) == 0
        and link.arm_answers.get("DENIED", 0) >= 1
        and dev.errors == 0
        and fw.returncode == 0
    )
    return {
        "mode": "alone",
        "command": " ".join(argv),
        "wall_s": round(wall, 1),
        "startup_s": round(t0 - started, 1),
        "bus": asdict(counts),
        "actuator_enable_frames": enables,
        "drop_weight_cmds": drops,
        "link": {k: v for k, v in asdict(link).items() if not k.startswith("_")},
        "adapter": {"to_host": dev.to_host, "to_bus": dev.to_bus, "errors": dev.errors},
        "firmware_exit": fw.returncode,
        "firmware_stderr_tail": stderr.splitlines()[-12:],
        "ok": ok,
    }


def _ini(path: Path, tty: str) -> str:
    path.write_text(
        f"[default]\ninterface = slcan\nchannel = {tty}\nbitrate = 500000\nsleep_after_open = 0\n"
    )
    return str(path)


class _Arming:
    """The ground station's arm, as a process beside the paced plant; done when it answered (or gave up)."""

    def __init__(self, how: str, port: int, out: Path) -> None:
        self.how = how
        self.out = out
        self.port = port
        self.proc: subprocess.Popen[Any] | None = None
        self.started_at_s = -1.0
        self.answer = ""
        self.done = False
        self.tlog = out / "mavproxy.tlog"
        self.console = out / "mavproxy.out"
        self._console_fh: Any = None

    def start(self, t_s: float) -> None:
        duv = [sys.executable, "-m", "tools"]
        self.started_at_s = t_s
        if self.how == "gcs":
            argv = [*duv, "gcs", "cmd", "--connect", f"udp:127.0.0.1:{self.port}", "--timeout", "20", "arm"]
            self.proc = subprocess.Popen(
                argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
            )
        else:
            argv = [
                *(sys.executable, "-m", "MAVProxy.mavproxy", f"--master=udpin:127.0.0.1:{self.port}"),
                *("--daemon", "--non-interactive", "--default-modules=misc,arm"),
                *(f"--logfile={self.tlog}", f"--state-basedir={self.out}", "--cmd=repeat add 3 arm throttle"),
            ]
            self._console_fh = open(self.console, "w")  # noqa: SIM115 - MAVProxy's console while it runs
            self.proc = subprocess.Popen(
                argv,
                cwd=self.out,
                stdin=subprocess.DEVNULL,
                stdout=self._console_fh,
                stderr=subprocess.STDOUT,
            )
        self.argv = argv

    def poll(self, started: bool, wall_left_s: float) -> None:
        """Called every paced step: done when the command exited, or MAVProxy says ARMED and the mission
        began (or its wall time ran out)."""
        if self.proc is None or self.done:
            return
        if self.how == "gcs":
            if self.proc.poll() is not None:
                out, _ = self.proc.communicate()
                self.answer = f"exit {self.proc.returncode}: " + " | ".join(out.strip().splitlines())
                self.done = True
            return
        text = self.console.read_text() if self.console.exists() else ""
        if (started and "ARMED" in text) or wall_left_s <= 0 or self.proc.poll() is not None:
            self.stop()
            lines = [ln for ln in self.console.read_text().splitlines() if "ARM" in ln or "PreArm" in ln]
            self.answer = " | ".join(lines[-6:])
            self.done = True

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if self._console_fh is not None:
            self._console_fh.close()
            self._console_fh = None


def run_mixed(mission_path: str, how: str, check_s: float, arm_at_s: float, out: Path) -> dict[str, Any]:
    """Firmware, safety and stand-in buoyancy node as processes on their adapters; the plant here."""
    from firmware_py.core.mission import load_mission
    from hil.harness import Harness, RunConfig
    from protocol.enums import DuvMode

    channel = f"bench-mixed-{os.getpid()}"
    adapters = [_adapter(channel) for _ in range(4)]  # firmware, safety, stand-in, duv can check
    ttys = [a[2] for a in adapters]
    port = free_udp_port()
    env = dict(os.environ, HOME=str(out))
    duv = [sys.executable, "-m", "tools"]
    # the processes' stderr and the plant's CAN log, open for the run (closed in the finally below)
    fw_err = open(out / "firmware.stderr", "w")  # noqa: SIM115
    node_err = open(out / "node.stderr", "w")  # noqa: SIM115
    fw_argv = [
        *(sys.executable, "-m", "firmware_py", "--mission", mission_path, "--clock", "sync"),
        *("--bus", f"slcan:{ttys[0]}@500000", "--log-dir", str(out / "log")),
        *("--mavlink", f"udpout:127.0.0.1:{port}"),
    ]
    fw = subprocess.Popen(fw_argv, cwd=ROOT, env=env, stderr=fw_err, stdout=subprocess.DEVNULL)
    safety = subprocess.Popen(
        [*duv, "hil", "safety", "--bus-config", _ini(out / "s.ini", ttys[1]), "--max-depth", "400"],
        cwd=ROOT,
        env=env,
        stderr=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
    )
    node = subprocess.Popen(
        [*duv, "hil", "node", "buoyancy", "--clock", "sync", "--bus", f"slcan:{ttys[2]}@500000"],
        cwd=ROOT,
        env=env,
        stderr=node_err,
        stdout=subprocess.DEVNULL,
    )
    arming = _Arming(how, port, out)
    check_argv = [
        *(*duv, "can", "check", "--bus", f"slcan:{ttys[3]}@500000", "--seconds", f"{check_s:g}"),
        *("--mission", mission_path),
    ]
    check: dict[str, Any] = {"argv": check_argv}
    state: dict[str, Any] = {"check_proc": None, "started_at_s": -1.0, "wall0": -1.0}
    state.update(fast_from_s=-1.0, paced_wall_s=0.0)
    can_log = open(out / "can.log", "w")  # noqa: SIM115
    h = Harness(
        RunConfig(
            mission=load_mission(mission_path),
            topology="plant",
            bus=f"virtual:{channel}",
            real_nodes=frozenset({"BUOYANCY"}),
            sync_timeout_s=30.0,
            can_log=can_log,
        )
    )
    wall_limit = [0.0]

    def pace(hh: Harness) -> None:
        """Real time until the arm and the bus check are done; then as fast as the nodes answer."""
        t = hh.plant.t_s
        # the vehicle's HEARTBEAT says ARMED to the ground; on the bus, leaving SURFACE says the mission began
        mode = hh.plant_node.fw_mode
        started = mode >= 0 and mode not in (int(DuvMode.BOOT), int(DuvMode.SURFACE))
        if state["check_proc"] is None and t >= 1.0:
            state["check_proc"] = subprocess.Popen(
                check_argv, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
            )
            wall_limit[0] = time.monotonic() + check_s + 120.0
        if arming.proc is None and t >= arm_at_s:
            arming.start(t)
        arming.poll(started, wall_limit[0] - time.monotonic())
        if started and state["started_at_s"] < 0:
            state["started_at_s"] = t
        cp = state["check_proc"]
        check_done = cp is not None and cp.poll() is not None
        if not (arming.done and check_done):
            # paced to the wall clock, one 0.1 s step per 0.1 s on a fixed schedule (as the harness's
            # --realtime does), so the bus check sees the DBC's rates; a bench script, not a test
            if state["wall0"] < 0:
                state["wall0"] = time.monotonic() - t
            delay = state["wall0"] + t + 0.1 - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        elif state["fast_from_s"] < 0:
            state["fast_from_s"] = t
            state["paced_wall_s"] = time.monotonic() - state["wall0"] if state["wall0"] >= 0 else 0.0

    h.cfg.step_hooks.append(pace)
    t0 = time.monotonic()
    try:
        h.run()
    finally:
        wall = time.monotonic() - t0
        h.close()
        arming.stop()
        cp = state["check_proc"]
        if cp is not None:
            try:
                text, _ = cp.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                cp.kill()
                text, _ = cp.communicate()
            check["exit"] = cp.returncode
            check["output"] = text
        fw.send_signal(signal.SIGTERM)
        safety.terminate()
        node.terminate()
        for p in (fw, safety, node):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=30)
        for dev, far, _ in adapters:
            dev.stop()
            far.shutdown()
        fw_err.close()
        node_err.close()
        can_log.close()
    # the same bus from the plant's CAN log (every frame on the adapters' far side, stamped in simulated
    # time): the whole flight, at the rates the DBC speaks of
    log_argv = [*duv, "can", "check", "--log", str(out / "can.log"), "--bitrate", "500000"]
    log_argv += ["--seconds", f"{h.plant.t_s:.0f}", "--mission", mission_path]
    done = subprocess.run(log_argv, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    log_check = {"argv": log_argv, "exit": done.returncode, "output": done.stdout + done.stderr}
    from hil.checks import evaluate_all

    checks = evaluate_all(h.cfg.mission, h.trace, h.events, h.modes)
    modes = h.modes
    first: dict[str, Any] = {}
    for m in modes:
        first.setdefault(m["mode"], m.get("t_s", m.get("t")))
    stderr = (out / "firmware.stderr").read_text()
    arm_lines = [ln for ln in stderr.splitlines() if "arm" in ln.lower()]
    ok = (
        h.end_reason == "mission done, at the surface"
        and "ARGO_DESCENT" in first
        and "ACCEPTED" in arming.answer
        and all(c["ok"] for c in checks.values())
    )
    node_text = (out / "node.stderr").read_text()
    m_final = re.search(r"m_b (-?[0-9.]+) kg", node_text)
    return {
        "mode": f"mixed, armed with {how}",
        "firmware_command": " ".join(fw_argv),
        "arm_command": " ".join(arming.argv) if arming.proc is not None else "",
        "arm_requested_at_sim_s": arming.started_at_s,
        "arm_answer": arming.answer,
        "mission_started_at_sim_s": state["started_at_s"],
        "end_reason": h.end_reason,
        "sim_end_s": round(h.plant.t_s, 1),
        "first_time_in_mode": first,
        "max_depth_m": round(float(max(h.trace.col("depth_m"))), 2),
        "checks": {name: f"{'ok' if c['ok'] else 'FAIL'} {c.get('value')}" for name, c in checks.items()},
        "feedback_applied": h.plant_node.feedback_applied,
        "standin_final": m_final.group(0) if m_final else "",
        "firmware_arm_lines": arm_lines[-6:],
        "firmware_exit": fw.returncode,
        "wall_s": round(wall, 1),
        "adapter_errors": [dev.errors for dev, _, _ in adapters],
        "paced_until_sim_s": state["fast_from_s"],
        "paced_wall_s": round(state["paced_wall_s"], 1),
        "can_check": check,
        "can_check_log": log_check,
        "ok": ok,
    }


def main(argv: list[str] | None = None) -> int:
    """Command line: ``alone`` or ``mixed``; prints the summary and writes DIR/summary.json."""
    from tools.output_dir import check_out_dir, staged_dir

    ap = argparse.ArgumentParser(prog="python -m tools.bench.bench_proof", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    a = sub.add_parser("alone", help="the flight executable alone, disarmed, for --minutes")
    a.add_argument("--minutes", type=float, default=10.0)
    a.add_argument("--arm-every", type=float, default=60.0, metavar="S", help="ask to arm every S s")
    m = sub.add_parser("mixed", help="stand-in buoyancy node, the rest simulated, armed from the ground")
    m.add_argument("--arm", choices=["gcs", "mavproxy"], default="gcs")
    m.add_argument("--check-seconds", type=float, default=10.0)
    m.add_argument("--arm-at", type=float, default=3.0, metavar="S", help="simulated time of the arm request")
    for p in (a, m):
        p.add_argument("--mission", default=DEFAULT_MISSION)
        p.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    if args.what == "alone" and not args.minutes > 0:
        print("bench_proof: error: --minutes: must be > 0", file=sys.stderr)
        return 2
    check_out_dir(args.out, "--out", [args.mission])
    with staged_dir(args.out, inputs=[args.mission]) as tmp:
        if args.what == "alone":
            summary = run_alone(args.mission, args.minutes * 60.0, args.arm_every, tmp)
        else:
            summary = run_mixed(args.mission, args.arm, args.check_seconds, args.arm_at, tmp)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, default=str) + "\n")
    print(json.dumps(summary, indent=1, default=str))
    return 0 if summary["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())

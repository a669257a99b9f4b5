"""What the tests that run MAVProxy as the ground station share: a free UDP port and a tlog read back."""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path
from typing import Any


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing is bound to right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def vehicle_messages(tlog: Path, system_id: int = 1) -> dict[str, list[Any]]:
    """The messages of vehicle ``system_id`` in a tlog, by type ({} when MAVProxy wrote no tlog)."""
    from pymavlink import mavutil

    out: dict[str, list[Any]] = {}
    if not tlog.exists():
        return out
    conn = mavutil.mavlink_connection(str(tlog))
    try:
        while (msg := conn.recv_match()) is not None:
            if msg.get_srcSystem() == system_id:
                out.setdefault(msg.get_type(), []).append(msg)
    finally:
        conn.close()
    return out


def mavproxy_argv(port: int, tlog: Path, state_dir: Path, modules: str, *extra: str) -> list[str]:
    """MAVProxy as a headless daemon listening on ``port``, logging to ``tlog``, with ``modules`` loaded."""
    return [
        sys.executable,
        "-m",
        "MAVProxy.mavproxy",
        f"--master=udpin:127.0.0.1:{port}",
        "--daemon",
        "--non-interactive",
        f"--default-modules={modules}",
        f"--logfile={tlog}",
        f"--state-basedir={state_dir}",
        *extra,
    ]


def stop(proc: subprocess.Popen[Any]) -> None:
    """Terminate ``proc``; kill it if it has not gone within 10 s."""
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)

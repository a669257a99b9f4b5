"""``vcan_frames_per_s``: frames sent and received per second over a real SocketCAN interface.

Runs only where one exists (``DUV_SOCKETCAN=vcan0``, e.g. inside ``hil/vcan/vm_run.sh``); elsewhere it
reports nothing. Two python-can socketcan buses on the channel, one sends, the other receives every frame.
"""

from __future__ import annotations

import os
import time

import can


def run(quick: bool) -> dict[str, float]:
    """Round-trip throughput of ``n`` 8-byte frames (sent from one bus, received on the other)."""
    channel = os.environ.get("DUV_SOCKETCAN")
    if not channel:
        return {}
    n = 2000 if quick else 20000
    tx = can.Bus(interface="socketcan", channel=channel)
    rx = can.Bus(interface="socketcan", channel=channel)
    try:
        msg = can.Message(arbitration_id=0x123, data=bytes(8), is_extended_id=False)
        got = 0
        t0 = time.perf_counter()
        for _ in range(n):
            tx.send(msg)
            while rx.recv(0.0) is not None:
                got += 1
        deadline = time.perf_counter() + 5.0
        while got < n and time.perf_counter() < deadline:
            if rx.recv(0.1) is not None:
                got += 1
        wall = time.perf_counter() - t0
    finally:
        tx.shutdown()
        rx.shutdown()
    return {"vcan_frames_per_s": got / wall, "vcan_frames_lost": float(n - got)}

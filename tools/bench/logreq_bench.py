"""LOG_REQUEST_LIST against a one-day onboard log, on the real-time flight executable (wall clock).

``logreq_*``: ``python -m firmware_py`` runs as its own process on the monotonic clock (a python-can
``virtual`` bus of its own, no plant), its ``--log-dir`` holding a generated one-day onboard log
(:func:`one_day_log`: a CTD sample every 2 s, a PROGRESS record every second, an event every 10 min, as
the firmware's housekeeping and CTD groups write them: 86,400 s, ~5.5 MB), and its MAVLink endpoint sending
to this process. Once its HEARTBEAT flows, this process sends ``requests`` LOG_REQUEST_LIST datagrams at once
(an attacker's or an impatient ground station's burst; ``spread_s``: evenly over that many seconds
instead), keeps listening until every answer is in (or none has come for ``settle_s``, or
``answer_timeout_s``), listens ``settle_s`` more and stops the firmware with SIGTERM. Figures:

* ``logreq_heartbeat_gap_s``: the largest interval between two HEARTBEATs arriving here (wall clock), from the
  burst to the end (target <= 1.5 s; the stream is 1 Hz);
* ``logreq_worst_tick_late_us``: the firmware's own worst tick lateness against the tick it was due at
  (``max late`` of its exit line; a checkout without it reports ``max jitter``, the lateness against the
  latest slot boundary, which hides whole slipped periods), ``logreq_slips`` and ``logreq_overruns`` (target:
  0 slips) and, where the firmware reports them, ``logreq_service_max_us`` (the longest MAVLink service call)
  and ``logreq_service_over_budget``;
* ``logreq_entries`` (LOG_ENTRY answers received), ``logreq_first_answer_s`` / ``logreq_last_answer_s`` (from
  the burst; LIST requests that coalesce get one answer), ``logreq_log_bytes``, ``logreq_startup_s`` (process
  start to its first HEARTBEAT: the one-time index recovery of the existing log is in it).

The firmware may be another checkout (``--repo``, e.g. today's main before a change) so one command measures
before and after; it runs with ``DUV_NATIVE=0`` (the Python sources) unless ``--native``:

    python -m tools.bench.logreq_bench [--repo DIR] [--requests 64] [--hours 24] [--spread S]

``duv bench --only logreq`` runs the same (quick: a 2-hour log).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from firmware_py.core.events import EventRing
from firmware_py.core.onboard_log import OnboardLog
from firmware_py.udp_link import open_udp_link
from tools.gcs.station import GroundStation

ROOT = Path(__file__).resolve().parents[2]
MISSION = "missions/hil_short_argo.toml"
#: The firmware's exit line (main_loop.serve_realtime); later fields optional (older checkouts lack them).
_EXIT_LINE = re.compile(
    r"(?P<ticks>\d+) control ticks, (?P<overruns>\d+) overruns, (?P<slips>\d+) slips, "
    r"max jitter (?P<jitter>\d+) us, max exec (?P<exec>\d+) us"
    r"(?:, max late (?P<late>\d+) us)?(?:, service max (?P<service>\d+) us \((?P<sover>\d+) over budget\))?"
)


def one_day_log(path: Path, hours: float = 24.0) -> int:
    """Write an onboard log of ``hours`` of flight to ``path`` with the firmware's own writer; its size."""
    with path.open("wb") as fh:
        log = OnboardLog(fh, EventRing(16))
        log.boot(0.0, 0)
        for k in range(int(hours * 3600.0)):
            t = float(k)
            if k % 2 == 0:  # the CTD group: 0.5 Hz
                log.ctd(t, 4.2 + 1e-6 * k, 28.0 - 1e-5 * k, 0.01 * (k % 100_000), 0.0099 * (k % 100_000))
            log.progress(t, t, k // 3600, k // 600, 6, float(k % 3600), 5)  # housekeeping: 1 Hz
            if k % 600 == 0:
                log.event(t, 5, float(k), math.pi)
        return log.bytes_written


def measure(
    repo: Path = ROOT,
    *,
    requests: int = 64,
    hours: float = 24.0,
    answer_timeout_s: float = 180.0,
    settle_s: float = 5.0,
    spread_s: float = 0.0,
    native: bool = False,
) -> dict[str, float]:
    """One run (see the module docstring); the figures by name."""
    with tempfile.TemporaryDirectory(prefix="duv-logreq-") as tmp:
        log_dir = Path(tmp) / "log"
        log_dir.mkdir()
        size = one_day_log(log_dir / "onboard.log", hours)
        params = Path(tmp) / "params.toml"
        params.write_text("[params]\nLOG_FSYNC_S = 10.0\n")
        gcs = open_udp_link("udp:127.0.0.1:0")
        station = GroundStation(gcs)
        beats: list[float] = []
        entries: list[float] = []

        def listen(msg: Any) -> None:
            kind = msg.get_type()
            if kind == "HEARTBEAT" and msg.get_srcSystem() == station.target_system:
                beats.append(time.monotonic())
            elif kind == "LOG_ENTRY":
                entries.append(time.monotonic())

        station.listeners.append(listen)
        env = dict(os.environ, HOME=tmp, PYTHONPATH=str(repo), CAN_INTERFACE="virtual")
        env["CAN_CHANNEL"] = f"logreq-{os.getpid()}"
        env.pop("CAN_CONFIG", None)
        env.pop("CAN_BITRATE", None)
        if not native:
            env["DUV_NATIVE"] = "0"
        cmd = [sys.executable, "-m", "firmware_py", "--mission", MISSION, "--params", str(params)]
        cmd += ["--log-dir", str(log_dir), "--mavlink", f"udpout:127.0.0.1:{gcs.local_address[1]}"]
        t_spawn = time.monotonic()
        proc = subprocess.Popen(cmd, cwd=repo, env=env, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 120.0
            while len(beats) < 3 and time.monotonic() < deadline:  # up, ticking, and our address learnt
                station.poll()
                time.sleep(0.005)  # a real process on the wall clock: waiting for it is the measurement
            if len(beats) < 3:
                raise RuntimeError("the firmware sent no heartbeat within 120 s")
            n_before = len(beats)
            startup = beats[0] - t_spawn
            t_burst = time.monotonic()
            mav = station.mav
            for k in range(requests):
                while time.monotonic() < t_burst + k * spread_s / requests:  # spread_s 0: all at once
                    station.poll()
                    time.sleep(0.002)
                station.send(
                    mav.log_request_list_encode(station.target_system, station.target_component, 0, 0xFFFF)
                )
            end = t_burst + answer_timeout_s
            while time.monotonic() < end and len(entries) < requests:
                if entries and time.monotonic() - entries[-1] > settle_s:
                    break  # answered, the rest coalesced into it: no more coming
                station.poll()
                time.sleep(0.002)
            t_answered = time.monotonic()
            while time.monotonic() < t_answered + settle_s:
                station.poll()
                time.sleep(0.002)
            t_end = time.monotonic()
            proc.send_signal(signal.SIGTERM)
            _, err = proc.communicate(timeout=60.0)
        finally:
            if proc.poll() is None:
                proc.kill()
            gcs.close()
    times = [t_burst, *beats[n_before:], t_end]
    gap = max(b - a for a, b in itertools.pairwise(times))
    m = _EXIT_LINE.search(err)
    if m is None:
        raise RuntimeError(f"no exit line from the firmware:\n{err[-2000:]}")
    out = {
        "logreq_requests": float(requests),
        "logreq_log_bytes": float(size),
        "logreq_startup_s": startup,
        "logreq_heartbeat_gap_s": gap,
        "logreq_entries": float(len(entries)),
        "logreq_first_answer_s": (entries[0] - t_burst) if entries else math.inf,
        "logreq_last_answer_s": (entries[-1] - t_burst) if entries else math.inf,
        "logreq_worst_tick_late_us": float(m["jitter"]),
        "logreq_max_tick_exec_us": float(m["exec"]),
        "logreq_slips": float(m["slips"]),
        "logreq_overruns": float(m["overruns"]),
        "logreq_ticks": float(m["ticks"]),
    }
    if m["late"] is not None:  # the lateness against the due tick, slipped periods included
        out["logreq_worst_tick_late_us"] = float(m["late"])
        out["logreq_max_tick_jitter_us"] = float(m["jitter"])
    if m["service"] is not None:
        out["logreq_service_max_us"] = float(m["service"])
        out["logreq_service_over_budget"] = float(m["sover"])
    return out


def run(quick: bool) -> dict[str, float]:
    """``duv bench`` entry: 64 LOG_REQUEST_LIST against a one-day log (quick: a 2-hour log)."""
    return measure(requests=64, hours=2.0 if quick else 24.0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.bench.logreq_bench", description=__doc__.split("\n")[0])
    p.add_argument("--repo", type=Path, default=ROOT, help="the checkout whose firmware runs (default: this)")
    p.add_argument("--requests", type=int, default=64)
    p.add_argument("--hours", type=float, default=24.0, help="length of the generated onboard log")
    p.add_argument(
        "--spread", type=float, default=0.0, metavar="S", help="send the requests over S s (0: at once)"
    )
    p.add_argument("--native", action="store_true", help="let the firmware load the native build")
    args = p.parse_args(argv)
    fig = measure(
        args.repo.resolve(),
        requests=args.requests,
        hours=args.hours,
        spread_s=args.spread,
        native=args.native,
    )
    print(json.dumps(fig, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

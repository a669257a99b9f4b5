"""``mission_rtf``: the paper's dual-mode mission in lockstep on the in-process bus, telemetry recorded.

This is ``duv run`` itself (tools.run_mission) with its defaults: plant, firmware and safety nodes, every
frame over the default in-process bus (``lockstep``, hil/lockstep_bus.py) and into can.log, the firmware's
MAVLink telemetry through the ground station into telemetry.rrd (in its own process, as ``duv run`` does:
tools/gcs/station_process.py), the onboard log, the report. Simulated seconds per wall second for the whole
run (into a temporary directory), the wait for the station process to finish the recording included.
``mission_rtf_virtual`` is the same run on python-can's ``virtual`` bus (frame-identical, slower).
``mission_cpu_rtf`` divides by the lockstep process's CPU time instead of the wall clock (the station
process's is not counted): on a shared, loaded machine it moves far less than the wall figure.
``mission_station_cpu_s`` is the station process's CPU time (the second core's share of the run).
"""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path
from typing import Any

from tools.run_mission import run_mission

ROOT = Path(__file__).resolve().parents[2]


def _children_cpu_s() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)  # processes waited for: the station process
    return ru.ru_utime + ru.ru_stime


def _one(name: str, bus: str) -> tuple[dict[str, Any], float, float, float]:
    with tempfile.TemporaryDirectory(prefix="duv-bench-") as tmp:
        t0 = time.perf_counter()
        c0 = time.process_time()
        k0 = _children_cpu_s()
        summary = run_mission(
            str(ROOT / "missions" / f"{name}.toml"),
            Path(tmp) / "run",
            quiet=True,
            bus=bus,
            station_process=None,  # duv run's --station auto: its own process for this mission
        )
        return summary, time.perf_counter() - t0, time.process_time() - c0, _children_cpu_s() - k0


def run(quick: bool) -> dict[str, float]:
    """Run the paper mission (the short Argo mission with ``quick``) on both in-process buses."""
    name = "hil_short_argo" if quick else "paper_dual_mode"
    summary, wall, cpu, station_cpu = _one(name, "lockstep")
    slow, wall_slow, _, _ = _one(name, "virtual")
    sim = float(summary["sim_time_s"])
    checks: dict[str, dict[str, Any]] = summary["checks"]
    return {
        "mission_rtf": sim / wall,
        "mission_cpu_rtf": sim / cpu,
        "mission_station_cpu_s": station_cpu,
        "mission_rtf_virtual": float(slow["sim_time_s"]) / wall_slow,
        "mission_sim_s": sim,
        "mission_wall_s": wall,
        "mission_frames_per_s": float(summary["can_frames_sent"]) / wall,
        "mission_checks_passed": float(sum(bool(c["ok"]) for c in checks.values())),
        "mission_checks": float(len(checks)),
    }

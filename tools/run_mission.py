"""``duv run``: run a mission in the HIL harness and write summary.json, telemetry.rrd, can.log, report.png.

Outputs are written into a temporary directory beside ``--out`` and moved into place only when complete, so a
failed or interrupted run leaves nothing half-written.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from firmware_py.mission import Mission, load_mission
from hil.bus import parse_bus_spec
from hil.checks import evaluate_all
from hil.harness import Harness, LockstepError, RunConfig
from protocol.errors import ConfigError
from tools.report import write_report
from tools.telemetry import write_recording


def _progress(t_s: float, mode: str) -> None:
    print(f"[run] t = {t_s:7.0f} s  mode {mode}", file=sys.stderr, flush=True)


def run_mission(
    mission_path: str, out_dir: Path, *, seed: int = 0, bus: str = "virtual", quiet: bool = False
) -> dict[str, Any]:
    """Run ``mission_path`` and write the outputs into ``out_dir``; returns the summary."""
    interface, channel = parse_bus_spec(bus)
    if interface != "virtual":
        raise ConfigError("--bus", bus, "duv run drives the in-process bus; use 'duv hil' for socketcan")
    mission: Mission = load_mission(mission_path)
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        summary = _run_into(mission, tmp, seed=seed, channel=channel, quiet=quiet)
        if out_dir.exists():
            shutil.rmtree(out_dir)
        tmp.rename(out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return summary


def _run_into(mission: Mission, tmp: Path, *, seed: int, channel: str, quiet: bool) -> dict[str, Any]:
    t0 = time.perf_counter()
    error = ""
    with open(tmp / "can.log", "w", encoding="ascii") as can_log:
        harness = Harness(
            RunConfig(
                mission=mission,
                seed=seed,
                channel=channel,
                can_log=can_log,
                progress=None if quiet else _progress,
            )
        )
        try:
            harness.run()
        except LockstepError as exc:
            error = str(exc)
            print(f"[run] {error}", file=sys.stderr)
        finally:
            harness.close()
    wall = time.perf_counter() - t0
    trace = harness.trace
    checks = evaluate_all(mission, trace, harness.events, harness.modes)
    if error:
        checks["lockstep"] = {"ok": False, "value": error, "limit": "every SYNC answered"}
    depth = trace.col("depth_m")
    summary: dict[str, Any] = {
        "mission": mission.name,
        "seed": seed,
        "sim_time_s": round(harness.plant.t_s, 3),
        "wall_time_s": round(wall, 3),
        "rtf": round(harness.plant.t_s / wall, 1) if wall > 0 else None,
        "result": "pass" if all(c["ok"] for c in checks.values()) else "fail",
        "end_reason": error or harness.end_reason,
        "checks": checks,
        "modes": harness.modes,
        "max_depth_m": round(float(depth.max()), 3) if len(depth) else 0.0,
        "final_depth_m": round(float(depth[-1]), 3) if len(depth) else 0.0,
        "ctd_samples": int(harness.sensors.sample_counts[2]),
        "events": harness.events,
        "faults_injected": harness.faults_injected,
        "can_frames": harness.ep_plant.sent + harness.ep_fw.sent + harness.ep_safety.sent,
    }
    columns = trace.as_dict()
    write_recording(tmp / "telemetry.rrd", columns, harness.events, name=mission.name, seed=seed)
    write_report(columns, tmp / "report.png", f"{mission.name} (seed {seed}): {summary['result']}")
    (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary

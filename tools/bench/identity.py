"""The fingerprint of a ``duv run``: what must stay bit-identical for one seed when the chain gets faster.

``python -m tools.bench.identity MISSION [--seed N] [--bus B] [--out DIR]`` runs ``tools.run_mission`` and
prints one JSON object: the SHA-256 of can.log and onboard.log, of summary.json without its wall-clock fields
(``wall_time_s``, ``rtf``; ``bus`` and ``station`` too, since they name the bus that carried the run and
where the ground station ran) and of each trace column (the arrays the report is drawn from, as the run
saved them in trace.npz). Two runs agree when their fingerprints are equal; a performance change must not
move any of them. telemetry.rrd is left out: its bytes differ between two runs of one seed (the Rerun SDK
stamps its own wall-clock times into the file; tools.gcs.rrd_read.recording_content compares what it holds).

The firmware's scheduler times each tick; in lockstep its timer is an execution-time model
(``firmware_py.core.scheduler.modelled_exec_clock``), never the wall clock, so a process descheduled on a
loaded
machine cannot log a SCHED_OVERRUN event into summary.json and onboard.log that a quiet machine does not.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

#: summary.json fields that measure or name the run rather than its result.
WALL_FIELDS = ("wall_time_s", "rtf", "bus", "station")


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def summary_digest(summary: dict[str, Any]) -> str:
    """SHA-256 of ``summary`` without :data:`WALL_FIELDS`, keys sorted."""
    kept = {k: v for k, v in summary.items() if k not in WALL_FIELDS}
    return _sha(json.dumps(kept, sort_keys=True).encode())


def fingerprint(
    mission_path: str,
    *,
    seed: int = 0,
    bus: str = "lockstep",
    out: Path | None = None,
) -> dict[str, Any]:
    """Run ``mission_path`` (a mission or a scenario); returns its fingerprint (see the module docstring)."""
    import tools.run_mission as rm

    with tempfile.TemporaryDirectory(prefix="duv-ident-") as tmp:
        run_dir = out if out is not None else Path(tmp) / "run"
        summary = rm.run_mission(mission_path, run_dir, seed=seed, bus=bus, quiet=True)
        with np.load(run_dir / "trace.npz") as npz:  # the columns the report is drawn from
            captured = {k: npz[k] for k in npz.files}
        onboard = run_dir / "onboard.log"
        return {
            "mission": mission_path,
            "seed": seed,
            "bus": bus,
            "sim_time_s": summary["sim_time_s"],
            "can_frames_sent": summary["can_frames_sent"],
            "can_log": _sha((run_dir / "can.log").read_bytes()),
            "onboard_log": _sha(onboard.read_bytes()) if onboard.exists() else None,
            "summary": summary_digest(summary),
            "trace": {
                k: _sha(np.ascontiguousarray(v, dtype=np.float64).tobytes()) for k, v in captured.items()
            },
        }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.bench.identity", description=__doc__.split("\n")[0])
    p.add_argument("mission")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--bus", default="lockstep")
    p.add_argument("--out", type=Path, default=None, help="keep the run here (default: a temp directory)")
    args = p.parse_args(argv)
    print(
        json.dumps(
            fingerprint(
                args.mission,
                seed=args.seed,
                bus=args.bus,
                out=args.out,
            ),
            indent=2,
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

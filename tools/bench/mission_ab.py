"""The paper mission in two checkouts, alternating: CPU and wall time of ``run_mission`` in each.

``python -m tools.bench.mission_ab BASE_DIR [--rounds N] [--mission M]`` runs the mission through
``tools.run_mission.run_mission`` in a fresh process per run, first in ``BASE_DIR`` (another checkout, e.g.
``git archive COMMIT | tar -x -C BASE_DIR``; run with this venv's Python, which imports from the current
directory first) and then in this checkout, ``N`` rounds, and prints one JSON line per run: simulated
seconds, wall time, the process's CPU time and its children's (the station process). Alternating the two
puts them under the same load, which a shared machine changes from minute to minute. This checkout runs with
``duv run``'s ``--station auto``; a base without that option runs its own default. ``--native-dirs BASE THIS``
runs each side with its own native build (``DUV_NATIVE_DIR``, with ``DUV_NATIVE=1``: a missing or stale
build is an error, not a silent interpreted run); without it both inherit this environment.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_ONE = r"""
import inspect, json, resource, sys, tempfile, time
from pathlib import Path
from tools.run_mission import run_mission
kw = {"station_process": None} if "station_process" in inspect.signature(run_mission).parameters else {}
def children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime
with tempfile.TemporaryDirectory() as d:
    t0, c0, k0 = time.perf_counter(), time.process_time(), children()
    s = run_mission(sys.argv[1], Path(d) / "run", quiet=True, **kw)
    print(json.dumps({"sim_s": s["sim_time_s"], "wall_s": time.perf_counter() - t0,
                      "cpu_s": time.process_time() - c0, "children_cpu_s": children() - k0}))
"""


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.bench.mission_ab", description=__doc__.split("\n")[0])
    p.add_argument("base", type=Path, help="the other checkout's directory")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--mission", default="missions/paper_dual_mode.toml")
    p.add_argument(
        "--native-dirs",
        nargs=2,
        type=Path,
        metavar=("BASE", "THIS"),
        help="each side's native build directory",
    )
    args = p.parse_args(argv)
    if not (args.base / "tools" / "run_mission.py").is_file():
        print(f"mission_ab: {args.base}: not a checkout (no tools/run_mission.py)", file=sys.stderr)
        return 2
    for _ in range(args.rounds):
        for who, cwd in (("base", args.base), ("this", ROOT)):
            load = os.getloadavg()[0]
            cmd = [sys.executable, "-c", _ONE, args.mission]
            env = None
            if args.native_dirs is not None:
                native_dir = args.native_dirs[1 if who == "this" else 0]
                env = dict(os.environ, DUV_NATIVE="1", DUV_NATIVE_DIR=str(native_dir.resolve()))
            out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, check=True)
            rec = json.loads(out.stdout.strip().splitlines()[-1])
            print(json.dumps({"who": who, "load_1min": load, **rec}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

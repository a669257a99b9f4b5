"""``duv bench --peers DIR``: our plant, our whole chain and the peer simulators timed in one invocation.

The peers are other people's open-source vehicle simulators, checked out by the user into DIR (see
docs/hil.md, "Peers"); nothing here downloads anything, and a peer that is absent or does not import is
skipped with one line on stderr. Our own figures never depend on them.

- **PythonVehicleSimulator** (Fossen; ``DIR/PythonVehicleSimulator``): the REMUS 100 model, one
  ``dynamics`` + ``attitudeEuler`` step at its usual 0.02 s, with the depth/heading autopilot as its own
  ``simulate`` loop calls it (but without its per-step ``np.vstack`` of the log, which is quadratic).
- **glidersim** (Merckel; ``DIR/glidersim``): a 1,000 m yo of its Slocum deep-glider model
  (tools/bench/glidersim_yo.py) at its native 0.5 s step and at our 0.1 s, run in a subprocess by the
  interpreter that has glidersim's dependencies (``DIR/.venv-glidersim/bin/python`` when it exists, else
  ours), so our environment never installs them.

Ours at equal step: :class:`sim.plant.Plant` at 0.1 s (the lockstep's) and at 0.02 s, and the chain (``duv
run``'s code on the paper mission). Figures: per-step cost [us], real-time factor (simulated seconds per wall
second), and ratios ``ours / peer`` of the per-step cost at equal step (below 1: we are cheaper).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from tools.bench.timing import median_us

#: Peer name -> the directory under DIR its clone is expected in.
PEER_DIRS = {"pvs": "PythonVehicleSimulator", "glidersim": "glidersim"}
#: The interpreter with glidersim's dependencies, relative to DIR (ours is used when it is absent).
GLIDERSIM_PYTHON = Path(".venv-glidersim") / "bin" / "python"
#: glidersim's native step and ours [s].
GLIDERSIM_STEPS_S = (0.5, 0.1)
#: A yo that reached less than this was not flown (aborted at the surface, say) and is not timed [m].
GLIDERSIM_MIN_YO_DEPTH_M = 900.0


def _skip(name: str, why: str) -> None:
    print(f"[bench] peer {name}: skipped ({why})", file=sys.stderr, flush=True)


def _our_plant_step_us(dt_s: float, repeats: int) -> float:
    from sim.ocean import Ocean
    from sim.parameters import load_params
    from sim.plant import Plant
    from sim.sensors import SensorSuite

    params = load_params("consistent")
    plant = Plant(params, Ocean(seed=1), SensorSuite(seed=1), dt_s=dt_s, seed=1)
    plant.set_targets(params.mass.m_b_max, params.mass.r_mrx_max, math.pi)
    for _ in range(500):
        plant.step()
    return median_us(plant.step, repeats, 20)


def _pvs_step(root: Path) -> Callable[[], object] | None:
    """One REMUS 100 step of PythonVehicleSimulator at 0.02 s, or None (with a line) if it is not there."""
    src = root / "src"
    if not (src / "python_vehicle_simulator").is_dir():
        _skip("PythonVehicleSimulator", f"no checkout at {root}")
        return None
    sys.path.insert(0, str(src))
    try:
        from python_vehicle_simulator.lib.gnc import attitudeEuler
        from python_vehicle_simulator.vehicles.remus100 import remus100
    except Exception as exc:  # a peer's import error is its own, not ours
        _skip("PythonVehicleSimulator", f"import failed: {exc}")
        return None
    finally:
        sys.path.remove(str(src))
    import numpy as np

    vehicle = remus100("depthHeadingAutopilot", 30.0, 50.0, 1525.0, 0.5, 170.0)
    state = {"eta": np.zeros(6), "nu": vehicle.nu, "u": vehicle.u_actual}
    dt = 0.02

    def step() -> None:
        eta, nu = state["eta"], state["nu"]
        u_control = vehicle.depthHeadingAutopilot(eta, nu, dt)
        nu, u_actual = vehicle.dynamics(eta, nu, state["u"], u_control, dt)
        state["eta"] = attitudeEuler(eta, nu, dt)
        state["nu"], state["u"] = nu, u_actual

    for _ in range(200):
        step()
    return step


def _glidersim_yo(peers_dir: Path, dt_s: float, runs: int) -> dict[str, float] | None:
    """The median-time yo of ``runs`` at ``dt_s``, or None (with a line) if glidersim cannot fly it."""
    checkout = peers_dir / PEER_DIRS["glidersim"]
    if not (checkout / "glidersim").is_dir():
        _skip("glidersim", f"no checkout at {checkout}")
        return None
    python = peers_dir / GLIDERSIM_PYTHON
    interpreter = str(python) if python.is_file() else sys.executable
    script = Path(__file__).with_name("glidersim_yo.py")
    results: list[dict[str, float]] = []
    for _ in range(runs):
        proc = subprocess.run(
            [interpreter, str(script), str(checkout), str(dt_s)], capture_output=True, text=True, check=False
        )
        lines = proc.stdout.strip().splitlines()
        if proc.returncode != 0 or not lines:
            last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            _skip("glidersim", f"{interpreter} could not fly the yo: {last}")
            return None
        result: dict[str, float] = {k: float(v) for k, v in json.loads(lines[-1]).items()}  # its lines first
        if result["max_depth_m"] < GLIDERSIM_MIN_YO_DEPTH_M:
            _skip("glidersim", f"the yo reached {result['max_depth_m']:.0f} m only (not flown)")
            return None
        results.append(result)
    return sorted(results, key=lambda r: r["wall_s"])[len(results) // 2]


def _our_chain() -> tuple[float, float]:
    """(real-time factor, wall us per 0.1 s step) of ``duv run`` on the paper's dual-mode mission.

    The whole mission (8,900 s simulated), as glidersim's yo is a whole 12,000 s dive and climb, so the
    start-up (imports, opening the recording) weighs in both as it does for a user.
    """
    import tempfile

    from tools.run_mission import run_mission

    root = Path(__file__).resolve().parents[2]
    with tempfile.TemporaryDirectory(prefix="duv-peers-") as tmp:
        t0 = time.perf_counter()
        mission = str(root / "missions" / "paper_dual_mode.toml")
        # station_process=None: duv run's own choice (the station in its own process for this long mission)
        summary = run_mission(mission, Path(tmp) / "run", quiet=True, station_process=None)
        wall = time.perf_counter() - t0
    sim = float(summary["sim_time_s"])
    return sim / wall, wall / (sim / 0.1) * 1e6


def run_peers(peers_dir: Path, quick: bool) -> dict[str, float]:
    """Time ours and every peer found under ``peers_dir``; ratios only for peers that ran."""
    repeats = 30 if quick else 200
    out: dict[str, float] = {}
    ours_01 = _our_plant_step_us(0.1, repeats)
    ours_002 = _our_plant_step_us(0.02, repeats)
    out["ours_plant_step_us_dt0.1"] = ours_01
    out["ours_plant_step_us_dt0.02"] = ours_002
    out["ours_plant_rtf_dt0.1"] = 0.1 / (ours_01 * 1e-6)
    out["ours_plant_rtf_dt0.02"] = 0.02 / (ours_002 * 1e-6)
    chain_rtf, chain_step_us = _our_chain()
    out["ours_chain_rtf"] = chain_rtf
    out["ours_chain_step_us_dt0.1"] = chain_step_us
    pvs = _pvs_step(peers_dir / PEER_DIRS["pvs"])
    if pvs is not None:
        pvs_us = median_us(pvs, repeats, 20)
        out["pvs_remus100_step_us_dt0.02"] = pvs_us
        out["pvs_remus100_rtf_dt0.02"] = 0.02 / (pvs_us * 1e-6)
        out["ours_over_pvs_step_ratio_dt0.02"] = ours_002 / pvs_us
    runs = 1 if quick else 3
    for dt_s in GLIDERSIM_STEPS_S:
        yo = _glidersim_yo(peers_dir, dt_s, runs)
        if yo is None:
            break
        out[f"glidersim_yo_rtf_dt{dt_s}"] = yo["rtf"]
        out[f"glidersim_yo_step_us_dt{dt_s}"] = yo["step_us"]
        out[f"ours_chain_over_glidersim_rtf_dt{dt_s}"] = chain_rtf / yo["rtf"]
        if dt_s == 0.1:
            out["ours_plant_over_glidersim_step_ratio_dt0.1"] = ours_01 / yo["step_us"]
    return out

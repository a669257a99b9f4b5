"""A 1,000 m yo of smerckel's glidersim, timed; ``duv bench --peers DIR`` runs it with glidersim's Python.

This script is executed as ``PYTHON glidersim_yo.py GLIDERSIM_CHECKOUT DT_S`` by the interpreter that has
glidersim and its dependencies installed (usually a virtual environment beside the peers' clones, see
docs/hil.md, "Peers"). It imports nothing of ours, so our environment never needs glidersim's packages, and
prints one JSON object on stdout: wall seconds, simulated seconds, steps, the real-time factor, the
per-step cost and the deepest depth reached (the check that the yo was flown, not aborted at the surface).

The yo: glidersim's Slocum deep-glider hardware (``DeepGliderModel``) with the flight-model coefficients of
its own example (Cd0 0.20, mass 73.3 kg, volume 71.542 l, its fitted pitch model), one dive to 1,000 m and one
climb, heading held by the compass (no fin spiral), in still water 2,000 m deep whose density rises linearly
from 1,024 to 1,028 kg/m^3 over the top 1,000 m. The mission is glidersim's own ``spiral`` example mission
with the yo's target depth, half-cycle count and heading mode changed: it keeps its surfacing, abort and
sensor behaviours, which a yo needs to start and to end.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

#: (text in the example's files, what it becomes) - each must be found, or the run stops with what moved.
YO_EDITS = (
    ("d_target_depth(m) 50", "d_target_depth(m) 1000"),
    ("d_target_altitude(m) 4", "d_target_altitude(m) -1"),  # no altimeter: deep water
    ("num_half_cycles_to_do(nodim) -1", "num_half_cycles_to_do(nodim) 2"),  # one dive, one climb
    ("end_action(enum) 2", "end_action(enum) 0"),  # quit (and surface) when the yo is done
)
#: Hold a heading by the compass instead of the example's fixed-fin spiral.
MISSION_EDITS = (("b_arg: use_heading(bool) 4", "b_arg: use_heading(bool) 1"),)


class StillDeepWater:
    """glidersim's environment interface: no current, 2,000 m of water, a linear density profile."""

    def reset(self) -> None:
        """Nothing is cached."""

    def initialise_velocity_data(self, t: float, lat: float, lon: float) -> None:
        """No current data to load."""

    def get_data(self, t: float, lat: float, lon: float, z: float) -> tuple[float, ...]:
        """(u, v, w, water depth, surface elevation, salinity, temperature, density) at depth -z."""
        depth = min(max(-z, 0.0), 1000.0)
        return 0.0, 0.0, 0.0, 2000.0, 0.0, 35.0, 10.0, 1024.0 + 4.0 * depth / 1000.0


def _edit(path: Path, edits: tuple[tuple[str, str], ...]) -> None:
    text = path.read_text()
    for old, new in edits:
        if old not in text:
            raise SystemExit(f"{path}: expected '{old}' in glidersim's example mission (a newer checkout?)")
        text = text.replace(old, new)
    path.write_text(text)


def fly_yo(checkout: Path, dt_s: float) -> dict[str, float]:
    """Fly the yo at step ``dt_s``; time only ``GliderMission.run`` (not the mission parsing)."""
    sys.path.insert(0, str(checkout))
    import glidersim.configuration
    import glidersim.glidermodels
    import glidersim.glidersim

    with tempfile.TemporaryDirectory(prefix="duv-glidersim-") as tmp:
        mission_dir = Path(tmp) / "yo"
        example = checkout / "data" / "comet" / "spiral"
        shutil.copytree(example, mission_dir, ignore=shutil.ignore_patterns("trim"))
        _edit(mission_dir / "mafiles" / "yo10.ma", YO_EDITS)
        _edit(mission_dir / "missions" / "spiral.mi", MISSION_EDITS)
        glider = glidersim.glidermodels.DeepGliderModel()
        glider.initialise_gliderflightmodel(Cd0=0.20, mg=73.3, Vg=71.542e-3, T1=2052, T2=-35.5, T3=0.36)
        conf = glidersim.configuration.Config(
            "spiral.mi",
            description="duv bench yo",
            datestr=None,  # glidersim's date path calls arrow's .timestamp as an attribute (arrow < 1.0)
            timestr=None,
            lat_ini=5440.1099,
            lon_ini=646.5619,
            mission_directory=str(mission_dir),
            output=str(Path(tmp) / "yo.nc"),
            sensor_settings={},
            special_settings={
                "glider.gps.acquiretime": 100.0,
                "mission_initialisation_time": 0,
                "mission_start": "initial",
                "initial_heading": 0,
            },
        )
        mission = glidersim.glidersim.GliderMission(
            conf, verbose=False, glider_model=glider, environment_model=StillDeepWater()
        )
        mission.loadmission(verbose=False)
        t0 = time.perf_counter()
        mission.run(dt=dt_s, CPUcycle=4, maxSimulationTime=1, end_on_surfacing=True)
        wall_s = time.perf_counter() - t0
        sim_s = float(mission.get("m_present_secs_into_mission")[-1])
        max_depth_m = float(mission.get("m_depth").max())
    steps = sim_s / dt_s
    return {
        "wall_s": wall_s,
        "sim_s": sim_s,
        "steps": steps,
        "rtf": sim_s / wall_s,
        "step_us": wall_s / steps * 1e6,
        "max_depth_m": max_depth_m,
    }


def main(argv: list[str]) -> int:
    """``glidersim_yo.py CHECKOUT DT_S``: print the timing of one yo as JSON."""
    if len(argv) != 2:
        print("usage: glidersim_yo.py GLIDERSIM_CHECKOUT DT_S", file=sys.stderr)
        return 2
    result = fly_yo(Path(argv[0]), float(argv[1]))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""``duv run``: run a mission in the HIL harness and write summary.json, telemetry.rrd, can.log, report.png.

Outputs are written into a staging folder beside ``--out`` and moved into place only when complete, so a
failed or interrupted run leaves nothing half-written; ``--out`` is checked before the run and only an empty
directory or a previous output of ours is ever replaced (:mod:`tools.output_dir`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from firmware_py.core.flight import FlightSoftware
from firmware_py.core.mission import CONTROLLER_KINDS, Mission, load_mission
from firmware_py.main_loop import GroundLink
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import open_udp_link
from hil.bus import IN_PROCESS, parse_bus_spec
from hil.check_spec import mission_checks
from hil.checks import evaluate, evaluate_all, validate_checks
from hil.faults import schedule
from hil.harness import STEP_S, Harness, LockstepError, RunConfig
from hil.node_process import firmware_command
from hil.scenario import Scenario, load_scenario
from sim.variation import Variation, from_mission_tables, from_overrides, load_variation
from tools.gcs.live_surface import LiveSurfaceLink
from tools.gcs.lockstep import LockstepGroundStation
from tools.gcs.recorder import mission_waypoints
from tools.output_dir import check_out_dir, staged_dir
from tools.report_process import ReportProcess
from tools.telemetry import write_recording
from userinput.errors import ConfigError
from userinput.toml_file import read_toml


def _is_scenario(path: str) -> bool:
    """A scenario file names its mission; a mission file has legs."""
    try:
        return isinstance(read_toml(path).get("mission"), str)
    except ConfigError:
        return False  # let the mission loader report it, as one line


def load_mission_file(path: str) -> Mission:
    """A mission file as ``duv run`` and ``duv mission check`` accept it: the firmware's schema, the checks'
    signal names and the ``[plant]`` / ``[ocean]`` tables (which the flight software itself never reads)."""
    mission = load_mission(path)
    validate_checks(mission_checks(mission), path)
    from_mission_tables(read_toml(path), path)
    return mission


def _progress(t_s: float, mode: str) -> None:
    print(f"[run] t = {t_s:7.0f} s  mode {mode}", file=sys.stderr, flush=True)


def run_mission(
    mission_path: str,
    out_dir: Path,
    *,
    seed: int = 0,
    bus: str = "lockstep",
    quiet: bool = False,
    spawn: bool = True,
    realtime: bool = False,
    link: str = "bench",
    bus_config: str | None = None,
    mavlink: str | None = None,
    speed: float | None = None,
    plant: str | None = None,
    ocean: str | None = None,
    overrides: dict[str, Any] | None = None,
    controller: str | None = None,
    station_process: bool | None = False,
    real_nodes: frozenset[str] = frozenset(),
    loss: float = 0.0,
) -> dict[str, Any]:
    """Run ``mission_path`` and write the outputs into ``out_dir``; returns the summary.

    ``plant``/``ocean`` are variation files (sim/variation.py) layered over the mission's own ``[plant]`` /
    ``[ocean]`` tables; ``overrides`` (dotted keys, as a campaign's factors) go on top; ``controller``
    replaces the mission's ``[controller] kind``. All are validated before anything is written.
    ``bus_config``: python-can's config file for a bus in another process (topology "plant").
    ``mavlink``: a live ground link (``udpout:HOST:PORT`` or ``udp:HOST:PORT``) served while the run goes on;
    with ``link="surface"`` it is behind the surface link model too, and ``loss`` (0 to 0.9) loses that share
    of its datagrams each way, seeded by ``seed`` (tools/gcs/live_surface.py).
    ``speed``: pace the run at ``speed`` x real time (``realtime`` is speed 1; None and not realtime:
    lockstep as fast as it goes).
    ``station_process``: the ground station that records telemetry.rrd runs in its own process
    (tools/gcs/station_process.py), not in the lockstep loop; the recording is the same. None (``duv run``'s
    ``--station auto``): in its own process when the run may last longer than
    :data:`STATION_PROCESS_MIN_S` of simulated time and the machine has a second core, else inline. A
    campaign keeps it inline: its workers already use every core.
    ``real_nodes``: mixed bench, plant nodes that are real hardware on the bus (sim/can_node.py).
    """
    inputs = [p for p in (mission_path, plant, ocean) if p is not None]
    check_out_dir(out_dir, "--out", inputs)  # before anything runs: a bad --out costs no flight
    if speed is not None and not (math.isfinite(speed) and 0.0 < speed <= 1000.0):
        raise ConfigError("--speed", str(speed), "must be a number in (0, 1000] (times real time)")
    if mavlink is not None:
        open_udp_link(mavlink, "--mavlink").close()  # bad endpoint: exit 2 before anything runs
    if not (math.isfinite(loss) and 0.0 <= loss <= 0.9):
        raise ConfigError("--loss", str(loss), "must be a share in [0, 0.9] of the datagrams lost")
    if loss > 0.0 and mavlink is None:
        raise ConfigError("--loss", str(loss), "applies to the live link: needs --mavlink")
    parse_bus_spec(bus)
    if link != "bench" and bus.split(":", 1)[0] not in IN_PROCESS:
        raise ConfigError("--link", link, "surface needs the in-process topology (--bus virtual or lockstep)")
    scenario: Scenario | None = None
    if _is_scenario(mission_path):
        scenario = load_scenario(mission_path)
        mission: Mission = scenario.mission
        mission_path = scenario.mission_path
    else:
        mission = load_mission(mission_path)
    validate_checks(
        scenario.checks if scenario is not None else mission_checks(mission),
        scenario.source if scenario else mission_path,
    )
    if controller is not None:
        if controller not in CONTROLLER_KINDS:
            raise ConfigError("--controller", controller, f"must be one of {', '.join(CONTROLLER_KINDS)}")
        mission = dataclasses.replace(mission, controller=controller)
    variation = Variation.combine(
        from_mission_tables(read_toml(mission_path), mission_path),
        load_variation(plant, ocean),
        from_overrides(overrides or {}, "campaign factors"),
    )
    with staged_dir(out_dir, inputs=[*inputs, mission_path]) as tmp:
        summary = _run_into(
            mission,
            mission_path,
            tmp,
            seed=seed,
            bus=bus,
            quiet=quiet,
            spawn=spawn,
            scenario=scenario,
            realtime=realtime,
            link=link,
            bus_config=bus_config,
            mavlink=mavlink,
            speed=speed,
            variation=variation,
            station_process=station_process,
            real_nodes=real_nodes,
            loss=loss,
        )
    return summary


#: ``--station auto``: a run that may last longer than this [s of simulated time] gets the station process.
#: Starting it (a Python with Rerun and pymavlink) takes ~1-2 s of wall time, which a short run would wait for
#: at its end; a long one (the paper mission: 12,000 s limit) saves the station's ~13 % of its CPU time.
STATION_PROCESS_MIN_S = 3600.0


def use_station_process(limit_s: float, cores: int | None = None) -> bool:
    """``--station auto``: whether a run with this duration limit gets its ground station in a process."""
    n = os.cpu_count() if cores is None else cores
    return limit_s > STATION_PROCESS_MIN_S and (n or 1) > 1


def spawn_nodes(
    mission_path: str, bus: str, mission: Mission, bus_config: str | None = None, mavlink: str | None = None
) -> list[subprocess.Popen[bytes]]:
    """Start the firmware (the flight executable, ``python -m firmware_py --clock sync``) and the safety
    node processes on ``bus`` (topology "plant")."""
    duv = [sys.executable, "-m", "tools"]
    max_depth = str(mission.limits.max_depth_m + 200.0)
    cfg = ["--bus-config", bus_config] if bus_config is not None else []
    return [
        subprocess.Popen(
            firmware_command(bus, mission_path, bus_config=bus_config, clock="sync", mavlink=mavlink)
        ),
        subprocess.Popen([*duv, "hil", "safety", "--bus", bus, "--max-depth", max_depth, *cfg]),
    ]


class LiveLink:
    """The vehicle's MAVLink endpoint on UDP, serviced by the in-process firmware's flight loop.

    :meth:`attach` hands :meth:`service` to the harness's ``FlightLoop`` (``add_service``): it runs after
    each SYNC's tick with the firmware's time, as the flight executable runs its ``GroundLink``
    (docs/architecture.md, "One loop").

    A ground station there (``duv gcs``, MAVProxy, QGroundControl) watches the run live and commands it.
    Without one talking, nothing it does reaches the firmware, so the run is the run without it.
    ``log_source``: the in-memory onboard log (the flash), served over LOG_* as the flight executable serves
    its file (without it the endpoint offered no log: ``duv gcs log download`` got nothing to fetch).
    """

    def __init__(
        self,
        fw: FlightSoftware,
        spec: str,
        log_source: Callable[[], bytes] | None = None,
        link: str = "bench",
        loss: float = 0.0,
        seed: int = 0,
    ) -> None:
        self.spec = spec
        self.fw = fw
        self.surface: LiveSurfaceLink | None = None
        self._t_s = 0.0
        self._up = True
        self._at_surface: Callable[[], bool] = _always_up
        if link == "bench" and loss == 0.0:
            self.ground: GroundLink | None = GroundLink(fw, spec, log_source=log_source)
            self.udp = self.ground.link
            self.endpoint = self.ground.endpoint
            return
        # ``--link surface`` (and/or ``--loss``): the vehicle's end of the live link behind the surface model
        # (tools/gcs/live_surface.py), so a ground station against the run sees the lossy surface link
        self.ground = None
        self.udp = open_udp_link(spec, "--mavlink")
        up = self._is_up if link == "surface" else _always_up
        self.surface = LiveSurfaceLink(self.udp, up, self._sim_s, loss=loss, seed=seed)
        self.endpoint = MavlinkEndpoint(fw, self.surface, t_boot_s=0.0, log_source=log_source)

    def _is_up(self) -> bool:
        return self._up

    def _sim_s(self) -> float:
        return self._t_s

    def attach(self, harness: Harness) -> None:
        """Be serviced by ``harness``'s in-process flight loop (a killed firmware is not stepped, so it
        sends nothing); the surface link is up while the plant's hull is at the surface."""
        assert harness.fw_loop is not None, "the live link needs the firmware in process"
        plant = harness.plant
        self._at_surface = lambda: bool(plant.truth.at_surface)
        harness.fw_loop.add_service(self.service)

    def service(self, t_s: float) -> None:
        """One service of the endpoint at the firmware's time ``t_s`` (after a tick)."""
        if self.ground is not None:
            self.ground.service(t_s)
            return
        self._t_s = t_s
        self._up = self._at_surface()
        self.fw.scheduler.run_service(self.endpoint.service, t_s)
        assert self.surface is not None
        self.surface.pump()  # what the endpoint just queued goes now, if the link and budget allow

    def stats(self) -> dict[str, Any]:
        """Datagrams each way and what the endpoint counted (commands accepted, bad frames...)."""
        link = self.udp
        out: dict[str, Any] = {
            "link": self.spec,
            "tx_datagrams": link.tx_datagrams,
            "rx_datagrams": link.rx_datagrams,
            **self.endpoint.counters.as_dict(),
        }
        if self.surface is not None:
            out["model"] = self.surface.stats()
        return out

    def close(self) -> None:
        self.udp.close()


def _always_up() -> bool:
    return True


#: Simulated seconds per window over which a paced run's speed is measured (min and max in summary.json).
PACING_WINDOW_S = 600.0


def window_speeds(late_s: np.ndarray, period_s: float, steps: int) -> np.ndarray:
    """Speed (simulated / wall time) over every window of ``steps`` steps, from each step's lateness:
    step k starts at k * period + late[k] of wall time."""
    n = len(late_s)
    if n <= steps:
        return np.zeros(0)
    start = np.arange(n) * period_s + late_s
    wall = start[steps:] - start[:-steps]
    return np.asarray((steps * STEP_S) / np.maximum(wall, 1e-9))


def pacing_stats(harness: Harness) -> dict[str, Any]:
    """How well a paced run held its speed: achieved x real time and the step-start jitter."""
    late = harness.rt_late_s
    wall = harness.rt_wall_s
    sim = harness.step_index * STEP_S
    speeds = window_speeds(late, STEP_S / harness.cfg.speed, round(PACING_WINDOW_S / STEP_S))
    return {
        "speed": harness.cfg.speed,
        "achieved_speed": round(sim / wall, 4) if wall > 0 else None,
        "window_s": PACING_WINDOW_S,
        "window_speed_min": round(float(speeds.min()), 4) if len(speeds) else None,
        "window_speed_max": round(float(speeds.max()), 4) if len(speeds) else None,
        "late_steps": harness.rt_overruns,
        "mean_jitter_ms": round(float(late.mean()) * 1e3, 3) if len(late) else 0.0,
        "p99_jitter_ms": round(float(np.percentile(late, 99)) * 1e3, 3) if len(late) else 0.0,
        "max_jitter_ms": round(harness.rt_max_jitter_s * 1e3, 3),
    }


def _run_into(
    mission: Mission,
    mission_path: str,
    tmp: Path,
    *,
    seed: int,
    bus: str,
    quiet: bool,
    spawn: bool,
    scenario: Scenario | None,
    realtime: bool = False,
    link: str = "bench",
    bus_config: str | None = None,
    mavlink: str | None = None,
    speed: float | None = None,
    variation: Variation | None = None,
    station_process: bool | None = False,
    real_nodes: frozenset[str] = frozenset(),
    loss: float = 0.0,
) -> dict[str, Any]:
    t0 = time.perf_counter()
    variation = variation if variation is not None else Variation.none()
    error = ""
    inprocess = bus.split(":", 1)[0] in IN_PROCESS
    # the station is closed last, on every path: after the checks and report below (in its own process it
    # writes telemetry.rrd meanwhile), or at once when the run raises
    closing = contextlib.ExitStack()
    with closing, open(tmp / "can.log", "w", encoding="ascii") as can_log:
        harness = Harness(
            RunConfig(
                mission=mission,
                seed=seed,
                topology="inprocess" if inprocess else "plant",
                bus=bus,
                can_log=can_log,
                progress=None if quiet else _progress,
                max_duration_s=scenario.duration_s if scenario is not None else None,
                actions=schedule(scenario.faults, seed) if scenario is not None else [],
                realtime=realtime or speed is not None,
                speed=speed if speed is not None else 1.0,
                bus_config=bus_config,
                variation=variation,
                real_nodes=real_nodes,
            )
        )
        if station_process is None:
            limit_s = scenario.duration_s if scenario is not None else None
            if limit_s is None:
                limit_s = mission.limits.max_duration_s
            station_process = use_station_process(limit_s)
        # with a core for the station there is one for the report too: warmed up while the mission flies
        report = ReportProcess(tmp / "report.png") if station_process else None
        if report is not None:
            closing.callback(report.kill)  # after a failed run (a finished one has waited for it already)
        # in process, telemetry.rrd is what a ground station receives over MAVLink (tools/gcs)
        gcs: LockstepGroundStation | None = None
        if harness.fw is not None:
            flash = harness.onboard_log
            gcs = LockstepGroundStation(
                harness.fw,
                tmp / "telemetry.rrd",
                name=mission.name,
                seed=seed,
                log_source=flash.getvalue if flash is not None else None,
                link=link,
                process=station_process,
                waypoints=mission_waypoints(mission),
            )
            gcs.attach(harness)
            closing.callback(gcs.close)
        live = None
        if mavlink is not None and harness.fw is not None:
            flash = harness.onboard_log
            live = LiveLink(
                harness.fw,
                mavlink,
                flash.getvalue if flash is not None else None,
                link=link,
                loss=loss,
                seed=seed,
            )
        if live is not None:
            live.attach(harness)
        procs = (
            spawn_nodes(mission_path, bus, mission, bus_config, mavlink) if spawn and not inprocess else []
        )
        if procs:
            harness.kill_hook = procs[0].kill
        try:
            harness.run()
        except LockstepError as exc:
            error = str(exc)
            print(f"[run] {error}", file=sys.stderr)
        finally:
            harness.close()
            if gcs is not None:
                gcs.finish_input()  # its input ends here; closing waits for the recording
            if live is not None:
                live.close()
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.wait(timeout=10)
        return _finish_run(
            tmp,
            mission,
            mission_path,
            harness,
            gcs,
            live,
            scenario,
            seed,
            bus,
            error,
            t0,
            variation,
            station_process=bool(station_process),
            report=report,
        )


def _finish_run(
    tmp: Path,
    mission: Mission,
    mission_path: str,
    harness: Harness,
    gcs: LockstepGroundStation | None,
    live: LiveLink | None,
    scenario: Scenario | None,
    seed: int,
    bus: str,
    error: str,
    t0: float,
    variation: Variation,
    *,
    station_process: bool,
    report: ReportProcess | None = None,
) -> dict[str, Any]:
    """Checks, summary, trace, report and onboard log of a flown run (the station may still be writing).

    With a ``report`` process the report is drawn there while the other outputs are written here."""
    wall = time.perf_counter() - t0
    trace = harness.trace
    if scenario is None:
        checks = evaluate_all(mission, trace, harness.events, harness.modes)
    else:
        checks = {c.name: evaluate(c, trace, harness.events, harness.modes) for c in scenario.checks}
    expect_failure = scenario is not None and scenario.expect_lockstep_failure
    if error or expect_failure:
        ok = bool(error) == expect_failure
        limit = "the lockstep fails with a clear message" if expect_failure else "every SYNC answered"
        checks["lockstep"] = {"ok": ok, "value": error or "no failure", "limit": limit}
    depth = trace.col("depth_m")
    summary: dict[str, Any] = {
        "mission": mission.name,
        "mission_path": mission_path,
        "scenario": scenario.name if scenario is not None else None,
        "expect": scenario.expect if scenario is not None else None,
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
        "bus": bus,
        "station": "process" if station_process and gcs is not None else "inline",
        "can_frames_sent": sum(ep.sent for ep in harness.endpoints),
        "controller": mission.controller,
        "variation": variation.resolved(),
    }
    if gcs is not None:  # the ground link model and its byte counts (tools/gcs/linkmodel.py)
        summary["link"] = gcs.link_stats()
    if harness.cfg.realtime:
        summary["realtime"] = pacing_stats(harness)
    if live is not None:
        summary["mavlink"] = live.stats()
    columns = trace.as_dict()
    title = f"{mission.name} (seed {seed}): {summary['result']}"
    if report is not None:
        report.render(columns, title)
    # the run's 1 Hz trace, so checks can be re-evaluated and runs compared without flying them again
    np.savez_compressed(tmp / "trace.npz", **columns)  # type: ignore[arg-type]
    if gcs is None:  # other processes run the firmware: record the plant's trace instead
        write_recording(tmp / "telemetry.rrd", columns, harness.events, name=mission.name, seed=seed)
    if harness.onboard_log is not None:  # the vehicle's flash, as the science-data download would fetch it
        (tmp / "onboard.log").write_bytes(harness.onboard_log.getvalue())
    if report is None:
        from tools.report import write_report  # matplotlib: imported only by the runs that draw here

        write_report(columns, tmp / "report.png", title)
    (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if report is not None:
        report.wait()
    return summary

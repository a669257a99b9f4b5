"""Fleet runs with one ground station: ``duv run missions/network_trial.toml`` (or ``duv fleet``).

Every vehicle runs in its own lockstep :class:`~hil.harness.Harness` (own in-process CAN bus, firmware and
safety node), ``workers`` of them in parallel processes. Each vehicle's firmware speaks MAVLink as its own
system id through a :class:`~firmware_py.mavlink.endpoint.MavlinkEndpoint` serviced at every 0.1 s step; what
it sends is its downlink, kept as a standard telemetry log (``telemetry_<id>.tlog``: 8-byte big-endian Unix
microseconds, then the MAVLink frame, as MAVProxy writes them). When the vehicles are done, one
:class:`FleetGroundStation` reads the downlinks merged in time order, tells the vehicles apart by the frame's
system id, records both into one ``telemetry.rrd`` (``/fleet/<name>/...``) and builds ``ctd.csv`` from the
DUV_CTD_SAMPLE messages: the science data as an operator receives it, with the position each vehicle reported
(a GPS fix at the surface, dead reckoning underwater).

Nothing is lost silently: fleet.json compares, per vehicle, the samples the firmware logged onboard with the
samples the ground station received (and their sequence gaps), and a run where they differ exits 1. The
simulated clock starts at :data:`~tools.gcs.lockstep.SIM_EPOCH_UNIX_S`, so identical inputs give identical
logs.
"""

from __future__ import annotations

import heapq
import json
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

import protocol.mavlink as pm
from firmware_py.core.mission import Mission
from firmware_py.main_loop import GroundLink
from firmware_py.mavlink.endpoint import MavlinkEndpoint, StreamRates
from hil.fleet import (
    CTD_COLUMNS,
    FleetConfig,
    FleetVehicle,
    load_fleet,
    position_error_summary,
    vehicle_harness,
    vehicle_summary,
    write_ctd_csv,
)
from hil.geodesy import xy_from_latlon
from hil.harness import Harness
from sim.ocean_config import OCEAN_JSON, write_ocean_json
from tools.engine import EngineSpec, dask_client
from tools.gcs.blueprint import build_fleet_blueprint
from tools.gcs.hub import FleetHub
from tools.gcs.linkmodel import LINK_MODELS, SurfaceLink
from tools.gcs.lockstep import SIM_EPOCH_UNIX_S, open_recording, recording_id
from tools.gcs.recorder import RerunRecorder
from tools.gcs.station import GroundStation
from tools.gcs.tlog import TlogLink, frame_system_id, read_tlog
from tools.output_dir import check_out_dir, staged_dir
from userinput.errors import ConfigError

_INT32_UNKNOWN = 2**31 - 1
#: The 1 Hz truth track columns kept per vehicle (trace_<id>.csv).
TRACE_COLUMNS: tuple[str, ...] = ("t_s", "x_m", "y_m", "depth_m", "mode")


# ---------------------------------------------------------- the downlink
class DownlinkTap:
    """A harness step hook: the vehicle's MAVLink endpoint (its own system id), writing into a tlog.

    ``link="surface"`` puts :class:`~tools.gcs.linkmodel.SurfaceLink` in between: frames cross (and are
    stamped in the tlog) only while the hull is at the surface, within the link's byte budget.
    """

    def __init__(
        self, path: Path, system_id: int, rates: StreamRates, link: str = "bench", live: str | None = None
    ) -> None:
        if link not in LINK_MODELS:
            raise ConfigError("--link", link, f"must be one of {', '.join(LINK_MODELS)}")
        self.path = path
        self.system_id = system_id
        self.rates = rates
        self._fh = open(path, "wb", buffering=1 << 20)  # noqa: SIM115 - closed in close()
        self._t_s = 0.0
        self._up = True
        self.link = TlogLink(self._fh, self._unix_s)
        self.downlink = SurfaceLink(self.link, self._is_up, self._sim_s) if link == "surface" else None
        self.endpoint: MavlinkEndpoint | None = None
        #: ``live``: a second endpoint (same system id) on UDP to the fleet hub, for a live ground station
        self.live_spec = live
        self.live: GroundLink | None = None

    def _unix_s(self) -> float:
        return SIM_EPOCH_UNIX_S + self._t_s

    def _sim_s(self) -> float:
        return self._t_s

    def _is_up(self) -> bool:
        return self._up

    def __call__(self, harness: Harness) -> None:
        if not harness.firmware_alive or harness.fw is None:
            return  # a dead firmware sends nothing
        if self.endpoint is None:
            self.endpoint = MavlinkEndpoint(
                harness.fw,
                self.downlink if self.downlink is not None else self.link,
                system_id=self.system_id,
                rates=self.rates,
                clock_unix_s=self._unix_s,
                t_boot_s=0.0,
            )
            if self.live_spec is not None:
                # the vehicle's flash, served over LOG_* as `duv run --mavlink` serves it (without it the
                # science-log download against a fleet's vehicle stalled at "0 of 0 bytes")
                flash = harness.onboard_log
                self.live = GroundLink(
                    harness.fw,
                    self.live_spec,
                    system_id=self.system_id,
                    log_source=flash.getvalue if flash is not None else None,
                )
        self._t_s = float(harness.plant.t_s)
        self._up = bool(harness.plant.truth.at_surface)
        self.endpoint.service(self._t_s)
        if self.downlink is not None:
            self.downlink.pump()  # what the endpoint just queued goes now, if the link and budget allow
        if self.live is not None:
            self.live.service(self._t_s)

    def link_stats(self) -> dict[str, Any]:
        """The link model and, for ``surface``, what it queued, sent, superseded, dropped and still holds."""
        if self.downlink is None:
            return {"model": "bench"}
        return {
            "model": "surface",
            "bytes_per_s": self.downlink.cfg.bytes_per_s,
            "queue_bytes": self.downlink.cfg.queue_bytes,
            "up_s": round(self.downlink.up_s, 1),
            "ctd_still_queued": self.downlink.pending_of(pm.MSG_ID_DUV_CTD_SAMPLE),
            **self.downlink.stats(),
        }

    def live_stats(self) -> dict[str, Any] | None:
        """The live endpoint's datagrams and counters (None without ``live``)."""
        if self.live is None:
            return None
        return {
            "tx_datagrams": self.live.link.tx_datagrams,
            "rx_datagrams": self.live.link.rx_datagrams,
            **self.live.endpoint.counters.as_dict(),
        }

    def close(self) -> None:
        """Flush and close the tlog (and the live socket)."""
        self._fh.close()
        if self.live is not None:
            self.live.close()


def run_vehicle(
    cfg: FleetConfig,
    v: FleetVehicle,
    tlog: Path,
    max_duration_s: float | None,
    quiet: bool,
    bus: str,
    link: str = "bench",
    live: str | None = None,
    speed: float | None = None,
) -> dict[str, Any]:
    """Run one vehicle with its downlink tap; returns its summary and 1 Hz truth track (a worker's job).

    ``live``: also stream to the fleet hub (:class:`~tools.gcs.hub.FleetHub`); ``speed``: pace at that many
    times real time.
    """
    tap = DownlinkTap(tlog, v.system_id, cfg.rates, link, live)
    try:
        h = vehicle_harness(cfg, v, max_duration_s=max_duration_s, quiet=quiet, step_hooks=(tap,), bus=bus)
        if speed is not None:
            h.cfg.realtime, h.cfg.speed = True, speed
        t0 = time.perf_counter()
        try:
            h.run()
        finally:
            h.close()
    finally:
        tap.close()
    summary = vehicle_summary(h, v, time.perf_counter() - t0)
    summary["downlink"] = {
        "datagrams": tap.link.datagrams,
        "bytes": tap.link.bytes,
        "tlog": tlog.name,
        "link": tap.link_stats(),
    }
    if live is not None:
        summary["live"] = tap.live_stats()
    trace = {k: h.trace.col(k).copy() for k in TRACE_COLUMNS}
    if not quiet:
        print(
            f"[fleet] {v.name} done: {summary['sim_time_s'] / 3600.0:.1f} h simulated in "
            f"{summary['wall_time_s']:.0f} s ({summary['rtf']:.0f}x), {summary['end_reason']}",
            file=sys.stderr,
            flush=True,
        )
    return {"summary": summary, "trace": trace}


def _run_vehicle_job(
    args: tuple[FleetConfig, FleetVehicle, Path, float | None, bool, str, str, str | None, float | None],
) -> dict[str, Any]:
    return run_vehicle(*args)


# ---------------------------------------------------- the ground station
class _CtdCollector:
    """A station listener keeping every DUV_CTD_SAMPLE (the science data) as rows."""

    def __init__(self) -> None:
        self.rows: list[tuple[float, ...]] = []

    def __call__(self, msg: Any) -> None:
        if msg.get_msgId() == pm.MSG_ID_DUV_CTD_SAMPLE:
            self.rows.append(
                (
                    msg.time_boot_ms / 1000.0,
                    float(msg.sample_seq),
                    float(msg.conductivity),
                    float(msg.temperature),
                    float(msg.pressure),
                    float(msg.depth),
                    float(msg.lat),
                    float(msg.lon),
                    float(msg.position_estimated),
                )
            )


class FleetGroundStation:
    """One ground station for a whole fleet: a :class:`GroundStation` per system id, one recording."""

    def __init__(self, cfg: FleetConfig, rrd_path: Path) -> None:
        self.cfg = cfg
        roots = [f"/fleet/{v.name}" for v in cfg.vehicles]
        self.recording_id = recording_id(cfg.name, cfg.seed)
        self.recording = open_recording(
            rrd_path, name=cfg.name, seed=cfg.seed, blueprint=build_fleet_blueprint(roots)
        )
        self.recorders: dict[int, RerunRecorder] = {}
        self.stations: dict[int, GroundStation] = {}
        self.ctd: dict[int, _CtdCollector] = {}
        self.unknown_system = 0  # frames from a system id that is not in the fleet
        origin = (cfg.origin_lat_deg, cfg.origin_lon_deg)
        for v, root in zip(cfg.vehicles, roots, strict=True):
            rec = RerunRecorder(self.recording, flush_rows=1 << 16, root=root, label=v.name)
            st = GroundStation(
                _NoUplink(),
                recorder=rec,
                target_system=v.system_id,
                origin_deg=origin,
                clock_unix_s=_no_clock,
            )
            coll = _CtdCollector()
            st.listeners.append(coll)
            self.recorders[v.system_id], self.stations[v.system_id], self.ctd[v.system_id] = rec, st, coll

    def ingest(self, tlogs: list[Path], progress: Callable[[int], None] | None = None) -> int:
        """Feed the downlinks merged in time order; returns the frames read."""
        n = 0
        for _t_us, frame in heapq.merge(*(read_tlog(p) for p in tlogs), key=lambda r: r[0]):
            st = self.stations.get(frame_system_id(frame))
            if st is None:
                self.unknown_system += 1
            else:
                st.feed(frame)
            n += 1
            if progress is not None and n % 500_000 == 0:
                progress(n)
        return n

    def close(self) -> None:
        """Flush every vehicle's rows and finish the recording file."""
        for rec in self.recorders.values():
            rec.close()
        self.recording.disconnect()


class _NoUplink:
    """The fleet ground station only listens: nothing to receive from, sending is a programming error."""

    def send(self, data: bytes) -> None:
        raise RuntimeError("the fleet ground station has no uplink")

    def recv(self) -> bytes | None:
        return None


def _no_clock() -> float:
    return SIM_EPOCH_UNIX_S  # no signing in a fleet run: the clock is never read for a timestamp


# ------------------------------------------------------------ assembling
def received_ctd(
    cfg: FleetConfig, v: FleetVehicle, rows: list[tuple[float, ...]], trace: dict[str, np.ndarray]
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """One vehicle's received CTD samples as :data:`CTD_COLUMNS`, and what was checked about them."""
    a = np.asarray(rows, dtype=float).reshape(-1, 9)
    t, seq, cond, temp, pres, depth, lat_e7, lon_e7, est = a.T
    positioned = (lat_e7 != _INT32_UNKNOWN) & (lon_e7 != _INT32_UNKNOWN)
    # sample_seq counts from 1 at boot: numbers below the highest one received that never came are gaps
    unique = np.unique(seq)
    gaps = int(unique[-1]) - unique.size if unique.size else 0
    duplicates = int(seq.size - unique.size)
    keep = positioned
    lat = lat_e7[keep] / 1e7
    lon = lon_e7[keep] / 1e7
    x, y = xy_from_latlon(lat, lon, cfg.origin_lat_deg, cfg.origin_lon_deg)
    tt = trace["t_s"]
    err = np.hypot(x - np.interp(t[keep], tt, trace["x_m"]), y - np.interp(t[keep], tt, trace["y_m"]))
    cols = {
        "system_id": np.full(int(keep.sum()), float(v.system_id)),
        "t_s": t[keep],
        "x_m": x,
        "y_m": y,
        "lat_deg": lat,
        "lon_deg": lon,
        "pressure_dbar": pres[keep],
        "temperature_c": temp[keep],
        "conductivity_s_per_m": cond[keep],
        "depth_m": depth[keep],
        "position_estimated": est[keep],
        "position_error_m": err,
    }
    dr = est[keep] > 0.5
    stats: dict[str, Any] = {
        "received": int(seq.size),
        "sequence_gaps": gaps,
        "duplicates": duplicates,
        "without_position": int((~positioned).sum()),
        "written": int(keep.sum()),
        "position_error_m": position_error_summary(err, dr),
    }
    return cols, stats


def check_fleet(path: str) -> tuple[FleetConfig, list[Mission]]:
    """Validate a fleet file as ``duv mission check`` does: the fleet, then every vehicle's mission in full.

    Each mission passes what ``duv run`` checks (``load_mission_file``: the schema, the checks' signals, the
    ``[plant]``/``[ocean]`` tables) and must fit its limits from that vehicle's launch point
    (:func:`firmware_py.core.mission.check_fit`). ConfigError names the fleet file and the vehicle.
    """
    from firmware_py.core.mission import check_fit
    from tools.run_mission import load_mission_file

    cfg = load_fleet(path)
    missions = []
    for i, v in enumerate(cfg.vehicles):
        mission = load_mission_file(v.mission_path)
        try:
            check_fit(mission, v.lat_deg, v.lon_deg)
        except ConfigError as exc:
            where = f"vehicle[{i}] {v.name} of {path}, launched at {v.lat_deg:g}, {v.lon_deg:g}"
            raise ConfigError(exc.source, exc.field, f"{exc.allowed} ({where})") from None
        missions.append(mission)
    return cfg, missions


def run_fleet(
    cfg: FleetConfig,
    out_dir: Path,
    *,
    max_duration_s: float | None = None,
    workers: int = 1,
    quiet: bool = False,
    bus: str = "lockstep",
    link: str = "bench",
    scheduler: str | None = None,
    mavlink: str | None = None,
    speed: float | None = None,
) -> dict[str, Any]:
    """Run every vehicle, then the ground station, and write the run directory; returns fleet.json's content.

    Outputs go to a staging folder beside ``out_dir`` and are moved into place only when complete;
    ``out_dir`` is checked first and only an empty directory or a previous output of ours is replaced
    (:mod:`tools.output_dir`).
    ``mavlink``: stream every vehicle live (its own system id) through one hub to a ground station there;
    ``speed``: pace each vehicle at that many times real time.
    """
    check_out_dir(out_dir, "--out", [cfg.source])  # before any vehicle flies
    t0 = time.perf_counter()
    hub = FleetHub(mavlink) if mavlink is not None else None
    live = hub.vehicle_spec if hub is not None else None
    with staged_dir(out_dir, inputs=[cfg.source]) as tmp:
        jobs = [
            (cfg, v, tmp / f"telemetry_{v.system_id}.tlog", max_duration_s, quiet, bus, link, live, speed)
            for v in cfg.vehicles
        ]
        try:
            if (workers > 1 and len(jobs) > 1) or scheduler:
                # the project's one engine for parallel work (tools/engine.py): a local cluster or a scheduler
                engine = EngineSpec(scheduler=scheduler, workers=min(workers, len(jobs)))
                with dask_client(engine, quiet=quiet) as client:
                    futures = [client.submit(_run_vehicle_job, j, pure=False) for j in jobs]
                    results = client.gather(
                        futures
                    )  # in vehicle order; a vehicle's exception re-raised as is
            else:
                results = [_run_vehicle_job(j) for j in jobs]
        finally:
            if hub is not None:
                hub.close()
        t_vehicles = time.perf_counter() - t0
        meta = _ground_station(cfg, tmp, results, quiet)
        meta.update(
            {
                "bus": bus,
                "link": link,
                "workers": workers,
                "live": hub.stats() if hub is not None else None,
                "vehicles_wall_time_s": round(t_vehicles, 2),
                "wall_time_s": round(time.perf_counter() - t0, 2),
            }
        )
        sim_max = max(r["summary"]["sim_time_s"] for r in results)
        meta["fleet_rtf"] = round(sim_max / meta["wall_time_s"], 1) if meta["wall_time_s"] > 0 else None
        (tmp / "fleet.json").write_text(json.dumps(meta, indent=2) + "\n")
        # the ocean flown in, for duv fields to rebuild the same truth (sim.ocean_config.load_run_ocean)
        write_ocean_json(tmp / OCEAN_JSON, cfg.ocean_config(), cfg.seed)
    return meta


def _ground_station(
    cfg: FleetConfig, tmp: Path, results: list[dict[str, Any]], quiet: bool
) -> dict[str, Any]:
    """Ingest the downlinks, write telemetry.rrd, ctd.csv and the traces; returns fleet.json's content."""
    t0 = time.perf_counter()
    gcs = FleetGroundStation(cfg, tmp / "telemetry.rrd")

    def progress(n: int) -> None:
        if not quiet:
            print(f"[fleet] ground station: {n} frames", file=sys.stderr, flush=True)

    frames = gcs.ingest([tmp / f"telemetry_{v.system_id}.tlog" for v in cfg.vehicles], progress)
    gcs.close()
    parts: list[dict[str, np.ndarray]] = []
    vehicles: list[dict[str, Any]] = []
    complete = True
    for v, r in zip(cfg.vehicles, results, strict=True):
        cols, stats = received_ctd(cfg, v, gcs.ctd[v.system_id].rows, r["trace"])
        st = gcs.stations[v.system_id]
        summary = r["summary"]
        # every logged sample arrived, or (surface link) is still queued onboard for the next surfacing;
        # none dropped, none missing from the sequence
        queued = int(summary["downlink"]["link"].get("ctd_still_queued", 0))
        stats["still_queued_onboard"] = queued
        ok = (
            stats["received"] + queued == summary["onboard_ctd_samples"]
            and stats["sequence_gaps"] == 0
            and stats["duplicates"] == 0
        )
        complete &= ok
        summary["ground_station"] = {
            "messages": st.messages,
            "seq_lost": st.counters.seq_lost,
            "bad_crc": st.counters.rx_bad_crc,
            "ctd": stats,
            "ctd_complete": ok,
        }
        summary["ctd_samples"] = stats["written"]
        vehicles.append(summary)
        parts.append(cols)
        tr = r["trace"]
        np.savetxt(
            tmp / f"trace_{v.system_id}.csv",
            np.column_stack([tr[k] for k in TRACE_COLUMNS]),
            delimiter=",",
            header=",".join(TRACE_COLUMNS),
            comments="",
            fmt="%.3f",
        )
    ctd = {c: np.concatenate([p[c] for p in parts]) for c in CTD_COLUMNS}
    write_ctd_csv(tmp / "ctd.csv", ctd)
    return {
        "name": cfg.name,
        "fleet_file": cfg.source,
        "seed": cfg.seed,
        "ocean": cfg.ocean_config().as_dict(),
        "origin_lat_deg": cfg.origin_lat_deg,
        "origin_lon_deg": cfg.origin_lon_deg,
        "recording_id": gcs.recording_id,
        "position_source": "as reported in DUV_CTD_SAMPLE: GPS fix at the surface, dead reckoning below",
        "stream_rates_hz": asdict(cfg.rates),
        "ground_station_frames": frames,
        "ground_station_unknown_system": gcs.unknown_system,
        "ground_station_wall_time_s": round(time.perf_counter() - t0, 2),
        "ctd_samples": int(ctd["t_s"].size),
        "ctd_complete": complete,
        "vehicle_sim_time_s": sum(s["sim_time_s"] for s in vehicles),
        "vehicles": vehicles,
    }

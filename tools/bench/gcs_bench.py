"""Ground-station throughput: MAVLink messages decoded and logged to Rerun per second.

A vehicle endpoint (flight software core fed plausible surface readings and a CTD sample every 2 s, default
stream rates) is serviced for a stretch of simulated time into a MemoryLink; the datagrams are captured, then
timed through :meth:`GroundStation.feed` into a :class:`RerunRecorder` on an in-memory recording, flush
included. ``gcs_msgs_per_s`` = messages / wall seconds (median of the repeats); ``gcs_us_per_msg`` its
inverse. ``gcs_sim_msgs_per_s`` is the vehicle's message rate per simulated second, so
``gcs_msgs_per_s / gcs_sim_msgs_per_s`` is the real-time factor the ground station alone could keep up with.
"""

from __future__ import annotations

import math
import statistics
import time

import rerun as rr

from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from tools.gcs.recorder import RerunRecorder
from tools.gcs.station import GroundStation

_MISSION = "missions/paper_dual_mode.toml"


def _capture(sim_s: float) -> list[bytes]:
    fw = build_flight_software(load_mission(_MISSION), auto_start=False)
    veh, gnd = memory_link_pair(1 << 20)
    ep = MavlinkEndpoint(fw, veh)
    si = fw.inputs
    for k in range(1, round(sim_s / 0.1) + 1):
        t = k * 0.1
        si.pressure_dbar, si.t_pressure_s = 0.3, t
        si.q0, si.q1, si.q2, si.q3 = math.cos(0.25), 0.0, 0.0, math.sin(0.25)
        si.p_rps = si.q_rps = si.r_rps = 0.0
        si.t_ahrs_s = t
        tg = fw.targets
        si.m_b_kg, si.r_mrx_m, si.gamma_rad, si.t_actuator_s = tg.m_b_kg, tg.r_mrx_m, tg.gamma_rad, t
        si.leak, si.t_leak_s = 0.0, t
        si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.5, 1.25, 990.0 - 1e-3 * t, t
        si.t_can_rx_s = t
        si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.25, 109.5, 1.0, t
        if k % 20 == 0:
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 5.3, 28.0, 0.3, t
        fw.tick(t)
        ep.service(t)
    out = []
    while (d := gnd.recv()) is not None:
        out.append(d)
    return out


def run(quick: bool) -> dict[str, float]:
    sim_s = 300.0 if quick else 1800.0
    repeats = 3 if quick else 7
    datagrams = _capture(sim_s)
    rates: list[float] = []
    n = 0
    for _ in range(repeats):
        rec = rr.RecordingStream("duv-bench", send_properties=False)
        rec.memory_recording()
        _, gnd = memory_link_pair()
        station = GroundStation(gnd, recorder=RerunRecorder(rec, flush_rows=0))
        t0 = time.perf_counter()
        n = 0
        for d in datagrams:
            n += station.feed(d)
        station.recorder.close()  # type: ignore[union-attr]
        rates.append(n / (time.perf_counter() - t0))
        rec.disconnect()
    rate = statistics.median(rates)
    return {
        "gcs_msgs_per_s": round(rate, 1),
        "gcs_us_per_msg": round(1e6 / rate, 2),
        "gcs_sim_msgs_per_s": round(n / sim_s, 2),
    }

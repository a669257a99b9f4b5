"""The mode list (AVAILABLE_MODES) reaches a ground station over the ``surface`` link within a surfacing.

Before: MAVProxy with tools/mavproxy_duv.py over ``duv run --link surface --speed 10`` never had the whole
list. It asks (REQUEST_MESSAGE 435, all modes) on a HEARTBEAT, again every 2 s of wall time until it has every
mode; the vehicle answers with one AVAILABLE_MODES per mode. The surface link queued those answers as
science, first in, first out, behind the dive's CTD samples, and a surfacing does not drain a dive's backlog
(the paper mission ends with 194 kB still queued): the answers, and each repeat's 11 copies, waited for a
later surfacing, or for ever. Now AVAILABLE_MODES goes first out with the mission protocol's frames, and a
copy of one still waiting is not queued again (tools/gcs/linkmodel.py ``CONTROL_MSG_IDS``).

GIVEN the vehicle's MAVLink endpoint and a ground station speaking pymavlink's own ``all`` dialect (MAVProxy's
default) over the surface link model, in simulated time, WHEN the vehicle surfaces from a 30-minute dive
with 0.5 Hz CTD samples queued and the ground asks as tools/mavproxy_duv.py does at ``--speed 10``, THEN the
ground has all 11 modes, named, within seconds of the surfacing, and the CTD backlog still arrives whole
and in order behind them.
"""

from __future__ import annotations

from typing import Any

from pymavlink.dialects.v20 import all as mav_all

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.standard_modes import N_MODES
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tools.gcs.linkmodel import SurfaceLinkConfig, frame_msg_id, frame_payload, surface_link_pair

DT_S = 0.1
DIVE_S = 1800.0
#: current_crossing's surface leg; the dive's CTD backlog takes longer than this to drain at 300 B/s.
WINDOW_S = 120.0
#: tools/mavproxy_duv.py asks every REQUEST_PERIOD_S = 2 s of wall time: at --speed 10, 20 s simulated.
ASK_PERIOD_S = 20.0
AVAILABLE_MODES = int(mav_all.MAVLINK_MSG_ID_AVAILABLE_MODES)
DUV_CTD_SAMPLE = pm.MSG_ID_DUV_CTD_SAMPLE


class _Station:
    """The ground: pymavlink's ``all`` dialect, asking for the modes as tools/mavproxy_duv.py does."""

    def __init__(self, link: Any) -> None:
        self.link = link
        self.mav = mav_all.MAVLink(None, srcSystem=255, srcComponent=190)
        self.names: dict[int, str] = {}
        self.expected = -1
        self.t_asked = -1e9
        self.asked = 0
        self.ctd_seq: list[int] = []
        self.t_complete = -1.0

    @property
    def complete(self) -> bool:
        return self.expected > 0 and len(self.names) >= self.expected

    def feed(self, t: float, data: bytes) -> None:
        if frame_msg_id(data) == DUV_CTD_SAMPLE:  # not in `all` (MAVProxy's module registers it): by hand
            self.ctd_seq.append(int.from_bytes(frame_payload(data)[4:8], "little"))  # after time_boot_ms
        for m in self.mav.parse_buffer(data) or []:
            kind = m.get_type()
            if kind == "HEARTBEAT" and not self.complete and t - self.t_asked >= ASK_PERIOD_S:
                self.t_asked = t
                self.asked += 1
                cmd = self.mav.command_long_encode(
                    m.get_srcSystem(), m.get_srcComponent(), 512, 0, AVAILABLE_MODES, 0, 0, 0, 0, 0, 0
                )  # MAV_CMD_REQUEST_MESSAGE, param2 0: every mode
                self.link.send(cmd.pack(self.mav))
            elif kind == "AVAILABLE_MODES":
                self.expected = int(m.number_modes)
                self.names[int(m.custom_mode)] = str(m.mode_name).rstrip("\0")
                if self.complete and self.t_complete < 0.0:
                    self.t_complete = t


def test_the_mode_list_completes_within_a_surfacing_behind_a_dives_ctd_backlog() -> None:
    fw = paper_flight_software()
    t = 0.0
    up = False
    veh, gnd = memory_link_pair(1 << 16)
    down, upl = surface_link_pair(veh, gnd, lambda: up, lambda: t, SurfaceLinkConfig(bytes_per_s=300.0))
    endpoint = MavlinkEndpoint(fw, down)
    station = _Station(upl)
    si = fw.inputs
    most_waiting = 0
    k = 0
    t_up = DIVE_S
    while t < DIVE_S + WINDOW_S - 1e-9:
        k += 1
        t = round(k * DT_S, 9)
        up = t >= t_up
        feed_sensors(fw, t, 0.3 if up else 100.0)
        if k % 20 == 0:  # the CTD at 0.5 Hz: one DUV_CTD_SAMPLE each, queued while submerged
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5, 15.0, si.pressure_dbar, t
        fw.tick(t)
        endpoint.service(t)
        down.pump()
        upl.pump()
        while (data := gnd.recv()) is not None:
            station.feed(t, data)
        most_waiting = max(most_waiting, down.pending_of(AVAILABLE_MODES))
    ctd_queued = endpoint.telemetry.ctd_seq
    assert ctd_queued >= DIVE_S / 2.0 - 1  # the dive's backlog: ~40 kB, more than the window drains
    assert down.pending_of(DUV_CTD_SAMPLE) > 0, "the window drained the whole backlog: the test shows nothing"
    assert station.complete, (
        f"{len(station.names)}/{station.expected} modes after a {WINDOW_S:.0f} s surfacing "
        f"({station.asked} requests)"
    )
    # the first snapshot's HEARTBEAT, the request up, 11 x ~35 B down at 300 B/s: ~2 s, not the backlog's
    # minutes
    assert station.t_complete - t_up <= 5.0, station.t_complete - t_up
    assert station.expected == N_MODES
    assert [station.names[int(m)] for m in DuvMode] == [m.name for m in DuvMode]
    assert most_waiting <= N_MODES  # the repeated requests never queued a second copy of a mode
    # the science behind them: in order, nothing lost, the rest still waiting for the next surfacing
    assert station.ctd_seq == list(range(1, len(station.ctd_seq) + 1)) and station.ctd_seq
    assert len(station.ctd_seq) + down.pending_of(DUV_CTD_SAMPLE) == ctd_queued
    assert down.counters.dropped == 0

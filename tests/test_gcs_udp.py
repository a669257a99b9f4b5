"""Over real UDP on 127.0.0.1 (ephemeral ports): plain pymavlink ``mavutil`` as the ground station, and
``duv gcs`` commands end to end. The vehicle is stepped in simulated time from the test's own loop (no
threads, no sleeping); every loop is bounded.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import pytest

from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import UdpLink
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software
from tools.cli import gcs_cmd, main
from tools.gcs import Client, GroundStation


class UdpVehicle:
    """Flight software + endpoint on a UDP socket, sending to ``gcs`` (host, port)."""

    def __init__(self, gcs: tuple[str, int]) -> None:
        self.fw = paper_flight_software()
        self.link = UdpLink(remote=gcs, local=("127.0.0.1", 0))
        self.endpoint = MavlinkEndpoint(self.fw, self.link)
        self.t = 0.0

    def step(self) -> None:
        self.t = round(self.t + 0.1, 6)
        feed_sensors(self.fw, self.t)
        self.fw.tick(self.t)
        self.endpoint.service(self.t)


def test_plain_pymavlink_mavutil_as_the_ground_station(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MAVLINK20", "1")
    from pymavlink import mavutil

    conn: Any = mavutil.mavlink_connection("udpin:127.0.0.1:0", dialect="common", source_system=255)
    vehicle: UdpVehicle | None = None
    try:
        port = conn.port.getsockname()[1]
        vehicle = UdpVehicle(("127.0.0.1", port))
        for _ in range(100):  # the boot votes on ~1 s of depth samples (firmware_py/core/estimator.py)
            if vehicle.fw.mode is not DuvMode.BOOT:
                break
            vehicle.step()
        while conn.recv_match(blocking=False) is not None:
            pass  # what was sent during the boot
        seen: dict[str, Any] = {}
        for _ in range(100):  # 10 s simulated: every 1 Hz stream at least once
            vehicle.step()
            while (m := conn.recv_match(blocking=False)) is not None:
                seen.setdefault(m.get_type(), m)
            if {"HEARTBEAT", "ATTITUDE", "GLOBAL_POSITION_INT"} <= seen.keys():
                break
        hb = seen["HEARTBEAT"]
        assert hb.type == mavutil.mavlink.MAV_TYPE_GENERIC
        assert hb.custom_mode == DuvMode.SURFACE
        assert seen["GLOBAL_POSITION_INT"].lat != 2**31 - 1  # a fix at the surface
        assert abs(seen["ATTITUDE"].pitch - math.pi / 2) < 0.05  # the vertical hull fed to the sensors
        # a command from the foreign ground station is acknowledged and obeyed
        conn.mav.command_long_send(
            1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0, 1, float(DuvMode.SAFE), 0, 0, 0, 0, 0
        )
        ack = None
        for _ in range(20):
            vehicle.step()
            while (m := conn.recv_match(blocking=False)) is not None:
                if m.get_type() == "COMMAND_ACK":
                    ack = m
            if ack is not None:
                break
        assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
        assert vehicle.fw.mode is DuvMode.SAFE
    finally:
        conn.close()
        if vehicle is not None:
            vehicle.link.close()


def test_duv_gcs_cmd_over_udp(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    made: list[UdpVehicle] = []

    def make_client(args: argparse.Namespace, recorder: Any = None) -> Client:
        link = gcs_cmd.open_link(args.connect)  # the real parser and socket
        vehicle = UdpVehicle(link.local_address)
        while vehicle.fw.mode is DuvMode.BOOT and vehicle.t < 10.0:  # the boot votes on ~1 s of samples
            vehicle.step()
        vehicle.fw.command_arm(vehicle.t, force=True)  # no CTD fed: "CTD silent"; mission start needs armed
        made.append(vehicle)
        return Client(GroundStation(link), clock=lambda: vehicle.t, pump=vehicle.step)

    monkeypatch.setattr(gcs_cmd, "_make_client", make_client)
    assert main(["gcs", "--connect", "udp:127.0.0.1:0", "cmd", "mission", "start"]) == 0
    assert "mission start: COMMAND_ACK ACCEPTED" in capsys.readouterr().out
    assert made[0].fw.sequencer.started
    assert main(["gcs", "param", "get", "EST_VZ_TAU_S", "--connect", "udp:127.0.0.1:0"]) == 0
    assert capsys.readouterr().out.strip() == "EST_VZ_TAU_S = 5"
    for v in made:
        v.link.close()

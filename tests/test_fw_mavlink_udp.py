"""UdpLink on the loopback interface (127.0.0.1, ephemeral ports): the endpoint and a ground station talk both
ways; the vehicle learns its peer from the first datagram; wire trouble never raises."""

from __future__ import annotations

import socket
from typing import Any

import pytest

import protocol.mavlink as pm
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import GCS_DEFAULT_PORT, UdpLink, memory_link_pair, parse_udp_endpoint
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MOD, feed_sensors, paper_flight_software
from userinput.errors import ConfigError

LOOPBACK = "127.0.0.1"


def _drain(link: UdpLink, mav: Any, tries: int = 200) -> list[Any]:
    """Read what the loopback delivered. Datagrams to 127.0.0.1 are queued by the kernel at once, but poll a
    little in case the scheduler has not run the receive path yet (a bounded loop of non-blocking reads)."""
    out: list[Any] = []
    empty = 0
    while empty < tries:
        data = link.recv()
        if data is None:
            empty += 1
            if out:
                break
            continue
        out.extend(m for m in pm.parse_bytes(mav, data) if m.get_type() != "BAD_DATA")
    return out


def test_endpoint_and_ground_talk_over_real_udp_loopback() -> None:
    with UdpLink(remote=None, local=(LOOPBACK, 0), learn_peer="first") as ground_link:
        gcs_addr = ground_link.local_address
        with UdpLink(remote=gcs_addr, local=(LOOPBACK, 0)) as vehicle_link:
            fw = paper_flight_software()
            ep = MavlinkEndpoint(fw, vehicle_link)
            gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
            for k in range(11):  # 1 s of simulated time: BOOT -> SURFACE
                feed_sensors(fw, k * 0.1)
                fw.tick(k * 0.1)
                ep.service(k * 0.1)
            down = _drain(ground_link, gcs)
            kinds = [m.get_type() for m in down]
            assert "HEARTBEAT" in kinds and "ATTITUDE" in kinds
            assert ground_link.peer == vehicle_link.local_address  # the ground learnt the vehicle
            hb = [m for m in down if m.get_type() == "HEARTBEAT"][-1]
            assert hb.type == MOD.MAV_TYPE_GENERIC and hb.get_srcSystem() == 1
            # uplink: a command over UDP, answered over UDP
            cmd = gcs.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, DuvMode.SAFE, 0, 0, 0, 0, 0)
            ground_link.send(bytes(cmd.pack(gcs)))
            for k in range(11, 40):
                feed_sensors(fw, k * 0.1)
                fw.tick(k * 0.1)
                ep.service(k * 0.1)
                if ep.counters.rx_ok:
                    break
            assert ep.counters.rx_ok == 1 and fw.mode is DuvMode.SAFE
            acks = [m for m in _drain(ground_link, gcs) if m.get_type() == "COMMAND_ACK"]
            assert [(a.command, a.result) for a in acks] == [
                (MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_RESULT_ACCEPTED)
            ]
            assert vehicle_link.tx_errors == 0 and vehicle_link.rx_datagrams >= 1


def test_vehicle_learns_the_peer_from_the_first_datagram() -> None:
    with UdpLink(local=(LOOPBACK, 0)) as vehicle, UdpLink(remote=None, local=(LOOPBACK, 0)) as first:
        assert vehicle.peer == (LOOPBACK, GCS_DEFAULT_PORT)  # SITL default before anyone talks
        with UdpLink(remote=None, local=(LOOPBACK, 0)) as second:
            first.peer = vehicle.local_address
            second.peer = vehicle.local_address
            first.send(b"one")
            second.send(b"two")
            got = [vehicle.recv() for _ in range(2)]
            assert got == [b"one", b"two"]
            assert vehicle.peer == first.local_address  # the first sender wins
            vehicle.send(b"reply")
            assert first.recv() == b"reply" and second.recv() is None


def test_latest_policy_follows_a_restarted_ground_station() -> None:
    with UdpLink(local=(LOOPBACK, 0), learn_peer="latest") as vehicle:
        for payload in (b"a", b"b"):
            with UdpLink(remote=vehicle.local_address, local=(LOOPBACK, 0)) as gcs:
                gcs.send(payload)
                assert vehicle.recv() == payload and vehicle.peer == gcs.local_address


def test_send_without_a_peer_and_to_a_closed_port_never_raises() -> None:
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind((LOOPBACK, 0))
    closed_port = probe.getsockname()[1]
    probe.close()  # nobody listens there now
    with UdpLink(remote=None, local=(LOOPBACK, 0)) as link:
        link.send(b"x")
        assert link.tx_errors == 1 and link.recv() is None
        link.peer = (LOOPBACK, closed_port)
        for _ in range(3):
            link.send(b"y")  # Linux may answer with ICMP port-unreachable: reported later, never raised
        assert link.recv() is None
        assert link.tx_datagrams + link.tx_errors == 4


def test_bind_failure_and_bad_endpoints_are_config_errors() -> None:
    with UdpLink(remote=None, local=(LOOPBACK, 0)) as taken, pytest.raises(ConfigError, match="cannot bind"):
        UdpLink(local=taken.local_address)
    assert parse_udp_endpoint("udp:127.0.0.1:14550") == ("127.0.0.1", 14550)
    assert parse_udp_endpoint("localhost:0") == ("localhost", 0)
    for bad in ("udp:127.0.0.1", "udp::14550", "127.0.0.1:70000", "127.0.0.1:port"):
        with pytest.raises(ConfigError, match="udp:HOST:PORT"):
            parse_udp_endpoint(bad, "--connect")


def test_memory_link_pair_is_bounded_and_drops_the_oldest() -> None:
    a, b = memory_link_pair(capacity=2)
    for payload in (b"1", b"2", b"3"):
        a.send(payload)
    assert b.dropped == 1 and b.pending() == 2
    assert [b.recv(), b.recv(), b.recv()] == [b"2", b"3", None]
    b.send(b"back")
    assert a.recv() == b"back"

"""Commands and parameters from the ground station: results shown, timeouts clear, signing enforced.

The vehicle (flight software core + MAVLink endpoint) and the ground station share a MemoryLink; the
client's ``pump`` steps the vehicle 0.1 s of simulated time and its clock is that simulated time, so every
wait is deterministic and nothing sleeps.
"""

from __future__ import annotations

import argparse

import pytest

from firmware_py.core.flight import FlightSoftware
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import KEY, T0_UNIX_S, feed_sensors, paper_flight_software
from tools.cli import gcs_cmd
from tools.gcs import Client, GcsTimeoutError, GroundStation
from userinput.errors import ConfigError

ACCEPTED, DENIED = 0, 2


class Rig:
    """Vehicle and ground station on simulated time; ``vehicle_key`` / ``ground_key`` sign each side."""

    def __init__(
        self, vehicle_key: bytes | None = None, ground_key: bytes | None = None, armed: bool = True
    ) -> None:
        self.t = 0.0
        self.fw: FlightSoftware = paper_flight_software()
        veh, gnd = memory_link_pair()
        self.endpoint = MavlinkEndpoint(self.fw, veh, key=vehicle_key, clock_unix_s=self.unix_s)
        self.station = GroundStation(gnd, key=ground_key, clock_unix_s=self.unix_s)
        self.client = Client(self.station, clock=lambda: self.t, pump=self.step)
        for _ in range(10):  # boot to SURFACE
            self.step()
        # feed_sensors gives no CTD, so the pre-arm checks fail on "CTD silent": force-armed, as the
        # commands below (mission start, abort) need an armed vehicle (tests/test_arming*.py test arming)
        if armed:
            self.fw.command_arm(self.t, force=True)

    def unix_s(self) -> float:
        return T0_UNIX_S + self.t

    def step(self) -> None:
        self.t = round(self.t + 0.1, 6)
        feed_sensors(self.fw, self.t)
        self.fw.tick(self.t)
        self.endpoint.service(self.t)


def test_set_mode_accepted_changes_the_vehicle_mode() -> None:
    rig = Rig()
    assert rig.fw.mode is DuvMode.SURFACE
    assert rig.client.set_mode("safe") == ACCEPTED
    assert rig.fw.mode is DuvMode.SAFE
    rig.client.wait_heartbeat(2.0)
    assert rig.station.state.mode == DuvMode.SAFE


def test_a_refused_mode_is_denied_with_the_reason() -> None:
    rig = Rig()
    assert rig.client.set_mode("GLIDE_DOWN") == DENIED
    assert rig.fw.mode is DuvMode.SURFACE
    rig.client.wait_for(lambda: True if rig.station.statustexts else None, 1.0, "STATUSTEXT")
    assert any("GLIDE_DOWN from SURFACE: DENIED" in text for _, _, text in rig.station.statustexts)


def test_mission_start_and_abort() -> None:
    rig = Rig()
    assert rig.client.mission_start() == ACCEPTED
    assert rig.fw.sequencer.started
    assert rig.client.abort() == ACCEPTED
    assert rig.fw.mode is DuvMode.ABORT


def test_unknown_mode_name_is_bad_input() -> None:
    with pytest.raises(ConfigError, match="GLIDE_DOWN"):
        Rig().client.set_mode("NOSUCHMODE")


def test_no_vehicle_times_out_with_a_clear_message() -> None:
    _, gnd = memory_link_pair()
    t = [0.0]

    def tick() -> None:
        t[0] += 0.1

    client = Client(GroundStation(gnd), clock=lambda: t[0], pump=tick)
    with pytest.raises(
        GcsTimeoutError, match="no COMMAND_ACK for MAV_CMD_DO_SET_MODE from system 1 within 3 s"
    ):
        client.set_mode("SAFE", timeout_s=3.0)
    assert 3.0 <= t[0] < 3.5  # it gave up on time (simulated clock)


def test_param_get_set_list() -> None:
    rig = Rig()
    assert rig.client.param_get("EST_VZ_TAU_S") == pytest.approx(5.0)
    assert rig.client.param_set("EST_VZ_TAU_S", 7.5) == pytest.approx(7.5)
    assert rig.fw.params.get("EST_VZ_TAU_S") == pytest.approx(7.5)
    assert rig.client.param_set("EST_VZ_TAU_S", 500.0) == pytest.approx(7.5)  # out of range: refused
    assert rig.fw.params.get("EST_VZ_TAU_S") == pytest.approx(7.5)
    table = rig.client.param_list()
    assert len(table) == len(rig.fw.params.defs)
    assert table["EST_VZ_TAU_S"] == pytest.approx(7.5)
    assert table["SCH_CTL_PER_S"] == 0.1  # float32 on the wire, read back as typed


def test_param_get_of_an_unknown_name_times_out() -> None:
    rig = Rig()
    with pytest.raises(GcsTimeoutError, match="NO_SUCH_PARAM"):
        rig.client.param_get("NO_SUCH_PARAM", timeout_s=1.0)


def test_with_a_key_on_the_vehicle_unsigned_commands_are_rejected_and_signed_accepted() -> None:
    unsigned = Rig(vehicle_key=KEY, ground_key=None)
    with pytest.raises(GcsTimeoutError):
        unsigned.client.set_mode("SAFE", timeout_s=1.5)
    assert unsigned.fw.mode is DuvMode.SURFACE  # nothing happened
    assert unsigned.endpoint.counters.rx_unsigned_rejected >= 3  # every send was refused, none acked
    assert unsigned.endpoint.counters.cmds_accepted == 0

    signed = Rig(vehicle_key=KEY, ground_key=KEY)
    assert signed.client.set_mode("SAFE") == ACCEPTED
    assert signed.fw.mode is DuvMode.SAFE
    assert signed.endpoint.counters.rx_unsigned_rejected == 0
    assert signed.station.counters.rx_bad_signature == 0  # the vehicle's signed replies were accepted


def test_a_ground_station_with_a_key_ignores_an_unsigned_vehicle() -> None:
    rig = Rig(vehicle_key=None, ground_key=KEY)
    with pytest.raises(GcsTimeoutError, match="HEARTBEAT"):
        rig.client.wait_heartbeat(2.0)
    assert rig.station.counters.rx_bad_signature > 0


def _args(**kw: object) -> argparse.Namespace:
    base: dict[str, object] = {"timeout": 3.0, "connect": "udp:127.0.0.1:0", "key": None}
    base.update(kw)
    return argparse.Namespace(**base)


def test_cli_cmd_prints_the_ack_and_sets_the_exit_code(capsys: pytest.CaptureFixture[str]) -> None:
    rig = Rig()
    assert gcs_cmd.run_cmd(_args(command_name="mode", name="SAFE"), rig.client) == 0
    assert "mode SAFE: COMMAND_ACK ACCEPTED" in capsys.readouterr().out
    assert gcs_cmd.run_cmd(_args(command_name="mode", name="GLIDE_DOWN"), rig.client) == 1
    assert "COMMAND_ACK DENIED" in capsys.readouterr().out


def test_cli_param_set_out_of_range_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    rig = Rig()
    assert gcs_cmd.run_param(_args(param_action="set", name="EST_VZ_TAU_S", value="500"), rig.client) == 1
    assert "refused" in capsys.readouterr().out
    with pytest.raises(ConfigError):
        gcs_cmd.run_param(_args(param_action="set", name="EST_VZ_TAU_S", value="fast"), rig.client)


def test_cli_timeout_exits_1_with_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    _, gnd = memory_link_pair()
    t = [0.0]

    def tick() -> None:
        t[0] += 0.1

    client = Client(GroundStation(gnd), clock=lambda: t[0], pump=tick)
    assert gcs_cmd.run_cmd(_args(command_name="abort", timeout=1.0), client) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("duv gcs: error: no HEARTBEAT")


@pytest.mark.parametrize(
    "argv",
    [
        ["gcs", "cmd", "mode", "NOSUCHMODE"],
        ["gcs", "--connect", "tcp:1.2.3.4:5", "cmd", "abort"],
        ["gcs", "--key", "/nonexistent/key", "cmd", "abort"],
        ["gcs", "param", "set", "EST_VZ_TAU_S", "fast", "--connect", "udp:127.0.0.1:0"],
        ["gcs", "cmd", "abort", "--timeout", "-1"],
    ],
)
def test_cli_bad_input_exits_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    from tools.cli import main

    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = int(exc.code or 0)
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error:" in err[0]

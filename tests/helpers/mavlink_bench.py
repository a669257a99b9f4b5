"""Shared set-up for the MAVLink endpoint tests: a flight software core, plausible sensors, a ground side.

Everything runs on simulated time: ``Bench.run(until_s)`` feeds the sensors, ticks the core and services the
endpoint every ``dt_s``; the ground side collects what arrived. No sleeping, no real network.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import MavlinkEndpoint, StreamRates
from firmware_py.udp_link import Link, MemoryLink, memory_link_pair
from protocol.enums import DuvMode
from protocol.mavlink.signing import LinkId, SigningClock, configure_signing, refresh_timestamp

MISSION = Path(__file__).resolve().parents[2] / "missions" / "paper_dual_mode.toml"
T0_UNIX_S = datetime(2026, 3, 1, tzinfo=UTC).timestamp()
KEY = bytes(range(32))
MOD = pm.mavlink_module()

SURFACE_LAT_DEG = 18.25
SURFACE_LON_DEG = 109.5


def paper_flight_software() -> FlightSoftware:
    """The paper's mission, not auto-started (the tests start it by command)."""
    return build_flight_software(load_mission(MISSION), auto_start=False)


def feed_sensors(
    fw: FlightSoftware, t_s: float, depth_m: float = 0.3, pitch_rad: float = math.pi / 2
) -> None:
    """Plausible readings of a vertical vehicle near the surface with a GPS fix (roll 0, heading 0.5 rad)."""
    si = fw.inputs
    si.pressure_dbar = depth_m / 0.9934  # ~0.99 m per dbar near the surface
    si.t_pressure_s = t_s
    heading = 0.5
    cy, sy = math.cos(0.5 * heading), math.sin(0.5 * heading)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    si.q0, si.q1, si.q2, si.q3 = cy * cp, -sy * sp, cy * sp, sy * cp
    si.p_rps, si.q_rps, si.r_rps = 0.01, -0.02, 0.03
    si.t_ahrs_s = t_s
    tg = fw.targets  # ideal actuators: the feedback is the target (no stall fault)
    si.m_b_kg, si.r_mrx_m, si.gamma_rad = tg.m_b_kg, tg.r_mrx_m, tg.gamma_rad
    si.t_actuator_s = si.t_buoyancy_s = si.t_mass_s = t_s  # every actuator node
    si.leak, si.t_leak_s = 0.0, t_s
    si.batt_v, si.batt_a, si.batt_wh, si.t_power_s = 28.5, 1.25, 990.0, t_s
    si.t_can_rx_s = t_s
    if depth_m < 0.5:
        si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = SURFACE_LAT_DEG, SURFACE_LON_DEG, 1.0, t_s


def fly_second(
    fw: FlightSoftware, endpoint: MavlinkEndpoint, t_s: float, after_tick: Callable[[], None] | None = None
) -> float:
    """Ten 0.1 s ticks at the surface (:func:`feed_sensors`, tick, ``after_tick()``, service) from ``t_s``;
    returns the new time. One round of a simulated-time loop against an external ground station."""
    for _ in range(10):
        t_s = round(t_s + 0.1, 6)
        feed_sensors(fw, t_s)
        fw.tick(t_s)
        if after_tick is not None:
            after_tick()
        endpoint.service(t_s)
    return t_s


class Ground:
    """A pymavlink ground station on one end of a link: sends (optionally signed), collects what arrives."""

    def __init__(self, link: Link, key: bytes | None = None, clock_s: list[float] | None = None) -> None:
        self.link = link
        self.mav = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        self.clock_s = clock_s if clock_s is not None else [0.0]
        self.signing_clock = SigningClock(lambda: T0_UNIX_S + self.clock_s[0])
        if key is not None:
            configure_signing(self.mav, key, LinkId.RADIO, self.signing_clock)
        self.received: list[Any] = []

    def pack(self, msg: Any) -> bytes:
        """The wire bytes of ``msg`` (signed when a key is set), advancing the sequence number."""
        if self.mav.signing.secret_key is not None:
            refresh_timestamp(self.mav, self.signing_clock)
        data = bytes(msg.pack(self.mav))
        self.mav.seq = (self.mav.seq + 1) % 256
        return data

    def send(self, msg: Any) -> None:
        self.link.send(self.pack(msg))

    def command(self, cmd: int, *params: float, target: int = 1) -> None:
        p = list(params) + [0.0] * (7 - len(params))
        self.send(self.mav.command_long_encode(target, 1, cmd, 0, *p))

    def poll(self) -> list[Any]:
        """Parse every waiting datagram; returns the new good messages (also kept in :attr:`received`)."""
        new: list[Any] = []
        while (data := self.link.recv()) is not None:
            for m in pm.parse_bytes(self.mav, data):
                if m.get_type() != "BAD_DATA":
                    new.append(m)
        self.received.extend(new)
        return new

    def of(self, kind: str, msgs: list[Any] | None = None) -> list[Any]:
        return [m for m in (self.received if msgs is None else msgs) if m.get_type() == kind]


class Bench:
    """Flight software + endpoint + ground over a memory link, on simulated time."""

    def __init__(
        self, key: bytes | None = None, rates: StreamRates | None = None, ground_key: bytes | None = None
    ) -> None:
        self.fw = paper_flight_software()
        vehicle_link, ground_link = memory_link_pair()
        self.vehicle_link: MemoryLink = vehicle_link
        self.ground_link: MemoryLink = ground_link
        self.t_s = 0.0
        self.clock_s = [0.0]
        self.endpoint = MavlinkEndpoint(
            self.fw,
            vehicle_link,
            key=key,
            rates=rates,
            clock_unix_s=lambda: T0_UNIX_S + self.clock_s[0],
        )
        self.ground = Ground(ground_link, ground_key if ground_key is not None else key, self.clock_s)
        self.depth_m = 0.3
        self._k = 0

    def step(self, dt_s: float = 0.1) -> list[Any]:
        """One control tick at the current time, then advance; returns what the ground received."""
        t = self._k * dt_s  # integer steps: no accumulated rounding
        self.t_s = t
        self.clock_s[0] = t
        feed_sensors(self.fw, t, self.depth_m)
        self.fw.tick(t)
        self.endpoint.service(t)
        self._k += 1
        return self.ground.poll()

    def run(self, duration_s: float, dt_s: float = 0.1) -> list[Any]:
        """Step for ``duration_s`` of simulated time; returns everything received meanwhile."""
        out: list[Any] = []
        for _ in range(round(duration_s / dt_s)):
            out.extend(self.step(dt_s))
        return out

    def mode(self) -> DuvMode:
        """The core's mode now (a call, so type checkers do not carry narrowing across steps)."""
        return self.fw.mode

    def boot_to_surface(self) -> None:
        # the bench feeds no CTD (its tests feed their own samples), so the pre-arm checks fail on "CTD
        # silent": force-armed, as the link tests before arming existed expect an armed vehicle
        self.fw.command_arm(self.t_s, force=True)
        self.run(1.0)
        assert int(self.fw.mode) == int(pm.enum_values("DUV_MODE")["DUV_MODE_SURFACE"])

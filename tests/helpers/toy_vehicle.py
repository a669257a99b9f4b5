"""A kinematic stand-in vehicle and controller for the firmware tests (no plant, no real controller needed).

The toy vehicle turns the firmware's setpoint into motion with first-order lags (pitch, heading, speed), its
actuators follow the targets exactly, and its sensors report the state. It exercises sequencing, modes,
failsafes and logging in closed loop quickly; it says nothing about control quality (the control and HIL tests
do).
"""

from __future__ import annotations

import math
from pathlib import Path

from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.flight import FlightSoftware
from firmware_py.core.mission import Mission
from firmware_py.core.params import ParamStore

PA_PER_DBAR_RHO_G = 1.0 / 1.0197  # ~1 dbar per 1.02 m: inverse used only to make plausible pressures
PAPER_MISSION = Path(__file__).resolve().parents[2] / "missions" / "paper_dual_mode.toml"


class StandInController:
    """Drives gamma to 0 (glide) or pi (vertical) at a fixed rate; counts resets and steps."""

    def __init__(self, gamma_goal_rad: float) -> None:
        self.gamma_goal_rad = gamma_goal_rad
        self.resets = 0
        self.steps = 0

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        self.resets += 1

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        self.steps += 1
        err = self.gamma_goal_rad - nav.gamma_rad
        out.gamma_dot = 0.2 if err > 0.01 else (-0.2 if err < -0.01 else 0.0)
        out.r_mrx_dot = 0.0
        out.m_b_dot = 0.0


class ToyVehicle:
    """Kinematic vehicle: attitude and speed follow the setpoint with lags; ideal actuators and sensors."""

    def __init__(self, fw: FlightSoftware, tau_s: float = 20.0) -> None:
        self.fw = fw
        self.tau_s = tau_s
        self.depth_m = 0.0
        self.pitch = math.pi / 2
        self.heading = 0.0
        self.speed = 0.0
        self.gamma = math.pi
        self.m_b = 0.0
        self.r_mrx = 0.0
        self.t_s = 0.0
        self.leak = 0.0
        self.sensors_alive = True
        self.max_depth_m = 0.0

    def publish(self) -> None:
        si = self.fw.inputs
        t = self.t_s
        si.t_can_rx_s = t
        si.t_ground_link_s = t
        if not self.sensors_alive:
            return
        si.pressure_dbar = self.depth_m * PA_PER_DBAR_RHO_G
        si.t_pressure_s = t
        half = 0.5 * self.pitch
        cy, sy = math.cos(0.5 * self.heading), math.sin(0.5 * self.heading)
        cp, sp = math.cos(half), math.sin(half)
        si.q0, si.q1, si.q2, si.q3 = cy * cp, -sy * sp, cy * sp, sy * cp
        si.p_rps = si.q_rps = si.r_rps = 0.0
        si.t_ahrs_s = t
        si.m_b_kg, si.r_mrx_m, si.gamma_rad = self.m_b, self.r_mrx, self.gamma
        si.t_actuator_s = si.t_buoyancy_s = si.t_mass_s = t  # every actuator node
        si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar = 4.5, 15.0, si.pressure_dbar
        si.t_ctd_s = t
        si.leak = self.leak
        si.t_leak_s = t
        si.batt_v, si.batt_a, si.batt_wh = 28.0, 1.0, 1000.0
        si.t_power_s = t
        if self.depth_m < 0.5:
            si.gps_lat_deg, si.gps_lon_deg, si.gps_fix, si.t_gps_s = 18.0, 110.0, 1.0, t

    def step(self, dt_s: float) -> None:
        fw = self.fw
        sp = fw.setpoint
        k = dt_s / self.tau_s
        self.pitch += (sp.theta_d - self.pitch) * k
        dpsi = math.atan2(math.sin(sp.psi_d - self.heading), math.cos(sp.psi_d - self.heading))
        self.heading += dpsi * k
        self.speed += (sp.u_d - self.speed) * k
        self.depth_m = max(0.0, self.depth_m - self.speed * math.sin(self.pitch) * dt_s)
        self.max_depth_m = max(self.max_depth_m, self.depth_m)
        tg = fw.targets
        self.m_b, self.r_mrx, self.gamma = tg.m_b_kg, tg.r_mrx_m, tg.gamma_rad
        self.t_s += dt_s

    def run(self, until_s: float, dt_s: float = 0.5, stop_mode: int | None = None) -> list[tuple[float, int]]:
        """Advance to ``until_s``; returns the (t_s, mode) changes."""
        modes = [(self.t_s, int(self.fw.mode))]
        while self.t_s < until_s:
            self.publish()
            self.fw.tick(self.t_s)
            if int(self.fw.mode) != modes[-1][1]:
                modes.append((self.t_s, int(self.fw.mode)))
                if stop_mode is not None and int(self.fw.mode) == stop_mode:
                    break
            self.step(dt_s)
        return modes


def standin_flight_software(
    mission: Mission | None, ctl_period_s: float = 0.5, **kwargs: object
) -> FlightSoftware:
    """A FlightSoftware with stand-in controllers and a coarse control period (fast tests)."""
    params = ParamStore()
    assert params.set("SCH_CTL_PER_S", ctl_period_s).name == "ACCEPTED"
    return FlightSoftware(
        mission, StandInController(0.0), StandInController(math.pi), params=params, **kwargs
    )  # type: ignore[arg-type]

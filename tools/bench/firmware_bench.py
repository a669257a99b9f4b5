"""Firmware benchmark: one full 10 Hz tick and its allocations.

A tick is what the CAN node runs at each SYNC: the fresh sensor values into the inputs, the estimator,
failsafes, modes, sequencer and controller, and the actuator frames encoded (the send is a no-op).
``firmware_tick_us``: median wall time of one tick mid-glide in the paper mission with its controller (pid);
``firmware_tick_backstepping_us``: the same with the backstepping glide law (target: within 1.5x of the pid
tick); ``firmware_alloc_blocks`` and ``firmware_alloc_blocks_backstepping``: change of
``sys.getallocatedblocks()`` over 10,000 ticks after warm-up. Targets: < 100 us, ~0 blocks.
"""

from __future__ import annotations

import math
from pathlib import Path

from firmware_py.can_node import FirmwareCanNode
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.flight import FlightSoftware
from firmware_py.core.mission import load_mission
from tools.bench.timing import alloc_blocks, median_us

MISSION = Path(__file__).resolve().parents[2] / "missions" / "paper_dual_mode.toml"


class _StandIn:
    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        return None

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        out.r_mrx_dot = 0.001 * (sp.theta_d - nav.theta)
        out.gamma_dot = 0.01 * (sp.psi_d - nav.psi)
        out.m_b_dot = 0.0


def _controllers(kind: str) -> tuple[object, object, str]:
    try:
        from firmware_py.control import make_controller

        return make_controller(kind), make_controller("vertical"), kind
    except ImportError:
        return _StandIn(), _StandIn(), "stand-in"


class _Driver:
    """Feeds a steady glide at -45 deg through the inputs and ticks the firmware every 0.1 s."""

    def __init__(self, fw: FlightSoftware) -> None:
        self.fw = fw
        self.node = FirmwareCanNode(fw, lambda frame_id, data: None)
        self.t = 0.0
        self.depth = 200.0
        th = math.radians(-45.0)
        si = fw.inputs
        si.q0, si.q1, si.q2, si.q3 = math.cos(th / 2), 0.0, math.sin(th / 2), 0.0
        si.p_rps = si.q_rps = si.r_rps = 0.0
        si.m_b_kg, si.r_mrx_m, si.gamma_rad = 0.4, 0.02, 0.0
        si.batt_v, si.batt_a, si.batt_wh = 28.0, 1.0, 1000.0
        si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar = 4.5, 15.0, 200.0

    def __call__(self) -> None:
        fw = self.fw
        si = fw.inputs
        self.t += 0.1
        self.depth += 0.028
        t = self.t
        si.pressure_dbar = self.depth * 1.0075
        si.t_pressure_s = si.t_ahrs_s = si.t_actuator_s = si.t_can_rx_s = si.t_power_s = si.t_leak_s = t
        si.t_ctd_s = t
        tg = fw.targets  # ideal actuators: the feedback follows the targets (no stall failsafe)
        si.m_b_kg, si.r_mrx_m, si.gamma_rad = tg.m_b_kg, tg.r_mrx_m, tg.gamma_rad
        self.node.run_tick(t)


def _glide_fw(kind: str) -> tuple[FlightSoftware, _Driver, str]:
    mission = load_mission(MISSION)
    glide, vertical, name = _controllers(kind)
    fw = FlightSoftware(mission, glide, vertical, auto_start=False)  # type: ignore[arg-type]
    drv = _Driver(fw)
    for _ in range(3):
        drv()
    fw.command_start_mission(drv.t)
    # jump the sequencer into the first glide leg, mid-glide: the tick then does the full glide chain
    fw.sequencer.begin_mission(drv.t)
    fw.sequencer.next_leg(drv.t)
    fw.modes.mode = fw.modes.mode.__class__.GLIDE_DOWN
    fw._select_controller(fw.modes.mode)
    return fw, drv, name


def run(quick: bool) -> dict[str, float]:
    """The firmware figures (see the module docstring)."""
    repeats = 200 if quick else 2000
    ticks: dict[str, float] = {}
    for kind in ("pid", "backstepping"):
        _, drv, _ = _glide_fw(kind)
        for _ in range(200):
            drv()
        ticks[kind] = median_us(drv, repeats)
    blocks: dict[str, int] = {}
    for kind in ("pid", "backstepping"):
        _, drv2, _ = _glide_fw(kind)
        blocks[kind] = alloc_blocks(drv2, warmup=2000, count=10_000)
    return {
        "firmware_tick_us": ticks["pid"],
        "firmware_tick_backstepping_us": ticks["backstepping"],
        "firmware_alloc_blocks": float(blocks["pid"]),
        "firmware_alloc_blocks_backstepping": float(blocks["backstepping"]),
    }

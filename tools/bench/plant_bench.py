"""Plant benchmarks: step time (RK4 + actuators + ocean lookup + sensors), allocation, real-time factor."""

from __future__ import annotations

import math
import time

from tools.bench.timing import alloc_blocks, median_us


def _plant() -> object:
    from sim.ocean import Ocean
    from sim.parameters import load_params
    from sim.plant import Plant
    from sim.sensors import SensorSuite

    params = load_params("consistent")
    plant = Plant(params, Ocean(seed=1), SensorSuite(seed=1), seed=1)
    plant.set_targets(params.mass.m_b_max, params.mass.r_mrx_max, math.pi)  # pumping, sinking: all paths busy
    return plant


def run(quick: bool) -> dict[str, float]:
    """``plant_step_us`` (median), ``plant_alloc_blocks`` (10,000 steps after warm-up), ``plant_rtf``."""
    plant = _plant()
    step = plant.step  # type: ignore[attr-defined]
    for _ in range(1000):
        step()
    step_us = median_us(step, 50 if quick else 300, 20)
    blocks = alloc_blocks(step, 1000, 10_000)
    n = 2_000 if quick else 20_000
    t0 = time.perf_counter()
    for _ in range(n):
        step()
    wall = time.perf_counter() - t0
    return {
        "plant_step_us": step_us,
        "plant_alloc_blocks": float(blocks),
        "plant_rtf": n * plant.dt_s / wall,  # type: ignore[attr-defined]
    }

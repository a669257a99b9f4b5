"""Why argo_park_glide checks its ascent speed only below 150 m: above it the pump cannot keep up (physics).

In an Argo ascent at a steady depth rate w the net buoyancy must stay at the drag's, so the ballast must
follow the hull's displaced mass, which falls as the hull rises into warm, light upper water (the water's
density falls faster than the hull expands). The pump must then move |d m_d / dz| w; where that exceeds
its 1.5 g/s, no controller can hold w. This pins the default ocean's numbers that docs/control.md quotes.
"""

from __future__ import annotations

from sim.ocean import Ocean, OceanSample
from sim.parameters import load_params
from sim.plant import hull_volume_m3

PUMP_KGPS = 1.5e-3
ASCENT_MPS = 0.5


def _displaced_kg(z_m: float) -> float:
    params = load_params("consistent")
    sample = OceanSample()
    Ocean(seed=0).sample(0.0, 0.0, z_m, 0.0, sample)
    return sample.density_kg_m3 * hull_volume_m3(params, sample.pressure_dbar, sample.temperature_c)


def _pump_needed_kgps(z_deep_m: float, z_shallow_m: float) -> float:
    slope = (_displaced_kg(z_deep_m) - _displaced_kg(z_shallow_m)) / (z_deep_m - z_shallow_m)
    return abs(slope) * ASCENT_MPS


def test_the_pump_keeps_up_below_150_m_and_cannot_above() -> None:
    # the check's window (400 -> 150 m): well inside the pump's rate
    assert _pump_needed_kgps(400.0, 150.0) < 0.5 * PUMP_KGPS
    assert _pump_needed_kgps(200.0, 150.0) < PUMP_KGPS
    # the warm layer: twice the pump's rate, so the ascent slows to ~0.25-0.3 m/s there
    needed = _pump_needed_kgps(125.0, 50.0)
    assert needed > 1.8 * PUMP_KGPS
    assert 0.2 < PUMP_KGPS / needed * ASCENT_MPS < 0.35

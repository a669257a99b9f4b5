"""Band edges of the yos (issue 30, item 2): the inflection look-ahead's model of the turn.

The look-ahead inflects ``k x 2/3 |w| (sin theta_h / sin theta)^(3/2) T`` ahead of a band edge (sequencer.py,
docs/control.md "Band edges"): the net buoyancy ``K_D0 u^2 / (g sin theta)`` runs down at the engine's rated
rate over ``T`` while both glide laws hold the pitch at the next glide's magnitude ``theta_h`` on the present
side. The fast tests pin that model on the shallow yo's asymmetric glides; the slow one flies the steep yo
(-45/+45 deg, 0.4 m/s, the paper's glides), which the shallow yo's fitted priors (0.8 bottom / 1.2 top, the
held pitch not modelled) missed: first bottom 711.0 m, top turn 263.5 m (seed 0, backstepping).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from firmware_py.control.types import NavState
from firmware_py.core.mission import load_mission
from firmware_py.core.params import MisParams, ParamStore
from firmware_py.core.sequencer import COAST_K0_BOTTOM, COAST_K0_TOP, Sequencer

ROOT = Path(__file__).resolve().parents[1]


def _glide_sequencer(name: str) -> Sequencer:
    seq = Sequencer(load_mission(str(ROOT / "missions" / name)), ParamStore().section(MisParams))
    seq.begin_mission(0.0)
    return seq


def _nav(theta_deg: float, u: float) -> NavState:
    nav = NavState()
    nav.theta = math.radians(theta_deg)
    nav.u = u
    nav.depth_rate_mps = -u * math.sin(nav.theta)
    return nav


def _quasi_steady(seq: Sequencer, nav: NavState) -> float:
    """The old model: the glide's net buoyancy run down at the present pitch."""
    s = abs(math.sin(nav.theta))
    m_net = seq._k_d0 * nav.u * nav.u / (9.81 * s)
    return 2.0 / 3.0 * abs(nav.depth_rate_mps) * m_net * seq.swap_s_per_kg


def test_the_lead_carries_the_pitch_held_through_each_turn_of_the_shallow_yo() -> None:
    seq = _glide_sequencer("shallow_yo.toml")
    down = _nav(-30.0, 0.35)  # held through the bottom turn at -25 deg (the climb's magnitude)
    up = _nav(25.0, 0.35)  # held through the top turn at +30 deg (the dive's)
    r_bottom = (math.sin(math.radians(25.0)) / math.sin(math.radians(30.0))) ** 1.5
    assert seq.inflection_lead_m(down, True) == pytest.approx(r_bottom * _quasi_steady(seq, down), rel=1e-9)
    assert seq.inflection_lead_m(up, False) == pytest.approx(_quasi_steady(seq, up) / r_bottom, rel=1e-9)
    # the ratios the shallow yo's fitted priors were (0.8 / 1.2); the priors now are the model itself
    assert r_bottom == pytest.approx(0.777, abs=0.001)
    assert COAST_K0_BOTTOM == 1.0 and COAST_K0_TOP == 1.0
    # the last climb of the leg ends in no dive: nothing held, the present pitch
    seq.yo_count = 1  # of yo_count = 2
    assert seq.inflection_lead_m(up, False) == pytest.approx(_quasi_steady(seq, up), rel=1e-9)


def test_a_symmetric_glide_keeps_the_quasi_steady_lead() -> None:
    seq = _glide_sequencer("steep_yo.toml")
    for nav, down in ((_nav(-45.0, 0.4), True), (_nav(45.0, 0.4), False)):
        assert seq.inflection_lead_m(nav, down) == pytest.approx(_quasi_steady(seq, nav), rel=1e-9)


@pytest.mark.slow
def test_the_steep_yo_turns_within_ten_metres_of_both_band_edges() -> None:
    """~35 s: the whole steep yo on the full plant (lockstep), every check and each band edge."""
    from hil.checks import evaluate_all
    from hil.harness import Harness, RunConfig

    mission = replace(load_mission(str(ROOT / "missions" / "steep_yo.toml")), controller="backstepping")
    h = Harness(RunConfig(mission=mission, seed=0))
    try:
        h.run()
    finally:
        h.close()
    results = evaluate_all(mission, h.trace, h.events, h.modes)
    for name in ("bottom_edge_1", "bottom_edge_2"):
        assert abs(float(results[name]["value"]) - 700.0) <= 10.0, (name, results[name])
    assert abs(float(results["top_edge_dive"]["value"]) - 250.0) <= 10.0, results["top_edge_dive"]
    failed = {k: v for k, v in results.items() if not v["ok"]}
    assert not failed, failed

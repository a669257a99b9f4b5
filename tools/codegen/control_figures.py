"""Print the controllers' figures on the simplified model (quoted in docs/control.md).

``python -m tools.codegen.control_figures``: settling times (pitch +-3 deg, heading +-0.05 rad, speed
+-0.02 m/s) for each controller and scenario with the default ActuatorLimits, and the step() cost.
"""

from __future__ import annotations

import math
import time

import numpy as np

from firmware_py.control import (
    ActuatorLimits,
    ActuatorRates,
    ControlModel,
    NavState,
    Setpoint,
    make_controller,
)
from tools.codegen.design_model_closed_loop import (
    PSI,
    THETA,
    SimplifiedSim,
    U,
    run_closed_loop,
    settling_time_s,
    trim,
)

SCENARIOS = (
    ("pitch -20 -> -45 deg", -20.0, -45.0, 0.0, 900.0),
    ("pitch +20 -> +45 deg", 20.0, 45.0, 0.0, 900.0),
    ("leg change -45 -> +45 deg", -45.0, 45.0, 0.0, 1200.0),
    ("heading step 0.5 rad at -45 deg", -45.0, -45.0, 0.5, 600.0),
)


def main() -> None:
    """Run every scenario for the three glide controllers and print one line each."""
    model = ControlModel()
    limits = ActuatorLimits()
    for kind in ("backstepping", "mimo", "pid"):
        for name, th0, thd, psid, dur in SCENARIOS:
            sim = SimplifiedSim(model, limits, trim(model, math.radians(th0), 0.35))
            ctrl = make_controller(kind, model, None, limits)

            def sp_fn(_t: float, sp: Setpoint, thd: float = thd, psid: float = psid) -> None:
                sp.theta_d, sp.psi_d, sp.u_d = math.radians(thd), psid, 0.4

            tr = run_closed_loop(sim, ctrl, sp_fn, dur)
            th = [math.degrees(v) for v in tr.column(THETA)]
            ts = settling_time_s(tr.t_s, np.array(th), thd, 3.0)
            tp = settling_time_s(tr.t_s, tr.column(PSI), psid, 0.05)
            tu = settling_time_s(tr.t_s, tr.column(U), 0.4, 0.02)
            print(f"{kind:12s} {name:32s} pitch {ts:7.1f} s  heading {tp:7.1f} s  speed {tu:7.1f} s")
    for kind in ("backstepping", "mimo", "pid", "vertical"):
        ctrl = make_controller(kind, model, None, limits)
        nav = NavState()
        nav.theta, nav.u, nav.w, nav.r_mrx_m, nav.m_b_kg = -0.7, 0.4, 0.02, 0.07, 0.4
        sp = Setpoint()
        sp.theta_d, sp.psi_d, sp.u_d = -0.78, 0.3, 0.4
        out = ActuatorRates()
        ctrl.reset(nav)
        n = 20000
        t0 = time.perf_counter()
        for _ in range(n):
            ctrl.step(nav, sp, 0.1, out)
        print(f"{kind:12s} step() {1e6 * (time.perf_counter() - t0) / n:.1f} us (mean of {n})")


if __name__ == "__main__":
    main()

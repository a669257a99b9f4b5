"""Window checks: statistics over a leg, a mode or a time span, that fail what an engineer calls a failure.

GIVEN a trace shaped like the paper mission, WHEN the heading swings +-0.6 rad about its setpoint (the limit
cycle a 30 % weaker hydrodynamic plant settles into), THEN the paper mission's tracking checks fail it, while
the old ``heading_reached`` (minimum error at some time) alone still passes it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from firmware_py.core.mission import load_mission, parse_mission
from hil.check_signals import SIGNALS, signal
from hil.check_spec import Check, mission_checks
from hil.check_windows import select
from hil.checks import evaluate, evaluate_all, validate_checks
from hil.trace import COLUMNS, Trace
from protocol.enums import DuvMode
from userinput.errors import ConfigError

PAPER = "missions/paper_dual_mode.toml"
#: (leg, mode, from t_s) of the paper mission's plan, as the firmware flies it
PLAN = (
    (0, DuvMode.ARGO_DESCENT, 0.0),
    (1, DuvMode.GLIDE_DOWN, 301.0),
    (2, DuvMode.GLIDE_UP, 5001.0),
    (3, DuvMode.ARGO_ASCENT, 7001.0),
)


def paper_like_trace(heading_swing_rad: float = 0.0, period_s: float = 130.0) -> tuple[Trace, list, list]:
    """A clean paper-mission trace; ``heading_swing_rad`` adds a limit cycle in the glide-down hold."""
    t = np.arange(0.0, 8860.0, 1.0)
    cols = {name: np.zeros_like(t) for name in COLUMNS}
    cols["t_s"] = t
    leg = np.searchsorted([p[2] for p in PLAN], t, side="right") - 1
    cols["leg"] = leg.astype(float)
    cols["mode"] = np.array([float(PLAN[i][1].value) for i in leg])
    theta = np.choose(leg, [-math.pi / 2, math.radians(-45), math.radians(45), math.pi / 2])
    cols["theta_d_rad"] = theta
    cols["pitch_rad"] = theta
    psi = np.where(leg == 1, np.minimum(3.2, 0.002 * (t - 301.0)), 0.0)
    psi = np.where(leg == 2, 3.2, psi)
    cols["psi_d_rad"] = psi
    swing = np.where((leg == 1) & (t > 2000.0), heading_swing_rad * np.sin(2 * math.pi * t / period_s), 0.0)
    cols["heading_rad"] = psi + swing
    cols["u_d_mps"] = np.full_like(t, 0.4)
    cols["u_mps"] = np.full_like(t, 0.4)
    cols["u_r_mps"] = np.full_like(t, 0.4)
    depth = np.interp(t, [0, 300, 5000, 7000, 8800, 8860], [0, 95, 1500, 1010, 1.0, 1.0])
    cols["depth_m"] = depth
    cols["vz_mps"] = np.gradient(depth, t)
    trace = Trace.from_columns(cols)
    modes = [{"t_s": 0.0, "mode": "SURFACE"}] + [{"t_s": p[2], "mode": p[1].name} for p in PLAN]
    modes += [{"t_s": 8800.0, "mode": "SURFACE"}, {"t_s": 8800.1, "mode": "SAFE"}]
    return trace, [], modes


def test_heading_limit_cycle_fails_the_paper_checks_and_the_old_check_alone_did_not():
    mission = load_mission(PAPER)
    clean = evaluate_all(mission, *paper_like_trace())
    swinging = evaluate_all(mission, *paper_like_trace(heading_swing_rad=0.6))
    assert clean["spiral_heading_hold_rms"]["ok"] and clean["spiral_heading_hold_max"]["ok"]
    assert not swinging["spiral_heading_hold_rms"]["ok"]
    assert not swinging["spiral_heading_hold_max"]["ok"]
    assert swinging["spiral_heading_hold_rms"]["value"] == pytest.approx(0.6 / math.sqrt(2), rel=0.05)
    assert swinging["spiral_heading_hold_max"]["value"] == pytest.approx(0.6, rel=0.01)
    # the old "reached at some time" check cannot see it
    assert swinging["spiral_heading_reached"]["ok"]


def test_paper_checks_name_only_known_signals():
    mission = load_mission(PAPER)
    validate_checks(mission_checks(mission), PAPER)  # raises on an unknown signal
    assert any(c.metric == "rms" for c in mission_checks(mission))


def _check(metric: str, **params: float | str) -> Check:
    return Check(name="c", metric=metric, params=tuple(sorted(params.items())))


def test_window_by_leg_mode_occurrence_and_trims():
    trace, _, _ = paper_like_trace()
    w = select(trace, _check("rms", **{"window.leg": 1.0, "window.skip_s": 300.0}))
    t = trace.col("t_s")[w.mask]
    assert t[0] == 601.0 and t[-1] == 5000.0
    w = select(trace, _check("rms", **{"window.mode": "GLIDE_UP", "window.duration_s": 100.0}))
    t = trace.col("t_s")[w.mask]
    assert t[0] == 5001.0 and t[-1] == 5100.0  # the mode began between the rows 5000 and 5001
    w = select(trace, _check("rms", **{"window.leg": 2.0, "window.end_skip_s": 1000.0}))
    assert trace.col("t_s")[w.mask][-1] == 6000.0
    w = select(trace, _check("rms", **{"window.t_from_s": 10.0, "window.t_to_s": 20.0}))
    assert w.mask.sum() == 11


def test_window_that_never_occurs_fails_with_its_reason():
    trace, events, modes = paper_like_trace()
    for params, reason in (
        ({"window.leg": 7.0}, "leg 7 never occurs"),
        ({"window.mode": "ABORT"}, "mode ABORT never occurs"),
        ({"window.leg": 0.0, "window.skip_s": 5000.0}, "shorter than its trims"),
        ({"window.mode": "GLIDE_UP", "window.occurrence": 1.0}, "never occurs"),
    ):
        r = evaluate(_check("rms", signal="pitch_error_deg", max=1.0, **params), trace, events, modes)
        assert not r["ok"] and r["value"] is None
        assert reason in r["limit"]


def test_leg_window_without_firmware_legs_says_so():
    trace, events, modes = paper_like_trace()
    cols = trace.as_dict()
    cols["leg"][:] = math.nan  # the firmware ran in another process: its leg is not traced
    r = evaluate(
        _check("rms", signal="pitch_error_deg", max=1.0, **{"window.leg": 1.0}),
        Trace.from_columns(cols),
        events,
        modes,
    )
    assert not r["ok"] and "not known" in r["limit"]


def test_statistics_measure_the_whole_window():
    trace, events, modes = paper_like_trace(heading_swing_rad=0.6)
    win = {"window.leg": 1.0, "window.skip_s": 1700.0}
    p95 = evaluate(_check("p95_abs", signal="heading_error_rad", max=0.1, **win), trace, events, modes)
    assert not p95["ok"] and 0.5 < p95["value"] <= 0.6
    frac = evaluate(
        _check("fraction_above", signal="heading_error_rad", threshold=0.3, max=0.01, **win),
        trace,
        events,
        modes,
    )
    assert not frac["ok"] and frac["value"] == pytest.approx(
        1.0 / 3.0, abs=0.03
    )  # sin > 0.5 a third of the time
    mean = evaluate(
        _check("mean", signal="heading_error_rad", min=-0.05, max=0.05, **win), trace, events, modes
    )
    assert mean["ok"]  # a symmetric swing has a zero mean: why the max and rms checks exist


def test_mode_flapping_is_counted_and_fails():
    trace, events, _ = paper_like_trace()
    flapping = [{"t_s": 0.0, "mode": "SURFACE"}]
    flapping += [{"t_s": 100.0 + 0.1 * i, "mode": "ABORT" if i % 2 else "SAFE"} for i in range(1234)]
    r = evaluate(_check("mode_changes", max=10.0), trace, events, flapping)
    assert not r["ok"] and r["value"] == 1234.0
    windowed = evaluate(
        _check("mode_changes", max=10.0, **{"window.t_from_s": 0.0, "window.t_to_s": 100.5}),
        trace,
        events,
        flapping,
    )
    assert windowed["value"] == 6.0


def test_event_count_bounds_both_ways():
    trace, _, modes = paper_like_trace()
    one = {"t_s": 0.0, "severity": "emergency", "text": "drop weight released by the safety node"}
    events = [dict(one, t_s=10.0 * i) for i in range(616)]
    once = _check("event_count", text="drop weight released", min=1.0, max=1.0)
    assert not evaluate(once, trace, events, modes)["ok"]
    assert evaluate(once, trace, events[:1], modes)["ok"]
    assert not evaluate(once, trace, [], modes)["ok"]


def test_saturation_share_and_course_signals():
    trace, _, _ = paper_like_trace()
    cols = trace.as_dict()
    cols["gamma_sat_steps"] = np.cumsum(np.where(cols["t_s"] % 2 == 0, 10.0, 0.0))  # saturated every other s
    cols["x_m"] = 0.3 * cols["t_s"]  # due north at 0.3 m/s
    tr = Trace.from_columns(cols)
    share = signal(tr, "gamma_rate_saturated")
    assert np.nanmean(share) == pytest.approx(0.5, abs=0.01)
    course = signal(tr, "course_error_rad")
    leg0 = (cols["t_s"] > 5) & (cols["t_s"] < 290)  # psi_d = 0: on course
    assert np.nanmax(np.abs(course[leg0])) < 1e-9
    assert set(SIGNALS) >= {"pitch_error_deg", "heading_error_rad", "speed_error_mps", "course_error_rad"}


MISSION_HEAD = """
name = "w"
[limits]
max_depth_m = 100.0
max_duration_s = 1000.0
[[leg]]
kind = "surface"
interval_s = 10.0
"""


@pytest.mark.parametrize(
    ("check", "field", "text"),
    [
        ('metric = "rms"\nsignal = "pitch_error_deg"', "check[0].max", "needs min and/or max"),
        (
            'metric = "rms"\nsignal = "pitch_error_deg"\nmax = 1\nwindow = { lap = 1 }',
            "check[0].window.lap",
            "unknown",
        ),
        (
            'metric = "rms"\nsignal = "pitch_error_deg"\nmax = 1\nwindow = {}',
            "check[0].window",
            "at least one",
        ),
        ('metric = "rms"\nsignal = "x"\nmax = 1\nwindow = { leg = -1 }', "check[0].window.leg", "integer"),
        (
            'metric = "rms"\nsignal = "x"\nmax = 1\nwindow = { leg = 1, mode = "SAFE" }',
            "window.mode",
            "not both",
        ),
        ('metric = "mode_changes"\nmin = 5\nmax = 1', "check[0].max", "must be >= min"),
        ('metric = "fraction_above"\nsignal = "roll_deg"\nmax = 0.1', "check[0].threshold", "required"),
    ],
)
def test_bad_window_checks_name_the_field(check, field, text):
    import tomllib

    doc = tomllib.loads(MISSION_HEAD + '[[check]]\nname = "c"\n' + check + "\n")
    with pytest.raises(ConfigError) as err:
        mission_checks(parse_mission(doc, "m.toml"))
    assert field in str(err.value) and text in str(err.value)


def test_unknown_signal_is_a_config_error():
    import tomllib

    doc = tomllib.loads(
        MISSION_HEAD + '[[check]]\nname = "c"\nmetric = "rms"\nsignal = "pich_error"\nmax = 1\n'
    )
    m = parse_mission(doc, "m.toml")
    with pytest.raises(ConfigError, match=r"check\[0\].signal.*pitch_error_deg"):
        validate_checks(mission_checks(m), "m.toml")

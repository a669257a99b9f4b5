"""Hardening of the core: parameters in range stay bounded, modes do not flap, files fail cleanly.

Each test here reproduces a failure found by attacking the vehicle (issue 13) and fails on the code before the
fix: EST_KD near 0 built an unbounded table; a latched abort fault at the surface flipped ABORT <-> SAFE every
tick; invalid UTF-8 or deeply nested TOML escaped as a traceback.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.core.estimator import ALPHA_TABLE_MAX_LEN, Estimator
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.modes import TRANSITIONS, ModeEvent, ModeMachine
from firmware_py.core.params import SCHEMAS, ParamStore
from firmware_py.core.params import EstParams as _EstParams
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MISSION, Bench, feed_sensors
from userinput.errors import MAX_PART_CHARS, ConfigError
from userinput.toml_file import MAX_NESTING, read_toml

# --- parameters: every value in range is handled in bounded time and memory ------------------------------


@pytest.mark.parametrize("kd", [0.0, 1e-300, 5e-324, 1e-12, 1e-6, 1e-3, 1.0, 1e4])
def test_est_kd_anywhere_in_its_range_builds_a_bounded_alpha_table(kd: float) -> None:
    store = ParamStore()
    assert store.set("EST_KD", kd).name == "ACCEPTED"
    est = Estimator(store.section(_EstParams))
    assert 1 <= len(est.alpha_tab) <= ALPHA_TABLE_MAX_LEN
    assert all(math.isfinite(a) and 0.0 < a <= est.alpha_max_rad for a in est.alpha_tab)
    assert math.isfinite(est.alpha_for_pitch(10.0)) and math.isfinite(est.alpha_for_pitch(-1e9))


def _sweep_values(lo: float, hi: float, integer: bool) -> list[float]:
    """Edges, tiny and huge values of a parameter's range (what an operator or an attacker may send)."""
    vals = [lo, hi, lo + (hi - lo) * 0.5, math.nextafter(hi, lo), math.nextafter(lo, hi)]
    if lo <= 0.0 <= hi:
        vals += [0.0, 5e-324, 1e-300, 1e-9]
    vals = [v for v in vals if lo <= v <= hi]
    return sorted({float(round(v)) if integer else v for v in vals if not integer or lo <= round(v) <= hi})


_ALL_PARAMS = [d for defs in SCHEMAS.values() for d in defs]


@pytest.mark.parametrize("pdef", _ALL_PARAMS, ids=[d.name for d in _ALL_PARAMS])
def test_every_parameter_across_its_range_then_ticks_stay_bounded(pdef: object) -> None:
    d = pdef
    bench = Bench()
    bench.boot_to_surface()
    for value in _sweep_values(float(d.min), float(d.max), d.type is int):  # type: ignore[attr-defined]
        t0 = time.process_time()
        if d.reboot:  # type: ignore[attr-defined]
            # read at start-up only (a live set is refused, tests/test_hardening_params.py): boot with it
            store = ParamStore()
            assert store.set(d.name, value).name == "ACCEPTED"  # type: ignore[attr-defined]
            fw = build_flight_software(load_mission(MISSION), store, auto_start=False)
            for k in range(5):
                feed_sensors(fw, k * 0.1)
                fw.tick(k * 0.1)
            assert time.process_time() - t0 < 2.0, (d.name, value)  # type: ignore[attr-defined]
            continue
        result = bench.fw.set_param(bench.t_s, d.name, int(value) if d.type is int else value)  # type: ignore[attr-defined]
        assert result.name == "ACCEPTED", (d.name, value)  # type: ignore[attr-defined]
        bench.run(0.5)
        # generous (CPU time of one set + 5 ticks on a shared 2-core machine); EST_KD = 1e-300 took minutes
        assert time.process_time() - t0 < 2.0, (d.name, value)  # type: ignore[attr-defined]
        assert len(bench.fw.estimator.alpha_tab) <= ALPHA_TABLE_MAX_LEN
        assert bench.fw.mode in DuvMode


# --- modes: no flapping ----------------------------------------------------------------------------------


def test_a_latched_leak_at_the_surface_aborts_once_and_does_not_flap() -> None:
    bench = Bench()
    bench.boot_to_surface()
    fw = bench.fw
    cursor = fw.events.total
    changes0 = fw.modes.accepted
    events: list[tuple[int, float]] = []
    for k in range(600):  # 60 s at the surface with water in the hull (latched LEAK, action ABORT)
        t = (10 + k) * 0.1
        feed_sensors(fw, t, 0.3)
        fw.inputs.leak = 1.0
        fw.tick(t)
        events.extend((e, a1) for _t, e, _a0, a1 in fw.events.since(cursor))
        cursor = fw.events.total
    changes = fw.modes.accepted - changes0
    to_modes = [DuvMode(int(a1)) for e, a1 in events if e == EventId.MODE_CHANGED]
    assert to_modes == [DuvMode.ABORT, DuvMode.SAFE] and fw.mode is DuvMode.SAFE
    assert changes == 2, f"{changes} mode transitions in 60 s (expected ABORT, then SAFE)"
    assert [e for e, _ in events].count(EventId.DROP_WEIGHT) == 1


_AUTOMATIC = [e for e in ModeEvent if e not in (ModeEvent.SET_MODE, ModeEvent.MISSION_START)]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.sampled_from(list(ModeEvent)),
            st.integers(-1, len(DuvMode)),
            st.booleans(),
            st.booleans(),
        ),
        max_size=200,
    )
)
def test_random_event_sequences_through_the_table(steps: list[tuple[ModeEvent, int, bool, bool]]) -> None:
    ring = EventRing(256)
    mm = ModeMachine(ring)
    for event, target, surface, sensors in steps:
        before = mm.mode
        accepted0 = mm.accepted
        mm.ctx.at_surface = surface
        mm.ctx.sensors_ok = sensors
        mm.ctx.mission_loaded = True
        result = mm.dispatch(0.0, event, target)
        after = mm.mode
        assert mm.accepted - accepted0 <= 1  # one dispatch, at most one transition
        if result.name != "ACCEPTED":
            assert after is before  # a refusal changes nothing
            continue
        row = TRANSITIONS[(before, event)]
        assert after is row.next or after in row.allowed
        # terminal states stay terminal: out of ABORT only to SAFE at the surface; out of SAFE only ABORT or,
        # by the operator at the surface, SURFACE
        if before is DuvMode.ABORT:
            assert after in (DuvMode.ABORT, DuvMode.SAFE)
            assert after is DuvMode.ABORT or surface
        if before is DuvMode.SAFE and event in _AUTOMATIC:
            assert after in (DuvMode.SAFE, DuvMode.ABORT)


# --- files: every decode, nesting and encoding error is one line -----------------------------------------


def test_invalid_utf8_is_a_one_line_config_error(tmp_path: Path) -> None:
    bad = tmp_path / "m.toml"
    bad.write_bytes(b'name = "\xff\xfe"\n')
    with pytest.raises(ConfigError, match="not UTF-8") as err:
        read_toml(bad)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("depth", [MAX_NESTING + 1, 400, 5000, 100_000])
def test_deeply_nested_toml_is_a_short_one_line_config_error(tmp_path: Path, depth: int) -> None:
    bad = tmp_path / "deep.toml"
    bad.write_text("x = " + "[" * depth + "]" * depth + "\n")
    with pytest.raises(ConfigError, match="nested") as err:
        read_toml(bad)
    text = str(err.value)
    assert "\n" not in text and len(text) < 2 * MAX_PART_CHARS + len(str(bad)) + 20


def test_nesting_at_the_limit_is_read(tmp_path: Path) -> None:
    ok = tmp_path / "ok.toml"
    ok.write_text("x = " + "[" * (MAX_NESTING - 1) + "1" + "]" * (MAX_NESTING - 1) + "\n")
    assert "x" in read_toml(ok)


def test_an_echoed_huge_value_is_cut() -> None:
    err = ConfigError("f.toml", "leg.depth", f"must be a number (got {'[' * 400 + ']' * 400!r})")
    assert len(str(err)) < 2 * MAX_PART_CHARS + 40 and "chars)" in str(err)
    err = ConfigError("f.toml", "x", "line one\nline two")
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    "content", [b'name = "\xff\xfe"\n', b"x = " + b"[" * 100_000 + b"]" * 100_000 + b"\n"]
)
def test_duv_run_of_an_undecodable_file_is_one_line_exit_2_and_writes_nothing(
    tmp_path: Path, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    from tools.cli import main

    bad = tmp_path / "m.toml"
    bad.write_bytes(content)
    out = tmp_path / "out"
    assert main(["run", str(bad), "--out", str(out)]) == 2  # before: a traceback from the scenario sniffing
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "m.toml" in err and not out.exists()

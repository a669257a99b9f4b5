"""The firmware's tick timer in lockstep is an execution-time model: a slow host cannot change the run."""

from __future__ import annotations

import io
import itertools
import os
import subprocess
import sys
import time
from typing import Any

import pytest

import hil.harness as harness_mod
from firmware_py.core.events import EventId
from firmware_py.core.mission import load_mission
from firmware_py.core.scheduler import MODEL_EXEC_US, Scheduler, modelled_exec_clock
from hil.harness import Harness, RunConfig

#: What a descheduled process on a loaded host sees: 150 ms of wall time between any two timer readings,
#: longer than the 100 ms control period.
SLOW_HOST_NS = 150_000_000
_THIS = "test_the_wall_clock_tick_timer_breaks_it"


def _slow_host(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(time, "perf_counter_ns", itertools.count(0, SLOW_HOST_NS).__next__)


def _run(seed: int = 0) -> dict[str, Any]:
    log = io.StringIO()
    h = Harness(
        RunConfig(
            mission=load_mission("missions/hil_short_argo.toml"),
            seed=seed,
            can_log=log,
            max_duration_s=60.0,
        )
    )
    try:
        h.run()
    finally:
        h.close()
    assert h.fw is not None and h.onboard_log is not None
    g = h.fw.ctl_group
    return {
        "can_log": log.getvalue(),
        "onboard_log": h.onboard_log.getvalue(),
        "events": h.events,
        "overruns": g.overruns,
        "max_exec_us": g.max_exec_us,
        "overrun_events": sum(1 for _, eid, _, _ in h.fw.events.since(0) if eid == EventId.SCHED_OVERRUN),
    }


def test_the_model_measures_every_run_at_its_execution_time() -> None:
    sched = Scheduler(modelled_exec_clock(250))
    g = sched.add("control", 0.1, lambda t: None)
    for k in range(10):
        sched.run_due(k * 0.1)
    assert g.runs == 10 and g.last_exec_us == 250.0 and g.max_exec_us == 250.0 and g.overruns == 0
    over = Scheduler(modelled_exec_clock(200_000))  # a model slower than the 100 ms period overruns
    h = over.add("control", 0.1, lambda t: None)
    over.run_due(0.0)
    assert h.overruns == 1
    with pytest.raises(ValueError):
        modelled_exec_clock(-1)


def test_a_lockstep_run_on_a_slow_host_is_the_run_on_a_quiet_one(monkeypatch: pytest.MonkeyPatch) -> None:
    quiet = _run()
    _slow_host(monkeypatch)
    slow = _run()
    assert quiet["can_log"].count("\n") > 5_000  # 60 s of a mission: ~14 frames per 0.1 s step
    assert slow["overruns"] == 0 and slow["overrun_events"] == 0 and slow["max_exec_us"] == MODEL_EXEC_US
    assert slow == quiet


def test_the_wall_clock_tick_timer_breaks_it(monkeypatch: pytest.MonkeyPatch) -> None:
    """The check above can fail: the same slow host with the wall clock as the timer (the old wiring).

    The old wiring is made by replacing the harness's module global, which natively compiled code does not
    look up again; with the native build loaded, this test runs itself in a Python-only process.
    """
    if not str(harness_mod.__file__).endswith(".py"):
        done = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"{__file__}::{_THIS}"],
            env={**os.environ, "DUV_NATIVE": "0"},
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0 and done.stdout.lstrip().startswith("."), done.stdout[-3000:]
        return
    quiet = _run()
    _slow_host(monkeypatch)
    monkeypatch.setattr(harness_mod, "modelled_exec_clock", lambda: time.perf_counter_ns)
    slow = _run()
    assert slow["overruns"] > 500 and slow["overrun_events"] > 0
    assert slow["onboard_log"] != quiet["onboard_log"] and slow["events"] != quiet["events"]

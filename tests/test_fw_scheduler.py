"""Rate groups with an injected clock: exact rates, cycle slips, jitter and overruns."""

from __future__ import annotations

import pytest

from firmware_py.core.scheduler import Scheduler


class FakePerf:
    """A perf counter that advances ``cost_ns`` between the two reads around each group's execution."""

    def __init__(self, cost_ns: int) -> None:
        self.now = 0
        self.cost_ns = cost_ns
        self.reads = 0

    def __call__(self) -> int:
        self.reads += 1
        if self.reads % 2 == 0:
            self.now += self.cost_ns
        return self.now


def _three_groups(perf: FakePerf) -> tuple[Scheduler, dict[str, list[float]]]:
    sched = Scheduler(perf)
    calls: dict[str, list[float]] = {"control": [], "hk": [], "ctd": []}
    sched.add("control", 0.1, calls["control"].append)
    sched.add("hk", 1.0, calls["hk"].append)
    sched.add("ctd", 2.0, calls["ctd"].append)
    return sched, calls


@pytest.mark.parametrize("accumulate", [False, True])
def test_rates_are_exact_without_float_drift(accumulate: bool) -> None:
    sched, calls = _three_groups(FakePerf(1000))
    t = 0.0
    for k in range(100_000):  # 1000 s in 10 ms plant steps
        t = t + 0.01 if accumulate and k else k * 0.01
        sched.run_due(t)
    assert len(calls["control"]) == 10_000
    assert len(calls["hk"]) == 1000
    assert len(calls["ctd"]) == 500
    assert calls["control"][-1] == pytest.approx(999.9)
    assert all(g.slips == 0 and g.overruns == 0 for g in sched.groups)
    assert sched.groups[0].max_jitter_us <= 1


def test_repeated_time_runs_nothing() -> None:
    sched, _ = _three_groups(FakePerf(0))
    assert sched.run_due(0.0) == 3
    assert sched.run_due(0.0) == 0
    assert sched.run_due(0.05) == 0
    assert sched.run_due(0.1) == 1


def test_cycle_slips_and_jitter_are_counted() -> None:
    sched, calls = _three_groups(FakePerf(0))
    sched.run_due(0.0)
    sched.run_due(0.35)  # ticks 0.1 and 0.2 missed, 0.3 runs 50 ms late
    ctl = sched.groups[0]
    assert ctl.runs == 2 and ctl.slips == 2
    assert ctl.last_jitter_us == 50_000
    assert calls["control"] == [0.0, pytest.approx(0.3)]
    sched.run_due(0.4)
    assert ctl.runs == 3 and ctl.last_jitter_us == 0 and ctl.max_jitter_us == 50_000


def test_overruns_measured_with_the_injected_perf_counter() -> None:
    sched, _ = _three_groups(FakePerf(150_000_000))  # every execution "takes" 150 ms
    for k in range(20):
        sched.run_due(k * 0.1)
    ctl, hk, ctd = sched.groups
    assert ctl.overruns == 20  # 150 ms > 100 ms period
    assert hk.overruns == 0 and ctd.overruns == 0  # 150 ms < 1 s, 2 s
    assert ctl.max_exec_us == pytest.approx(150_000.0)


def test_start_offset_and_reset() -> None:
    sched = Scheduler(FakePerf(0))
    seen: list[float] = []
    sched.add("g", 0.5, seen.append, start_s=10.0)
    for k in range(0, 30):
        sched.run_due(k * 0.5)
    assert seen[0] == 10.0 and len(seen) == 10
    sched.reset(100.0)
    sched.run_due(99.0)
    assert len(seen) == 10
    sched.run_due(100.0)
    assert seen[-1] == 100.0


def test_bad_period_rejected() -> None:
    with pytest.raises(ValueError):
        Scheduler().add("g", 0.0, lambda t: None)

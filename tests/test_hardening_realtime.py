"""The real-time GC discipline: frozen after start-up, no automatic collection, collect only with slack."""

from __future__ import annotations

import gc

from firmware_py.gc_discipline import GcDiscipline


def test_start_freezes_and_disables_and_stop_restores() -> None:
    assert gc.isenabled()
    now = [0.0]
    gcd = GcDiscipline(min_slack_s=0.02, clock=lambda: now[0])
    gcd.start()
    try:
        assert not gc.isenabled() and gc.get_freeze_count() > 0
        assert not gcd.idle(0.01)  # 10 ms left before the next tick: no collection
        assert gcd.skipped == 1 and gcd.collections == 0
        assert gcd.idle(0.05)  # 50 ms left: collect now, off the control path
        assert gcd.collections == 1
    finally:
        gcd.stop()
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_idle_before_start_does_nothing() -> None:
    gcd = GcDiscipline(clock=lambda: 0.0)
    assert not gcd.idle(1.0) and gcd.collections == 0 and gc.isenabled()

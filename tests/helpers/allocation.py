"""The allocation-free checks' one measure: memory blocks a per-tick call leaves behind."""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable
from typing import Any


def blocks_kept(step: Callable[[], None], n: int) -> int:
    """Net memory blocks still allocated after ``n`` calls of ``step`` (warm it up first: the first calls
    may fill caches). A per-tick path that allocates nothing keeps a handful at most (tracemalloc's own)."""
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for _ in range(n):
        step()
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    return sum(s.count_diff for s in after.compare_to(before, "filename"))


def navigate_ticker(seq: Any, ring: Any, lat: float, lon: float, t0: float = 100.0) -> Callable[[], None]:
    """One 0.1 s tick of ``seq.navigate`` at a fixed fix (``lat``, ``lon``) per call, the clock advancing
    from ``t0``: the per-tick call the sequencer's allocation checks measure."""
    t = [t0]

    def one() -> None:
        t[0] += 0.1
        seq.navigate(t[0], lat, lon, -0.05, 0.08, 0.3, ring)

    return one

"""The allocation-free checks' one measure: memory blocks a per-tick call leaves behind."""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable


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

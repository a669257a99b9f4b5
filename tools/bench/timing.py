"""Small timing and allocation helpers shared by the benchmarks."""

from __future__ import annotations

import gc
import statistics
import sys
import time
from collections.abc import Callable


def median_us(fn: Callable[[], object], repeats: int, inner: int = 1) -> float:
    """Median wall time of ``fn()`` in microseconds over ``repeats`` samples of ``inner`` calls each."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter_ns() - t0) / inner / 1e3)
    return statistics.median(samples)


def alloc_blocks(fn: Callable[[], object], warmup: int, count: int) -> int:
    """Change of ``sys.getallocatedblocks()`` over ``count`` calls of ``fn`` after ``warmup`` calls."""
    # Collect first, then warm up: gc.collect() empties CPython's float free list, and refilling it inside the
    # measured loop would show up as a few dozen blocks that are not a leak.
    gc.collect()
    gc.disable()
    try:
        for _ in range(warmup):
            fn()
        before = sys.getallocatedblocks()
        for _ in range(count):
            fn()
        after = sys.getallocatedblocks()
    finally:
        gc.enable()
    return after - before

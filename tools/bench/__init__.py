"""Benchmarks behind ``duv bench``.

Each module listed in :data:`BENCH_MODULES` exposes ``run(quick: bool) -> dict[str, float]`` returning named
figures; the name carries the unit (``_us``, ``_s``, ``_per_s``, ``_blocks``, ``_ratio``, ``rtf``).
Benchmarks measure; they never assert. Targets live in docs and closing notes.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

#: Benchmark modules in report order. A module not written yet is skipped.
BENCH_MODULES: tuple[str, ...] = (
    "tools.bench.plant_bench",
    "tools.bench.can_bench",
    "tools.bench.mavlink_bench",
    "tools.bench.firmware_bench",
    "tools.bench.mission_bench",
    "tools.bench.vcan_bench",
    "tools.bench.gcs_bench",
    "tools.bench.fields_bench",
    "tools.bench.fields_suite",
    "tools.bench.campaign_bench",
    "tools.bench.fuzz_bench",
    "tools.bench.realtime_bench",
    "tools.bench.logreq_bench",
)


def available() -> dict[str, Callable[[bool], dict[str, float]]]:
    """Map short name (``plant``, ``can``, ...) to its ``run`` function, for the modules that exist."""
    found: dict[str, Callable[[bool], dict[str, float]]] = {}
    for name in BENCH_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        found[name.rsplit(".", 1)[1].removesuffix("_bench")] = module.run
    return found

"""The one engine for parallel work: Dask (``dask.distributed``).

Campaigns, fleets and field blocks all run through :func:`dask_client` and :func:`run_tasks`: a
``LocalCluster`` of worker *processes* by default (one thread each, because every task is CPU-bound
Python), or an existing cluster given by its scheduler address (``tcp://HOST:8786``, e.g. one started
with ``dask scheduler`` + ``dask worker``, dask-jobqueue on SLURM, or dask-kubernetes).

Results never depend on the number of workers: tasks carry their own seeds and the caller orders the
results by task key, not by completion order.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from userinput.errors import ConfigError

#: Environment variable read when no ``--scheduler`` is given (same spelling as Dask's own config).
SCHEDULER_ENV = "DUV_DASK_SCHEDULER"


@dataclass(frozen=True)
class EngineSpec:
    """Where parallel work runs: ``scheduler`` (an address) or a local cluster of ``workers`` processes."""

    scheduler: str | None = None
    workers: int | None = None

    def __post_init__(self) -> None:
        if self.workers is not None and not 1 <= self.workers <= 256:
            raise ConfigError("--workers", str(self.workers), "an integer in [1, 256]")
        if self.scheduler is not None and "://" not in self.scheduler:
            raise ConfigError("--scheduler", self.scheduler, "an address such as tcp://HOST:8786")

    def describe(self) -> str:
        if self.scheduler:
            return f"Dask cluster at {self.scheduler}"
        return f"Dask LocalCluster, {self.n_local_workers()} worker process(es)"

    def n_local_workers(self) -> int:
        return self.workers if self.workers is not None else max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def dask_client(spec: EngineSpec, *, quiet: bool = False) -> Iterator[Any]:
    """A ``distributed.Client`` for ``spec``; a local cluster is started and closed around the block."""
    from distributed import Client, LocalCluster

    scheduler = spec.scheduler or os.environ.get(SCHEDULER_ENV) or None
    if scheduler:
        client = Client(scheduler, timeout="20s")  # type: ignore[no-untyped-call]
        cluster = None
    else:
        try:
            import bokeh  # noqa: F401  (the dashboard needs it; without it Dask runs without one)

            dashboard: str | None = "127.0.0.1:0"
        except ImportError:
            dashboard = None
        cluster = LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=spec.n_local_workers(),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=dashboard,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)  # type: ignore[no-untyped-call]
    try:
        if not quiet:
            link = getattr(client, "dashboard_link", None)
            where = scheduler or spec.describe()
            print(f"[dask] {where}" + (f"; dashboard {link}" if link else ""), flush=True)
        yield client
    finally:
        client.close()  # type: ignore[no-untyped-call]
        if cluster is not None:
            cluster.close()


@dataclass
class TaskOutcome:
    """One finished task: its key, the value it returned (or None) and the traceback text if it raised."""

    key: str
    value: Any
    error: str | None
    wall_s: float


def run_tasks(
    client: Any,
    fn: Callable[..., Any],
    tasks: Iterable[tuple[str, tuple[Any, ...]]],
    *,
    on_done: Callable[[TaskOutcome], None] | None = None,
) -> dict[str, TaskOutcome]:
    """Run ``fn(*args)`` for every ``(key, args)`` on ``client``; returns the outcomes by key.

    A task that raises becomes an outcome with ``error`` set (its traceback), never an exception here, so
    one bad case cannot stop the others. ``on_done`` is called in completion order (for progress and for
    writing results as they arrive); the returned mapping is what callers should order by key.
    """
    import traceback

    from distributed import as_completed

    def _guarded(*args: Any) -> tuple[Any, str | None, float]:
        t0 = time.perf_counter()
        try:
            return fn(*args), None, time.perf_counter() - t0
        except Exception:  # a case's failure is data, not a crash of the engine
            return None, traceback.format_exc(), time.perf_counter() - t0

    futures = {}
    for key, args in tasks:
        fut = client.submit(_guarded, *args, key=f"duv-{key}-{os.getpid()}-{time.monotonic_ns()}", pure=False)
        futures[fut] = key
    out: dict[str, TaskOutcome] = {}
    for fut in as_completed(futures):  # type: ignore[no-untyped-call]
        key = futures[fut]
        try:
            value, err, wall = fut.result()
        except Exception as exc:  # a worker died: the task is recorded, the run goes on
            value, err, wall = None, f"worker lost: {exc!r}", 0.0
        outcome = TaskOutcome(key=key, value=value, error=err, wall_s=wall)
        out[key] = outcome
        if on_done is not None:
            on_done(outcome)
    return out

"""Kriging neighbourhoods as Dask tasks on the project's engine (:mod:`tools.engine`).

:func:`dask_runner` turns a ``distributed.Client`` into a :data:`tools.fields.kriging.Runner`: the blocks
of every kriging call go out as tasks of :data:`tools.fields.kriging.BLOCKS_PER_TASK` blocks each, and the
results come back in task order, so the fields are identical on one worker, two, or a cluster given by
``--scheduler``. The data (a few thousand bins) travel with each task; the grid's targets are split by task.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from tools.engine import TaskOutcome, run_tasks
from tools.fields.kriging import Runner


def dask_runner(client: Any, *, progress: bool = True) -> Runner:
    """A runner that solves the tasks on ``client``'s workers (a task's exception is raised here)."""

    def run(fn: Callable[..., Any], args_list: list[tuple[Any, ...]]) -> list[Any]:
        n = len(args_list)
        done = [0]

        def on_done(_o: TaskOutcome) -> None:
            done[0] += 1
            if progress and (done[0] == n or done[0] % max(1, n // 10) == 0):
                print(f"[fields] kriging tasks {done[0]}/{n}", file=sys.stderr, flush=True)

        keys = [f"krige-{i:06d}" for i in range(n)]
        out = run_tasks(client, fn, zip(keys, args_list, strict=True), on_done=on_done)
        results = []
        for k in keys:
            o = out[k]
            if o.error is not None:
                raise RuntimeError(f"kriging task {k} failed:\n{o.error}")
            results.append(o.value)
        return results

    return run

"""The benchmark trend: ``duv bench`` results appended to a JSON-lines file, and a plot of it.

One line per recorded run: ``{"date", "commit", "dirty", "machine", "build", "results"}``. ``machine`` says
what the figures were measured on (architecture, cores, CPU model, Python), because a figure means nothing
without it; it never holds the host name. ``build`` says how the code ran: ``plant_kernel`` is ``native``
(the RK4 compiled with the native build) or ``python`` (interpreted; see sim/rigid_body_kernel.py);
``native`` is true when the per-step modules ran natively compiled (duv_native; ``native_reason`` says why
not otherwise).
``duv bench --json --history docs/bench/history.jsonl --trend docs/bench/trend.png`` records a release;
``python -m tools.bench.history HISTORY PNG`` redraws the plot.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duv_native
from sim import rigid_body_kernel

#: Figures drawn in the trend plot (when present in a record), one panel each.
TREND_KEYS = ("mission_rtf", "mission_cpu_rtf", "plant_step_us", "firmware_tick_us", "can_speedup_ratio")

_ROOT = Path(__file__).resolve().parents[2]


def _git(*args: str) -> str:
    try:
        done = subprocess.run(["git", *args], cwd=_ROOT, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return done.stdout.strip() if done.returncode == 0 else ""


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine() -> dict[str, Any]:
    """What the figures were measured on (no host name)."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {
        "arch": platform.machine(),
        "cores": os.cpu_count(),
        "cpu": _cpu_model(),
        "python": platform.python_version(),
        "system": platform.system(),
        "load_1min": round(load, 2) if load is not None else None,
    }


def record(results: dict[str, float]) -> dict[str, Any]:
    """A history record of ``results`` for the current commit and machine."""
    return {
        "date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "commit": _git("rev-parse", "--short=12", "HEAD") or "unknown",
        "dirty": bool(_git("status", "--porcelain", "--untracked-files=no")),
        "machine": machine(),
        "build": {
            "plant_kernel": rigid_body_kernel.KERNEL,
            "native": duv_native.STATUS.active,
            "native_reason": duv_native.STATUS.reason,
        },
        "results": results,
    }


def append(path: Path, results: dict[str, float]) -> dict[str, Any]:
    """Append a record of ``results`` to the JSON-lines file ``path``; returns the record."""
    rec = record(results)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a", encoding="utf-8") as fh:
        fh.write(json.dumps(rec, sort_keys=True) + "\n")
    return rec


def load(path: Path) -> list[dict[str, Any]]:
    """The records of ``path`` in file order."""
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def plot(history: Path, png: Path) -> None:
    """Draw :data:`TREND_KEYS` over the records of ``history`` (x: record, labelled by commit) to ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = load(history)
    labels = [f"{r['commit'][:7]}\n{r['date'][:10]}" for r in recs]
    fig, axes = plt.subplots(len(TREND_KEYS), 1, figsize=(8, 2.2 * len(TREND_KEYS)), sharex=True, dpi=90)
    for ax, key in zip(axes, TREND_KEYS, strict=True):
        xs = [i for i, r in enumerate(recs) if key in r["results"]]
        ax.plot(xs, [recs[i]["results"][key] for i in xs], "o-", lw=1)
        ax.set_ylabel(key, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xticks(range(len(recs)), labels, fontsize=7)
    fig.suptitle("duv bench over time (machine and load in docs/bench/history.jsonl)", fontsize=9)
    fig.subplots_adjust(left=0.14, right=0.97, top=0.94, bottom=0.1, hspace=0.15)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m tools.bench.history HISTORY.jsonl TREND.png", file=sys.stderr)
        return 2
    plot(Path(args[0]), Path(args[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

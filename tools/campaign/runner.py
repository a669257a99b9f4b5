"""Running a campaign on Dask: every case is a ``duv run`` in a worker process, resumable, never half-written.

Layout of ``--out DIR``::

    campaign.json        what the cases are (a resume into a directory of another campaign is refused)
    cases/<case>.json    one finished case (written atomically: its presence means the case is done)
    runs/<case>/         the case's duv run output (summary.json, trace.npz, can.log, telemetry.rrd, ...)
    errors/<case>.txt    the traceback of a case that raised (it is recorded as "error" and retried on resume)
    results.parquet      one row per case, rewritten atomically after every case
    summary.json, report.png, failures.txt   written at the end

Ctrl-C or a lost worker leaves every file consistent: re-running the same command skips the finished cases.
``--out`` is checked before any case runs (:mod:`tools.output_dir`): it may be missing, empty, or a campaign
directory of ours (the ``.duv-output`` marker, or a ``campaign.json`` written before markers existed); any
other non-empty directory, a file or a bad link is one line, exit 2. A ``cases/<case>.json`` that cannot be
read (truncated, not JSON, not a record) is not a finished case: it is re-run, and one line says so.
"""

from __future__ import annotations

import json
import math
import os
import resource
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tools.campaign.spec import Campaign, Case
from tools.engine import EngineSpec, TaskOutcome, dask_client, run_tasks
from tools.output_dir import check_out_dir, claim_dir
from userinput.errors import ConfigError

FINISHED = ("pass", "fail")
#: Columns that differ from run to run of the same case (excluded when comparing results).
TIMING_COLUMNS = ("wall_time_s", "peak_rss_mb")


def execute_case(case: Case, run_dir: str, bus: str | None) -> dict[str, Any]:
    """In a worker: fly the case with duv run's own code; returns what its results row needs."""
    from tools.run_mission import run_mission

    summary = run_mission(
        case.path,
        Path(run_dir),
        seed=case.seed,
        bus=bus or "lockstep",  # duv run's default
        quiet=True,
        controller=case.controller,
        overrides=case.overrides,
    )
    return {
        "result": summary["result"],
        "checks": {n: {"ok": c["ok"], "value": c["value"]} for n, c in summary["checks"].items()},
        "sim_time_s": summary["sim_time_s"],
        "wall_time_s": summary["wall_time_s"],
        # ru_maxrss is in KiB on Linux: the worker process's peak so far (what sizing a worker needs)
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
    }


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _read_record(path: Path) -> dict[str, Any] | None:
    """A JSON object from ``path``, or None if it cannot be read, is not JSON or is not an object."""
    try:
        rec = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) else None


def _well_formed(rec: dict[str, Any]) -> bool:
    """A case record as :func:`run_campaign` writes it: a result and checks of ``{ok, value}``."""
    checks = rec.get("checks", {})
    return (
        isinstance(rec.get("result"), str)
        and isinstance(checks, dict)
        and all(isinstance(c, dict) and "ok" in c and "value" in c for c in checks.values())
    )


def _row(camp: Campaign, case: Case, out: Path, record: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"case": case.case}
    row.update({k: case.factors.get(k) for k in camp.factors})
    row.update(
        run_seed=case.seed,
        result=record["result"],
        run_dir=str(out / "runs" / case.case),
        sim_time_s=record.get("sim_time_s"),
        wall_time_s=record.get("wall_time_s"),
        peak_rss_mb=record.get("peak_rss_mb"),
        command=case.command(str(out / "repro" / case.case), camp.bus),
    )
    for name, c in record.get("checks", {}).items():
        row[f"check.{name}.value"] = c["value"]
        row[f"check.{name}.ok"] = bool(c["ok"])
    return row


def write_results(rows: list[dict[str, Any]], path: Path) -> None:
    """results.parquet from the rows (sorted by case), atomically; check values typed per column."""
    import pandas as pd

    frame = pd.DataFrame(sorted(rows, key=lambda r: r["case"]))
    for col in frame.columns:
        if col.startswith("check.") and col.endswith(".value"):
            values = frame[col]
            numeric = all(
                v is None or (isinstance(v, int | float) and not isinstance(v, bool)) for v in values
            )
            frame[col] = (
                values.astype(float) if numeric else values.map(lambda v: None if v is None else str(v))
            )
        elif col.startswith("check.") and col.endswith(".ok"):
            frame[col] = frame[col].astype("boolean")
    for col in frame.columns:  # factor columns with mixed types (e.g. 0 and 0.1) become one type
        if frame[col].dtype == object and col not in ("case", "result", "run_dir", "command"):
            kinds = {type(v) for v in frame[col] if v is not None}
            if kinds <= {int, float}:
                frame[col] = frame[col].astype(float)
            elif len(kinds) > 1:
                frame[col] = frame[col].map(lambda v: None if v is None else str(v))
    tmp = path.with_name(f".{path.name}.tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, path)


class _Progress:
    """One console line per finished case: count, pass rate so far, ETA."""

    def __init__(self, total: int, already: int, quiet: bool) -> None:
        self.total, self.done, self.passed = total, already, 0
        self.ran = 0
        self.t0 = time.monotonic()
        self.quiet = quiet

    def __call__(self, case: str, result: str) -> None:
        self.done += 1
        self.ran += 1
        self.passed += result == "pass"
        if self.quiet:
            return
        elapsed = time.monotonic() - self.t0
        left = self.total - self.done
        eta = elapsed / self.ran * left
        print(
            f"[campaign] {self.done}/{self.total} done ({case} {result}); pass rate so far "
            f"{self.passed}/{self.ran} this run; ETA {eta / 60.0:.1f} min",
            file=sys.stderr,
            flush=True,
        )


def run_campaign(
    camp: Campaign,
    out: Path,
    engine: EngineSpec,
    *,
    quiet: bool = False,
    execute: Callable[[Case, str, str | None], dict[str, Any]] = execute_case,
) -> dict[str, Any]:
    """Run every unfinished case of ``camp`` into ``out``; returns summary.json's content."""
    from tools.campaign.report import summarize, write_report

    inputs = [camp.source, *sorted({c.path for c in camp.cases})]
    out = check_out_dir(out, "--out", inputs, accept=lambda d: (d / "campaign.json").is_file())
    meta_path = out / "campaign.json"
    meta = {"name": camp.name, "source": camp.source, "digest": camp.digest(), "cases": len(camp.cases)}
    old = _read_record(meta_path) if meta_path.exists() else None
    if meta_path.exists():
        if old is None:
            raise ConfigError(str(meta_path), "campaign.json", "cannot be read; use a new --out")
        if old.get("digest") != meta["digest"]:
            raise ConfigError(
                str(out), "campaign.json", f"holds another campaign ({old.get('name')!r}); use a new --out"
            )
    claim_dir(out)
    for sub in ("cases", "runs", "errors"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    if old is None:
        _write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
    by_id = {c.case: c for c in camp.cases}
    records: dict[str, dict[str, Any]] = {}
    for f in sorted((out / "cases").glob("*.json")):
        if f.stem not in by_id:
            continue
        rec = _read_record(f)
        if rec is None or not _well_formed(rec):
            print(f"[campaign] {f} cannot be read: case {f.stem} runs again", file=sys.stderr, flush=True)
            continue
        if rec.get("result") in FINISHED:
            records[f.stem] = rec
    todo = [c for c in camp.cases if c.case not in records]
    if not quiet:
        print(
            f"[campaign] {camp.name}: {len(camp.cases)} cases, {len(records)} finished earlier, "
            f"{len(todo)} to run on {engine.describe() if not engine.scheduler else engine.scheduler}",
            file=sys.stderr,
            flush=True,
        )
    progress = _Progress(len(camp.cases), len(records), quiet)
    rows = {cid: _row(camp, by_id[cid], out, rec) for cid, rec in records.items()}

    def done(outcome: TaskOutcome) -> None:
        case = by_id[outcome.key]
        if outcome.error is not None:
            (out / "errors" / f"{case.case}.txt").write_text(outcome.error)
            rec: dict[str, Any] = {"result": "error", "checks": {}, "error_file": f"errors/{case.case}.txt"}
        else:
            rec = dict(outcome.value)
        _write_atomic(out / "cases" / f"{case.case}.json", json.dumps(rec, indent=1) + "\n")
        records[case.case] = rec
        rows[case.case] = _row(camp, case, out, rec)
        write_results(list(rows.values()), out / "results.parquet")
        progress(case.case, rec["result"])

    t0 = time.monotonic()
    if todo:
        with dask_client(engine, quiet=quiet) as client:
            n_workers = len(client.scheduler_info().get("workers", {})) or engine.n_local_workers()
            tasks = [(c.case, (c, str(out / "runs" / c.case), camp.bus)) for c in todo]
            run_tasks(client, execute, tasks, on_done=done)
    else:
        n_workers = 0
    wall = time.monotonic() - t0
    if rows:
        write_results(list(rows.values()), out / "results.parquet")
    summary = summarize(camp, list(rows.values()), ran=len(todo), wall_s=wall, workers=n_workers)
    _write_atomic(out / "summary.json", json.dumps(summary, indent=2, default=_json_default) + "\n")
    failed = [r for r in sorted(rows.values(), key=lambda r: r["case"]) if r["result"] != "pass"]
    _write_atomic(
        out / "failures.txt", "".join(f"# {r['case']} {r['result']}\n{r['command']}\n" for r in failed)
    )
    write_report(camp, list(rows.values()), out / "report.png")
    return summary


def _json_default(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return str(v)

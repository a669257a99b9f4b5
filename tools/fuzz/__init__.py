"""Fuzzing as part of the product: long seeded campaigns against every entry point (``duv fuzz``).

A *target* (:mod:`.can_fuzz`, :mod:`.mavlink_fuzz`, :mod:`.files_fuzz`) turns a case number into one input
(a CAN frame, a MAVLink datagram, a mutated file), feeds it to the real code path and checks the result with
an oracle of its own: the call must not raise (a **crash**); must not use more than :data:`HANG_S` of CPU
time (a **hang**: measured, not interrupted; CPU time, so that a busy machine leaving the process waiting is
not mistaken for a slow input; the wall time is reported too); and must not leave a value the vehicle should
have refused (an **accepted-but-invalid** input: a NaN in the inputs, a clock that leapt, a HEARTBEAT turned
off, a forged frame accepted on a signed link, a file loaded with a non-finite number). :func:`run_campaign`
runs the cases with a seeded generator (the same seed gives the same cases) and reports counts, the first few
findings and the target's own counters (what was refused, by reason).
"""

from __future__ import annotations

import random
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

#: A case using more CPU than this is reported as a hang [s of process CPU time].
HANG_S = 2.0
#: Findings kept per kind (the counts are complete).
KEEP_FINDINGS = 5


class Target(Protocol):
    """One fuzz target: ``case(rng)`` runs one input and returns '' or why it was accepted-but-invalid."""

    name: str

    def case(self, rng: random.Random) -> str:
        """Generate one input from ``rng``, feed it, check it: '' if fine, else what was wrongly accepted."""

    def counters(self) -> dict[str, int]:
        """What the code under test refused so far, by reason."""


@dataclass
class Finding:
    """One crash, hang or accepted-but-invalid input, with the case number that reproduces it."""

    kind: str
    case: int
    detail: str


@dataclass
class FuzzReport:
    """The outcome of one campaign."""

    target: str
    seed: int
    cases: int = 0
    crashes: int = 0
    hangs: int = 0
    invalid_accepted: int = 0
    elapsed_s: float = 0.0
    worst_case_s: float = 0.0  # wall time of the slowest case (includes waiting for the CPU)
    worst_case: int = -1  # its case number
    worst_cpu_s: float = 0.0  # CPU time of the most expensive case (what a hang is judged on)
    findings: list[Finding] = field(default_factory=list)
    counters: dict[str, int] = field(default_factory=dict)

    @property
    def cases_per_s(self) -> float:
        """Throughput [cases/s] (what ``duv bench`` reports)."""
        return self.cases / self.elapsed_s if self.elapsed_s > 0.0 else 0.0

    @property
    def clean(self) -> bool:
        """No crash, no hang, nothing invalid accepted."""
        return self.crashes == self.hangs == self.invalid_accepted == 0

    def as_dict(self) -> dict[str, object]:
        """Plain data for ``--json``."""
        return {
            "target": self.target,
            "seed": self.seed,
            "cases": self.cases,
            "crashes": self.crashes,
            "hangs": self.hangs,
            "invalid_accepted": self.invalid_accepted,
            "elapsed_s": round(self.elapsed_s, 3),
            "cases_per_s": round(self.cases_per_s, 1),
            "worst_case_ms": round(self.worst_case_s * 1e3, 3),
            "worst_case": self.worst_case,
            "worst_cpu_ms": round(self.worst_cpu_s * 1e3, 3),
            "findings": [f.__dict__ for f in self.findings],
            "counters": self.counters,
        }


def run_campaign(
    target: Target,
    cases: int,
    seed: int,
    progress: Callable[[FuzzReport], None] | None = None,
    progress_every_s: float = 10.0,
) -> FuzzReport:
    """Run ``cases`` cases of ``target`` from ``seed``; never raises for what a case does."""
    report = FuzzReport(target.name, seed)
    rng = random.Random(seed)
    t0 = time.perf_counter()
    t_progress = t0 + progress_every_s
    for k in range(cases):
        case_seed = rng.getrandbits(64)
        t_case = time.perf_counter()
        cpu_case = time.process_time()
        try:
            invalid = target.case(random.Random(case_seed))
        except Exception as exc:
            report.crashes += 1
            frame = traceback.extract_tb(exc.__traceback__)[-1]
            where = f"{Path(frame.filename).name}:{frame.lineno}"
            _keep(report, Finding("crash", k, f"{type(exc).__name__}: {exc} (at {where})"[:300]))
            invalid = ""
        dt = time.perf_counter() - t_case
        cpu = time.process_time() - cpu_case
        if dt > report.worst_case_s:
            report.worst_case_s = dt
            report.worst_case = k
        if cpu > report.worst_cpu_s:
            report.worst_cpu_s = cpu
        if cpu > HANG_S:
            report.hangs += 1
            _keep(report, Finding("hang", k, f"{cpu:.2f} s CPU ({dt:.2f} s wall)"))
        if invalid:
            report.invalid_accepted += 1
            _keep(report, Finding("invalid_accepted", k, invalid))
        report.cases = k + 1
        now = time.perf_counter()
        if progress is not None and now >= t_progress:
            report.elapsed_s = now - t0
            progress(report)
            t_progress = now + progress_every_s
    report.elapsed_s = time.perf_counter() - t0
    report.counters = target.counters()
    return report


def _keep(report: FuzzReport, finding: Finding) -> None:
    if sum(1 for f in report.findings if f.kind == finding.kind) < KEEP_FINDINGS:
        report.findings.append(finding)


def print_progress(report: FuzzReport) -> None:
    """One progress line on stderr (long campaigns)."""
    print(
        f"[fuzz {report.target}] {report.cases} cases, {report.cases_per_s:.0f}/s, "
        f"{report.crashes} crashes, {report.hangs} hangs, {report.invalid_accepted} invalid accepted",
        file=sys.stderr,
        flush=True,
    )

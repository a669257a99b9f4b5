"""``duv fuzz can|mavlink|files|sequence|paths --cases N --seed S``: long seeded fuzz campaigns.

``can``, ``mavlink`` and ``files`` fuzz single inputs; ``sequence`` runs the Hypothesis state machines of
:mod:`tools.fuzz.sequence_fuzz` (``--machine mavlink|can|both``; a case is one example, a sequence of rules)
and ``paths`` the command-line path fuzz of :mod:`tools.fuzz.paths_fuzz`. Prints, per campaign, the cases
run, crashes, hangs, accepted-but-invalid inputs (with the first few, and the
case number that reproduces each with the same seed), cases per second and the code's own reject counters.
``mavlink`` runs an unsigned and a signed link (``--link`` picks one). Exit 0 when every campaign is clean,
1 when anything was found. Progress goes to stderr every 10 s.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from userinput.errors import ConfigError

#: Most cases one campaign may be asked for (a billion: days of CPU).
MAX_CASES = 1_000_000_000


def register(sub: Any) -> None:
    p = sub.add_parser("fuzz", help="fuzz the CAN receive path, the MAVLink endpoint or the file readers")
    p.add_argument("target", choices=("can", "mavlink", "files", "sequence", "paths"), help="what to fuzz")
    p.add_argument("--cases", type=int, default=10_000, help="cases per campaign (default 10000)")
    p.add_argument("--seed", type=int, default=1, help="seed of the case generator (default 1)")
    p.add_argument(
        "--link", choices=("unsigned", "signed", "both"), default="both", help="mavlink: which link (both)"
    )
    p.add_argument(
        "--machine", choices=("mavlink", "can", "both"), default="both", help="sequence: which state machine"
    )
    p.add_argument("--no-shrink", action="store_true", help="sequence: report findings unshrunk (faster)")
    p.add_argument(
        "--command",
        action="append",
        default=None,
        metavar="NAME",
        help="paths: only this command (repeatable; e.g. run, replay, 'mission check')",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object per campaign")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tools.fuzz import FuzzReport, Target, print_progress, run_campaign

    if not 1 <= args.cases <= MAX_CASES:
        raise ConfigError("--cases", "cases", f"must be in [1, {MAX_CASES}] (got {args.cases})")
    if not 0 <= args.seed < 2**63:
        raise ConfigError("--seed", "seed", f"must be in [0, 2^63) (got {args.seed})")
    targets: list[Target] = []
    reports: list[FuzzReport] = []
    if args.target == "sequence":
        from tools.fuzz.sequence_fuzz import run_sequence_campaign

        machines = ("mavlink", "can") if args.machine == "both" else (args.machine,)
        for name in machines:
            reports.append(
                run_sequence_campaign(name, args.cases, args.seed, print_progress, shrink=not args.no_shrink)
            )
    elif args.target == "paths":
        from tools.fuzz.paths_fuzz import PathsTarget

        known = ("run", "demo", "fleet", "fields", "campaign", "sim argo-dive", "replay", "mission check")
        for c in args.command or ():
            if c not in known:
                raise ConfigError("--command", c, f"must be one of {', '.join(known)}")
        targets.append(PathsTarget(tuple(args.command) if args.command else None))
    elif args.target == "can":
        from tools.fuzz.can_fuzz import CanTarget

        targets.append(CanTarget())
    elif args.target == "mavlink":
        from tools.fuzz.mavlink_fuzz import MavlinkTarget

        links = ("unsigned", "signed") if args.link == "both" else (args.link,)
        targets.extend(MavlinkTarget(signed=link == "signed") for link in links)
    elif args.target == "files":
        from tools.fuzz.files_fuzz import FilesTarget

        targets.append(FilesTarget())
    for target in targets:
        reports.append(run_campaign(target, args.cases, args.seed, progress=print_progress))
        close = getattr(target, "close", None)
        if callable(close):
            close()
    clean = True
    for report in reports:
        clean = clean and report.clean
        if args.json:
            print(json.dumps(report.as_dict(), sort_keys=True))
            continue
        print(
            f"{report.target}: {report.cases} cases (seed {report.seed}) in {report.elapsed_s:.1f} s "
            f"({report.cases_per_s:.0f} cases/s, worst {report.worst_case_s * 1e3:.1f} ms wall at case "
            f"{report.worst_case}, {report.worst_cpu_s * 1e3:.1f} ms CPU): "
            f"{report.crashes} crashes, {report.hangs} hangs, {report.invalid_accepted} invalid accepted"
        )
        for f in report.findings:
            print(f"  {f.kind} at case {f.case}: {f.detail}")
        counts = ", ".join(f"{k}={v}" for k, v in sorted(report.counters.items()))
        print(f"  counters: {counts}")
    return 0 if clean else 1

"""Fuzz throughput: cases per second of each ``duv fuzz`` target (seed 1).

``fuzz_can_cases_per_s``, ``fuzz_mavlink_unsigned_cases_per_s``, ``fuzz_mavlink_signed_cases_per_s``,
``fuzz_files_cases_per_s``: cases run / wall time of a campaign of 5,000 cases (500 with ``--quick``), the
target's set-up excluded. They say how long a campaign of a million cases takes on this machine.
"""

from __future__ import annotations

from tools.fuzz import Target, run_campaign


def run(quick: bool) -> dict[str, float]:
    from tools.fuzz.can_fuzz import CanTarget
    from tools.fuzz.files_fuzz import FilesTarget
    from tools.fuzz.mavlink_fuzz import MavlinkTarget

    n = 500 if quick else 5000
    targets: list[Target] = [
        CanTarget(),
        MavlinkTarget(signed=False),
        MavlinkTarget(signed=True),
        FilesTarget(),
    ]
    out: dict[str, float] = {}
    for target in targets:
        report = run_campaign(target, n if target.name != "can" else 10 * n, seed=1)
        out[f"fuzz_{target.name.replace('-', '_')}_cases_per_s"] = report.cases_per_s
    return out

"""The covariance families side by side on one run: what the coverage-aware selection sees, and the truth.

``python -m research.fields.family_study RUN_DIR [--grid 20,20,50] [--estimator NAME]`` prints a table
(docs/fields.md, rounds 5 and 6): for temperature and salinity and each family the ``select`` estimators try,
that family's whole calibrated fit as the default makes it (vertical range and long component chosen,
variances calibrated; :func:`tools.fields.reconstruct.fit_variable` with the family fixed), and for it the
data-only evidence (selection score, variance factor, mean log kriging variance at the probes of
:func:`tools.fields.reconstruct.probe_points`) beside the grid's RMSE and the coverage of its 95 % interval
against ``Ocean(seed).truth_fields``; then the family the default takes (the lowest score) and the one the
``-cs`` candidate takes (:func:`tools.fields.reconstruct.choose_family`).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from research.fields.reconstruct import (
    CANDIDATES,
    SELECT_FAMILIES_SHORT,
    Estimator,
    FamilyEvidence,
    GridSpec,
    _probe_log_variance,
    choose_family,
    coverage,
    fit_variable,
    krige_grid,
    probe_points,
)
from research.fields.trend_study import SCORED, grid_shape, run_with_truth
from tools.fields.profiles import BinnedProfiles
from userinput.errors import ConfigError

#: The candidate whose rule the table shows by default (round 5's); its family-fixed variants are the rows.
STUDIED = CANDIDATES["sk-signed-select-nested-b3h-cs"]


def family_rows(
    b: BinnedProfiles, grid: GridSpec, truth: np.ndarray, name: str, studied: Estimator = STUDIED
) -> list[str]:
    """Markdown rows for one variable: each family's evidence and truth scores, then the two choices."""
    probes = probe_points(b)
    evidence: dict[str, FamilyEvidence] = {}
    rows = []
    for family in SELECT_FAMILIES_SHORT:
        fit = fit_variable(b, name, estimator=replace(studied, family=family))
        evidence[family] = FamilyEvidence(
            fit.selection_score, fit.variance_factor, _probe_log_variance(b, fit, probes)
        )
        fe = krige_grid(b, fit, grid)
        err = fe.value.ravel() - truth
        rmse = float(np.sqrt(np.mean(err**2)))
        cov = coverage(err, fe.variance.ravel())
        ev = evidence[family]
        rows.append(
            f"| {name} | {family} | {ev.score:.5g} | {ev.variance_factor:.3g} | {ev.probe_log_variance:.3f} "
            f"| {rmse:.5g} | {100 * cov:.1f} % |"
        )
    lowest = min(evidence, key=lambda fam: evidence[fam].score)
    chosen = choose_family(evidence, studied.calibration_ratio_max, studied.probe_variance_ratio_min)
    widest = max(ev.probe_log_variance for ev in evidence.values())
    ratio = math.exp(evidence[lowest].probe_log_variance - widest)
    rows.append(
        f"| {name} | default: {lowest}; `-cs`: {chosen} | | | ratio {ratio:.2f} (limit "
        f"{studied.probe_variance_ratio_min:g}) | | |"
    )
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m research.fields.family_study", description=__doc__)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--grid", default="20,20,50")
    p.add_argument("--estimator", default=STUDIED.name, help="the candidate whose families are compared")
    a = p.parse_args(argv)
    try:
        if a.estimator not in CANDIDATES:
            raise ConfigError("--estimator", a.estimator, f"must be one of {', '.join(CANDIDATES)}")
        studied = CANDIDATES[a.estimator]
        b, grid, tr = run_with_truth(a.run_dir, grid_shape(a.grid))
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    print("| variable | family | score | variance factor | probe log variance | grid RMSE | coverage |")
    print("|---|---|---|---|---|---|---|")
    for name in SCORED:
        print("\n".join(family_rows(b, grid, tr[name], name, studied)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

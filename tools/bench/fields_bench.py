"""``fields``: the week-of-two-vehicles reconstruction on a 40 x 40 x 100 grid (target: fields_s < 60 s).

The 55 profiles (DUV1 23 to 1000 m, DUV2 32 to 600 m, 6 days, triangular paths) are synthesised by sampling
the ocean's truth along the plan (:mod:`tools.fields.synthetic`), because a week of lockstep simulation
takes ~33 min of wall time here (measured). ``fields_s`` times what ``duv fields`` does with them: TEOS-10,
casts and bins, three variogram fits (with the vertical-range selection), kriging of T, S and C on the grid
(in process), the baselines, isosurfaces, figures and the output files; cross-validation is timed
separately (``fields_cv_s``).
``fields_*_coverage_95``: share of the truth inside the 95 % interval on the grid (target 0.90-0.98);
``fields_*_rmse_default_*``: the shipped field (kriging or a baseline, per variable, by blocked CV).
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

from tools.fields.pipeline import run_fields
from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
from tools.fields.synthetic import synthetic_samples


def run(quick: bool) -> dict[str, float]:
    shape = (20, 20, 50) if quick else (40, 40, 100)
    s = synthetic_samples(seed=0)
    with tempfile.TemporaryDirectory(prefix="duv-fields-bench-") as tmp:
        d = Path(tmp)
        write_ctd_csv(d / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
        (d / "fleet.json").write_text(json.dumps({"seed": 0}))
        t0 = time.perf_counter()
        m = run_fields(d, shape=shape, cross_validation=False)
        fields_s = time.perf_counter() - t0
        t1 = time.perf_counter()
        cv = run_fields(d, d / "cv", shape=(10, 10, 10), cross_validation=True)
        cv_s = cv["timings_s"]["cv_s"] if "cv_s" in cv["timings_s"] else time.perf_counter() - t1
    tr = m["truth"]
    return {
        "fields_s": fields_s,
        "fields_profiles": float(m["casts"]) / 2.0,  # dives (a descent and an ascent cast each)
        "fields_grid_nodes": float(shape[0] * shape[1] * shape[2]),
        "fields_krige_s": float(m["timings_s"]["krige_s"]),
        "fields_fit_s": float(m["timings_s"]["fit_s"]),
        "fields_cv_s": float(cv_s),
        "fields_t_rmse_default_c": tr["temperature_c"]["default"]["rmse"],
        "fields_s_rmse_default_psu": tr["salinity_psu"]["default"]["rmse"],
        "fields_t_rmse_kriging_c": tr["temperature_c"]["kriging"]["rmse"],
        "fields_t_rmse_idw_c": tr["temperature_c"]["idw"]["rmse"],
        "fields_t_rmse_nearest_c": tr["temperature_c"]["nearest_profile"]["rmse"],
        "fields_s_rmse_kriging_psu": tr["salinity_psu"]["kriging"]["rmse"],
        "fields_s_rmse_idw_psu": tr["salinity_psu"]["idw"]["rmse"],
        "fields_s_rmse_nearest_psu": tr["salinity_psu"]["nearest_profile"]["rmse"],
        "fields_t_coverage_95": tr["temperature_c"]["coverage_95"]["all"],
        "fields_s_coverage_95": tr["salinity_psu"]["coverage_95"]["all"],
    }

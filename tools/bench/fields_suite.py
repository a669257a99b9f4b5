"""``fields_suite``: the fields benchmark that is not ours alone (issue 32, item 3).

Scores the shipped estimator (``default``) and both baselines (IDW, nearest profile) on three families of
data sets, each reconstructed by :func:`tools.fields.pipeline.run_fields` exactly as ``duv fields`` does:

(a) **the trial's records**: the three-hour trial flown in lockstep (``missions/network_trial_short.toml``
    through ``duv fleet``, ocean seed 7), and an 18 h and a week of two vehicles for ocean seeds 0, 3 and 21,
    synthesised by sampling the truth along the plan (:mod:`tools.fields.synthetic`), because the lockstep
    18 h takes 7-13 min and the week 24-74 min of wall time per seed here (docs/fields.md);
(b) **other oceans**: the synthetic week (seed 0) in oceans whose generator parameters differ from the
    default (:data:`VARIANTS`), each scored against that same ocean's truth (the run directory's
    ``ocean.json``, which ``duv fields`` reads);
(c) **real data** nobody here made (``tests/data/fields``): a SeaExplorer glider's two days and an Argo
    float's first 40 profiles, leave-one-profile-out cross-validation only (no truth exists).

Figures (T degC, S psu): grid RMSE against the truth for (a) and (b), LOPO RMSE for (c); the 95 % coverage
of the shipped field (the truth inside estimate +- 1.96 std on the grid; for (c) the held-out observations
inside kriging's calibrated interval). The data sets run as tasks of the project's Dask engine
(:mod:`tools.engine`, a LocalCluster of ``--workers`` processes) or one after another with ``--workers 1``.

    python -m tools.bench.fields_suite [--quick] [--grid 40,40,100] [--workers N] [--out DIR]
                                       [--only NAME,...] [--trial-run RUN_DIR]
    duv bench --only fields_suite [--quick]

``--quick`` (for tests): a 10 x 10 x 10 grid and one data set per family (the week of seed 0, the small
strong eddy, the glider).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.ocean import Ocean
from sim.ocean_config import OCEAN_JSON, OceanConfig, write_ocean_json
from tools.output_dir import check_out_dir, claim_dir
from userinput.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "fields"
TRIAL_FLEET = REPO / "missions" / "network_trial_short.toml"
#: The ocean seeds of the 18 h and the week (0 the tuned one; 3 and 21 held out in issue 16's rounds).
SEEDS = (0, 3, 21)
#: Each round of issue 32's held-out sets, oldest first: (family, the table's title, name prefix, label,
#: 18 h ocean seeds, week ocean seeds). Each round's sets were added to the suite before that round changed
#: the estimator and run only once, at its end, in a table of their own; by the next round they are seen.
#: - "held_out": issue 32's first round (before the calibration and continuity changes);
#: - "held_out_new": its calibration round (covariate-shift weights);
#: - "held_out_3c": its third round (the snapshot's error model);
#: - "held_out_3d": its fourth round (the turn-bin pass);
#: - "held_out_3e": its fifth round (the floor pass);
#: - "held_out_3f": its sixth round (added before that round's changes).
HELD_OUT_ROUNDS: tuple[tuple[str, str, str, str, tuple[int, ...], tuple[int, ...]], ...] = (
    ("held_out", "Held out", "heldout_", "held out: ", (8,), (5, 11)),
    ("held_out_new", "New held out", "new_heldout_", "new held out: ", (12,), (13, 17)),
    (
        "held_out_3c",
        "Held out, round 3c (run once, at the end)",
        "heldout3c_",
        "held out 3c: ",
        (16,),
        (19, 23),
    ),
    (
        "held_out_3d",
        "Held out, round 3d (run once, at the end)",
        "heldout3d_",
        "held out 3d: ",
        (20,),
        (27, 31),
    ),
    (
        "held_out_3e",
        "Held out, round 3e (run once, at the end)",
        "heldout3e_",
        "held out 3e: ",
        (24,),
        (35, 39),
    ),
    (
        "held_out_3f",
        "Held out, round 3f (run once, at the end)",
        "heldout3f_",
        "held out 3f: ",
        (28,),
        (43, 47),
    ),
)
#: The first 40 profiles of the Argo float (the whole float's 222 did not finish in ten minutes here).
ARGO_PROFILES = 40
#: Oceans whose generator parameters differ from the default: name -> the ``[ocean]`` tables a fleet or
#: mission file would carry (sim/variation.py OCEAN_SCHEMA; docs/missions.md).
VARIANTS: dict[str, dict[str, dict[str, Any]]] = {
    # issue 32's: a stronger, smaller eddy (r = 20 km, 50 m), its centre 10 km from the plan's centre at the
    # start, drifting slowly (0.02 m/s, ~10 km in the week) so that it stays within ~15 km of the casts
    "eddy_small_strong": {
        "eddy": {
            "radius_m": 20_000.0,
            "displacement_m": 50.0,
            "north_m": 8_000.0,
            "east_m": -6_000.0,
            "drift_speed_mps": 0.02,
        }
    },
    "no_tide": {"tide": {"amplitude_m": 0.0}},
    # another internal-wave field: a 15 h, 60 km long wave and a 6 h, 25 km short one, both stronger
    "other_waves": {
        "tide": {"amplitude_m": 10.0, "period_s": 54_000.0, "wavelength_m": 60_000.0},
        "wave": {"amplitude_m": 6.0, "period_s": 21_600.0, "wavelength_m": 25_000.0},
    },
    "sargasso_sea": {"stratification": {"profile": "sargasso_sea"}},
}
VARIABLES = ("temperature_c", "salinity_psu")


@dataclass(frozen=True)
class DataSet:
    """One row of the suite: how to make its input and how it is scored."""

    name: str
    family: str  # "trial", "variant", "real" or a held-out round's (:data:`HELD_OUT_ROUNDS`)
    what: str  # one line for the table
    scoring: str  # "truth" (grid against the ocean's truth) or "cv" (leave-one-profile-out only)
    seed: int | None = None
    days: float = 6.0
    window_s: tuple[float, float] | None = None  # keep only samples in this time window
    ocean: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    files: tuple[str, ...] = ()
    argo_profiles: int | None = None
    lockstep: bool = False


#: The 18 h record: DUV2 starts 0.8 day after DUV1 in the synthetic plan, so its first 18 h with both
#: vehicles working are the samples from 0.8 d to 1.55 d of a 1.55-day plan.
DAYS_18H = 1.55
WINDOW_18H_S = (69_120.0, 133_920.0)


def _synthetic_18h(prefix: str, family: str, label: str, seed: int) -> DataSet:
    """The 18 h of the synthetic plan on ocean ``seed`` (``label``: the table's words before "18 h")."""
    return DataSet(
        f"{prefix}18h_s{seed}",
        family,
        f"{label}18 h, synthetic, seed {seed}",
        "truth",
        seed=seed,
        days=DAYS_18H,
        window_s=WINDOW_18H_S,
    )


def _synthetic_week(prefix: str, family: str, label: str, seed: int) -> DataSet:
    """The week of the synthetic plan on ocean ``seed`` (``label``: the table's words before "the week")."""
    return DataSet(
        f"{prefix}week_s{seed}", family, f"{label}the week, synthetic, seed {seed}", "truth", seed=seed
    )


def datasets(quick: bool, trial_run: Path | None = None) -> list[DataSet]:
    """The suite's data sets (quick: one per family)."""
    out: list[DataSet] = []
    if not quick:
        out.append(
            DataSet(
                "trial_3h",
                "trial",
                "the 3 h trial, lockstep fleet run, seed 7",
                "truth",
                lockstep=True,
                files=(str(trial_run),) if trial_run else (),
            )
        )
        out.extend(_synthetic_18h("synthetic_", "trial", "", seed) for seed in SEEDS)
    out.extend(_synthetic_week("synthetic_", "trial", "", seed) for seed in (SEEDS[:1] if quick else SEEDS))
    for name, tables in list(VARIANTS.items())[:1] if quick else VARIANTS.items():
        out.append(
            DataSet(
                f"variant_{name}",
                "variant",
                f"the week, synthetic, seed 0, {_describe(tables)}",
                "truth",
                seed=0,
                ocean=tables,
            )
        )
    out.append(
        DataSet(
            "glider_dfo_eva035",
            "real",
            "SeaExplorer dfo-eva035, 2 days to 712 dbar",
            "cv",
            files=(str(DATA / "dfo-eva035-20190718-ctd.nc"),),
        )
    )
    if not quick:
        out.append(
            DataSet(
                "argo_6900388_40",
                "real",
                f"Argo 6900388, first {ARGO_PROFILES} profiles",
                "cv",
                files=(str(DATA / "6900388_prof-ctd.nc"),),
                argo_profiles=ARGO_PROFILES,
            )
        )
    if not quick:
        for family, _title, prefix, label, seeds_18h, seeds_week in HELD_OUT_ROUNDS:
            out.extend(_synthetic_18h(prefix, family, label, seed) for seed in seeds_18h)
            out.extend(_synthetic_week(prefix, family, label, seed) for seed in seeds_week)
    return out


def _describe(tables: Mapping[str, Mapping[str, Any]]) -> str:
    return "; ".join(
        f"{t}." + ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in kv.items())
        for t, kv in tables.items()
    )


def ocean_of(ds: DataSet) -> OceanConfig:
    """The generator configuration of a data set (its ``[ocean]`` tables over the default)."""
    from sim.variation import Variation, validate_ocean

    return Variation(plant={}, ocean=validate_ocean(dict(ds.ocean), ds.name, "ocean.")).ocean_config()


@contextlib.contextmanager
def _sampling_ocean(config: OceanConfig) -> Iterator[None]:
    """Make :func:`tools.fields.synthetic.synthetic_samples` sample ``config``'s ocean, not the default.

    The sampler builds ``Ocean(seed=seed)`` itself; its module's name is swapped for the duration rather
    than the sampler edited (another change to tools/fields is under way beside this one).
    """
    import tools.fields.synthetic as synthetic

    def make(seed: int = 0) -> Ocean:
        return Ocean(config, seed=seed)

    names = vars(synthetic)
    saved = names["Ocean"]
    names["Ocean"] = make
    try:
        yield
    finally:
        names["Ocean"] = saved


def write_synthetic_run(ds: DataSet, run_dir: Path) -> OceanConfig:
    """A run directory (ctd.csv, fleet.json, ocean.json) of synthetic casts of ``ds``'s ocean and seed."""
    from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
    from tools.fields.synthetic import synthetic_samples

    assert ds.seed is not None
    cfg = ocean_of(ds)
    profiles = (20, 16) if ds.window_s is not None else (23, 32)
    with _sampling_ocean(cfg):
        s = synthetic_samples(seed=ds.seed, days=ds.days, profiles=profiles)
    cols = {c: np.asarray(getattr(s, c)) for c in CTD_COLUMNS}
    if ds.window_s is not None:
        keep = (cols["t_s"] >= ds.window_s[0]) & (cols["t_s"] <= ds.window_s[1])
        cols = {c: v[keep] for c, v in cols.items()}
    run_dir.mkdir(parents=True, exist_ok=True)
    write_ctd_csv(run_dir / "ctd.csv", cols)
    (run_dir / "fleet.json").write_text(json.dumps({"seed": ds.seed, "synthetic": ds.name}) + "\n")
    write_ocean_json(run_dir / OCEAN_JSON, cfg, ds.seed)
    return cfg


def _trial_run(ds: DataSet, work: Path) -> Path:
    """The lockstep 3 h trial's run directory: the one given (``--trial-run``), else flown now."""
    if ds.files:
        run = Path(ds.files[0])
        if not (run / "ctd.csv").is_file():
            raise ConfigError("--trial-run", str(run), "must be a run directory of duv fleet (with ctd.csv)")
        return run
    from hil.fleet import load_fleet
    from tools.run_fleet import run_fleet

    run = work / "network_trial_short"
    run_fleet(load_fleet(str(TRIAL_FLEET)), run, workers=1, quiet=True)
    return run


def _argo_subset(src: str, n: int, dst: Path) -> Path:
    import xarray as xr

    with xr.open_dataset(src, decode_times=False) as ds:
        ds.isel(N_PROF=slice(0, n)).load().to_netcdf(dst)
    return dst


def score_dataset(ds: DataSet, shape: tuple[int, int, int], work: str) -> dict[str, Any]:
    """Make ``ds``'s input in ``work`` and reconstruct it; returns its row (figures and timings)."""
    from tools.fields.pipeline import run_fields

    t0 = time.perf_counter()
    base = Path(work) / ds.name
    base.mkdir(parents=True, exist_ok=True)
    inputs: Path | list[Path]
    if ds.lockstep:
        inputs = _trial_run(ds, base)
    elif ds.family == "real":
        files = [Path(f) for f in ds.files]
        if ds.argo_profiles is not None:
            files = [_argo_subset(str(files[0]), ds.argo_profiles, base / "argo_subset.nc")]
        inputs = files
    else:
        inputs = base / "run"
        write_synthetic_run(ds, inputs)
    t_input = time.perf_counter() - t0
    m = run_fields(inputs, base / "fields", shape=shape, cross_validation=ds.scoring == "cv")
    row: dict[str, Any] = {
        "name": ds.name,
        "family": ds.family,
        "what": ds.what,
        "scoring": "grid vs truth" if ds.scoring == "truth" else "leave-one-profile-out CV",
        "casts": m.get("casts"),
        "input_s": round(t_input, 1),
        "fields_s": round(float(m.get("fields_s", math.nan)), 1),
        "ocean": dict(ds.ocean),
    }
    for var in VARIABLES:
        row[var] = _figures(m, var, ds.scoring)
    return row


def _rmse(block: Mapping[str, Any], method: str) -> float:
    entry = block.get(method)
    return float(entry["rmse"]) if isinstance(entry, Mapping) and "rmse" in entry else math.nan


def _figures(m: Mapping[str, Any], var: str, scoring: str) -> dict[str, Any]:
    """default / IDW / nearest RMSE and the 95 % coverage of one variable, from metrics.json's blocks.

    ``default`` is the shipped field: metrics.json's ``default`` entry where the estimator has one (the
    field may be a baseline chosen by its score), else ``kriging`` (the shipped field before that choice);
    in cross-validation, the LOPO score of the method chosen for the variable (``cv.<var>.chosen``).
    """
    if scoring == "truth":
        block = m["truth"][var]
        cov = block.get("coverage_95", {})
        coverage = cov.get("all") if isinstance(cov, Mapping) else cov
        default = "default" if "default" in block else "kriging"
        chosen = block.get("chosen", "kriging")
    else:
        # LOPO scores each method; the shipped one is the method the estimator chose for that variable
        block = m["lopo_cv"][var]
        chosen = m.get("cv", {}).get(var, {}).get("chosen", "kriging")
        default = chosen if chosen in block else "kriging"
        # the shipped method's own interval (its error model from the blocked CV) on the held-out bins
        coverage = block.get(default, {}).get("coverage_95")
    return {
        "default": _rmse(block, default),
        "idw": _rmse(block, "idw"),
        "nearest": _rmse(block, "nearest_profile"),
        "coverage_95": float(coverage) if coverage is not None else math.nan,
        "chosen": chosen,
    }


def run_suite(
    sets: list[DataSet],
    shape: tuple[int, int, int],
    workers: int = 1,
    work: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Score every data set (in order); on Dask when ``workers`` > 1, else one after another."""
    say = progress if progress is not None else (lambda line: None)
    with contextlib.ExitStack() as stack:
        wdir = work if work is not None else Path(stack.enter_context(tempfile.TemporaryDirectory()))
        rows: dict[str, dict[str, Any]] = {}
        if workers > 1 and len(sets) > 1:
            from tools.engine import EngineSpec, dask_client, run_tasks

            client = stack.enter_context(dask_client(EngineSpec(workers=workers), quiet=True))

            def done(outcome: Any) -> None:
                if outcome.error is not None:
                    say(f"{outcome.key}: FAILED\n{outcome.error}")
                else:
                    say(progress_line(outcome.value, outcome.wall_s))

            tasks = [(ds.name, (ds, shape, str(wdir))) for ds in sets]
            for key, outcome in run_tasks(client, score_dataset, tasks, on_done=done).items():
                if outcome.error is None:
                    rows[key] = outcome.value
        else:
            for ds in sets:
                say(f"{ds.name}: started ({ds.what})")
                t0 = time.perf_counter()
                rows[ds.name] = score_dataset(ds, shape, str(wdir))
                say(progress_line(rows[ds.name], time.perf_counter() - t0))
    return [rows[ds.name] for ds in sets if ds.name in rows]


def progress_line(row: Mapping[str, Any], wall_s: float) -> str:
    """One line per finished data set."""
    t, s = row["temperature_c"], row["salinity_psu"]
    return (
        f"{row['name']}: T {t['default']:.4f} / IDW {t['idw']:.4f} / nearest {t['nearest']:.4f}, "
        f"S {s['default']:.5f} / {s['idw']:.5f} / {s['nearest']:.5f} ({wall_s:.0f} s)"
    )


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The suite's table: RMSE of default / IDW / nearest, the shipped field's 95 % coverage, and which
    method the default shipped per variable (``kriging`` or a baseline its blocked CV preferred)."""
    head = (
        "| data set | scored by | casts | T default | T IDW | T nearest | T cov 95 | S default | S IDW | "
        "S nearest | S cov 95 | shipped T / S |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    # each round's held-out sets in a table of their own, after the others (the newest last)
    for family, title, *_ in reversed(HELD_OUT_ROUNDS):
        held = [r for r in rows if r.get("family") == family]
        if held and len(held) < len(rows):
            main = [r for r in rows if r.get("family") != family]
            return markdown_table(main) + f"\n{title}:\n\n" + markdown_table(held)
    for r in rows:
        t, s = r["temperature_c"], r["salinity_psu"]

        def cells(v: Mapping[str, Any], fmt: str) -> str:
            best = min(v["default"], v["idw"], v["nearest"])
            keys = ("default", "idw", "nearest")
            out = [(f"**{v[k]:{fmt}}**" if v[k] == best else f"{v[k]:{fmt}}") for k in keys]
            cov = v["coverage_95"]
            return " | ".join([*out, f"{100 * cov:.1f} %" if math.isfinite(cov) else "-"])

        scored = "truth grid" if r["scoring"].startswith("grid") else "LOPO CV"
        shipped = f"{t.get('chosen', 'kriging')} / {s.get('chosen', 'kriging')}"
        row = f"| {r['what']} | {scored} | {r['casts']} | {cells(t, '.4f')} | {cells(s, '.5f')} | {shipped} |"
        lines.append(row)
    return head + "\n".join(lines) + "\n"


def run(quick: bool) -> dict[str, float]:
    """``duv bench`` entry: every data set's figures as flat named values (quick: one set per family)."""
    shape = (10, 10, 10) if quick else (40, 40, 100)
    rows = run_suite(datasets(quick), shape, workers=1)
    out: dict[str, float] = {}
    for r in rows:
        for var, unit in (("temperature_c", "c"), ("salinity_psu", "psu")):
            short = "t" if var == "temperature_c" else "s"
            for k in ("default", "idw", "nearest"):
                out[f"suite_{r['name']}_{short}_rmse_{k}_{unit}"] = r[var][k]
            out[f"suite_{r['name']}_{short}_coverage_95"] = r[var]["coverage_95"]
    return out


def _parse_grid(text: str) -> tuple[int, int, int]:
    try:
        nx, ny, nz = (int(v) for v in text.split(","))
    except ValueError:
        raise ConfigError("--grid", text, "must be three integers NX,NY,NZ, each in [4, 200]") from None
    if not all(4 <= n <= 200 for n in (nx, ny, nz)):
        raise ConfigError("--grid", text, "must be three integers NX,NY,NZ, each in [4, 200]")
    return nx, ny, nz


def main(argv: list[str] | None = None) -> int:
    """Command line: run the suite, print the markdown table, write suite.json and suite.md to ``--out``."""
    doc = (__doc__ or "").split("\n")[0]
    ap = argparse.ArgumentParser(prog="python -m tools.bench.fields_suite", description=doc)
    ap.add_argument("--quick", action="store_true", help="10x10x10 grid, one data set per family")
    ap.add_argument("--grid", default=None, help="NX,NY,NZ (default 40,40,100; quick 10,10,10)")
    ap.add_argument("--workers", type=int, default=1, help="Dask LocalCluster processes (1: serial)")
    ap.add_argument("--out", type=Path, default=None, help="write suite.json and suite.md here")
    ap.add_argument("--only", default=None, help="comma-separated data set names")
    ap.add_argument("--trial-run", type=Path, default=None, help="an existing run of the 3 h trial")
    ap.add_argument("--keep", type=Path, default=None, help="keep the data sets' run and fields dirs here")
    a = ap.parse_args(argv)
    try:
        shape = _parse_grid(a.grid) if a.grid else ((10, 10, 10) if a.quick else (40, 40, 100))
        if not 1 <= a.workers <= 64:
            raise ConfigError("--workers", str(a.workers), "must be an integer in [1, 64]")
        sets = datasets(a.quick, a.trial_run)
        if a.only:
            names = {n.strip() for n in a.only.split(",")}
            unknown = names - {d.name for d in sets}
            if unknown:
                known = ", ".join(d.name for d in sets)
                raise ConfigError("--only", ",".join(sorted(unknown)), f"must name data sets among {known}")
            sets = [d for d in sets if d.name in names]
        # before any work (a suite runs ~12 min): the project's output rule, nothing foreign replaced
        out = check_out_dir(a.out, "--out") if a.out is not None else None
        keep = check_out_dir(a.keep, "--keep") if a.keep is not None else None
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    t0 = time.perf_counter()

    def say(line: str) -> None:
        print(f"[fields-suite] {line}", file=sys.stderr, flush=True)

    if keep is not None:
        claim_dir(keep)
    rows = run_suite(sets, shape, a.workers, keep, say)
    table = markdown_table(rows)
    print(table, end="")
    if out is not None:
        claim_dir(out)
        res = {
            "grid": list(shape),
            "workers": a.workers,
            "wall_s": round(time.perf_counter() - t0, 1),
            "rows": rows,
        }
        (out / "suite.json").write_text(json.dumps(res, indent=2, default=_json_default) + "\n")
        (out / "suite.md").write_text(table)
    return 0 if len(rows) == len(sets) else 1


def _json_default(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    raise TypeError(f"not JSON: {type(v).__name__}")


if __name__ == "__main__":
    sys.exit(main())

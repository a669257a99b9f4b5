"""``duv fields``: a run directory's CTD samples -> fields.nc, PNG sections, metrics.json, fields.rrd."""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hil.fleet import position_error_summary
from sim.ocean import Ocean
from sim.ocean_config import load_run_ocean
from tools.engine import EngineSpec, dask_client
from tools.fields.archive_export import write_ngdac_profiles
from tools.fields.derived import DERIVED_FROM, KRIGED, conductivity, grid_pressure_dbar
from tools.fields.estimator import (
    ESTIMATOR_NAME,
    UNCONSTRAINED,
    FieldEstimate,
    GridSpec,
    Reconstruction,
    baselines_at,
    cross_validate,
    estimate_grid,
    fit_variable,
    make_grid,
    time_scale,
    truth_scores,
    variance_ratio,
)
from tools.fields.exports import write_fields_nc, write_profiles
from tools.fields.isosurfaces import Isosurface, default_levels, isosurface, write_recording
from tools.fields.kriging import Runner
from tools.fields.parallel import dask_runner
from tools.fields.plots import write_isosurfaces_png, write_sections, write_uncertainty
from tools.fields.profiles import VARIABLES, BinnedProfiles, bin_profiles, split_casts
from tools.fields.readers import EPOCH, load_files
from tools.fields.samples import CtdSamples, RunMeta, load_run
from tools.fields.steps import along_track_steps_at_depth, continuity, neighbour_step_p99
from tools.output_dir import check_out_dir, staged_dir
from userinput.errors import ConfigError

MIN_CASTS = 3
#: Samples deeper than this count as water-column samples (reported: the trial should not be surface data).
DEEP_M = 50.0


def reconstruct(
    binned: BinnedProfiles,
    shape: tuple[int, int, int],
    t_s: float | None,
    depth_m: tuple[float, float] | None = None,
    *,
    baselines: bool = True,
    runner: Runner | None = None,
    latitude_deg: float,
) -> Reconstruction:
    """Fit temperature and salinity (model, blocked CV, choice of method: :mod:`tools.fields.estimator`),
    estimate them (and every variable's baselines) on the grid, derive conductivity from them
    (:mod:`tools.fields.derived`); timings in ``timings_s``.

    ``runner`` solves the kriging neighbourhoods (default: here; :mod:`tools.fields.parallel` for Dask).
    ``latitude_deg``: the survey's, for the grid's pressure (the derived conductivity). ``baselines``:
    kept for callers; the baselines' fields are always made (the choice needs them).
    """
    if binned.n_casts < MIN_CASTS:
        raise ConfigError(
            "ctd.csv", "casts", f"need at least {MIN_CASTS} vertical casts of >= 50 m (got {binned.n_casts})"
        )
    grid = make_grid(binned, shape, t_s, depth_m)
    t0 = time.perf_counter()
    # the error models are calibrated for the grid's nodes (their distance, at its instant, to the casts
    # covering their depth)
    gx, gy, gz = grid.points()
    nodes = (gx, gy, np.full(gx.size, grid.t_s), gz)
    fits = {name: fit_variable(binned, name, (grid.z_min_m, grid.z_max_m), nodes) for name in KRIGED}
    t1 = time.perf_counter()
    fields: dict[str, FieldEstimate] = {}
    kriged: dict[str, FieldEstimate] = {}
    bl: dict[str, dict[str, np.ndarray]] = {}
    for name in KRIGED:
        fields[name], kriged[name], bl[name] = estimate_grid(binned, fits[name], grid, runner=runner)
    fields.update(_derived_fields(grid, fields, latitude_deg))
    t2 = time.perf_counter()
    rec = Reconstruction(grid, fits, fields, kriged=kriged, timings_s={"fit_s": t1 - t0, "krige_s": t2 - t1})
    rec.baselines.update(bl)
    x, y, z = grid.points()
    t = np.full(x.size, grid.t_s)
    for name in VARIABLES:
        if name in rec.baselines:
            continue
        # a derived variable's baselines interpolate its own measurements, at its sources' time scale
        scale = time_scale(fits[DERIVED_FROM[name][0]])
        b3 = baselines_at(binned, name, x, y, z, t, scale)
        rec.baselines[name] = {k: v.reshape((grid.nx, grid.ny, grid.nz)) for k, v in b3.items()}
    rec.timings_s["baselines_s"] = time.perf_counter() - t2
    return rec


def _derived_fields(
    grid: GridSpec, kriged: dict[str, FieldEstimate], latitude_deg: float
) -> dict[str, FieldEstimate]:
    """The variables of :data:`DERIVED_FROM` on the grid, from the kriged ones (:mod:`.derived`)."""
    p = grid_pressure_dbar(grid.z_m, latitude_deg)[None, None, :]
    t_c, sp = (kriged[n] for n in DERIVED_FROM["conductivity_s_per_m"])
    value, variance = conductivity(t_c.value, sp.value, p, t_c.variance, sp.variance)
    return {"conductivity_s_per_m": FieldEstimate(value, variance)}


def _parse_levels(text: str | None, source: str) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConfigError(source, "LEVELS", f"must be comma-separated numbers (got {text!r})") from None


def _load_inputs(
    inputs: Path | Sequence[Path], out_dir: Path | None, positions: str
) -> tuple[CtdSamples, RunMeta, np.ndarray | None, list[Path], Path, str, list[dict[str, Any]] | None]:
    """A run directory (``ctd.csv`` + ``fleet.json``) or data files (:mod:`tools.fields.readers`).

    Returns samples, metadata, the casts when the files give them, the input paths, the output directory,
    a label for titles, and (data files only) what was read from each file.
    """
    paths = [inputs] if isinstance(inputs, Path) else [Path(p) for p in inputs]
    if len(paths) == 1 and paths[0].is_dir():
        run_dir = paths[0]
        samples, meta = load_run(run_dir, positions)
        return samples, meta, None, paths, out_dir or run_dir / "fields", run_dir.name, None
    for p in paths:
        if p.is_dir():
            raise ConfigError(
                str(p), "INPUT", "give one run directory or data files, not a directory among files"
            )
    if positions != "reported":
        raise ConfigError("--positions", positions, "needs a run directory (data files have no truth track)")
    if out_dir is None:
        raise ConfigError("--out", "(none)", "is required when the input is data files (no run directory)")
    data = load_files(paths)
    label = paths[0].name if len(paths) == 1 else f"{len(paths)} files"
    return data.samples, data.meta, data.cast, paths, out_dir, label, data.files


def run_fields(
    run_dir: Path | Sequence[Path],
    out_dir: Path | None = None,
    *,
    shape: tuple[int, int, int] = (40, 40, 100),
    t_s: float | None = None,
    depth_m: tuple[float, float] | None = None,
    iso_t: str | None = None,
    iso_s: str | None = None,
    cross_validation: bool = True,
    positions: str = "reported",
    estimator: str = ESTIMATOR_NAME,
    engine: EngineSpec | None = None,
) -> dict[str, Any]:
    """The whole ``duv fields`` job; returns the metrics written to ``metrics.json``.

    ``positions``: ``reported`` (what the vehicles sent: GPS at the surface, dead reckoning below) or
    ``true`` (the plant's track, to measure what navigation error costs the fields). ``estimator``: only
    :data:`tools.fields.estimator.ESTIMATOR_NAME` (the former candidates live in ``research/``). ``engine``:
    solve the kriging neighbourhoods as Dask tasks there (:mod:`tools.engine`); None solves them here.

    ``run_dir``: a run directory, or data files (IOOS Glider DAC, OG1, Argo ``*_prof.nc``, ``ctd.csv``;
    :mod:`tools.fields.readers`), which need ``out_dir`` and are scored by cross-validation only (no truth).

    Outputs go to a staging folder and are moved into ``out_dir`` (default: ``RUN_DIR/fields``) only
    when complete; ``out_dir`` is checked first: only an empty directory or a previous output of ours is
    replaced, and it must not hold ``run_dir`` (:mod:`tools.output_dir`).
    """
    t_start = time.perf_counter()
    if estimator != ESTIMATOR_NAME:
        raise ConfigError("--estimator", estimator, f"must be {ESTIMATOR_NAME} (the one estimator)")
    samples, meta, cast, inputs, out, label, files = _load_inputs(run_dir, out_dir, positions)
    check_out_dir(out, "--out", inputs)  # before the kriging: a bad --out costs nothing
    binned = bin_profiles(samples, cast=cast)
    levels_t = _parse_levels(iso_t, "--iso-t")
    levels_s = _parse_levels(iso_s, "--iso-s")
    with contextlib.ExitStack() as stack:
        runner = None
        if engine is not None:
            client = stack.enter_context(dask_client(engine, quiet=True))
            runner = dask_runner(client)
        rec = reconstruct(
            binned, shape, t_s, depth_m, runner=runner,
            latitude_deg=float(np.mean(samples.lat_deg)),
        )  # fmt: skip
    truth = _truth(rec, meta, run_dir)
    metrics = _metrics(rec, binned, samples, meta, truth, cross_validation)
    metrics["estimator"] = {
        "name": estimator,
        "description": {name: f.describe() for name, f in rec.fits.items()},
        "chosen": {name: f.chosen for name, f in rec.fits.items()},
    }
    metrics["engine"] = engine.describe() if engine is not None else "in process (no Dask)"
    metrics["positions"] = positions
    if files is not None:
        metrics["inputs"] = files
        metrics["epoch"] = EPOCH.isoformat()
        metrics["truth_scoring"] = (
            "none: external data have no truth grid; blocked and leave-one-profile-out CV only"
        )
        metrics["position_source"] = "as the files give them (their lat/lon on a tangent plane at the centre)"
    if positions == "true":
        metrics["position_source"] = "the plant's true track (trace_<id>.csv) at each sample time"
    with staged_dir(out, inputs=inputs) as tmp:
        title = f"DUV network trial fields ({label})" if files is None else f"DUV fields from {label}"
        write_fields_nc(rec, tmp / "fields.nc", meta.origin_lat_deg, meta.origin_lon_deg, title)
        n_prof = write_profiles(samples, tmp / "profiles.nc", tmp / "profiles.csv", title, cast)
        surfaces = _surfaces(rec, levels_t, levels_s)
        write_recording(
            tmp / "fields.rrd",
            rec,
            surfaces,
            binned,
            label,
            recording_id=meta.recording_id,
            vehicle_roots=[f"/fleet/{name}" for name in meta.vehicles.values()]
            if meta.recording_id
            else None,
        )
        write_sections(rec, binned, tmp / "sections.png", truth)
        write_isosurfaces_png(rec, surfaces, binned, tmp / "isosurfaces.png")
        write_uncertainty(rec, binned, tmp / "unconstrained.png")
        metrics["isosurfaces"] = [
            {
                "variable": s.variable,
                "level": s.level,
                "vertices": int(s.vertices_m.shape[0]),
                "faces": int(s.faces.shape[0]),
            }
            for s in surfaces
        ]
        metrics["profiles_exported"] = n_prof
        if files is None:  # a run of ours: its casts as IOOS Glider DAC profile files (archive_export)
            ngdac = write_ngdac_profiles(samples, split_casts(samples), meta, tmp / "ngdac", title)
            metrics["ngdac_profile_files"] = len(ngdac)
        metrics["fields_s"] = time.perf_counter() - t_start
        (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
    return metrics


def _surfaces(
    rec: Reconstruction, levels_t: list[float] | None, levels_s: list[float] | None
) -> list[Isosurface]:
    out: list[Isosurface] = []
    for name, levels, step in (("temperature_c", levels_t, 1.0), ("salinity_psu", levels_s, 0.05)):
        field = rec.fields[name].value
        for level in levels if levels is not None else default_levels(field, 3, step):
            s = isosurface(field, rec.grid, name, level)
            if s is not None:
                out.append(s)
    return out


def _truth(
    rec: Reconstruction, meta: RunMeta, run_dir: Path | Sequence[Path]
) -> dict[str, np.ndarray] | None:
    if meta.seed is None:
        return None
    x, y, z = rec.grid.points()
    # the run's own ocean (ocean.json; the default for runs made before it existed), not the default's
    tr = Ocean(load_run_ocean(run_dir), seed=meta.seed).truth_fields(x, y, z, rec.grid.t_s)
    shape = (rec.grid.nx, rec.grid.ny, rec.grid.nz)
    return {name: tr[name].reshape(shape) for name in VARIABLES}


def _grid_steps(rec: Reconstruction, truth: dict[str, np.ndarray] | None) -> dict[str, Any]:
    """The 99th-percentile step between adjacent nodes at :data:`STEP_DEPTH_M`, estimate beside truth."""
    z = rec.grid.z_m
    out: dict[str, Any] = {}
    for name in ("temperature_c", "salinity_psu"):
        row = {"default": neighbour_step_p99(rec.fields[name].value, z)}
        row["kriging"] = neighbour_step_p99(rec.kriged[name].value, z)
        for method, est in rec.baselines.get(name, {}).items():
            row[method] = neighbour_step_p99(est, z)
        if truth is not None:
            row["truth"] = neighbour_step_p99(truth[name], z)
        out[name] = row
    return out


def _metrics(
    rec: Reconstruction,
    binned: BinnedProfiles,
    samples: CtdSamples,
    meta: RunMeta,
    truth: dict[str, np.ndarray] | None,
    cross_validation: bool,
) -> dict[str, Any]:
    g = rec.grid
    deep = samples.depth_m > DEEP_M
    data_steps = {
        name: along_track_steps_at_depth(
            binned.cast, binned.depth_m, binned.values[name], binned.cast_system_id, binned.cast_t_s
        )
        for name in rec.fits
    }
    m: dict[str, Any] = {
        "samples": samples.n,
        "samples_below_50m": int(deep.sum()),
        "samples_below_50m_by_vehicle": {
            str(int(sid)): int((deep & (samples.system_id == sid)).sum())
            for sid in np.unique(samples.system_id)
        },
        "casts": binned.n_casts,
        "bins": binned.n,
        "bin_m": binned.bin_m,
        "vehicles": {str(k): v for k, v in meta.vehicles.items()},
        "seed": meta.seed,
        "grid": asdict(g),
        "position_source": "as reported with each sample (ctd.csv x_m, y_m): GPS at the surface, else DR",
        "position_error_m": position_error_summary(
            samples.position_error_m, samples.position_estimated > 0.5
        ),
        "variogram": {
            name: {
                **f.model.as_dict(),
                "variance_factor": f.variance_factor,
                "variance_factor_by_band": f.calibration.as_dict(),
                "variance_calibrated_by": (
                    "blocked CV: (q95 |error / predicted std| / 1.96)^2 in bands of the kriging variance "
                    "ratio times depth bands, equal counts, interpolated in depth (variance_factor: pooled)"
                ),
                "standardisation": "mean profile and spread by depth, minus the tide kept (data only)",
                "error_models": {m: e.as_dict() for m, e in f.error_models.items()},
                "effective_casts": f.n_eff,
                "field_variance_from": (
                    "the shipped method's own error model, fitted to its blocked-CV residuals "
                    "(tools.fields.errormodel); variance_factor_by_band: the banded kriging calibration"
                ),
            }
            for name, f in rec.fits.items()
        },
        "cv": {
            name: {
                "chosen": f.chosen,
                "selected_by": "least combined grid-like RMSE (space and time blocks, depths of the grid)",
                "choice_note": f.choice_note,
                "blocked": f.blocked_cv,
                "tide": f.tide_summary(),
            }
            for name, f in rec.fits.items()
        },
        "continuity": {
            name: {
                method: continuity(field, *data_steps[name], g.z_m)
                for method, field in (
                    ("default", rec.fields[name].value),
                    ("kriging", rec.kriged[name].value),
                    *rec.baselines.get(name, {}).items(),
                )
            }
            for name in rec.fits
        },
        "unconstrained": {
            name: {
                "share_of_grid": float(np.mean(variance_ratio(rec, name) >= UNCONSTRAINED)),
                "threshold": f"kriging variance >= {UNCONSTRAINED:g} x the prior variance",
            }
            for name in rec.fields
        },
        "timings_s": rec.timings_s,
    }
    if truth is not None:
        m["truth"] = truth_scores(rec, truth)
    m["grid_steps"] = _grid_steps(rec, truth)
    if cross_validation:
        t0 = time.perf_counter()
        m["lopo_cv"] = {
            name: cross_validate(rec.fits[name], binned) for name in ("temperature_c", "salinity_psu")
        }
        rec.timings_s["cv_s"] = time.perf_counter() - t0
    return m

"""Isosurfaces of the gridded fields (marching cubes) and their Rerun recording (``fields.rrd``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from skimage.measure import marching_cubes

from tools.fields.estimator import GridSpec, Reconstruction
from tools.fields.profiles import BinnedProfiles

#: Depth is stretched by this factor in the 3-D view (tens of km wide, 1 km deep); coordinates in km.
VERTICAL_EXAGGERATION = 20.0


@dataclass(frozen=True)
class Isosurface:
    """A triangle mesh in metres (x north, y east, z depth)."""

    variable: str
    level: float
    vertices_m: np.ndarray  # (n, 3)
    faces: np.ndarray  # (m, 3) int


def isosurface(field: np.ndarray, grid: GridSpec, variable: str, level: float) -> Isosurface | None:
    """The surface field == level on ``grid`` (None when the level is not crossed)."""
    if not (np.nanmin(field) < level < np.nanmax(field)):
        return None
    dx = (grid.x_max_m - grid.x_min_m) / (grid.nx - 1)
    dy = (grid.y_max_m - grid.y_min_m) / (grid.ny - 1)
    dz = (grid.z_max_m - grid.z_min_m) / (grid.nz - 1)
    verts, faces, _, _ = marching_cubes(field, level=level, spacing=(dx, dy, dz))  # type: ignore[no-untyped-call]
    verts = verts + np.array([grid.x_min_m, grid.y_min_m, grid.z_min_m])
    return Isosurface(variable, level, verts, faces.astype(np.int32))


def default_levels(field: np.ndarray, n: int = 3, step: float = 0.5) -> list[float]:
    """``n`` levels spread between the 15th and 85th percentiles, rounded to ``step``."""
    lo, hi = np.nanpercentile(field, [15.0, 85.0])
    raw = np.linspace(lo, hi, n)
    return sorted({round(float(v) / step) * step for v in raw})


def _view(p_m: np.ndarray) -> np.ndarray:
    # Rerun view: x east, y north, z up, km, depth exaggerated (a map-like right-handed frame)
    out = np.empty_like(p_m, dtype=np.float32)
    out[:, 0] = p_m[:, 1] / 1000.0
    out[:, 1] = p_m[:, 0] / 1000.0
    out[:, 2] = -p_m[:, 2] / 1000.0 * VERTICAL_EXAGGERATION
    return out


def _colours(values: np.ndarray, lo: float, hi: float, cmap: str = "viridis") -> np.ndarray:
    from matplotlib import colormaps

    f = np.clip((values - lo) / max(hi - lo, 1e-12), 0.0, 1.0)
    return (colormaps[cmap](f)[:, :3] * 255).astype(np.uint8)


def write_recording(
    path: Path,
    rec: Reconstruction,
    surfaces: list[Isosurface],
    binned: BinnedProfiles,
    name: str,
    *,
    recording_id: str | None = None,
    vehicle_roots: list[str] | None = None,
) -> None:
    """Isosurface meshes and the cast bins (coloured by temperature) into a Rerun file.

    With the run's ``recording_id`` (fleet.json) the file joins the run's recording: ``rerun
    RUN/telemetry.rrd RUN/fields/fields.rrd`` opens one recording, the fleet's panels in one tab and the
    fields in another (this file's blueprint, ``vehicle_roots`` naming the fleet's subtrees).
    """
    import rerun as rr
    import rerun.blueprint as rrb

    from tools.gcs.blueprint import build_fleet_blueprint

    stream = rr.RecordingStream(
        application_id="duv", recording_id=recording_id or name, send_properties=False
    )
    fields_view = rrb.Spatial3DView(origin="/fields", name="kriged fields (km; depth x20)")
    stream.save(str(path), default_blueprint=build_fleet_blueprint(vehicle_roots or [], fields_view))
    stream.log("/fields", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    stream.log(
        "fields/readme",
        rr.TextDocument(
            f"Kriged fields at t = {rec.grid.t_s:.0f} s. Axes: x east, y north (km), z up = -depth "
            f"(km x {VERTICAL_EXAGGERATION:g}). Meshes: isosurfaces; sections/: the figures' north section "
            "and slices at 50, 150, 400 m; unconstrained/: grid nodes where the kriging variance is at least "
            "half the prior (red points) and the share of each column that is (map at the top); "
            "points: CTD bins coloured by temperature."
        ),
        static=True,
    )
    temp = binned.values["temperature_c"]
    pts = np.column_stack((binned.x_m, binned.y_m, binned.depth_m))
    stream.log(
        "fields/ctd_bins",
        rr.Points3D(_view(pts), colors=_colours(temp, float(temp.min()), float(temp.max())), radii=0.05),
        static=True,
    )
    for s in surfaces:
        lo_hi = {
            "temperature_c": (float(temp.min()), float(temp.max())),
        }.get(s.variable, (s.level - 1.0, s.level + 1.0))
        colour = _colours(np.array([s.level]), *lo_hi)[0]
        stream.log(
            f"fields/{s.variable}/iso_{s.level:g}".replace(".", "_"),
            rr.Mesh3D(
                vertex_positions=_view(s.vertices_m),
                triangle_indices=s.faces,
                albedo_factor=np.append(colour, 180).astype(np.uint8),
            ),
            static=True,
        )
    _log_sections(stream, rec)
    _log_unconstrained(stream, rec)
    stream.flush()


def _plane_mesh(p_m: np.ndarray, colours: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A (n, m) grid of points (metres, (n, m, 3)) as a triangle mesh with per-vertex colours."""
    n, m = p_m.shape[:2]
    idx = np.arange(n * m).reshape(n, m)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    faces = np.concatenate((np.column_stack((a, b, c)), np.column_stack((c, b, d)))).astype(np.int32)
    return _view(p_m.reshape(-1, 3)), faces, colours.reshape(-1, 3)


def _log_sections(stream: object, rec: Reconstruction) -> None:
    """The figures' views in 3-D: the north section at mid-east and the slices at 50/150/400 m, T and S."""
    import rerun as rr

    from tools.fields.plots import SLICE_DEPTHS_M

    g = rec.grid
    j = g.ny // 2
    for name, cmap in (("temperature_c", "viridis"), ("salinity_psu", "cividis")):
        v = rec.fields[name].value
        lo, hi = float(np.nanmin(v)), float(np.nanmax(v))
        X, Z = np.meshgrid(g.x_m, g.z_m, indexing="ij")
        pts = np.stack((X, np.full_like(X, g.y_m[j]), Z), axis=-1)
        verts, faces, cols = _plane_mesh(pts, _colours(v[:, j, :].ravel(), lo, hi, cmap))
        stream.log(  # type: ignore[attr-defined]
            f"fields/sections/{name}/north_section",
            rr.Mesh3D(vertex_positions=verts, triangle_indices=faces, vertex_colors=cols),
            static=True,
        )
        for depth in SLICE_DEPTHS_M:
            k = int(np.argmin(np.abs(g.z_m - depth)))
            X, Y = np.meshgrid(g.x_m, g.y_m, indexing="ij")
            pts = np.stack((X, Y, np.full_like(X, g.z_m[k])), axis=-1)
            verts, faces, cols = _plane_mesh(pts, _colours(v[:, :, k].ravel(), lo, hi, cmap))
            stream.log(  # type: ignore[attr-defined]
                f"fields/sections/{name}/slice_{g.z_m[k]:.0f}m",
                rr.Mesh3D(vertex_positions=verts, triangle_indices=faces, vertex_colors=cols),
                static=True,
            )


def _log_unconstrained(stream: object, rec: Reconstruction) -> None:
    """Where the data do not constrain each field: the grid nodes (points) and a map of the column share."""
    import rerun as rr

    from tools.fields.estimator import UNCONSTRAINED, variance_ratio
    from tools.fields.plots import unconstrained_share

    g = rec.grid
    X, Y, Z = (a.reshape(g.nx, g.ny, g.nz) for a in g.points())
    for name in ("temperature_c", "salinity_psu"):
        free = variance_ratio(rec, name) >= UNCONSTRAINED
        sub = np.zeros_like(free)
        sub[::2, ::2, ::4] = True  # a quarter of the columns, every fourth depth: enough to see the regions
        pick = free & sub
        pts = np.column_stack((X[pick], Y[pick], Z[pick]))
        stream.log(  # type: ignore[attr-defined]
            f"fields/unconstrained/{name}/nodes",
            rr.Points3D(_view(pts), colors=np.array([230, 60, 60], dtype=np.uint8), radii=0.04),
            static=True,
        )
        share = unconstrained_share(rec, name)
        Xs, Ys = np.meshgrid(g.x_m, g.y_m, indexing="ij")
        plane = np.stack((Xs, Ys, np.full_like(Xs, g.z_min_m)), axis=-1)
        verts, faces, cols = _plane_mesh(plane, _colours(share.ravel(), 0.0, 1.0, "Reds"))
        stream.log(  # type: ignore[attr-defined]
            f"fields/unconstrained/{name}/column_share_map",
            rr.Mesh3D(vertex_positions=verts, triangle_indices=faces, vertex_colors=cols),
            static=True,
        )

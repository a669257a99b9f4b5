"""PNG figures of the kriged fields: sections, isosurfaces (like the paper's Figs. 12-14), uncertainty."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tools.fields.estimator import UNCONSTRAINED, Reconstruction, variance_ratio
from tools.fields.profiles import BinnedProfiles

if TYPE_CHECKING:
    from tools.fields.isosurfaces import Isosurface

#: Depths of the horizontal slices [m] (mixed layer, thermocline, below it).
SLICE_DEPTHS_M = (50.0, 150.0, 400.0)


def _plt() -> object:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_sections(
    rec: Reconstruction, binned: BinnedProfiles, path: Path, truth: dict[str, np.ndarray] | None
) -> None:
    """T and S: slices at three depths, a section along x (north) at mid-y, and the T error (or std) there."""
    import matplotlib.pyplot as plt

    _plt()
    g = rec.grid
    x_km, y_km, z = g.x_m / 1000.0, g.y_m / 1000.0, g.z_m
    j = g.ny // 2
    fig, axes = plt.subplots(2, 4, figsize=(20, 9), constrained_layout=True)
    for row, (name, label, unit, cmap) in enumerate(
        (("temperature_c", "T", "deg C", "viridis"), ("salinity_psu", "S", "psu", "cividis"))
    ):
        fe = rec.fields[name]
        for ax, depth in zip(axes[row][:3], SLICE_DEPTHS_M, strict=True):
            k = int(np.argmin(np.abs(z - depth)))
            im = ax.pcolormesh(y_km, x_km, fe.value[:, :, k], shading="auto", cmap=cmap)
            near = np.abs(binned.depth_m - z[k]) <= binned.bin_m
            ax.plot(binned.y_m[near] / 1000.0, binned.x_m[near] / 1000.0, "k.", ms=2)
            ax.set_title(f"{label} at {z[k]:.0f} m (t = {g.t_s / 3600:.1f} h)")
            ax.set_xlabel("east [km]")
            ax.set_ylabel("north [km]")
            fig.colorbar(im, ax=ax, label=unit)
        ax = axes[row][3]
        im = ax.pcolormesh(x_km, z, fe.value[:, j, :].T, shading="auto", cmap=cmap)
        ax.invert_yaxis()
        ax.set_title(f"{label} section along north at east = {y_km[j]:.1f} km")
        ax.set_xlabel("north [km]")
        ax.set_ylabel("depth [m]")
        fig.colorbar(im, ax=ax, label=unit)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    if truth is not None:
        _write_errors(rec, truth, path.with_name("errors.png"))


def _write_errors(rec: Reconstruction, truth: dict[str, np.ndarray], path: Path) -> None:
    """Error against the truth on the mid-y section, for T and S, beside 1.96 x the kriging std."""
    import matplotlib.pyplot as plt

    g = rec.grid
    x_km, z = g.x_m / 1000.0, g.z_m
    j = g.ny // 2
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), constrained_layout=True)
    for row, (name, label, unit) in enumerate(
        (("temperature_c", "T", "deg C"), ("salinity_psu", "S", "psu"))
    ):
        fe = rec.fields[name]
        err = (fe.value - truth[name].reshape(fe.value.shape))[:, j, :]
        half = 1.96 * np.sqrt(fe.variance[:, j, :])
        lim = float(np.nanpercentile(half, 95))
        for ax, a, title, cmap, lo in (
            (axes[row][0], err, f"{label} error vs truth", "RdBu_r", -lim),
            (axes[row][1], half, f"{label} 95 % half-interval (1.96 kriging std)", "magma", 0.0),
        ):
            im = ax.pcolormesh(x_km, z, a.T, shading="auto", cmap=cmap, vmin=lo, vmax=lim)
            ax.invert_yaxis()
            ax.set_title(title)
            ax.set_xlabel("north [km]")
            ax.set_ylabel("depth [m]")
            fig.colorbar(im, ax=ax, label=unit)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write_isosurfaces_png(
    rec: Reconstruction, surfaces: list[Isosurface], binned: BinnedProfiles, path: Path
) -> None:
    """Isosurfaces of T (left) and S (right) in 3-D, depth down, with the casts (as the paper's figures)."""
    import matplotlib.pyplot as plt
    from matplotlib import colormaps

    g = rec.grid
    fig = plt.figure(figsize=(14, 6.5), constrained_layout=True)
    for col, (name, label, cmap) in enumerate(
        (("temperature_c", "temperature [deg C]", "viridis"), ("salinity_psu", "salinity [psu]", "cividis"))
    ):
        ax = fig.add_subplot(1, 2, col + 1, projection="3d")
        mine = [s for s in surfaces if s.variable == name]
        levels = [s.level for s in mine]
        lo, hi = (min(levels), max(levels)) if levels else (0.0, 1.0)
        for s in mine:
            v = s.vertices_m
            f = 0.5 if hi == lo else (s.level - lo) / (hi - lo)
            ax.plot_trisurf(
                v[:, 1] / 1000.0, v[:, 0] / 1000.0, -v[:, 2], triangles=s.faces,
                color=colormaps[cmap](0.15 + 0.7 * f), alpha=0.75, linewidth=0.0, shade=True,
                label=f"{s.level:g}",
            )  # fmt: skip
        step = max(1, binned.n // 3000)
        ax.scatter(
            binned.y_m[::step] / 1000.0, binned.x_m[::step] / 1000.0, -binned.depth_m[::step], s=0.5, c="k"
        )
        ax.set_xlim(g.y_min_m / 1000.0, g.y_max_m / 1000.0)
        ax.set_ylim(g.x_min_m / 1000.0, g.x_max_m / 1000.0)
        ax.set_zlim(-g.z_max_m, -g.z_min_m)
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        ax.set_zlabel("-depth [m]")
        ax.set_title(f"{label} isosurfaces {', '.join(f'{v:g}' for v in levels)} (t = {g.t_s / 3600:.1f} h)")
        if mine:
            ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def unconstrained_share(rec: Reconstruction, name: str) -> np.ndarray:
    """Per (x, y): the share of the column where the data do not constrain ``name`` (nx, ny)."""
    out: np.ndarray = np.mean(variance_ratio(rec, name) >= UNCONSTRAINED, axis=2)
    return out


def write_uncertainty(rec: Reconstruction, binned: BinnedProfiles, path: Path) -> None:
    """Where the data do not constrain the fields: variance ratio at three depths and share of the column."""
    import matplotlib.pyplot as plt

    g = rec.grid
    x_km, y_km, z = g.x_m / 1000.0, g.y_m / 1000.0, g.z_m
    fig, axes = plt.subplots(2, 4, figsize=(20, 9), constrained_layout=True)
    for row, (name, label) in enumerate((("temperature_c", "T"), ("salinity_psu", "S"))):
        ratio = variance_ratio(rec, name)
        for ax, depth in zip(axes[row][:3], SLICE_DEPTHS_M, strict=True):
            k = int(np.argmin(np.abs(z - depth)))
            im = ax.pcolormesh(y_km, x_km, ratio[:, :, k], shading="auto", cmap="magma", vmin=0.0, vmax=1.0)
            ax.contour(y_km, x_km, ratio[:, :, k], levels=[UNCONSTRAINED], colors="w", linewidths=1.0)
            near = np.abs(binned.depth_m - z[k]) <= binned.bin_m
            ax.plot(binned.y_m[near] / 1000.0, binned.x_m[near] / 1000.0, "c.", ms=2)
            ax.set_title(f"{label} kriging var / prior at {z[k]:.0f} m (white: {UNCONSTRAINED:g})")
            ax.set_xlabel("east [km]")
            ax.set_ylabel("north [km]")
            fig.colorbar(im, ax=ax)
        ax = axes[row][3]
        im = ax.pcolormesh(
            y_km, x_km, unconstrained_share(rec, name), shading="auto", cmap="Reds", vmin=0, vmax=1
        )
        ax.plot(binned.cast_y_m / 1000.0, binned.cast_x_m / 1000.0, "k.", ms=3)
        ax.set_title(f"{label}: share of the column unconstrained")
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        fig.colorbar(im, ax=ax)
    fig.savefig(path, dpi=80)
    plt.close(fig)

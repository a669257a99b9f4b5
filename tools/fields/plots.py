"""PNG sections of the kriged fields: horizontal slices, vertical sections, kriging std."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tools.fields.profiles import BinnedProfiles
from tools.fields.reconstruct import Reconstruction


def write_sections(
    rec: Reconstruction, binned: BinnedProfiles, path: Path, truth: dict[str, np.ndarray] | None
) -> None:
    """One figure: T at three depths, a T and an S section along x (north) at mid-y, and the T kriging std."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = rec.grid
    x_km, y_km, z = g.x_m / 1000.0, g.y_m / 1000.0, g.z_m
    temp = rec.fields["temperature_c"]
    sal = rec.fields["salinity_psu"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 9), constrained_layout=True)
    for ax, depth in zip(axes[0], (50.0, 150.0, 400.0), strict=True):
        k = int(np.argmin(np.abs(z - depth)))
        im = ax.pcolormesh(y_km, x_km, temp.value[:, :, k], shading="auto", cmap="viridis")
        near = np.abs(binned.depth_m - z[k]) <= binned.bin_m
        ax.plot(binned.y_m[near] / 1000.0, binned.x_m[near] / 1000.0, "k.", ms=2)
        ax.set_title(f"T at {z[k]:.0f} m (t = {g.t_s / 3600:.1f} h)")
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        fig.colorbar(im, ax=ax, label="deg C")
    j = g.ny // 2
    for ax, fe, label, unit in (
        (axes[1][0], temp, "T", "deg C"),
        (axes[1][1], sal, "S", "psu"),
    ):
        im = ax.pcolormesh(x_km, z, fe.value[:, j, :].T, shading="auto", cmap="viridis")
        ax.invert_yaxis()
        ax.set_title(f"{label} section along north at east = {y_km[j]:.1f} km")
        ax.set_xlabel("north [km]")
        ax.set_ylabel("depth [m]")
        fig.colorbar(im, ax=ax, label=unit)
    ax = axes[1][2]
    if truth is not None:
        err = temp.value[:, j, :] - truth["temperature_c"].reshape(temp.value.shape)[:, j, :]
        im = ax.pcolormesh(x_km, z, err.T, shading="auto", cmap="RdBu_r", vmin=-0.5, vmax=0.5)
        ax.set_title("T error vs truth (same section)")
        fig.colorbar(im, ax=ax, label="deg C")
    else:
        im = ax.pcolormesh(x_km, z, np.sqrt(temp.variance[:, j, :]).T, shading="auto", cmap="magma")
        ax.set_title("T kriging std (same section)")
        fig.colorbar(im, ax=ax, label="deg C")
    ax.invert_yaxis()
    ax.set_xlabel("north [km]")
    ax.set_ylabel("depth [m]")
    fig.savefig(path, dpi=90)
    plt.close(fig)

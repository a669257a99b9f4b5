"""report.png: a run's trajectory, control inputs and states on one page (the paper's Figs. 4-6 together)."""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import matplotlib

matplotlib.use("Agg")  # no screen here or in CI
import matplotlib.pyplot as plt
import numpy as np


def write_report(columns: dict[str, np.ndarray], path: Path | BinaryIO, title: str) -> None:
    """Render the report for trace ``columns`` (see hil.trace.COLUMNS) to ``path`` (PNG; or a binary file)."""
    t = columns["t_s"]
    fig = plt.figure(figsize=(16, 11), dpi=90)
    fig.suptitle(title)
    ax3 = fig.add_subplot(3, 3, 1, projection="3d")
    ax3.plot(columns["y_m"], columns["x_m"], -columns["depth_m"], lw=1)
    ax3.set_xlabel("east [m]")
    ax3.set_ylabel("north [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("trajectory")

    def panel(index: int, names: list[tuple[str, str, float]], ylabel: str) -> None:
        ax = fig.add_subplot(3, 3, index)
        for name, label, scale in names:
            ax.plot(t, columns[name] * scale, label=label, lw=1)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")

    deg = 180.0 / np.pi
    # gamma in (-90, 270] deg, as the firmware reads it: the vertical hang (180) then plots as a line, not as
    # a flicker between -180 and +180.
    columns = dict(columns)
    for name in ("gamma_rad", "gamma_target_rad"):
        columns[name] = (columns[name] + np.pi / 2.0) % (2.0 * np.pi) - np.pi / 2.0
    panel(2, [("depth_m", "depth", 1.0)], "depth [m]")
    panel(3, [("speed_mps", "speed", 1.0), ("u_mps", "u", 1.0), ("u_d_mps", "u_d", 1.0)], "speed [m/s]")
    panel(4, [("pitch_rad", "pitch", deg), ("theta_d_rad", "pitch_d", deg)], "pitch [deg]")
    panel(5, [("heading_rad", "heading", 1.0), ("psi_d_rad", "heading_d", 1.0)], "heading [rad]")
    panel(6, [("roll_rad", "roll", deg)], "roll [deg]")
    panel(7, [("m_b_kg", "m_b", 1.0), ("m_b_target_kg", "target", 1.0)], "ballast m_b [kg]")
    panel(8, [("gamma_rad", "gamma", deg), ("gamma_target_rad", "target", deg)], "rotation gamma [deg]")
    panel(9, [("r_mrx_m", "r_mrx", 1000.0), ("r_mrx_target_m", "target", 1000.0)], "shift r_mrx [mm]")
    # Fixed margins, not tight_layout: that renders the whole figure once more to measure its text (a third of
    # the report's time on a long mission); a fixed legend corner, not "best", which searches every line.
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.05, top=0.94, wspace=0.28, hspace=0.3)
    if isinstance(path, Path):
        path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, pil_kwargs={"compress_level": 1})  # zlib level 1: faster, ~7 % more bytes
    plt.close(fig)

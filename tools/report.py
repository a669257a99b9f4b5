"""report.png: a run's trajectory, control inputs and states on one page (the paper's Figs. 4-6 together).

Every time panel is shaded by the vehicle's mode (the trace's ``mode`` column, one colour per DuvMode, the
legend under the title), so a transient reads against the phase it happened in. Heading is drawn in degrees,
unwrapped against its setpoint (:func:`heading_deg_unwrapped`: a turn through north is a continuous line, not
a jump of 360, and the gap between the two lines is the heading error).
"""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import matplotlib

matplotlib.use("Agg")  # no screen here or in CI
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from protocol.enums import DuvMode

#: Title of the heading panel's y axis (tests find the panel by it).
HEADING_LABEL = "heading [deg] (unwrapped)"
#: Opacity of the mode shading (behind the lines).
MODE_ALPHA = 0.18


def _unwrap_nan(a: np.ndarray) -> np.ndarray:
    """np.unwrap over the finite samples (NaN stays NaN; a gap does not restart the count of turns)."""
    out = np.full_like(a, np.nan)
    finite = np.isfinite(a)
    if finite.any():
        out[finite] = np.unwrap(a[finite])
    return out


def heading_deg_unwrapped(heading_rad: np.ndarray, setpoint_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(heading, setpoint) in degrees, unwrapped against the setpoint.

    The setpoint is unwrapped (a commanded turn through north is a continuous line); the heading is drawn at
    setpoint + (heading - setpoint) wrapped to [-180, 180): the gap between the lines is the error the
    controller steers on (the shortest way round), whichever angle has wrapped. Unwrapping the heading on its
    own instead would add up every spin of the vertical (Argo) phases, where heading is ill-defined, and push
    the glides thousands of degrees away. Where the setpoint is NaN the heading is unwrapped on its own.
    """
    h = np.asarray(heading_rad, dtype=float)
    sp = np.asarray(setpoint_rad, dtype=float)
    spu = _unwrap_nan(sp)
    err = (h - spu + np.pi) % (2.0 * np.pi) - np.pi
    hu = spu + err
    alone = ~np.isfinite(spu) & np.isfinite(h)
    if alone.any():
        hu[alone] = _unwrap_nan(h)[alone]
    return np.degrees(hu), np.degrees(spu)


def mode_segments(t: np.ndarray, mode: np.ndarray) -> list[tuple[int, float, float]]:
    """(mode number, start, end) of each stretch of constant mode (NaN / unknown numbers are left out)."""
    m = np.asarray(mode, dtype=float)
    if len(t) == 0:
        return []
    code = np.where(np.isfinite(m), np.rint(m), -1).astype(np.int64)
    change = np.flatnonzero(np.diff(code)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(t)]])
    out = []
    for a, b in zip(starts, ends, strict=True):
        c = int(code[a])
        if 0 <= c < len(DuvMode):
            # a stretch ends where the next begins (the last at the last sample)
            out.append((c, float(t[a]), float(t[b] if b < len(t) else t[-1])))
    return out


def _mode_color(code: int) -> tuple[float, float, float, float]:
    return tuple(plt.get_cmap("tab20")((2 * code) % 20 + (code // 10)))  # type: ignore[return-value]


def _shade(ax: Axes, segments: list[tuple[int, float, float]]) -> None:
    """One collection per mode (not a span per stretch: a week-long mission has hundreds of them)."""
    by_mode: dict[int, list[tuple[float, float]]] = {}
    for code, a, b in segments:
        by_mode.setdefault(code, []).append((a, b - a))
    for code, spans in by_mode.items():
        ax.broken_barh(
            spans,
            (0.0, 1.0),
            transform=ax.get_xaxis_transform(),  # x in data, y across the whole axis
            facecolors=_mode_color(code),
            alpha=MODE_ALPHA,
            zorder=0,
            linewidth=0,
        )


def build_report(columns: dict[str, np.ndarray], title: str) -> Figure:
    """The report's figure for trace ``columns`` (see hil.trace.COLUMNS); :func:`write_report` saves it."""
    t = columns["t_s"]
    fig = plt.figure(figsize=(16, 11), dpi=90)
    fig.suptitle(title)
    ax3 = fig.add_subplot(3, 3, 1, projection="3d")
    ax3.plot(columns["y_m"], columns["x_m"], -columns["depth_m"], lw=1)
    ax3.set_xlabel("east [m]")
    ax3.set_ylabel("north [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("trajectory")
    segments = mode_segments(t, columns["mode"]) if "mode" in columns else []

    def panel(index: int, names: list[tuple[str, str, float]], ylabel: str) -> None:
        ax = fig.add_subplot(3, 3, index)
        _shade(ax, segments)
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
    columns["heading_deg_unwrapped"], columns["psi_d_deg_unwrapped"] = heading_deg_unwrapped(
        columns["heading_rad"], columns["psi_d_rad"]
    )
    panel(2, [("depth_m", "depth", 1.0)], "depth [m]")
    panel(3, [("speed_mps", "speed", 1.0), ("u_mps", "u", 1.0), ("u_d_mps", "u_d", 1.0)], "speed [m/s]")
    panel(4, [("pitch_rad", "pitch", deg), ("theta_d_rad", "pitch_d", deg)], "pitch [deg]")
    panel(
        5,
        [("heading_deg_unwrapped", "heading", 1.0), ("psi_d_deg_unwrapped", "heading_d", 1.0)],
        HEADING_LABEL,
    )
    panel(6, [("roll_rad", "roll", deg)], "roll [deg]")
    panel(7, [("m_b_kg", "m_b", 1.0), ("m_b_target_kg", "target", 1.0)], "ballast m_b [kg]")
    panel(8, [("gamma_rad", "gamma", deg), ("gamma_target_rad", "target", deg)], "rotation gamma [deg]")
    panel(9, [("r_mrx_m", "r_mrx", 1000.0), ("r_mrx_target_m", "target", 1000.0)], "shift r_mrx [mm]")
    seen = sorted({code for code, _, _ in segments})
    if seen:
        fig.legend(
            handles=[Patch(facecolor=_mode_color(c), alpha=0.5, label=DuvMode(c).name) for c in seen],
            loc="upper center",
            bbox_to_anchor=(0.5, 0.965),
            ncol=len(seen),
            fontsize=8,
            frameon=False,
            title=None,
        )
    # Fixed margins, not tight_layout: that renders the whole figure once more to measure its text (a third of
    # the report's time on a long mission); a fixed legend corner, not "best", which searches every line.
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.05, top=0.92, wspace=0.28, hspace=0.3)
    return fig


def write_report(columns: dict[str, np.ndarray], path: Path | BinaryIO, title: str) -> None:
    """Render the report for trace ``columns`` (see hil.trace.COLUMNS) to ``path`` (PNG; or a binary file)."""
    fig = build_report(columns, title)
    if isinstance(path, Path):
        path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, pil_kwargs={"compress_level": 1})  # zlib level 1: faster, ~7 % more bytes
    plt.close(fig)

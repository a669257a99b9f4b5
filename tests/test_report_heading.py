"""report.png's heading panel: degrees, unwrapped, against the setpoint on the same branch; modes shaded.

Read from the figure :func:`tools.report.build_report` returns (the axes' line data and shading), not from
pixels. GIVEN a heading that turns through north twice (wrapped to [0, 2 pi) as the trace holds it) and a
setpoint 5 deg ahead of it (wrapped on its own), THEN the panel's heading line is continuous (no step beyond
the turn's own), spans the whole turn in degrees, and the setpoint line stays 5 deg from it everywhere. The
same measure on the raw wrapped data fails (the check can fail). Each mode stretch is a shaded span.
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.collections import PolyCollection

from hil.trace import COLUMNS
from protocol.enums import DuvMode
from tools.report import HEADING_LABEL, build_report, heading_deg_unwrapped, mode_segments

N = 2000


def _columns() -> dict[str, np.ndarray]:
    t = np.arange(N, dtype=float)
    cols = {name: np.zeros(N) for name in COLUMNS}
    cols["t_s"] = t
    turn = np.radians(300.0) + np.radians(0.25) * t  # 300 deg -> 800 deg: through north twice
    cols["heading_rad"] = turn % (2.0 * math.pi)
    cols["psi_d_rad"] = (turn + np.radians(5.0)) % (2.0 * math.pi)
    cols["mode"] = np.where(t < 500, float(DuvMode.SURFACE), float(DuvMode.GLIDE_DOWN))
    cols["mode"][1500:] = float(DuvMode.GLIDE_UP)
    return cols


def _heading_axis() -> plt.Axes:
    fig = build_report(_columns(), "t")
    axes = [a for a in fig.axes if a.get_ylabel() == HEADING_LABEL]
    assert len(axes) == 1
    return axes[0]


def _continuous(y: np.ndarray) -> bool:
    return bool(np.max(np.abs(np.diff(y))) < 5.0)  # the turn is 0.25 deg per sample


def test_the_heading_panel_is_in_degrees_unwrapped_with_its_setpoint() -> None:
    ax = _heading_axis()
    lines = {ln.get_label(): np.asarray(ln.get_ydata(), dtype=float) for ln in ax.get_lines()}
    heading, setpoint = lines["heading"], lines["heading_d"]
    assert _continuous(heading) and _continuous(setpoint)
    assert heading[0] == pytest.approx(300.0) and heading[-1] - heading[0] == pytest.approx(0.25 * (N - 1))
    assert np.allclose(setpoint - heading, 5.0)
    plt.close(ax.figure)


def test_the_measure_fails_on_the_wrapped_radians() -> None:
    cols = _columns()
    raw_deg = np.degrees(cols["heading_rad"])
    assert not _continuous(raw_deg)  # the old panel: a 360 deg jump at each pass through north
    assert not _continuous(cols["heading_rad"] * 1000.0)


def test_each_mode_stretch_is_shaded() -> None:
    ax = _heading_axis()
    shades = [c for c in ax.collections if isinstance(c, PolyCollection)]
    spans = sorted(
        (round(float(p.vertices[:, 0].min())), round(float(p.vertices[:, 0].max())))
        for c in shades
        for p in c.get_paths()
    )
    assert spans == [(0, 500), (500, 1500), (1500, N - 1)]
    plt.close(ax.figure)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=50),
    st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=50),
)
def test_heading_sits_within_half_a_turn_of_the_unwrapped_setpoint(h: list[float], sp: list[float]) -> None:
    n = min(len(h), len(sp))
    hr, spr = np.asarray(h[:n]), np.asarray(sp[:n])
    hu, spu = heading_deg_unwrapped(hr, spr)
    assert np.all(
        np.abs(hu - spu) <= 180.0 + 1e-6
    )  # the error the controller sees, never more than half a turn
    assert np.all(np.abs(np.diff(spu)) <= 180.0 + 1e-6)  # the setpoint unwrapped
    for drawn, raw in ((hu, hr), (spu, spr)):  # the same directions: only whole turns added
        off = (drawn - np.degrees(raw)) % 360.0
        assert np.all(np.minimum(off, 360.0 - off) < 1e-6)


def test_the_heading_falls_back_to_its_own_unwrap_without_a_setpoint() -> None:
    h = np.radians(np.arange(0.0, 720.0, 10.0)) % (2 * math.pi)
    hu, spu = heading_deg_unwrapped(h, np.full_like(h, np.nan))
    assert np.all(np.isnan(spu)) and np.allclose(hu, np.arange(0.0, 720.0, 10.0))


def test_mode_segments_leave_out_unknown_modes() -> None:
    t = np.arange(6, dtype=float)
    mode = np.array([np.nan, 1.0, 1.0, 99.0, 6.0, 6.0])
    assert mode_segments(t, mode) == [(1, 1.0, 3.0), (6, 4.0, 5.0)]

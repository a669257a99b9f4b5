"""The ground station's Rerun layout, written in code so every viewer opens the same panels.

Left: the 3-D scene (trajectory, the hull as an oriented body, CTD samples coloured by temperature) above the
mode/event log. Right: a grid of time series on the simulated-time timeline.
"""

from __future__ import annotations

import rerun.blueprint as rrb
import rerun.blueprint.archetypes as rrba

from tools.gcs.entities import TIMELINE, E

#: (panel title, entity paths) of the time-series grid, in reading order.
TIME_SERIES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("depth [m]", (E.DEPTH,)),
    ("pitch, roll [deg]", (E.PITCH, E.ROLL, E.PITCH_SP)),
    ("heading [deg]", (E.HEADING, E.HEADING_SP)),
    ("speed [m/s]", (E.SPEED, E.VSPEED)),
    ("m_b [kg]", (E.M_B, E.M_B_TARGET)),
    ("gamma [deg]", (E.GAMMA, E.GAMMA_TARGET)),
    ("r_mrx [mm]", (E.R_MRX, E.R_MRX_TARGET)),
    ("battery", (E.BATTERY_V, E.BATTERY_USED_WH)),
    ("CTD temperature [degC]", (E.CTD_TEMP,)),
    ("armed (1) / disarmed (0)", (E.ARMED,)),
)


def _whole_run_ranges() -> tuple[rrb.VisibleTimeRange, rrb.VisibleTimeRange, rrba.TimeAxis]:
    """(scene: start to cursor, plots: everything, an x axis spanning the whole run)."""
    to_cursor = rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.cursor_relative()
    )
    everything = rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite()
    )
    axis = rrba.TimeAxis(
        # the x axis spans the whole run, not the last minute
        view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite())
    )
    return to_cursor, everything, axis


def fleet_layout(roots: list[str]) -> rrb.Horizontal:
    """A fleet's panels: every vehicle's subtree (``roots``, e.g. ``/fleet/DUV1``) in one scene and one log,
    and each time-series panel holding that quantity for every vehicle."""
    to_cursor, everything, axis = _whole_run_ranges()
    scene = rrb.Spatial3DView(
        origin="/fleet",
        contents=[f"{r}{E.WORLD[len(E.ROOT) :]}/**" for r in roots],
        name="fleet tracks (x east, y north, z up; hulls drawn enlarged)",
        time_ranges=to_cursor,
    )
    events = rrb.TextLogView(
        origin="/fleet", contents=[f"{r}{E.EVENTS[len(E.ROOT) :]}" for r in roots], name="modes and events"
    )
    plots = [
        rrb.TimeSeriesView(
            name=title,
            contents=[r + p[len(E.ROOT) :] for r in roots for p in paths],
            time_ranges=everything,
            axis_x=axis,
        )
        for title, paths in TIME_SERIES
    ]
    return rrb.Horizontal(
        rrb.Vertical(scene, events, row_shares=[3, 1]),
        rrb.Grid(*plots, grid_columns=3),
        column_shares=[2, 3],
        name="fleet",
    )


def build_fleet_blueprint(roots: list[str], *extra_tabs: rrb.View) -> rrb.Blueprint:
    """The fleet recording's blueprint: :func:`fleet_layout`, with ``extra_tabs`` beside it (the fields)."""
    layout: rrb.Container = fleet_layout(roots)
    if extra_tabs:
        layout = rrb.Tabs(layout, *extra_tabs, active_tab=len(extra_tabs))
    return rrb.Blueprint(
        layout,
        rrb.TimePanel(timeline=TIMELINE, play_state="following", state="collapsed"),
        collapse_panels=True,
    )


def build_blueprint() -> rrb.Blueprint:
    """The layout: 3-D scene and event log on the left, the time-series grid on the right."""
    whole_run, everything, whole_axis = _whole_run_ranges()
    scene = rrb.Spatial3DView(
        origin=E.WORLD, name="trajectory (x east, y north, z up; hull drawn enlarged)", time_ranges=whole_run
    )
    events = rrb.TextLogView(origin=E.EVENTS, name="mode and events")
    plots = [
        rrb.TimeSeriesView(name=title, contents=list(paths), time_ranges=everything, axis_x=whole_axis)
        for title, paths in TIME_SERIES
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(scene, events, row_shares=[3, 1]),
            rrb.Grid(*plots, grid_columns=3),
            column_shares=[2, 3],
        ),
        # "following": the cursor sits at the newest data (the end of a file, now in a live run)
        rrb.TimePanel(timeline=TIMELINE, play_state="following", state="collapsed"),
        collapse_panels=True,
    )

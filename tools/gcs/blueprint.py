"""The ground station's Rerun layout, written in code so every viewer opens the same panels.

Left: the 3-D scene (trajectory, the hull as an oriented body, CTD samples coloured by temperature) beside the
map (the track in latitude / longitude, the mission's waypoints and the vehicle's estimate at the cursor),
above the mode/event log. Right: a grid of time series on the simulated-time timeline above the mode
timeline (a coloured band per mode at the row of its DuvMode number, ARMED/DISARMED at row -1).

The map's background tiles come from OpenStreetMap over the internet; without it the map is blank but the
track, waypoints and vehicle are drawn all the same (they need no tiles).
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
)
#: The mode timeline's title (the armed state folded in at row -1; E.ARMED stays recorded as 1/0).
MODE_TIMELINE_TITLE = "modes (row: DuvMode number; ARMED / DISARMED at -1)"
#: Its y range: every DuvMode number (0..10) and the armed row.
MODE_ROWS = (-1.5, 10.5)
#: The map's initial zoom (OpenStreetMap levels; 14: a few km across, a glider's day).
MAP_ZOOM = 14.0


def map_view(roots: list[str], name: str, zoom: float = MAP_ZOOM) -> rrb.MapView:
    """The map of every vehicle's ``geo`` subtree (track, waypoints, estimate at the cursor)."""
    return rrb.MapView(
        origin="/",
        contents=[f"{r}{E.GEO[len(E.ROOT) :]}/**" for r in roots],
        name=name,
        zoom=zoom,
        background=rrb.MapProvider.OpenStreetMap,
    )


def mode_timeline(root: str, name: str) -> rrb.TimeSeriesView:
    """One vehicle's mode band (``root``: ``/duv`` or ``/fleet/DUV1``) over the whole run."""
    _, everything, axis = _whole_run_ranges()
    return rrb.TimeSeriesView(
        origin=root + E.MODES[len(E.ROOT) :],
        name=name,
        time_ranges=everything,
        axis_x=axis,
        axis_y=rrb.ScalarAxis(range=MODE_ROWS, zoom_lock=True),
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
    modes = [mode_timeline(r, f"{r.rsplit('/', 1)[1]} {MODE_TIMELINE_TITLE}") for r in roots]
    return rrb.Horizontal(
        rrb.Vertical(
            rrb.Horizontal(scene, map_view(roots, "fleet map (lat / lon)")), events, row_shares=[3, 1]
        ),
        rrb.Vertical(rrb.Grid(*plots, grid_columns=3), *modes, row_shares=[4, *([1] * len(modes))]),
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
            rrb.Vertical(
                rrb.Horizontal(scene, map_view([E.ROOT], "map (lat / lon; tiles need the internet)")),
                events,
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.Grid(*plots, grid_columns=3),
                mode_timeline(E.ROOT, MODE_TIMELINE_TITLE),
                row_shares=[4, 1],
            ),
            column_shares=[2, 3],
        ),
        # "following": the cursor sits at the newest data (the end of a file, now in a live run)
        rrb.TimePanel(timeline=TIMELINE, play_state="following", state="collapsed"),
        collapse_panels=True,
    )


def build_map_blueprint(roots: list[str] | None = None, zoom: float = 16.0) -> rrb.Blueprint:
    """The map alone, full window (docs/gcs_map.png: ``python -m tools.gcs.look RRD PNG --view map``); zoom
    16 shows about 5 km across 1920 pixels at 18 deg N."""
    return rrb.Blueprint(
        map_view(roots or [E.ROOT], "map (lat / lon; tiles need the internet)", zoom),
        rrb.TimePanel(timeline=TIMELINE, play_state="following", state="collapsed"),
        collapse_panels=True,
    )

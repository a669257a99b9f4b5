"""The map view and the mode timeline in telemetry.rrd (read back with tools/gcs/rrd_read.py).

GIVEN ``duv run missions/duv1_short.toml`` (a dive, glides and a waypoint leg), THEN the recording holds:
the vehicle's track as GeoPoints, one per GLOBAL_POSITION_INT, and they agree with the 3-D track (the same
fixes, converted to the scene's east/north metres); the mission's waypoints as GeoPoints at t = 0; and the
mode timeline: at every HEARTBEAT exactly one mode entity has a point, at the row of the mode number the
HEARTBEAT carried, and the ARMED / DISARMED band says what the armed scalar says. (The 3-D scene has one
more point: the first report, before the fix.) The station-process path (``python -m
tools.gcs.station_process ... WAYPOINTS``) records the waypoints it is given. The blueprint has a MapView
over the geo subtree and the mode-timeline panel.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rerun.blueprint as rrb

from firmware_py.core.mission import load_mission
from protocol.enums import DuvMode
from tools.gcs.blueprint import build_blueprint, build_fleet_blueprint
from tools.gcs.entities import E
from tools.gcs.recorder import ARMED_ROW, local_en_m, mission_waypoints, mode_entity
from tools.gcs.rrd_read import _column, entity_paths, read_geo_points, read_scalars
from tools.gcs.station_process import record
from tools.run_mission import run_mission

pytestmark = pytest.mark.slow  # one duv1_short run (~20 s alone, more on a loaded machine)

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "missions" / "duv1_short.toml"


@pytest.fixture(scope="module")
def rrd(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("gcs_map") / "run"
    run_mission(str(MISSION), out, quiet=True)
    return out / "telemetry.rrd"


def test_the_track_is_recorded_in_lat_lon_and_agrees_with_the_3d_track(rrd: Path) -> None:
    t_geo, rows = read_geo_points(rrd, E.GEO_POSITION)
    t_pos, pos = _column(rrd, E.TRAJECTORY, "Points3D:positions")
    # one per GLOBAL_POSITION_INT with a fix (the very first report, before the GPS fix, has none)
    assert len(t_geo) > 1000 and len(t_geo) >= len(t_pos) - 5
    idx = np.searchsorted(t_pos, t_geo)
    assert np.array_equal(t_pos[idx], t_geo)
    ll = np.vstack(rows)
    assert ll.shape == (len(t_geo), 2)
    # the launch point of the mission (18 N, 116 E), and it moved (hundreds of metres)
    assert ll[0] == pytest.approx([18.0, 116.0], abs=1e-3)
    assert np.ptp(ll[:, 0]) > 1e-3
    lat0, lon0 = ll[0]
    east_north = np.array([local_en_m(a, b, lat0, lon0) for a, b in ll])
    scene = np.asarray([pos[i][0][:2] for i in idx], dtype=float)
    # the 3-D scene is centred on the first fix: the same fixes, in metres (float32 positions: cm)
    assert np.max(np.abs(east_north - scene)) < 0.05
    assert E.GEO_TRACK in entity_paths(rrd)


def test_the_missions_waypoints_are_recorded(rrd: Path) -> None:
    want = mission_waypoints(load_mission(str(MISSION)))
    assert want == [(18.01, 116.0)]
    t, rows = read_geo_points(rrd, E.WAYPOINTS)
    assert t.tolist() == [0.0]
    assert rows[0].tolist() == [list(w) for w in want]


def test_the_mode_timeline_holds_one_band_point_per_heartbeat(rrd: Path) -> None:
    t_mode, mode = read_scalars(rrd, E.MODE)
    _, armed = read_scalars(rrd, E.ARMED)
    seen_t: list[float] = []
    for m in DuvMode:
        t, row = read_scalars(rrd, mode_entity(m.name))
        assert np.all(row == float(m))  # the band sits at the mode's row
        # and exactly at the heartbeats that carried this mode
        assert t.tolist() == t_mode[mode == float(m)].tolist(), m.name
        seen_t.extend(t.tolist())
    assert sorted(seen_t) == t_mode.tolist()  # every heartbeat is in exactly one band
    for name, value in (("ARMED", 1.0), ("DISARMED", 0.0)):
        t, row = read_scalars(rrd, mode_entity(name))
        assert np.all(row == ARMED_ROW)
        assert t.tolist() == t_mode[armed == value].tolist(), name
    assert {"GLIDE_DOWN", "GLIDE_UP", "SURFACE"} <= {DuvMode(int(v)).name for v in set(mode.tolist())}


def test_the_station_process_records_the_waypoints_it_is_given(tmp_path: Path) -> None:
    out = tmp_path / "t.rrd"
    record(io.BytesIO(b""), out, name="x", seed=1, waypoints=[(18.0, 116.0), (18.02, 116.01)])
    _, rows = read_geo_points(out, E.WAYPOINTS)
    assert rows[0].tolist() == [[18.0, 116.0], [18.02, 116.01]]
    # the argv form StationPipe starts (stdin: the MAVLink bytes, none here)
    subprocess.run(
        [sys.executable, "-m", "tools.gcs.station_process", str(tmp_path / "u.rrd"), "x", "1", "1.5,2.5;3,4"],
        stdin=subprocess.DEVNULL,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        check=True,
    )
    assert read_geo_points(tmp_path / "u.rrd", E.WAYPOINTS)[1][0].tolist() == [[1.5, 2.5], [3.0, 4.0]]


def _views(node: object) -> list[object]:
    if isinstance(node, rrb.View):
        return [node]
    out: list[object] = []
    for child in getattr(node, "contents", None) or []:
        out.extend(_views(child))
    return out


@pytest.mark.parametrize("blueprint", [build_blueprint(), build_fleet_blueprint(["/fleet/A", "/fleet/B"])])
def test_the_blueprint_has_the_map_and_the_mode_timeline(blueprint: rrb.Blueprint) -> None:
    views = _views(blueprint.root_container)
    maps = [v for v in views if isinstance(v, rrb.MapView)]
    assert len(maps) == 1
    modes = [v for v in views if isinstance(v, rrb.TimeSeriesView) and str(v.origin).endswith("/modes")]
    assert modes
    # no separate armed panel any more: the armed band is in the mode timeline
    assert not [v for v in views if isinstance(v, rrb.TimeSeriesView) and E.ARMED in str(v.contents)]

"""Buffered Rerun logging for the ground station: rows are appended per message, sent in columns per flush.

``rr.log`` per sample costs tens of microseconds and one chunk each; the recorder keeps plain Python lists
per entity and sends them with ``rr.send_columns`` (bulk) when :attr:`flush_rows` rows are waiting,
when the caller flushes (the live console does every second), and on :meth:`close`. Everything is stamped
on the ``sim_time`` timeline (the vehicle's ``time_boot_ms``).

3-D conventions: world x = east, y = north, z = up (Rerun's default right-handed view); depth is -z. The hull
is an ellipsoid with the vehicle's proportions drawn :data:`HULL_DRAW_SCALE` times enlarged (a 3 m hull is
invisible on a track of kilometres), posed by a Transform3D per ATTITUDE sample.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Final

import numpy as np
import rerun as rr
from matplotlib import colormaps
from scipy.spatial.transform import Rotation

from protocol.enums import DuvMode
from tools.gcs.entities import TIMELINE, E
from tools.gcs.linktext import printable

#: Hull half sizes in its own frame (x forward) [m]: length 2.95 m, diameter 0.301 m (Table A1).
HULL_HALF_SIZES_M: Final[tuple[float, float, float]] = (1.475, 0.1505, 0.1505)
#: The hull is drawn this many times its size.
HULL_DRAW_SCALE: Final[float] = 20.0
#: CTD colour scale [degC] (turbo colormap): the paper's South China Sea profile spans about 2-30 degC.
CTD_TEMP_RANGE_C: Final[tuple[float, float]] = (2.0, 30.0)
CTD_POINT_RADIUS: Final[float] = 4.0
#: Rotation from the vehicle's NED axes to the world's east-north-up axes (a proper rotation, det +1).
_NED_TO_ENU: Final[np.ndarray] = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: Map view sizes in UI points (Rerun: a negative radius is in points, so they stay visible at any zoom).
GEO_TRACK_RADIUS: Final[float] = -1.5
GEO_VEHICLE_RADIUS: Final[float] = -7.0
GEO_WAYPOINT_RADIUS: Final[float] = -5.0
GEO_TRACK_COLOR: Final[tuple[int, int, int, int]] = (40, 120, 230, 255)
GEO_VEHICLE_COLOR: Final[tuple[int, int, int, int]] = (240, 200, 40, 255)
GEO_WAYPOINT_COLOR: Final[tuple[int, int, int, int]] = (220, 40, 40, 255)
GEO_ROUTE_COLOR: Final[tuple[int, int, int, int]] = (220, 40, 40, 140)
#: The mode timeline's row (y value) of the armed state: below every DuvMode number.
ARMED_ROW: Final[float] = -1.0
#: Marker size of the mode timeline's points (UI points): at a HEARTBEAT a second they touch, a band.
MODE_MARKER_SIZE: Final[float] = 4.0


def mode_colors() -> dict[str, tuple[int, int, int, int]]:
    """A distinct colour per mode band (``tab20``), ARMED red and DISARMED grey."""
    cmap = colormaps["tab20"]
    out = {
        m.name: (*(round(255 * c) for c in cmap((2 * i) % 20 + (i // 10))[:3]), 255)
        for i, m in enumerate(DuvMode)
    }
    out["ARMED"] = (210, 30, 30, 255)
    out["DISARMED"] = (150, 150, 150, 255)
    return out  # type: ignore[return-value]


def mode_entity(name: str) -> str:
    """The mode timeline's entity of one mode (or ``ARMED`` / ``DISARMED``)."""
    return f"{E.MODES}/{name}"


def hull_quaternions_xyzw(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """World-from-body quaternions (x, y, z, w) for Euler angles (ZYX, body x forward, z down) [rad].

    The body frame is forward-right-down; mapped to the world's east-north-up by a proper rotation, so a
    vehicle at heading 0 (north), level, points along world +y with its keel toward -z.
    """
    r_nb = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll]))
    return np.asarray((Rotation.from_matrix(_NED_TO_ENU) * r_nb).as_quat(), dtype=np.float32)


def temperature_colors(temp_c: np.ndarray) -> np.ndarray:
    """RGBA8 colours for temperatures on :data:`CTD_TEMP_RANGE_C` (turbo; NaN grey)."""
    lo, hi = CTD_TEMP_RANGE_C
    x = np.clip((np.asarray(temp_c, dtype=float) - lo) / (hi - lo), 0.0, 1.0)
    rgba = (colormaps["turbo"](np.nan_to_num(x)) * 255.0).astype(np.uint8)
    rgba[np.isnan(temp_c)] = (128, 128, 128, 255)
    return rgba


class _Series:
    __slots__ = ("t", "v")

    def __init__(self) -> None:
        self.t: list[float] = []
        self.v: list[float] = []


class RerunRecorder:
    """Collects ground-station rows and sends them to ``rec`` in columns.

    ``flush_rows``: send automatically when this many rows are buffered (0: only on :meth:`flush`).
    """

    def __init__(
        self, rec: rr.RecordingStream, *, flush_rows: int = 8192, root: str = E.ROOT, label: str = "DUV"
    ) -> None:
        if not root.startswith("/") or root.endswith("/"):
            raise ValueError(f"recorder root must look like /name (got {root!r})")
        self.rec = rec
        self.flush_rows = flush_rows
        #: The subtree this vehicle's entities go under (``/duv`` alone; ``/fleet/DUV1`` in a fleet run).
        self.root = root
        self.label = label
        self._series: dict[str, _Series] = {}
        self._pending = 0
        self._pos_t: list[float] = []
        self._pos: list[tuple[float, float, float]] = []
        self._path: list[tuple[float, float, float]] = []
        self._pose_t: list[float] = []
        self._pose: list[tuple[float, float, float, float, float, float]] = []
        self._ctd_t: list[float] = []
        self._ctd: list[tuple[float, float, float, float]] = []
        self._text_t: list[float] = []
        self._text: list[str] = []
        self._level: list[str] = []
        self._geo_t: list[float] = []
        self._geo: list[tuple[float, float]] = []
        self._geo_path: list[tuple[float, float]] = []
        self._wp_t: list[float] = []
        self._wp: list[list[tuple[float, float]]] = []
        self._styled: set[str] = set()  # mode-timeline entities whose SeriesPoints style is logged
        self.rows_logged = 0
        self._hull_logged = False

    def entity(self, path: str) -> str:
        """Where an :class:`~tools.gcs.entities.E` path lands in this recorder's subtree."""
        return path if self.root == E.ROOT else self.root + path[len(E.ROOT) :]

    # ------------------------------------------------------------------ rows
    def scalar(self, entity: str, t_s: float, value: float) -> None:
        """One sample of a time series."""
        s = self._series.get(entity)
        if s is None:
            s = self._series[entity] = _Series()
        s.t.append(t_s)
        s.v.append(value)
        if entity == E.MODE:
            # the timeline's band: a point at the mode's own row (its number) on that mode's entity
            n = int(value) if value == value else -1
            name = DuvMode(n).name if 0 <= n < len(DuvMode) else "UNKNOWN"
            self._band(mode_entity(name), t_s, float(n))
        elif entity == E.ARMED and value == value:
            self._band(mode_entity("ARMED" if value else "DISARMED"), t_s, ARMED_ROW)
        self._row()  # after the band: a flush here sends it too

    def _band(self, entity: str, t_s: float, row: float) -> None:
        s = self._series.get(entity)
        if s is None:
            s = self._series[entity] = _Series()
        s.t.append(t_s)
        s.v.append(row)

    def geo(self, t_s: float, lat_deg: float, lon_deg: float) -> None:
        """One position fix in latitude / longitude [deg] (the map view's track and current estimate)."""
        self._geo_t.append(t_s)
        self._geo.append((lat_deg, lon_deg))
        self._row()

    def waypoints(self, t_s: float, lat_lon_deg: Sequence[tuple[float, float]]) -> None:
        """The mission's waypoints (lat, lon) [deg] in flying order, in force from ``t_s`` on.

        ``duv run`` gives the mission file's at t = 0; a live link can give the ones the mission protocol
        reports whenever a mission arrives (each call is a row: the map shows the latest at the cursor). An
        empty list clears them.
        """
        self._wp_t.append(t_s)
        self._wp.append([(float(a), float(b)) for a, b in lat_lon_deg])
        self._row()

    def position(self, t_s: float, east_m: float, north_m: float, up_m: float) -> None:
        """One trajectory point (world frame)."""
        self._pos_t.append(t_s)
        self._pos.append((east_m, north_m, up_m))
        self._row()

    def pose(
        self,
        t_s: float,
        east_m: float,
        north_m: float,
        up_m: float,
        roll_rad: float,
        pitch_rad: float,
        yaw_rad: float,
    ) -> None:
        """Where the hull is and how it is oriented (Euler angles as in ATTITUDE)."""
        self._pose_t.append(t_s)
        self._pose.append((east_m, north_m, up_m, roll_rad, pitch_rad, yaw_rad))
        self._row()

    def ctd(self, t_s: float, east_m: float, north_m: float, up_m: float, temp_c: float) -> None:
        """One CTD sample in the 3-D scene (coloured by temperature)."""
        self._ctd_t.append(t_s)
        self._ctd.append((east_m, north_m, up_m, temp_c))
        self._row()

    def text(self, t_s: float, text: str, level: str) -> None:
        """One line of the mode/event log (level: a Rerun TextLog level, e.g. INFO, WARN, ERROR); text from
        the link is recorded with its non-printable characters escaped (:func:`tools.gcs.linktext.printable`).
        """
        self._text_t.append(t_s)
        self._text.append(printable(text))
        self._level.append(level)
        self._row()

    def _row(self) -> None:
        self._pending += 1
        if self.flush_rows and self._pending >= self.flush_rows:
            self.flush()

    # ------------------------------------------------------------------ sending
    def flush(self) -> None:
        """Send everything buffered, one ``send_columns`` call per entity."""
        if not self._pending:
            return
        rec = self.rec
        for entity, s in self._series.items():
            if s.t and entity.startswith(E.MODES + "/") and entity not in self._styled:
                self._style_band(entity)
            if s.t:
                rr.send_columns(
                    self.entity(entity),
                    indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(s.t))],
                    columns=rr.Scalars.columns(scalars=np.asarray(s.v)),
                    recording=rec,
                )
                s.t.clear()
                s.v.clear()
        if self._pos:
            pos = np.asarray(self._pos, dtype=np.float32)
            rr.send_columns(
                self.entity(E.TRAJECTORY),
                indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(self._pos_t))],
                columns=rr.Points3D.columns(positions=pos).partition(np.ones(len(pos), dtype=np.int64)),
                recording=rec,
            )
            self._path.extend(self._pos)
            rr.log(
                self.entity(E.PATH),
                rr.LineStrips3D([np.asarray(self._path, dtype=np.float32)]),
                static=True,
                recording=rec,
            )
            self._pos_t.clear()
            self._pos.clear()
        if self._pose:
            self._send_poses()
        if self._geo or self._wp:
            self._send_geo()
        if self._ctd:
            c = np.asarray(self._ctd, dtype=float)
            n = len(c)
            rr.send_columns(
                self.entity(E.CTD_POINTS),
                indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(self._ctd_t))],
                columns=rr.Points3D.columns(
                    positions=c[:, :3].astype(np.float32),
                    colors=temperature_colors(c[:, 3]),
                    radii=np.full(n, CTD_POINT_RADIUS, dtype=np.float32),
                ).partition(np.ones(n, dtype=np.int64)),
                recording=rec,
            )
            self._ctd_t.clear()
            self._ctd.clear()
        if self._text:
            rr.send_columns(
                self.entity(E.EVENTS),
                indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(self._text_t))],
                columns=rr.TextLog.columns(text=self._text, level=self._level),
                recording=rec,
            )
            self._text_t.clear()
            self._text.clear()
            self._level.clear()
        self.rows_logged += self._pending
        self._pending = 0

    def _style_band(self, entity: str) -> None:
        """A mode band is drawn as points (no line joins one stretch of a mode to its next)."""
        name = entity.rsplit("/", 1)[1]
        rr.log(
            self.entity(entity),
            rr.SeriesPoints(
                colors=[mode_colors().get(name, (255, 255, 255, 255))],
                names=[name if self.root == E.ROOT else f"{self.label} {name}"],
                markers=["square"],
                marker_sizes=[MODE_MARKER_SIZE],
            ),
            static=True,
            recording=self.rec,
        )
        self._styled.add(entity)

    def _send_geo(self) -> None:
        rec = self.rec
        if self._geo:
            ll = np.asarray(self._geo, dtype=np.float64)
            n = len(ll)
            rr.send_columns(
                self.entity(E.GEO_POSITION),
                indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(self._geo_t))],
                columns=rr.GeoPoints.columns(
                    positions=ll,
                    radii=np.full(n, GEO_VEHICLE_RADIUS, dtype=np.float32),
                    colors=np.tile(np.asarray(GEO_VEHICLE_COLOR, dtype=np.uint8), (n, 1)),
                ).partition(np.ones(n, dtype=np.int64)),
                recording=rec,
            )
            self._geo_path.extend(self._geo)
            rr.log(
                self.entity(E.GEO_TRACK),
                rr.GeoLineStrings(
                    lat_lon=[np.asarray(self._geo_path, dtype=np.float64)],
                    radii=[GEO_TRACK_RADIUS],
                    colors=[GEO_TRACK_COLOR],
                ),
                static=True,
                recording=rec,
            )
            self._geo_t.clear()
            self._geo.clear()
        if self._wp:
            lengths = np.asarray([len(w) for w in self._wp], dtype=np.int64)
            flat = np.asarray([p for w in self._wp for p in w], dtype=np.float64).reshape(-1, 2)
            times = [rr.TimeColumn(TIMELINE, duration=np.asarray(self._wp_t))]
            rr.send_columns(
                self.entity(E.WAYPOINTS),
                indexes=times,
                columns=rr.GeoPoints.columns(
                    positions=flat,
                    radii=np.full(len(flat), GEO_WAYPOINT_RADIUS, dtype=np.float32),
                    colors=np.tile(np.asarray(GEO_WAYPOINT_COLOR, dtype=np.uint8), (len(flat), 1)),
                ).partition(lengths),
                recording=rec,
            )
            for t, w in zip(self._wp_t, self._wp, strict=True):
                # the planned route: the vehicle's first fix is not known here, so it joins the waypoints only
                rec.set_time(TIMELINE, duration=t)
                rr.log(
                    self.entity(E.ROUTE),
                    rr.GeoLineStrings(
                        lat_lon=[np.asarray(w, dtype=np.float64).reshape(-1, 2)] if len(w) > 1 else [],
                        radii=[GEO_TRACK_RADIUS],
                        colors=[GEO_ROUTE_COLOR],
                    ),
                    recording=rec,
                )
            rec.reset_time()
            self._wp_t.clear()
            self._wp.clear()

    def _send_poses(self) -> None:
        p = np.asarray(self._pose, dtype=float)
        if not self._hull_logged:
            half = np.asarray(HULL_HALF_SIZES_M) * HULL_DRAW_SCALE
            rr.log(
                self.entity(E.HULL),
                rr.Ellipsoids3D(
                    half_sizes=[half], colors=[(240, 200, 40, 255)], fill_mode="solid", labels=[self.label]
                ),
                static=True,
                recording=self.rec,
            )
            self._hull_logged = True
        quat = hull_quaternions_xyzw(p[:, 3], p[:, 4], p[:, 5])
        rr.send_columns(
            self.entity(E.HULL),
            indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(self._pose_t))],
            columns=rr.Transform3D.columns(translation=p[:, :3].astype(np.float32), quaternion=quat),
            recording=self.rec,
        )
        self._pose_t.clear()
        self._pose.clear()

    def close(self) -> None:
        """Flush and let the recording stream finish writing."""
        self.flush()
        self.rec.flush()


def local_en_m(lat_deg: float, lon_deg: float, lat0_deg: float, lon0_deg: float) -> tuple[float, float]:
    """East and north offsets [m] of a position from an origin (equirectangular; fine over tens of km)."""
    m_per_deg = 6_371_000.0 * math.pi / 180.0
    north = (lat_deg - lat0_deg) * m_per_deg
    east = (lon_deg - lon0_deg) * m_per_deg * math.cos(math.radians(lat0_deg))
    return east, north


def mission_waypoints(mission: object) -> list[tuple[float, float]]:
    """(lat, lon) [deg] of every waypoint leg of a :class:`firmware_py.core.mission.Mission`, in flying
    order."""
    out: list[tuple[float, float]] = []
    for leg in getattr(mission, "legs", ()):
        heading = getattr(leg, "heading", None)
        if heading is not None and heading.has_waypoint:
            out.append((float(heading.waypoint_lat_deg), float(heading.waypoint_lon_deg)))
    return out

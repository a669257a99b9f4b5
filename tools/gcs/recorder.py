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
from typing import Final

import numpy as np
import rerun as rr
from matplotlib import colormaps
from scipy.spatial.transform import Rotation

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

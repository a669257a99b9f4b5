"""The local-frame geodesy of the simulation: latitude/longitude <-> metres north/east of an origin.

The same spherical-Earth tangent plane (radius :data:`sim.sensors.EARTH_RADIUS_M`, east scaled by the
cosine of the origin's latitude) as the simulated GPS and the firmware's dead reckoning (which starts from
its last fix), so positions converted here agree with what the vehicles report. A local frame for a fleet's
area, not a survey-grade projection. x is north, y is east; scalars or numpy arrays in, the same shape out.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sim.sensors import EARTH_RADIUS_M


def xy_from_latlon(lat_deg: Any, lon_deg: Any, lat0_deg: float, lon0_deg: float) -> tuple[Any, Any]:
    """North and east of (lat0, lon0) [m] on the GPS sensor's local tangent plane (scalars or arrays)."""
    x = np.radians(np.subtract(lat_deg, lat0_deg)) * EARTH_RADIUS_M
    y = np.radians(np.subtract(lon_deg, lon0_deg)) * EARTH_RADIUS_M * math.cos(math.radians(lat0_deg))
    return x, y


def latlon_from_xy(x_m: Any, y_m: Any, lat0_deg: float, lon0_deg: float) -> tuple[Any, Any]:
    """The inverse of :func:`xy_from_latlon`: (lat, lon) [deg] of points north/east of (lat0, lon0)."""
    lat = lat0_deg + np.degrees(np.divide(x_m, EARTH_RADIUS_M))
    lon = lon0_deg + np.degrees(np.divide(y_m, EARTH_RADIUS_M * math.cos(math.radians(lat0_deg))))
    return lat, lon

"""The local-frame geodesy: metres north/east of an origin <-> latitude/longitude, scalars and arrays."""

from __future__ import annotations

import math

import numpy as np

from hil.geodesy import latlon_from_xy, xy_from_latlon
from sim.sensors import EARTH_RADIUS_M

LAT0, LON0 = 18.0, 116.0


def test_one_degree_north_is_an_earth_radius_arc_and_east_shrinks_with_latitude() -> None:
    x, y = xy_from_latlon(LAT0 + 1.0, LON0 + 1.0, LAT0, LON0)
    arc_m = EARTH_RADIUS_M * math.pi / 180.0
    assert math.isclose(float(x), arc_m, rel_tol=1e-12)
    assert math.isclose(float(y), arc_m * math.cos(math.radians(LAT0)), rel_tol=1e-12)
    assert xy_from_latlon(LAT0, LON0, LAT0, LON0) == (0.0, 0.0)


def test_latlon_from_xy_inverts_xy_from_latlon_on_arrays() -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-50_000.0, 50_000.0, 200)
    y = rng.uniform(-50_000.0, 50_000.0, 200)
    lat, lon = latlon_from_xy(x, y, LAT0, LON0)
    assert lat.shape == x.shape and lon.shape == y.shape
    x2, y2 = xy_from_latlon(lat, lon, LAT0, LON0)
    assert np.max(np.abs(x2 - x)) < 1e-6 and np.max(np.abs(y2 - y)) < 1e-6

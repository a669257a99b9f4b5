"""Grid blocks blended across their horizontal edges (issue 16, round 8): a partition of unity, and no
step where two neighbourhoods meet."""

from __future__ import annotations

import numpy as np
import pytest

from research.fields.reconstruct import (
    BLOCK_H_M,
    ESTIMATOR,
    VariableFit,
    horizontal_blend,
    krige_points,
    residuals,
)
from research.tests.test_fields_estimator import _heave_profiles, _model


@pytest.mark.parametrize("half_width", [0.125, 0.25, 0.5])
def test_the_blend_is_a_partition_of_unity_that_ramps_across_block_edges(half_width: float) -> None:
    rng = np.random.default_rng(1)
    ux, uy = rng.uniform(-3.0, 3.0, 4000), rng.uniform(-3.0, 3.0, 4000)
    idx, w, bx, by = horizontal_blend(ux, uy, half_width)
    np.testing.assert_allclose(np.bincount(idx, w, minlength=ux.size), 1.0, rtol=0, atol=1e-12)
    assert (w > 0).all() and (w <= 1).all()
    # every block is the point's own or its neighbour across the nearer edge, the point within half_width
    # of that edge
    own_x, own_y = np.floor(ux[idx]), np.floor(uy[idx])
    assert (np.abs(bx - own_x) <= 1).all() and (np.abs(by - own_y) <= 1).all()
    fx, fy = ux[idx] - own_x, uy[idx] - own_y
    assert (np.minimum(fx, 1 - fx)[bx != own_x] <= half_width).all()
    assert (np.minimum(fy, 1 - fy)[by != own_y] <= half_width).all()
    assert (bx != own_x).any() and (by != own_y).any()
    # a point farther than half_width from every edge is its own block's alone
    inner = (np.minimum(ux % 1, 1 - ux % 1) > half_width) & (np.minimum(uy % 1, 1 - uy % 1) > half_width)
    if half_width < 0.5:
        assert inner.any() and np.bincount(idx, minlength=ux.size)[inner].max() == 1
    # continuous: along a line across an edge each block's weight changes by at most du / (2 half_width)
    u = np.linspace(0.3, 1.7, 1401)
    i2, w2, b2, _ = horizontal_blend(u, np.full(u.size, 0.5), half_width)
    for block in (0.0, 1.0):
        wb = np.zeros(u.size)
        np.add.at(wb, i2[b2 == block], w2[b2 == block])
        assert np.abs(np.diff(wb)).max() <= (u[1] - u[0]) / (2 * half_width) + 1e-12


def test_a_blended_field_has_no_step_where_two_blocks_meet() -> None:
    b = _heave_profiles()
    fit = VariableFit(
        "temperature_c", *residuals(b, "temperature_c", signed=True)[:3], _model(), estimator=ESTIMATOR
    )
    # a line of points 5 m apart across the block edge at x = BLOCK_H_M; few data per system, so that the two
    # blocks' neighbourhoods differ
    x = np.arange(BLOCK_H_M - 2000.0, BLOCK_H_M + 2000.0, 5.0)
    y, z, t = np.full(x.size, 500.0), np.full(x.size, 150.0), np.full(x.size, 20 * 3600.0)
    plain, plain_var = krige_points(b, fit, x, y, z, t, n_neighbours=20)
    blend, blend_var = krige_points(b, fit, x, y, z, t, n_neighbours=20, blend=0.25)
    edge = int(np.searchsorted(x, BLOCK_H_M))
    jump = abs(plain[edge] - plain[edge - 1])
    smooth = np.abs(np.diff(plain))
    assert jump > 20 * np.median(smooth)  # the plain field steps at the edge ...
    assert abs(blend[edge] - blend[edge - 1]) < 0.05 * jump  # ... the blended one does not
    assert np.abs(np.diff(blend)).max() < 0.2 * jump
    # so does its standard deviation (the weighted sum of the blocks')
    sd_plain, sd_blend = np.sqrt(plain_var), np.sqrt(blend_var)
    sd_jump = abs(sd_plain[edge] - sd_plain[edge - 1])
    assert sd_jump > 20 * np.median(np.abs(np.diff(sd_plain)))
    assert np.abs(np.diff(sd_blend)).max() < 0.2 * sd_jump

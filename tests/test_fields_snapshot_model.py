"""Issue 32, round 3c: the moments of casts that stop short, the bins' measurement noise, and distances to
the casts that cover a depth (the pieces of the error model that made the 18 h's deep temperature 3x
too narrow and the week's deep salinity too wide)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tools.fields.baselines import ProfileMatrix, idw_concentration
from tools.fields.errormodel import fit_error_model, nearest_scaled
from tools.fields.profiles import BinnedProfiles, bin_noise_variance, profile_moments


def _binned(values: np.ndarray, has: np.ndarray, bin_m: float = 10.0) -> BinnedProfiles:
    """Casts x bins of ``values`` where ``has`` (one bin entry per cast and bin)."""
    cast, k = np.nonzero(has)
    n_casts = has.shape[0]
    zeros = np.zeros(n_casts)
    return BinnedProfiles(
        bin_m, cast, np.zeros(cast.size), np.zeros(cast.size), np.zeros(cast.size), (k + 0.5) * bin_m,
        {"temperature_c": values[cast, k]}, zeros, zeros, zeros, zeros, zeros,
    )  # fmt: skip


def test_deep_moments_of_a_clustered_few_are_the_whole_boxs() -> None:
    """Every cast reaches bin 4; only a cluster of similar casts (the first fifth, by their anomaly)
    reaches bins 5-9. The anomaly is one displacement through the column (the deep one a 0.9 share of the
    reference's plus a little of its own), so the box's deep spread is 0.9 x the reference's. The plain
    moments of the cluster see a small spread and a biased mean; Anderson's regression on the reference
    bin recovers both."""
    rng = np.random.default_rng(1)
    n, nb = 400, 10
    a = rng.normal(0.0, 1.0, n)
    prof = np.outer(a, np.r_[np.ones(5), np.full(5, 0.9)]) + rng.normal(0.0, 0.05, (n, nb))
    has = np.ones((n, nb), dtype=bool)
    has[a > np.quantile(a, 0.2), 5:] = False  # the deep casts: the fifth with the lowest anomaly
    zc, mean, sd = profile_moments(_binned(prof, has), "temperature_c")
    assert zc.size == nb
    deep = prof[has[:, 9], 9]
    assert np.std(deep) < 0.6 and np.mean(deep) < -1.0  # the plain moments are far off ...
    # ... Anderson's are the box's (every cast's bin 9, the ones that stopped short included)
    assert abs(sd[9] - prof[:, 9].std(ddof=1)) < 0.05 and abs(mean[9] - prof[:, 9].mean()) < 0.05
    # where every cast is present the moments are the plain sample moments
    assert np.isclose(mean[2], prof[:, 2].mean()) and np.isclose(sd[2], prof[:, 2].std(ddof=1))


def test_a_bin_casts_turn_in_is_no_reference() -> None:
    """Half the casts stop at bin 4, where their value is off by the gradient times the offset of a
    half-filled bin (+0.5 here); the other half go on, a random sample of the box (spread 1 at every
    depth). The deepest bin with enough casts is bin 4, whose spread the turning casts' offset inflates;
    regressed on it, every deeper bin's spread came out inflated too. Bin 3, which no cast ends in, is the
    reference: the deep spread is the box's."""
    rng = np.random.default_rng(4)
    n, nb = 600, 10
    prof = np.outer(rng.normal(0.0, 1.0, n), np.ones(nb)) + rng.normal(0.0, 0.05, (n, nb))
    has = np.ones((n, nb), dtype=bool)
    short = rng.random(n) < 0.5
    has[short, 5:] = False
    prof[short, 4] += 0.5  # the turning casts' half bin: its samples' mean sits above the centre
    _zc, mean, sd = profile_moments(_binned(prof, has), "temperature_c")
    assert sd[4] > 1.02  # the turn bin's own spread is inflated (the offset of half its casts) ...
    # ... the deep bins' are not: every cast's bin 9 (those that stopped short included) is the box
    assert abs(sd[9] - prof[:, 9].std(ddof=1)) < 0.05 and abs(mean[9] - prof[:, 9].mean()) < 0.05
    # with bin 4 as the reference (the rule before), the deep spread took the turn bin's inflation
    c = np.cov(prof[~short, 9], prof[~short, 4])
    inflated = np.sqrt(c[0, 0] - c[0, 1] ** 2 / c[1, 1] + (c[0, 1] / c[1, 1]) ** 2 * sd[4] ** 2)
    assert inflated > sd[9] + 0.01


def test_bin_noise_variance_is_the_scatter_not_the_gradient() -> None:
    rng = np.random.default_rng(2)
    n_bins, per = 2000, 9
    inv = np.repeat(np.arange(n_bins), per)
    z = np.tile(np.linspace(0.5, 9.5, per), n_bins) + 10.0 * inv
    gradient = -0.05 * z  # a strong thermocline: no noise of its own
    counts = np.full(n_bins, per)
    assert np.allclose(bin_noise_variance(inv, counts, z, gradient), 0.0, atol=1e-20)
    noisy = gradient + rng.normal(0.0, 0.003, z.size)
    v = bin_noise_variance(inv, counts, z, noisy)
    assert abs(float(np.mean(v)) / (0.003**2 / per) - 1.0) < 0.05  # the bin mean's: sigma^2 / n
    few = np.full(n_bins, 3)  # too few samples to say: 0, not a guess
    inv3 = np.repeat(np.arange(n_bins), 3)
    assert np.all(bin_noise_variance(inv3, few, z[: inv3.size], noisy[: inv3.size]) == 0.0)


def test_bin_noise_pooled_over_a_depth_is_the_instruments() -> None:
    """400 casts' bins at one depth, 20 samples each of noise sd 0.003 (one bin of 3 samples): each bin's
    own estimate scatters by +-33 %, the pooled one is the instrument's to a few per cent, and the small
    bin gets the same instrument's over its 3 samples instead of nothing."""
    rng = np.random.default_rng(3)
    counts = np.r_[np.full(400, 20), 3]
    inv = np.repeat(np.arange(counts.size), counts)
    z = np.concatenate([np.linspace(100.5, 109.5, n) for n in counts])
    v = 0.02 * z + rng.normal(0.0, 0.003, z.size)
    level = np.zeros(counts.size, dtype=int)
    own = bin_noise_variance(inv, counts, z, v)
    pooled = bin_noise_variance(inv, counts, z, v, level=level)
    truth = 0.003**2 / counts
    assert np.std(own[:400] / truth[:400]) > 0.25 and own[400] == 0.0
    assert np.allclose(pooled / truth, pooled[0] / truth[0]) and abs(pooled[0] / truth[0] - 1.0) < 0.05
    # two depths keep their own noise (the instrument's varies with depth through the gradient's terms)
    level2 = np.r_[np.zeros(200, dtype=int), np.ones(201, dtype=int)]
    v2 = v + np.where(inv >= 200, rng.normal(0.0, 0.006, z.size), 0.0)
    two = bin_noise_variance(inv, counts, z, v2, level=level2)
    assert abs(two[0] / truth[0] - 1.0) < 0.1 and abs(two[300] / truth[300] - 5.0) < 0.5


def test_distance_is_to_the_casts_covering_the_depth() -> None:
    # a cast 1 km away that stops at 600 m, one 8 km away that reaches 1,000 m
    cx, cy, ct = np.array([1000.0, 8000.0]), np.zeros(2), np.zeros(2)
    reach = (np.array([0.0, 0.0]), np.array([600.0, 1000.0]))
    x = y = t = np.zeros(2)
    z = np.array([300.0, 900.0])
    plain = nearest_scaled(x, y, t, cx, cy, ct, 1000.0, 1.0)
    deep = nearest_scaled(x, y, t, cx, cy, ct, 1000.0, 1.0, z=z, reach=reach)
    assert np.allclose(plain, [1.0, 1.0]) and np.allclose(deep, [1.0, 8.0])
    none = nearest_scaled(x, y, t, cx, cy, ct, 1000.0, 1.0, z=np.array([1500.0, 1500.0]), reach=reach)
    assert np.all(np.isinf(none))


def test_the_interval_is_the_fields_when_observations_are_noisy() -> None:
    """Held-out observations = field error (variance 0.2 near the casts, rising to 1) + noise of variance
    0.5. Told the noise, the model's interval holds 95 % of the *field's* errors; not told, it is wider."""
    rng = np.random.default_rng(4)
    n = 8000
    d_m = rng.uniform(0.0, 3000.0, n)
    field = rng.normal(0.0, np.sqrt(1.0 - 0.8 * np.exp(-d_m / 1000.0)))
    noise = np.full(n, 0.5)
    obs = field + rng.normal(0.0, np.sqrt(noise))
    x, y, t, z = d_m, np.zeros(n), np.zeros(n), rng.uniform(0.0, 500.0, n)
    rest = [(np.arange(n), np.array([0.0]), np.array([0.0]), np.array([0.0]))]
    told = fit_error_model(obs, z, x, y, t, rest, g_inf=1.0, noise=noise)
    blind = fit_error_model(obs, z, x, y, t, rest, g_inf=1.5)
    for em, lo, hi in ((told, 0.94, 0.96), (blind, 0.985, 1.0)):
        d = nearest_scaled(x, y, t, *rest[0][1:], em.lh_m, em.lt_s)
        v = em.at(z, d, em.beyond_tested(x, y, t, *rest[0][1:]))
        assert lo <= float(np.mean(np.abs(field) <= 1.959964 * np.sqrt(v))) <= hi


def test_far_limit_by_depth_is_the_fields_share_never_zero() -> None:
    """Shallow bins: a field of spread 1 and no noise; deep bins: noise of variance 1 and a field of
    variance 0.01. The far limit is ~1 in the shallow water, and in the deep water the field's small share
    (after the noise), floored at the share's own sampling error, not 0."""
    from tools.fields.estimator import far_variance, fit_trend

    rng = np.random.default_rng(5)
    n, nb = 200, 10
    field = np.c_[rng.normal(0.0, 1.0, (n, 5)), rng.normal(0.0, 0.1, (n, 5))]
    noise_sd = np.r_[np.zeros(5), np.ones(5)]
    prof = field + rng.normal(0.0, 1.0, (n, nb)) * noise_sd
    b = _binned(prof, np.ones((n, nb), dtype=bool))
    b.noise_var["temperature_c"] = noise_sd[np.round(b.depth_m / 10.0 - 0.5).astype(int)] ** 2
    _z, s = far_variance(b, "temperature_c", fit_trend(b, "temperature_c"))
    assert np.all(np.abs(s[:3] - 1.0) < 0.1)
    # the share (~1 of the data's own spread) times sqrt(2 / N), N the 5 bins' values
    floor = np.sqrt(2.0 / (5 * n))
    assert np.all(s[-3:] > 0.9 * floor) and np.all(s[-3:] < 0.3)


def test_far_limits_floor_is_the_smoothed_shares_error_not_one_bins() -> None:
    """Twenty casts, 40 deep bins of noise alone (a field of 0): the floor is the sampling error of the
    5-bin mean the far limit uses, sqrt(2 / 100) of the share, and the far share stays near it. One
    bin's error, sqrt(2 / 20), as the floor kept it above ~0.3: an interval twice the noise's own
    uncertainty about a field of 0."""
    from tools.fields.estimator import far_variance, fit_trend

    rng = np.random.default_rng(6)
    n, nb = 20, 45
    noise_sd = np.r_[np.zeros(5), np.ones(nb - 5)]
    field = np.c_[rng.normal(0.0, 1.0, (n, 5)), np.zeros((n, nb - 5))]
    prof = field + rng.normal(0.0, 1.0, (n, nb)) * noise_sd
    b = _binned(prof, np.ones((n, nb), dtype=bool))
    b.noise_var["temperature_c"] = noise_sd[np.round(b.depth_m / 10.0 - 0.5).astype(int)] ** 2
    trend = fit_trend(b, "temperature_c")
    _z, s = far_variance(b, "temperature_c", trend)
    deep = s[10:]
    # never 0: the floor holds (the share is (n - 1) / n in units of the casts' own spread)
    assert np.all(deep >= 0.8 * np.sqrt(2.0 / (5 * n)))
    assert 0.1 < float(np.mean(deep)) < 0.2  # ~0.14; one bin's floor would give ~0.3


def test_per_column_level_is_the_function_at_every_point() -> None:
    """Columns x levels evaluated once each give what the function gives at every point: the depth
    matters (an earlier version took one depth per set of covering casts, so every level of a set got
    the first level's depth band)."""
    from tools.fields.estimator import per_column_level

    rng = np.random.default_rng(6)
    cx, cy = np.meshgrid(rng.uniform(0, 1e4, 7), rng.uniform(0, 1e4, 5), indexing="ij")
    z_levels = np.linspace(5.0, 995.0, 9)
    x = np.repeat(cx.ravel(), z_levels.size)
    y = np.repeat(cy.ravel(), z_levels.size)
    t = np.full(x.size, 3600.0)
    z = np.tile(z_levels, cx.size)

    def fn(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.sin(a / 1e3) + np.cos(b / 1e3) + c / 1e4 + np.floor(d / 200.0)
        return out

    assert np.array_equal(per_column_level(x, y, t, z, fn), fn(x, y, t, z))


def test_error_scales_no_longer_than_the_covariances_ranges() -> None:
    """Held-out data along a track (a glider at 1 m/s from the one training cast: space and time lags grow
    together), their error rising with the scaled distance D = sqrt((dh / 3 km)^2 + (dt / 3 h)^2). Along
    the track many pairs (L_h, L_t) fit alike; the covariance's ranges (fitted on every pair of data)
    bound the search, and the fit stays inside them wherever the free fit would have gone."""
    rng = np.random.default_rng(5)
    n = 6000
    dt = rng.uniform(0.0, 20000.0, n)
    x, y, t, z = dt * 1.0, np.zeros(n), dt, rng.uniform(0.0, 500.0, n)
    u = rng.normal(0.0, np.sqrt(1.0 - 0.9 * np.exp(-np.hypot(x / 3000.0, t / 10800.0))))
    rest = [(np.arange(n), np.zeros(1), np.zeros(1), np.zeros(1))]
    free = fit_error_model(u, z, x, y, t, rest, g_inf=1.0)
    cap = (0.5 * free.lh_m, 0.5 * free.lt_s)
    em = fit_error_model(u, z, x, y, t, rest, g_inf=1.0, max_scales=cap)
    assert em.lh_m <= cap[0] * (1 + 1e-12) and em.lt_s <= cap[1] * (1 + 1e-12)
    # the tested distances (and so the floor beyond them) are the data's, whatever the caps
    assert em.tested_h_m == free.tested_h_m and em.tested_t_s == free.tested_t_s
    # caps above the tested distances change nothing
    loose = fit_error_model(u, z, x, y, t, rest, g_inf=1.0, max_scales=(1e9, 1e9))
    assert (loose.lh_m, loose.lt_s, loose.g0) == (free.lh_m, free.lt_s, free.g0)


def test_idw_concentration_is_its_weighted_means_variance() -> None:
    """w^T R w of IDW's weights: 1 where one cast takes the weight, 1 / n for n equidistant independent
    casts, 1 again when those casts are one (fully correlated)."""
    n = 8
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    has = np.ones((n, 3), dtype=bool)
    b = _binned(np.zeros((n, 3)), has)
    b = replace(b, x_m=np.cos(ang)[b.cast] * 5000.0, y_m=np.sin(ang)[b.cast] * 5000.0)
    pm = ProfileMatrix(b, "temperature_c")
    centre = np.zeros(1)
    z = np.array([15.0])
    ind = idw_concentration(pm, centre, centre, z, centre, np.eye(n), time_scale_m_per_s=1.0)
    one = idw_concentration(pm, centre, centre, z, centre, np.ones((n, n)), time_scale_m_per_s=1.0)
    assert np.isclose(ind[0], 1.0 / n) and np.isclose(one[0], 1.0)
    # at a cast's own position its weight is nearly all (1 / d^2, d floored at 1 m)
    at_cast = idw_concentration(
        pm, np.array([5000.0]), np.zeros(1), z, np.zeros(1), np.eye(n), time_scale_m_per_s=1.0
    )
    assert at_cast[0] > 0.999
    # no cast covering the depth: NaN, not a guess
    deep = idw_concentration(pm, centre, centre, np.array([900.0]), centre, np.eye(n), time_scale_m_per_s=1.0)
    assert np.isnan(deep[0])


def test_a_far_limit_by_weights_needs_the_points_factor() -> None:
    em = fit_error_model(
        np.random.default_rng(6).normal(0.0, 1.0, 200), np.full(200, 100.0), np.linspace(0.0, 5000.0, 200),
        np.zeros(200), np.zeros(200), [(np.arange(200), np.zeros(1), np.zeros(1), np.zeros(1))], g_inf=2.0,
        far=(np.array([0.0, 1000.0]), np.array([1.0, 1.0])), far_k=np.full(200, 1.5),
    )  # fmt: skip
    assert em.far_by_weights
    z, d = np.array([100.0, 100.0]), np.array([50.0, 50.0])
    with pytest.raises(ValueError, match="weight factor"):
        em.at(z, d)
    # far away the limit is the share times the point's factor: 1 cast copied (2) against many (1.1)
    v = em.shape(d, z, np.array([2.0, 1.1]))
    assert np.allclose(v, [2.0, 1.1])

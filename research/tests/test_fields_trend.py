"""The time-local trend (issue 16, round 4): the mean of the casts' profiles near each time."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from research.fields.reconstruct import CANDIDATES, _trend_score, fit_variable, trend_window_h
from research.fields.trend import fit_trend, held_out_casts, trend_cv_rmse
from tools.fields.profiles import BinnedProfiles, mean_profile


def _drifting(drift_m: float, n_hours: int = 48) -> tuple[BinnedProfiles, np.ndarray]:
    """Two vehicles casting every hour; the whole column heaves by ``drift_m`` x sin(2 pi t / 1 day).
    Returns the bins and each cast's heave."""
    z = np.arange(5.0, 400.0, 10.0)
    hours = np.arange(n_hours)
    cast_t = np.concatenate([hours * 3600.0, hours * 3600.0 + 1800.0])
    sid = np.repeat([1.0, 2.0], hours.size)
    cx = np.where(sid == 1.0, 0.0, 12_000.0)
    eta = drift_m * np.sin(2 * np.pi * cast_t / 86_400.0)
    cast = np.repeat(np.arange(sid.size), z.size)
    zz = np.tile(z, sid.size)
    t_c = 28.0 - 0.04 * (zz - eta[cast])
    values = {"temperature_c": t_c, "salinity_psu": 34.6 + 0.0 * zz, "conductivity_s_per_m": 0.1 * t_c}
    b = BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), cast_t[cast], zz, values,
        sid, np.ones(sid.size), cast_t, cx, np.zeros(sid.size),
    )  # fmt: skip
    return b, eta


def test_an_infinite_window_is_the_mean_profile() -> None:
    b, _ = _drifting(25.0)
    zc, mean = mean_profile(b, "temperature_c")
    z = np.linspace(0.0, 420.0, 57)
    t = np.linspace(0.0, 2e5, 57)
    np.testing.assert_array_equal(fit_trend(b, "temperature_c").at(z, t), np.interp(z, zc, mean))


def test_a_time_local_trend_follows_a_column_that_heaves_over_the_day() -> None:
    b, eta = _drifting(25.0)
    # the column at 30 h (heave -25 m x sin(2 pi 30/24) ~ +25 m): what the grid's instant would see
    z = np.arange(15.0, 390.0, 10.0)
    t = np.full(z.size, 30 * 3600.0)
    column = 28.0 - 0.04 * (z - 25.0 * np.sin(2 * np.pi * 30 / 24))
    err_mean = np.abs(fit_trend(b, "temperature_c").at(z, t) - column).max()
    err_local = np.abs(fit_trend(b, "temperature_c", 3600.0).at(z, t) - column).max()
    assert err_mean > 0.9  # 25 m x 0.04 degC/m away from the mean
    assert err_local < 0.1 * err_mean
    # and at the bins: each cast's residual from its own time's trend is small where the mean's is not
    res_local = b.values["temperature_c"] - fit_trend(b, "temperature_c", 3600.0).at_bins(b)
    res_mean = b.values["temperature_c"] - fit_trend(b, "temperature_c").at_bins(b)
    assert np.sqrt(np.mean(res_local**2)) < 0.1 * np.sqrt(np.mean(res_mean**2))
    assert np.abs(eta).max() > 20.0


def test_far_from_every_cast_in_time_the_trend_is_the_mean_profile() -> None:
    b, _ = _drifting(25.0)
    z = np.array([55.0, 205.0])
    far = np.full(2, 100 * 86_400.0)  # 100 days after the last cast: every weight underflows
    local = fit_trend(b, "temperature_c", 3600.0)
    np.testing.assert_allclose(local.at(z, far), fit_trend(b, "temperature_c").at(z, far), rtol=0, atol=1e-12)


def test_a_cast_left_out_of_the_bins_does_not_inform_the_trend() -> None:
    # leave-one-profile-out refits the trend without the held-out cast: its values must not leak into it
    b, _ = _drifting(25.0)
    held = 30
    rest = b.subset(b.cast != held)
    z = np.arange(15.0, 390.0, 10.0)
    t = np.full(z.size, b.cast_t_s[held])
    before = fit_trend(rest, "temperature_c", 2 * 3600.0).at(z, t)
    changed = {k: v.copy() for k, v in b.values.items()}
    changed["temperature_c"][b.cast == held] += 5.0
    b2 = BinnedProfiles(
        b.bin_m, b.cast, b.x_m, b.y_m, b.t_s, b.depth_m, changed,
        b.cast_system_id, b.cast_direction, b.cast_t_s, b.cast_x_m, b.cast_y_m,
    )  # fmt: skip
    after = fit_trend(b2.subset(b2.cast != held), "temperature_c", 2 * 3600.0).at(z, t)
    np.testing.assert_array_equal(before, after)
    with_it = fit_trend(b2, "temperature_c", 2 * 3600.0).at(z, t)
    assert np.abs(with_it - before).min() > 0.2  # and it does inform the trend when it is in the bins
    assert math.isfinite(float(before.sum()))


def test_the_trend_alone_cross_validates_better_with_a_short_window_only_where_the_column_drifts() -> None:
    drifting, _ = _drifting(25.0)
    steady, _ = _drifting(0.0)
    for buffer_s in (0.0, 3 * 3600.0):
        assert trend_cv_rmse(drifting, "temperature_c", 2 * 3600.0, buffer_s) < 0.3 * trend_cv_rmse(
            drifting, "temperature_c", math.inf, buffer_s
        )
    # a steady column: every cast is the mean profile, and a window only adds the prior's pull (none here)
    assert trend_cv_rmse(steady, "temperature_c", math.inf) < 1e-9
    assert trend_cv_rmse(steady, "temperature_c", 2 * 3600.0) < 1e-9


def test_the_buffer_leaves_out_the_same_vehicles_casts_close_in_time_only() -> None:
    b, _ = _drifting(25.0)
    out = held_out_casts(b, 10, 3 * 3600.0)
    assert 10 in out and (b.cast_system_id[out] == b.cast_system_id[10]).all()
    assert np.abs(b.cast_t_s[out] - b.cast_t_s[10]).max() <= 3 * 3600.0
    assert out.size == 7  # hourly casts: three before, three after
    np.testing.assert_array_equal(held_out_casts(b, 10, 0.0), [10])


def test_the_estimator_keeps_the_trend_window_with_the_lowest_buffered_score() -> None:
    # the -tw candidate makes the whole fit for each window and keeps the one its score ranks first, not the
    # first one offered (here the mean profile, offered second, scores lower)
    b, _ = _drifting(25.0, n_hours=24)
    est = CANDIDATES["sk-signed-select-nested-b3h-tw"]
    windows = (6 * 3600.0, math.inf)
    chosen = fit_variable(b, "temperature_c", estimator=replace(est, trend_windows_s=windows))
    singles = [
        fit_variable(b, "temperature_c", estimator=replace(est, trend_windows_s=(w,))) for w in windows
    ]
    scores = [_trend_score(f, b) for f in singles]
    assert scores[0] != scores[1]
    assert chosen.trend_window_s == windows[int(np.argmin(scores))]
    assert chosen.model == singles[int(np.argmin(scores))].model
    assert trend_window_h(singles[0]) == 6.0 and trend_window_h(singles[1]) is None

"""Sensors: rates, noise statistics, GPS at the surface only, faults, determinism, no allocation."""

from __future__ import annotations

import gc
import math
import sys

import numpy as np
import pytest

from sim.sensors import (
    READING_FIELDS,
    SENSOR_ACTUATORS,
    SENSOR_AHRS,
    SENSOR_CTD,
    SENSOR_GPS,
    SENSOR_LEAK,
    SENSOR_NAMES,
    SENSOR_POWER,
    SENSOR_PRESSURE,
    SensorConfig,
    SensorReadings,
    SensorSuite,
)
from sim.truth import Truth
from userinput.errors import ConfigError

DT_S = 0.05  # a plant step that does not divide every period exactly in binary floating point


def _truth() -> Truth:
    t = Truth()
    t.z_m = 150.0
    t.pressure_dbar = 151.0
    t.temperature_c = 18.0
    t.conductivity_s_per_m = 4.55
    t.salinity_psu = 34.6
    t.battery_voltage_v = 28.0
    t.battery_current_a = 0.8
    t.battery_energy_wh = 900.0
    t.m_b_kg = 0.3
    t.oil_volume_m3 = 3e-4
    t.r_mrx_m = 0.05
    t.gamma_rad = 0.1
    t.at_surface = False
    # a 20 deg nose-down glide heading 30 deg: quaternion from ZYX Euler angles
    _set_attitude(t, roll=0.05, pitch=math.radians(-20.0), heading=math.radians(30.0))
    return t


def _set_attitude(t: Truth, roll: float, pitch: float, heading: float) -> None:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(heading / 2), math.sin(heading / 2)
    t.q0 = cr * cp * cy + sr * sp * sy
    t.q1 = sr * cp * cy - cr * sp * sy
    t.q2 = cr * sp * cy + sr * cp * sy
    t.q3 = cr * cp * sy - sr * sp * cy
    t.roll_rad, t.pitch_rad, t.heading_rad = roll, pitch, heading


def _run(suite: SensorSuite, truth: Truth, steps: int, t0_s: float = 0.0) -> list[tuple[float, int]]:
    out = []
    for k in range(steps):
        truth.t_s = t0_s + k * DT_S
        out.append((truth.t_s, suite.update(truth)))
    return out


def _count(events: list[tuple[float, int]], bit: int) -> int:
    return sum(1 for _, m in events if m & bit)


def test_rates_over_a_simulated_minute() -> None:
    truth = _truth()
    truth.at_surface = True
    events = _run(SensorSuite(seed=1), truth, int(60.0 / DT_S))  # t = 0 .. 59.95 s
    assert _count(events, SENSOR_PRESSURE) == 600
    assert _count(events, SENSOR_AHRS) == 600
    assert _count(events, SENSOR_ACTUATORS) == 600
    assert _count(events, SENSOR_CTD) == 30
    assert _count(events, SENSOR_GPS) == 60
    assert _count(events, SENSOR_LEAK) == 60
    assert _count(events, SENSOR_POWER) == 60
    ctd_times = [t for t, m in events if m & SENSOR_CTD]
    np.testing.assert_allclose(np.diff(ctd_times), 2.0, atol=1e-9)  # aligned to multiples of 2 s
    assert ctd_times[0] == 0.0


def test_accumulated_time_drift_neither_skips_nor_doubles() -> None:
    suite = SensorSuite(seed=1)
    truth = _truth()
    t = 0.0
    fresh = 0
    for _ in range(6000):  # 600 s in steps of 0.1 s accumulated by repeated addition (drifts)
        truth.t_s = t
        fresh += bool(suite.update(truth) & SENSOR_PRESSURE)
        t += 0.1
    assert fresh == 6000


def _many(suite: SensorSuite, truth: Truth, bit: int, n: int, fields: tuple[str, ...]) -> np.ndarray:
    vals = []
    t = 0.0
    rate = {SENSOR_PRESSURE: 10.0, SENSOR_AHRS: 10.0, SENSOR_CTD: 0.5, SENSOR_GPS: 1.0, SENSOR_POWER: 1.0}[
        bit
    ]
    for k in range(n):
        t = k / rate
        truth.t_s = t
        assert suite.update(truth) & bit
        vals.append([getattr(suite.readings, f) for f in fields])
    return np.array(vals)


def test_noise_statistics() -> None:
    n = 3000
    tol = 0.1  # 3000 samples: the sample std has a relative standard error of 1.3 %
    truth = _truth()
    p = _many(SensorSuite(seed=4), truth, SENSOR_PRESSURE, n, ("pressure_dbar",))[:, 0]
    assert np.std(p - 151.0) == pytest.approx(0.6, rel=tol)
    assert abs(np.mean(p - 151.0)) < 4 * 0.6 / math.sqrt(n)
    a = _many(SensorSuite(seed=4), truth, SENSOR_AHRS, n, ("roll_rad", "pitch_rad", "heading_rad", "r_rps"))
    heading_err = np.angle(np.exp(1j * (a[:, 2] - truth.heading_rad)))
    assert np.degrees(np.std(heading_err)) == pytest.approx(1.0, rel=tol)
    assert 0.1 < np.degrees(np.std(a[:, 1] - truth.pitch_rad)) < 0.3
    assert 0.1 < np.degrees(np.std(a[:, 0] - truth.roll_rad)) < 0.3
    assert np.std(a[:, 3]) == pytest.approx(0.002, rel=tol)
    c = _many(SensorSuite(seed=4), truth, SENSOR_CTD, n, ("ctd_temperature_c", "ctd_conductivity_s_per_m"))
    assert np.std(c[:, 0]) == pytest.approx(0.002, rel=tol)
    assert np.std(c[:, 1]) == pytest.approx(0.0003, rel=tol)
    truth.at_surface = True
    truth.x_m, truth.y_m = 1000.0, -2000.0
    g = _many(SensorSuite(seed=4), truth, SENSOR_GPS, n, ("gps_lat_deg", "gps_lon_deg"))
    north_m = (g[:, 0] - 18.0) * math.radians(1.0) * 6_371_000.0
    east_m = (g[:, 1] - 116.0) * math.radians(1.0) * 6_371_000.0 * math.cos(math.radians(18.0))
    assert np.mean(north_m) == pytest.approx(1000.0, abs=0.5)
    assert np.mean(east_m) == pytest.approx(-2000.0, abs=0.5)
    assert np.std(north_m) == pytest.approx(3.0, rel=tol)


def test_ahrs_quaternion_is_unit_and_consistent_with_euler() -> None:
    suite = SensorSuite(seed=2)
    truth = _truth()
    truth.t_s = 0.0
    suite.update(truth)
    r = suite.readings
    assert r.q0**2 + r.q1**2 + r.q2**2 + r.q3**2 == pytest.approx(1.0, abs=1e-12)
    assert r.pitch_rad == pytest.approx(truth.pitch_rad, abs=math.radians(1.5))
    assert r.heading_rad == pytest.approx(truth.heading_rad, abs=math.radians(5.0))
    # Argo attitude (pitch -90 deg) is no singularity for the quaternion output
    _set_attitude(truth, 0.0, -math.pi / 2, 0.3)
    truth.t_s = 0.1
    suite.update(truth)
    assert r.pitch_rad == pytest.approx(-math.pi / 2, abs=math.radians(1.5))
    assert abs(r.q0 * truth.q0 + r.q1 * truth.q1 + r.q2 * truth.q2 + r.q3 * truth.q3) > math.cos(
        math.radians(3)
    )


def test_gps_only_at_the_surface() -> None:
    suite = SensorSuite(SensorConfig(gps_time_to_fix_s=5.0), seed=3)
    truth = _truth()
    truth.at_surface = False
    events = _run(suite, truth, 200)  # 10 s submerged
    assert _count(events, SENSOR_GPS) == 0 and suite.readings.t_gps_s == -1.0
    assert _count(events, SENSOR_CTD) == 5  # other sensors unaffected
    truth.at_surface = True
    events = _run(suite, truth, 200, t0_s=10.0)  # surfaced at 10 s: fixes from 15 s, 1 Hz
    gps_times = [t for t, m in events if m & SENSOR_GPS]
    assert gps_times[0] == pytest.approx(15.0) and len(gps_times) == 5
    assert suite.readings.gps_fix and 4 <= suite.readings.gps_sats <= 14


def test_leak_power_and_actuator_feedback_follow_truth() -> None:
    suite = SensorSuite(seed=5)
    truth = _truth()
    truth.leak = True
    truth.drop_weight_released = True
    _run(suite, truth, 1)
    r = suite.readings
    assert r.leak is True and r.fb_drop_weight_released is True
    assert r.battery_voltage_v == pytest.approx(28.0, abs=0.06)
    assert r.fb_m_b_kg == pytest.approx(0.3, abs=0.012)
    assert r.fb_r_mrx_m == pytest.approx(0.05, abs=0.0012)
    assert r.fb_oil_volume_m3 == pytest.approx(3e-4, abs=1.2e-5)


def test_fault_dropout_stops_samples() -> None:
    suite = SensorSuite(seed=6)
    suite.faults.ctd.dropout = True
    events = _run(suite, _truth(), 400)
    assert _count(events, SENSOR_CTD) == 0 and _count(events, SENSOR_PRESSURE) == 200  # 20 s
    assert suite.readings.t_ctd_s == -1.0
    suite.faults.ctd.clear()
    assert _count(_run(suite, _truth(), 41, t0_s=20.0), SENSOR_CTD) == 2


def test_fault_stuck_holds_last_value() -> None:
    suite = SensorSuite(seed=6)
    truth = _truth()
    _run(suite, truth, 1)
    held = suite.readings.pressure_dbar
    suite.faults.pressure.stuck = True
    truth.pressure_dbar = 500.0
    events = _run(suite, truth, 50, t0_s=0.1)
    assert _count(events, SENSOR_PRESSURE) == 25  # samples keep coming (10 Hz over 2.5 s) ...
    assert suite.readings.pressure_dbar == held  # ... with the frozen value
    assert suite.readings.t_pressure_s == pytest.approx(0.1 + 48 * DT_S)
    suite.faults.pressure.stuck = False
    _run(suite, truth, 2, t0_s=10.0)
    assert suite.readings.pressure_dbar == pytest.approx(500.0, abs=3.0)


def test_fault_bias_shifts_primary_channel() -> None:
    a, b = SensorSuite(seed=7), SensorSuite(seed=7)
    b.faults.pressure.bias = 5.0
    b.faults.ahrs.bias = 0.2
    b.faults.ctd.bias = 0.01
    truth = _truth()
    _run(a, truth, 1)
    _run(b, truth, 1)
    assert b.readings.pressure_dbar - a.readings.pressure_dbar == pytest.approx(5.0, abs=1e-9)
    assert b.readings.heading_rad - a.readings.heading_rad == pytest.approx(0.2, abs=1e-9)
    assert b.readings.ctd_conductivity_s_per_m - a.readings.ctd_conductivity_s_per_m == pytest.approx(0.01)
    assert b.readings.ctd_temperature_c == a.readings.ctd_temperature_c


def test_fault_noise_scale_multiplies_noise() -> None:
    a, b = SensorSuite(seed=8), SensorSuite(seed=8)
    b.faults.pressure.noise_scale = 10.0
    truth = _truth()
    ea = _many(a, truth, SENSOR_PRESSURE, 200, ("pressure_dbar",))[:, 0] - 151.0
    eb = _many(b, truth, SENSOR_PRESSURE, 200, ("pressure_dbar",))[:, 0] - 151.0
    np.testing.assert_allclose(eb, 10.0 * ea, rtol=1e-9, atol=1e-9)


def _readings_tuple(r: SensorReadings) -> tuple[object, ...]:
    return tuple(getattr(r, k) for k in READING_FIELDS)


def test_determinism_and_independent_streams() -> None:
    truth = _truth()
    runs = []
    for seed in (9, 9, 10):
        suite = SensorSuite(seed=seed)
        _run(suite, truth, 45)
        runs.append(_readings_tuple(suite.readings))
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]
    # re-rating the AHRS does not change the pressure sensor's noise
    a, b = SensorSuite(seed=9), SensorSuite(SensorConfig(ahrs_rate_hz=2.0), seed=9)
    _run(a, truth, 45)
    _run(b, truth, 45)
    assert a.readings.pressure_dbar == b.readings.pressure_dbar
    assert a.readings.ctd_temperature_c == b.readings.ctd_temperature_c


def test_update_allocation_free() -> None:
    suite = SensorSuite(seed=11)
    truth = _truth()
    truth.at_surface = True
    times = [k * DT_S for k in range(30_000)]
    gc.collect()  # empties the float free list; warm up after it so refilling it is not counted
    gc.disable()
    try:
        for t in times[:20_000]:  # warm-up, crossing several noise-block refills
            truth.t_s = t
            suite.update(truth)
        before = sys.getallocatedblocks()
        for t in times[20_000:]:
            truth.t_s = t
            suite.update(truth)
        after = sys.getallocatedblocks()
    finally:
        gc.enable()
    assert abs(after - before) <= 5


def test_bad_config_and_unknown_fault_target() -> None:
    with pytest.raises(ConfigError) as err:
        SensorConfig(ctd_rate_hz=0.0)
    assert err.value.field == "ctd_rate_hz"
    with pytest.raises(ConfigError):
        SensorConfig(gps_noise_m=-1.0)
    with pytest.raises(ConfigError) as err:
        SensorConfig.from_mapping({"ctd_rate": 1.0}, source="m.toml")
    assert err.value.source == "m.toml"
    with pytest.raises(ConfigError):
        SensorSuite().faults.get("sonar")
    assert set(SENSOR_NAMES) == {"pressure", "ahrs", "ctd", "gps", "leak", "power", "actuators"}
    assert SENSOR_LEAK | SENSOR_POWER == 0b110000

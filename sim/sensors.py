"""The vehicle's sensors: rates, seeded noise, biases and fault hooks, read from the plant's :class:`Truth`.

Call :meth:`SensorSuite.update` after every plant step. Each sensor samples at its own rate on the grid
t = k / rate_hz of the plant's simulated time (k counted as an integer, so float drift in ``truth.t_s`` never
skips or doubles a sample); ``update`` returns a bitmask of the sensors with a fresh sample. The readings are
a slotted object of plain floats/bools/ints, each sensor with the time of its last sample (``-1.0`` = never).

Noise: every sensor draws from its own stream ``default_rng(SeedSequence(seed, spawn_key=(index,)))`` so
adding, removing or re-rating one sensor never changes another's noise. Streams are drawn in blocks of 4096
normals into a preallocated buffer and read as Python floats; ``update`` allocates nothing in steady state.

Faults (:attr:`SensorSuite.faults`, the HIL's fault-injection hooks), per sensor:
``dropout`` (no samples at all), ``stuck`` (samples keep coming, values frozen at the last ones),
``bias`` (added to the sensor's primary channel, see :data:`PRIMARY_CHANNEL`) and ``noise_scale``
(multiplies every noise standard deviation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from duv_native.slots import slot_names
from sim.truth import Truth
from userinput.errors import ConfigError

SENSOR_PRESSURE = 1 << 0
SENSOR_AHRS = 1 << 1
SENSOR_CTD = 1 << 2
SENSOR_GPS = 1 << 3
SENSOR_LEAK = 1 << 4
SENSOR_POWER = 1 << 5
SENSOR_ACTUATORS = 1 << 6

#: Sensor names in bit order; the index is also the noise stream's spawn key (never reorder, only append).
SENSOR_NAMES: tuple[str, ...] = ("pressure", "ahrs", "ctd", "gps", "leak", "power", "actuators")

#: The reading a fault's ``bias`` is added to, per sensor (in that reading's unit; GPS: metres north).
PRIMARY_CHANNEL: dict[str, str] = {
    "pressure": "pressure_dbar",
    "ahrs": "heading_rad",
    "ctd": "ctd_conductivity_s_per_m",
    "gps": "gps_lat_deg (bias in metres north)",
    "leak": "(none: leak is a switch; use stuck/dropout)",
    "power": "battery_voltage_v",
    "actuators": "fb_m_b_kg",
}

EARTH_RADIUS_M = 6_371_000.0  # spherical Earth for the local tangent-plane GPS conversion
_NOISE_BLOCK = 4096
_K_EPS = 1e-6  # fraction of a sample period forgiven for float drift in t_s
_SOURCE = "SensorConfig"


#: The non-float readings and their initial values.
_READING_ZERO: dict[str, bool | int] = {
    "gps_fix": False,
    "leak": False,
    "fb_drop_weight_released": False,
    "gps_sats": 0,
}


class SensorReadings:
    """Latest measured values (SI units, angles in radians) and per-sensor sample times ``t_*_s``."""

    __slots__ = (
        "pressure_dbar",
        "t_pressure_s",
        # AHRS: Euler angles (ZYX; heading in (-pi, pi]), quaternion body->inertial (w, x, y, z), body rates
        "roll_rad",
        "pitch_rad",
        "heading_rad",
        "q0",
        "q1",
        "q2",
        "q3",
        "p_rps",
        "q_rps",
        "r_rps",
        "t_ahrs_s",
        "ctd_conductivity_s_per_m",
        "ctd_temperature_c",
        "ctd_pressure_dbar",
        "t_ctd_s",
        "gps_lat_deg",
        "gps_lon_deg",
        "gps_fix",
        "gps_sats",
        "t_gps_s",
        "leak",
        "t_leak_s",
        "battery_voltage_v",
        "battery_current_a",
        "battery_energy_wh",
        "t_power_s",
        "fb_m_b_kg",
        "fb_oil_volume_m3",
        "fb_r_mrx_m",
        "fb_gamma_rad",
        "fb_drop_weight_released",
        "t_fb_s",
    )

    # Declared for type checkers (filled in __init__).
    pressure_dbar: float
    t_pressure_s: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    q0: float
    q1: float
    q2: float
    q3: float
    p_rps: float
    q_rps: float
    r_rps: float
    t_ahrs_s: float
    ctd_conductivity_s_per_m: float
    ctd_temperature_c: float
    ctd_pressure_dbar: float
    t_ctd_s: float
    gps_lat_deg: float
    gps_lon_deg: float
    gps_fix: bool
    gps_sats: int
    t_gps_s: float
    leak: bool
    t_leak_s: float
    battery_voltage_v: float
    battery_current_a: float
    battery_energy_wh: float
    t_power_s: float
    fb_m_b_kg: float
    fb_oil_volume_m3: float
    fb_r_mrx_m: float
    fb_gamma_rad: float
    fb_drop_weight_released: bool
    t_fb_s: float

    def __init__(self) -> None:
        # Each slot a value of its declared type (compiled, a bool slot rejects 0: docs/architecture.md).
        for name in slot_names(SensorReadings):
            setattr(self, name, -1.0 if name.startswith("t_") else _READING_ZERO.get(name, 0.0))
        self.q0 = 1.0
        self.gps_fix = False
        self.gps_sats = 0
        self.leak = False
        self.fb_drop_weight_released = False


#: SensorReadings' field names, in slot order (for callers that iterate them).
READING_FIELDS: tuple[str, ...] = slot_names(SensorReadings)


class SensorFault:
    """Fault state of one sensor; mutate freely between updates (the HIL's injection hooks)."""

    __slots__ = ("stuck", "bias", "noise_scale", "dropout")

    def __init__(self) -> None:
        self.stuck = False
        self.bias = 0.0
        self.noise_scale = 1.0
        self.dropout = False

    def clear(self) -> None:
        """Back to healthy."""
        self.stuck = False
        self.bias = 0.0
        self.noise_scale = 1.0
        self.dropout = False

    @property
    def active(self) -> bool:
        """True when any fault is set."""
        return self.stuck or self.dropout or self.bias != 0.0 or self.noise_scale != 1.0


class SensorFaults:
    """One :class:`SensorFault` per sensor, by name (``faults.ctd.stuck = True``) or by :meth:`get`."""

    __slots__ = SENSOR_NAMES

    pressure: SensorFault
    ahrs: SensorFault
    ctd: SensorFault
    gps: SensorFault
    leak: SensorFault
    power: SensorFault
    actuators: SensorFault

    def __init__(self) -> None:
        for name in SENSOR_NAMES:
            setattr(self, name, SensorFault())

    def get(self, name: str) -> SensorFault:
        """The fault state of sensor ``name`` (one of :data:`SENSOR_NAMES`); ConfigError otherwise."""
        if name not in SENSOR_NAMES:
            raise ConfigError("fault", "sensor", f"must be one of {', '.join(SENSOR_NAMES)} (got {name!r})")
        fault: SensorFault = getattr(self, name)
        return fault

    def clear(self) -> None:
        """Clear every sensor's faults."""
        for name in SENSOR_NAMES:
            self.get(name).clear()


def _check(name: str, value: object, lo: float, hi: float, unit: str) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and lo <= value <= hi
    if not ok:
        raise ConfigError(_SOURCE, name, f"must be a number in [{lo:g}, {hi:g}] {unit} (got {value!r})")


@dataclass(frozen=True)
class SensorConfig:
    """Rates [Hz], noise standard deviations and fixed biases (SI units, radians), GPS origin. Validated.

    Defaults: pressure 10 Hz, 0.01 % of a 6000 dbar full scale; AHRS 10 Hz, 0.2 deg attitude, 1 deg heading;
    CTD 0.5 Hz with Sea-Bird SBE 49 FastCAT-like accuracy (T 0.002 deg C, C 0.0003 S/m, p 0.1 dbar);
    GPS 1 Hz at the surface, 3 m per axis; leak and power 1 Hz; actuator feedback 10 Hz.
    """

    pressure_rate_hz: float = 10.0
    pressure_full_scale_dbar: float = 6000.0
    pressure_noise_fs_fraction: float = 1e-4
    pressure_bias_dbar: float = 0.0
    ahrs_rate_hz: float = 10.0
    ahrs_attitude_noise_rad: float = math.radians(0.2)  # tilt about each horizontal axis
    ahrs_heading_noise_rad: float = math.radians(1.0)  # about the vertical
    ahrs_heading_bias_rad: float = 0.0
    ahrs_rate_noise_rps: float = 0.002
    ahrs_rate_bias_rps: float = 0.0  # gyro bias, same on each axis
    ctd_rate_hz: float = 0.5
    ctd_conductivity_noise_s_per_m: float = 0.0003
    ctd_temperature_noise_c: float = 0.002
    ctd_pressure_noise_dbar: float = 0.1
    ctd_conductivity_bias_s_per_m: float = 0.0
    ctd_temperature_bias_c: float = 0.0
    ctd_pressure_bias_dbar: float = 0.0
    gps_rate_hz: float = 1.0
    gps_origin_lat_deg: float = 18.0
    gps_origin_lon_deg: float = 116.0
    gps_noise_m: float = 3.0
    gps_time_to_fix_s: float = 0.0  # after surfacing, before the first fix
    leak_rate_hz: float = 1.0
    power_rate_hz: float = 1.0
    power_voltage_noise_v: float = 0.01
    power_current_noise_a: float = 0.005
    power_energy_noise_wh: float = 0.01
    actuators_rate_hz: float = 10.0
    fb_m_b_noise_kg: float = 0.002
    fb_oil_volume_noise_m3: float = 2e-6
    fb_r_mrx_noise_m: float = 0.0002
    fb_gamma_noise_rad: float = 0.002

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_rate_hz"):
                _check(f.name, value, 0.001, 1000.0, "Hz")
            elif f.name == "gps_origin_lat_deg":
                _check(f.name, value, -80.0, 80.0, "deg")
            elif f.name == "gps_origin_lon_deg":
                _check(f.name, value, -180.0, 360.0, "deg")
            elif f.name == "pressure_full_scale_dbar":
                _check(f.name, value, 10.0, 20_000.0, "dbar")
            elif f.name == "pressure_noise_fs_fraction":
                _check(f.name, value, 0.0, 0.01, "(fraction of full scale)")
            elif f.name == "gps_time_to_fix_s":
                _check(f.name, value, 0.0, 3600.0, "s")
            elif "_noise_" in f.name:
                _check(f.name, value, 0.0, 1000.0, "(standard deviation, the field's unit)")
            else:  # biases
                _check(f.name, value, -1000.0, 1000.0, "(the field's unit)")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = _SOURCE) -> SensorConfig:
        """Build from a parsed file section; unknown keys and bad values raise ConfigError(source, ...)."""
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise ConfigError(
                    source, str(key), f"unknown sensor key; allowed: {', '.join(sorted(known))}"
                )
        try:
            return cls(**dict(data))
        except ConfigError as err:
            raise ConfigError(source, err.field, err.allowed) from None


class _Noise:
    """A standard-normal stream drawn in preallocated blocks; :meth:`next` returns a plain float."""

    __slots__ = ("_rng", "_buf", "_vals", "_i")

    def __init__(self, seed: int, key: int) -> None:
        self._rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(key,)))
        self._buf = np.empty(_NOISE_BLOCK)
        self._vals: list[float] = []
        self._i = _NOISE_BLOCK

    def next(self) -> float:
        i = self._i
        if i >= _NOISE_BLOCK:
            self._rng.standard_normal(out=self._buf)
            self._vals = self._buf.tolist()
            i = 0
        self._i = i + 1
        return self._vals[i]


class SensorSuite:
    """All sensors of the vehicle. ``readings`` holds the latest samples; ``faults`` the injection hooks."""

    def __init__(self, config: SensorConfig | None = None, seed: int = 0) -> None:
        cfg = config if config is not None else SensorConfig()
        self.config = cfg
        self.readings = SensorReadings()
        self.faults = SensorFaults()
        self._noise = [_Noise(seed, k) for k in range(len(SENSOR_NAMES))]
        self._rates_hz = [
            float(cfg.pressure_rate_hz),
            float(cfg.ahrs_rate_hz),
            float(cfg.ctd_rate_hz),
            float(cfg.gps_rate_hz),
            float(cfg.leak_rate_hz),
            float(cfg.power_rate_hz),
            float(cfg.actuators_rate_hz),
        ]
        self._next_k = [0] * len(SENSOR_NAMES)
        self._next_due_s = -math.inf
        self._surfaced_at_s = -1.0  # time the vehicle last came to the surface; -1 while submerged
        self._lat0 = float(cfg.gps_origin_lat_deg)
        self._lon0 = float(cfg.gps_origin_lon_deg)
        self._deg_per_m_n = math.degrees(1.0 / EARTH_RADIUS_M)
        self._deg_per_m_e = math.degrees(1.0 / (EARTH_RADIUS_M * math.cos(math.radians(self._lat0))))
        self.sample_counts = [0] * len(SENSOR_NAMES)  # fresh samples delivered per sensor (diagnostics)

    def _due(self, index: int, t_s: float) -> bool:
        """True once per grid instant k / rate_hz reached; robust to float drift in ``t_s``."""
        k = int(t_s * self._rates_hz[index] + _K_EPS)
        if k < self._next_k[index]:
            return False
        self._next_k[index] = k + 1
        return True

    def update(self, truth: Truth) -> int:
        """Sample every sensor due at ``truth.t_s``; return the bitmask (SENSOR_*) of fresh samples."""
        t = truth.t_s
        if truth.at_surface:
            if self._surfaced_at_s < 0.0:
                self._surfaced_at_s = t
        else:
            self._surfaced_at_s = -1.0
        if t < self._next_due_s:
            return 0
        faults = self.faults
        mask = 0
        if self._due(0, t) and not faults.pressure.dropout:
            if not faults.pressure.stuck:
                self._sample_pressure(truth)
            self.readings.t_pressure_s = t
            mask |= SENSOR_PRESSURE
        if self._due(1, t) and not faults.ahrs.dropout:
            if not faults.ahrs.stuck:
                self._sample_ahrs(truth)
            self.readings.t_ahrs_s = t
            mask |= SENSOR_AHRS
        if self._due(2, t) and not faults.ctd.dropout:
            if not faults.ctd.stuck:
                self._sample_ctd(truth)
            self.readings.t_ctd_s = t
            mask |= SENSOR_CTD
        # GPS: the antenna only sees satellites at the surface, after the receiver's time to fix.
        if (
            self._due(3, t)
            and not faults.gps.dropout
            and self._surfaced_at_s >= 0.0
            and t - self._surfaced_at_s >= self.config.gps_time_to_fix_s
        ):
            if not faults.gps.stuck:
                self._sample_gps(truth)
            self.readings.t_gps_s = t
            mask |= SENSOR_GPS
        if self._due(4, t) and not faults.leak.dropout:
            if not faults.leak.stuck:
                self.readings.leak = bool(truth.leak)
            self.readings.t_leak_s = t
            mask |= SENSOR_LEAK
        if self._due(5, t) and not faults.power.dropout:
            if not faults.power.stuck:
                self._sample_power(truth)
            self.readings.t_power_s = t
            mask |= SENSOR_POWER
        if self._due(6, t) and not faults.actuators.dropout:
            if not faults.actuators.stuck:
                self._sample_actuators(truth)
            self.readings.t_fb_s = t
            mask |= SENSOR_ACTUATORS
        # Earliest next grid instant over all sensors: steps before it return at the first check above.
        next_due = math.inf
        rates = self._rates_hz
        next_k = self._next_k
        for i in range(len(rates)):
            due = (next_k[i] - 2.0 * _K_EPS) / rates[i]
            if due < next_due:
                next_due = due
        self._next_due_s = next_due
        counts = self.sample_counts
        for i in range(len(counts)):
            if mask & (1 << i):
                counts[i] += 1
        return mask

    # ----------------------------------------------------------------------------------------------------
    def _sample_pressure(self, truth: Truth) -> None:
        cfg = self.config
        f = self.faults.pressure
        sigma = cfg.pressure_noise_fs_fraction * cfg.pressure_full_scale_dbar * f.noise_scale
        noise = self._noise[0].next()
        self.readings.pressure_dbar = truth.pressure_dbar + cfg.pressure_bias_dbar + f.bias + sigma * noise

    def _sample_ahrs(self, truth: Truth) -> None:
        cfg = self.config
        f = self.faults.ahrs
        n = self._noise[1]
        scale = f.noise_scale
        # Error as rotations in the inertial frame: a tilt about north/east, then a turn about down, so that
        # heading noise and bias add to the heading exactly. Half-angles below.
        ex = 0.5 * cfg.ahrs_attitude_noise_rad * scale * n.next()
        ey = 0.5 * cfg.ahrs_attitude_noise_rad * scale * n.next()
        ez = 0.5 * (cfg.ahrs_heading_noise_rad * scale * n.next() + cfg.ahrs_heading_bias_rad + f.bias)
        half = math.sqrt(ex * ex + ey * ey)
        k = math.sin(half) / half if half > 1e-12 else 1.0
        tw, tx, ty = math.cos(half), ex * k, ey * k
        cz, sz = math.cos(ez), math.sin(ez)
        dw, dx, dy, dz = cz * tw, cz * tx - sz * ty, cz * ty + sz * tx, sz * tw
        aw, ax, ay, az = truth.q0, truth.q1, truth.q2, truth.q3
        # q_meas = dq (x) q_true (Hamilton product): rotates the attitude in the inertial frame.
        w = dw * aw - dx * ax - dy * ay - dz * az
        x = dw * ax + dx * aw + dy * az - dz * ay
        y = dw * ay - dx * az + dy * aw + dz * ax
        z = dw * az + dx * ay - dy * ax + dz * aw
        norm = math.sqrt(w * w + x * x + y * y + z * z)
        if norm > 0.0:
            w, x, y, z = w / norm, x / norm, y / norm, z / norm
        r = self.readings
        r.q0, r.q1, r.q2, r.q3 = w, x, y, z
        r.roll_rad = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        s = 2.0 * (w * y - z * x)
        r.pitch_rad = math.asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
        r.heading_rad = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        sigma = cfg.ahrs_rate_noise_rps * scale
        bias = cfg.ahrs_rate_bias_rps
        r.p_rps = truth.p_rps + bias + sigma * n.next()
        r.q_rps = truth.q_rps + bias + sigma * n.next()
        r.r_rps = truth.r_rps + bias + sigma * n.next()

    def _sample_ctd(self, truth: Truth) -> None:
        cfg = self.config
        f = self.faults.ctd
        n = self._noise[2]
        scale = f.noise_scale
        r = self.readings
        r.ctd_conductivity_s_per_m = (
            truth.conductivity_s_per_m
            + cfg.ctd_conductivity_bias_s_per_m
            + f.bias
            + cfg.ctd_conductivity_noise_s_per_m * scale * n.next()
        )
        r.ctd_temperature_c = (
            truth.temperature_c + cfg.ctd_temperature_bias_c + cfg.ctd_temperature_noise_c * scale * n.next()
        )
        r.ctd_pressure_dbar = (
            truth.pressure_dbar + cfg.ctd_pressure_bias_dbar + cfg.ctd_pressure_noise_dbar * scale * n.next()
        )

    def _sample_gps(self, truth: Truth) -> None:
        f = self.faults.gps
        n = self._noise[3]
        sigma = self.config.gps_noise_m * f.noise_scale
        north_m = truth.x_m + f.bias + sigma * n.next()
        east_m = truth.y_m + sigma * n.next()
        r = self.readings
        r.gps_lat_deg = self._lat0 + north_m * self._deg_per_m_n
        r.gps_lon_deg = self._lon0 + east_m * self._deg_per_m_e
        r.gps_fix = True
        sats = round(10.0 + 1.5 * n.next())
        r.gps_sats = 4 if sats < 4 else (14 if sats > 14 else sats)

    def _sample_power(self, truth: Truth) -> None:
        cfg = self.config
        f = self.faults.power
        n = self._noise[5]
        scale = f.noise_scale
        r = self.readings
        r.battery_voltage_v = truth.battery_voltage_v + f.bias + cfg.power_voltage_noise_v * scale * n.next()
        r.battery_current_a = truth.battery_current_a + cfg.power_current_noise_a * scale * n.next()
        r.battery_energy_wh = truth.battery_energy_wh + cfg.power_energy_noise_wh * scale * n.next()

    def _sample_actuators(self, truth: Truth) -> None:
        cfg = self.config
        f = self.faults.actuators
        n = self._noise[6]
        scale = f.noise_scale
        r = self.readings
        r.fb_m_b_kg = truth.m_b_kg + f.bias + cfg.fb_m_b_noise_kg * scale * n.next()
        r.fb_oil_volume_m3 = truth.oil_volume_m3 + cfg.fb_oil_volume_noise_m3 * scale * n.next()
        r.fb_r_mrx_m = truth.r_mrx_m + cfg.fb_r_mrx_noise_m * scale * n.next()
        r.fb_gamma_rad = truth.gamma_rad + cfg.fb_gamma_noise_rad * scale * n.next()
        r.fb_drop_weight_released = bool(truth.drop_weight_released)

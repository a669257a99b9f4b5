"""Open-loop runs: fixed actuator settings, no controller; final and steady-state flight figures.

Used by ``duv sim open-loop`` and by the tests that check the plant against statics and the
glide polar. The vehicle starts at rest, level (pitch = roll = 0), at ``start_depth_m``, with its actuators
already at the requested settings; "at rest" means drifting with the water (zero speed through the water).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

from sim.parameters import VehicleParams
from sim.plant import DEFAULT_DT_S, InitialCondition, OceanLike, Plant
from userinput.errors import ConfigError

START_DEPTH_M = 5.0
MAX_DURATION_S = 1.0e6


@dataclass(frozen=True)
class FlightFigures:
    """Flight figures at one instant or averaged over a window (angles in degrees, + down for the path)."""

    depth_m: float
    horizontal_speed_mps: float
    vertical_speed_mps: float  # + descending
    speed_through_water_mps: float
    pitch_deg: float
    roll_deg: float
    heading_deg: float
    heading_rate_deg_s: float
    glide_path_deg: float  # atan2(vertical, horizontal) speed: + descending
    alpha_deg: float
    net_mass_kg: float


@dataclass(frozen=True)
class OpenLoopResult:
    """Final figures, steady-state figures (mean over the last ``window_s``) and whether it looks steady."""

    duration_s: float
    window_s: float
    final: FlightFigures
    steady: FlightFigures
    steady_reached: bool

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary."""
        return asdict(self)


def validate_settings(
    params: VehicleParams, m_b_kg: float, gamma_deg: float, r_mrx_m: float, duration_s: float
) -> None:
    """Reject out-of-range open-loop settings with a ConfigError naming the option."""
    mp = params.mass
    if not (math.isfinite(m_b_kg) and mp.m_b_min <= m_b_kg <= mp.m_b_max):
        raise ConfigError("--mb", "mb", f"must be in [{mp.m_b_min:g}, {mp.m_b_max:g}] kg (got {m_b_kg:g})")
    if not (math.isfinite(r_mrx_m) and mp.r_mrx_min <= r_mrx_m <= mp.r_mrx_max):
        raise ConfigError(
            "--rmrx",
            "rmrx",
            f"must be in [{mp.r_mrx_min:g}, {mp.r_mrx_max:g}] m from the trim (got {r_mrx_m:g})",
        )
    if not (math.isfinite(gamma_deg) and -360.0 <= gamma_deg <= 360.0):
        raise ConfigError("--gamma", "gamma", f"must be in [-360, 360] deg (got {gamma_deg:g})")
    if not (math.isfinite(duration_s) and 0.0 < duration_s <= MAX_DURATION_S):
        raise ConfigError(
            "--duration", "duration", f"must be in (0, {MAX_DURATION_S:g}] s (got {duration_s:g})"
        )


def run_open_loop(
    params: VehicleParams,
    *,
    m_b_kg: float,
    gamma_deg: float,
    r_mrx_m: float,
    duration_s: float,
    dt_s: float = DEFAULT_DT_S,
    ocean: OceanLike | None = None,
    start_depth_m: float = START_DEPTH_M,
    progress: Callable[[float, float], None] | None = None,
) -> OpenLoopResult:
    """Fly with fixed settings for ``duration_s``; ``progress(t_s, depth_m)`` is called every 600 s."""
    validate_settings(params, m_b_kg, gamma_deg, r_mrx_m, duration_s)
    ic = InitialCondition(
        depth_m=start_depth_m,
        roll_rad=0.0,
        pitch_rad=0.0,
        m_b_kg=m_b_kg,
        r_mrx_m=r_mrx_m,
        gamma_rad=math.radians(gamma_deg),
        at_rest_in_water=True,
    )
    plant = Plant(params, ocean, dt_s=dt_s, initial=ic)
    n_steps = max(1, round(duration_s / dt_s))
    window_s = min(300.0, 0.2 * n_steps * dt_s)
    n_window = max(1, round(window_s / dt_s))
    start_window = n_steps - n_window
    progress_every = max(1, round(600.0 / dt_s))
    acc = _Accumulator()
    half = _Accumulator()  # first half of the window, for the steadiness check
    for i in range(n_steps):
        plant.step()
        if i >= start_window:
            acc.add(plant)
            if i < start_window + n_window // 2:
                half.add(plant)
        if progress is not None and (i + 1) % progress_every == 0:
            progress(plant.t_s, plant.truth.z_m)
    steady = acc.figures()
    first = half.figures()
    second_sum = acc.minus(half)
    steady_reached = (
        abs(first.vertical_speed_mps - second_sum.vertical_speed_mps)
        < 0.01 + 0.02 * abs(steady.vertical_speed_mps)
        and abs(first.pitch_deg - second_sum.pitch_deg) < 1.0
    )
    return OpenLoopResult(
        duration_s=n_steps * dt_s,
        window_s=n_window * dt_s,
        final=_figures_now(plant),
        steady=steady,
        steady_reached=steady_reached,
    )


def _figures_now(plant: Plant) -> FlightFigures:
    t = plant.truth
    vh = math.hypot(t.vx_mps, t.vy_mps)
    cphi, sphi = math.cos(t.roll_rad), math.sin(t.roll_rad)
    cth = math.cos(t.pitch_rad)
    psi_dot = (t.q_rps * sphi + t.r_rps * cphi) / cth if abs(cth) > 1e-3 else 0.0
    return FlightFigures(
        depth_m=t.z_m,
        horizontal_speed_mps=vh,
        vertical_speed_mps=t.vz_mps,
        speed_through_water_mps=t.speed_through_water_mps,
        pitch_deg=math.degrees(t.pitch_rad),
        roll_deg=math.degrees(t.roll_rad),
        heading_deg=math.degrees(t.heading_rad) % 360.0,
        heading_rate_deg_s=math.degrees(psi_dot),
        glide_path_deg=math.degrees(math.atan2(t.vz_mps, vh)),
        alpha_deg=math.degrees(t.alpha_rad),
        net_mass_kg=t.net_mass_kg,
    )


class _Accumulator:
    """Sums of the figures over a window (heading averaged as a unit vector, rate from the body rates)."""

    def __init__(self) -> None:
        self.n = 0
        self.sums = [0.0] * 11

    def add(self, plant: Plant) -> None:
        f = _figures_now(plant)
        vals = (
            f.depth_m,
            f.horizontal_speed_mps,
            f.vertical_speed_mps,
            f.speed_through_water_mps,
            f.pitch_deg,
            f.roll_deg,
            math.cos(math.radians(f.heading_deg)),
            math.sin(math.radians(f.heading_deg)),
            f.heading_rate_deg_s,
            f.alpha_deg,
            f.net_mass_kg,
        )
        for i, v in enumerate(vals):
            self.sums[i] += v
        self.n += 1

    def minus(self, other: _Accumulator) -> FlightFigures:
        diff = _Accumulator()
        diff.n = self.n - other.n
        diff.sums = [a - b for a, b in zip(self.sums, other.sums, strict=True)]
        return diff.figures()

    def figures(self) -> FlightFigures:
        n = max(1, self.n)
        m = [s / n for s in self.sums]
        vh, vz = m[1], m[2]
        return FlightFigures(
            depth_m=m[0],
            horizontal_speed_mps=vh,
            vertical_speed_mps=vz,
            speed_through_water_mps=m[3],
            pitch_deg=m[4],
            roll_deg=m[5],
            heading_deg=math.degrees(math.atan2(m[7], m[6])) % 360.0,
            heading_rate_deg_s=m[8],
            glide_path_deg=math.degrees(math.atan2(vz, vh)),
            alpha_deg=m[9],
            net_mass_kg=m[10],
        )

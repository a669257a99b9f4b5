"""The simulated DUV: dynamics + actuators + battery + ocean + sensors, advanced in fixed steps.

:class:`Plant` owns simulated time. Each :meth:`Plant.step` moves the actuators towards their targets, draws
their power from the battery, updates the mass properties, integrates the 6-DOF dynamics over ``dt_s``
(RK4) in the water sampled at the vehicle, samples the ocean at the new position, refreshes
:attr:`Plant.truth` and lets the sensors sample it. Nothing is allocated per step.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import atan2, pi, sqrt
from typing import Protocol

from sim.actuators import Battery, BuoyancyEngine, DropWeight, MassRotator, MassShifter
from sim.dynamics import (
    IQ0,
    IQ1,
    IQ2,
    IQ3,
    IX,
    IY,
    IZ,
    N_STATE,
    MassModel,
    RigidBody,
    euler_from_quaternion,
    quaternion_from_euler,
)
from sim.ocean_sample import OceanSample
from sim.parameters import VehicleParams
from sim.truth import Truth
from userinput.errors import ConfigError

LOCKSTEP_PERIOD_S = 0.1
DEFAULT_DT_S = 0.1
PA_PER_DBAR = 1.0e4


class OceanLike(Protocol):
    """What the plant needs of an ocean (sim.ocean.Ocean satisfies it): fill the plant's one
    :class:`sim.ocean_sample.OceanSample` at a point and time."""

    def sample(self, x_m: float, y_m: float, z_m: float, t_s: float, out: OceanSample) -> None: ...


class SensorsLike(Protocol):
    """What the plant needs of a sensor suite (sim.sensors.SensorSuite satisfies it)."""

    def update(self, truth: Truth) -> int: ...


class UniformWater:
    """A still, uniform water column: constant density, temperature and salinity, hydrostatic pressure.

    The reference against which analytic results (drag balance, glide polar) are checked, and the stand-in
    when no ocean is given.
    """

    def __init__(
        self,
        density_kg_m3: float = 1025.0,
        temperature_c: float = 20.0,
        salinity_psu: float = 35.0,
        current_n_mps: float = 0.0,
        current_e_mps: float = 0.0,
    ) -> None:
        self.density_kg_m3 = density_kg_m3
        self.temperature_c = temperature_c
        self.salinity_psu = salinity_psu
        self.current_n_mps = current_n_mps
        self.current_e_mps = current_e_mps

    def sample(self, x_m: float, y_m: float, z_m: float, t_s: float, out: OceanSample) -> None:
        """Fill ``out`` at this point."""
        out.temperature_c = self.temperature_c
        out.salinity_psu = self.salinity_psu
        out.conductivity_s_per_m = 4.29  # ~ S = 35, T = 15 C; not used by the dynamics
        out.pressure_dbar = self.density_kg_m3 * 9.81 * (z_m if z_m > 0.0 else 0.0) / PA_PER_DBAR
        out.density_kg_m3 = self.density_kg_m3
        out.current_n_mps = self.current_n_mps
        out.current_e_mps = self.current_e_mps
        out.current_d_mps = 0.0

    def density(self, x_m: float, y_m: float, z_m: float, t_s: float) -> float:
        """In-situ density [kg/m^3]."""
        return self.density_kg_m3


@dataclass(frozen=True)
class InitialCondition:
    """Where and how the plant starts. ``None`` fields are derived from statics.

    ``depth_m = None``: floating equilibrium at the surface (or just submerged if heavy).
    ``pitch_rad``/``roll_rad = None``: the static balance attitude for the given actuator states.
    """

    x_m: float = 0.0
    y_m: float = 0.0
    depth_m: float | None = None
    roll_rad: float | None = None
    pitch_rad: float | None = None
    heading_rad: float = 0.0
    u_mps: float = 0.0
    v_mps: float = 0.0
    w_mps: float = 0.0
    p_rps: float = 0.0
    q_rps: float = 0.0
    r_rps: float = 0.0
    m_b_kg: float = -0.5  # slightly positive buoyancy
    r_mrx_m: float | None = None  # None: forward end of the travel (vertical nose-down with gamma = pi)
    gamma_rad: float = pi  # eccentric mass up: Argo mode
    battery_energy_wh: float | None = None
    at_rest_in_water: bool = False  # True: start drifting with the current (zero velocity through the water)


def hull_volume_m3(params: VehicleParams, pressure_dbar: float, temperature_c: float) -> float:
    """Displaced hull volume V(p, T) = V_ref (1 - kappa p)(1 + alpha (T - T_ref)) at m_b = 0 [m^3]."""
    h = params.hull
    return (
        h.volume_ref
        * (1.0 - h.compressibility * pressure_dbar * PA_PER_DBAR)
        * (1.0 + h.thermal_expansion * (temperature_c - h.T_ref))
    )


class Plant:
    """The simulated DUV (see module docstring). Units SI, angles radians, z down."""

    def __init__(
        self,
        params: VehicleParams,
        ocean: OceanLike | None = None,
        sensors: SensorsLike | None = None,
        *,
        dt_s: float = DEFAULT_DT_S,
        seed: int = 0,
        initial: InitialCondition | None = None,
        hydrodynamics: bool = True,
    ) -> None:
        if not (dt_s > 0.0):
            raise ConfigError(
                "dt_s", "dt_s", f"must be > 0 s and divide {LOCKSTEP_PERIOD_S} s (got {dt_s:g})"
            )
        n_sub = round(LOCKSTEP_PERIOD_S / dt_s)
        if n_sub < 1 or abs(n_sub * dt_s - LOCKSTEP_PERIOD_S) > 1e-9:
            raise ConfigError(
                "dt_s", "dt_s", f"must divide {LOCKSTEP_PERIOD_S} s, e.g. 0.1, 0.05, 0.02 (got {dt_s:g})"
            )
        self.params = params
        self.dt_s = dt_s
        self.seed = seed
        self.ocean: OceanLike = ocean if ocean is not None else _default_ocean(seed)
        self.sensors = sensors
        self.env = OceanSample()  # the water at the vehicle, refilled by the ocean every step
        ic = initial if initial is not None else InitialCondition()
        mp = params.mass
        self.buoyancy = BuoyancyEngine(
            params.buoyancy_engine, mp.m_b_min, mp.m_b_max, params.hull.rho_oil_conversion, ic.m_b_kg
        )
        r0 = mp.r_mrx_max if ic.r_mrx_m is None else ic.r_mrx_m
        self.shifter = MassShifter(params.shifter, mp.r_mrx_min, mp.r_mrx_max, r0)
        self.rotator = MassRotator(params.rotator, ic.gamma_rad)
        self.drop_weight = DropWeight(params.drop_weight)
        self.battery = Battery(params.battery, ic.battery_energy_wh)
        self.leak = False
        self.leak_rate_kg_per_s = 1.0e-4  # water ingress once ``leak`` is set (HIL fault hook)
        self.leaked_kg = 0.0
        self.mass_model = MassModel(
            m_rb=mp.m_rb,
            r_rb=mp.r_rb,
            I_rb=mp.I_rb,
            m_mr=mp.m_mr,
            R_mr=mp.R_mr,
            I_mr0=mp.I_mr0,
            r_b=mp.r_b,
            M_f=params.added_mass.M_f,
            I_f=params.added_mass.I_f,
        )
        hp = params.hydro
        dp = params.damping
        self.body = RigidBody(
            M_f=params.added_mass.M_f,
            K_D0=hp.K_D0,
            K_D=hp.K_D,
            K_L0=hp.K_L0,
            K_L=hp.K_L,
            K_beta=hp.K_beta,
            K_MR=hp.K_MR,
            K_p=hp.K_p,
            K_M0=hp.K_M0,
            K_M=hp.K_M,
            K_q=hp.K_q,
            K_MY=hp.K_MY,
            K_r=hp.K_r,
            damping_linear=dp.linear,
            damping_angular=dp.angular,
            surface_heave_damping=dp.surface_heave,
            hull_length_m=params.hull.length,
            hull_diameter_m=params.hull.diameter,
            hydrodynamics=hydrodynamics,
        )
        self.t_s = 0.0
        self.steps = 0
        self.x = [0.0] * N_STATE
        self.truth = Truth()
        self._mass_key = (float("nan"), 0.0, 0.0, 0.0, False)
        self._init_state(ic)
        self._refresh_truth()

    # ------------------------------------------------------------------ commands (what the firmware sends)
    def set_targets(self, m_b_kg: float, r_mrx_m: float, gamma_rad: float) -> None:
        """Actuator targets: ballast [kg] (+ heavier), moving-mass position from trim [m], rotation [rad]."""
        self.buoyancy.set_target(m_b_kg)
        self.shifter.set_target(r_mrx_m)
        self.rotator.set_target(gamma_rad)

    def release_drop_weight(self) -> None:
        """Emergency: drop the weight (irreversible)."""
        self.drop_weight.release()

    # ------------------------------------------------------------------ the step
    def step(self) -> int:
        """Advance exactly ``dt_s``; returns the sensors' fresh-sample bitmask (0 without sensors)."""
        dt = self.dt_s
        env = self.env
        self.buoyancy.advance(dt, env.pressure_dbar)
        self.shifter.advance(dt)
        self.rotator.advance(dt)
        self.battery.advance(dt, self.buoyancy.power_w + self.shifter.power_w + self.rotator.power_w)
        if self.leak:
            self.leaked_kg += self.leak_rate_kg_per_s * dt
        self._update_mass()
        body = self.body
        body.set_environment(
            env.density_kg_m3 * hull_volume_m3(self.params, env.pressure_dbar, env.temperature_c),
            env.current_n_mps,
            env.current_e_mps,
            env.current_d_mps,
        )
        body.step(self.x, dt)
        self.steps += 1
        self.t_s = self.steps * dt  # no drift from summing dt
        x = self.x
        z = x[IZ]
        self.ocean.sample(x[IX], x[IY], z if z > 0.0 else 0.0, self.t_s, env)
        self._refresh_truth()
        if self.sensors is not None:
            return self.sensors.update(self.truth)
        return 0

    def run(self, duration_s: float) -> None:
        """Step for ``duration_s`` (rounded to whole steps)."""
        for _ in range(round(duration_s / self.dt_s)):
            self.step()

    # ------------------------------------------------------------------ helpers
    def displaced_mass_kg(self) -> float:
        """m_d of the fully submerged hull at the current sample [kg]."""
        env = self.env
        rho: float = env.density_kg_m3
        return rho * hull_volume_m3(self.params, env.pressure_dbar, env.temperature_c)

    def total_mass_kg(self) -> float:
        """m = m_rb + m_mr + m_b (+ leaked water, - released drop weight) [kg]."""
        m = self.params.m_total_kg + self.buoyancy.m_b_kg + self.leaked_kg
        if self.drop_weight.released:
            m -= self.drop_weight.mass_kg
        return m

    def static_attitude(self) -> tuple[float, float]:
        """(roll, pitch) [rad] of static balance for the current actuator states: c parallel to gravity."""
        self._update_mass()
        b = self.body
        return atan2(b.c2, b.c3), atan2(-b.c1, sqrt(b.c2 * b.c2 + b.c3 * b.c3))

    def _update_mass(self) -> None:
        r = self.shifter.r_mrx_m
        g = self.rotator.gamma_rad
        mb = self.buoyancy.m_b_kg
        released = self.drop_weight.released
        k = self._mass_key
        if k[0] == r and k[1] == g and k[2] == mb and k[3] == self.leaked_kg and k[4] == released:
            return  # unchanged: keep the factored mass matrix
        self._mass_key = (r, g, mb, self.leaked_kg, released)
        dw = self.drop_weight
        self.mass_model.apply(
            self.body,
            self.params.mass.r_mrx_trim + r,
            g,
            mb + self.leaked_kg,  # leaked water settles near the ballast (a small mass; position immaterial)
            -dw.mass_kg if released else 0.0,
            dw.position,
        )

    def _init_state(self, ic: InitialCondition) -> None:
        self._update_mass()
        roll_eq, pitch_eq = self.static_attitude()
        roll = roll_eq if ic.roll_rad is None else ic.roll_rad
        pitch = pitch_eq if ic.pitch_rad is None else ic.pitch_rad
        q = quaternion_from_euler(roll, pitch, ic.heading_rad)
        x = self.x
        x[IX], x[IY] = ic.x_m, ic.y_m
        x[IQ0], x[IQ1], x[IQ2], x[IQ3] = q
        x[7], x[8], x[9] = ic.u_mps, ic.v_mps, ic.w_mps
        x[10], x[11], x[12] = ic.p_rps, ic.q_rps, ic.r_rps
        if ic.depth_m is not None:
            x[IZ] = ic.depth_m
        else:
            x[IZ] = self._floating_depth(q)
        env = self.env
        self.ocean.sample(x[IX], x[IY], max(0.0, x[IZ]), 0.0, env)
        self.body.set_environment(
            self.displaced_mass_kg(), env.current_n_mps, env.current_e_mps, env.current_d_mps
        )
        if ic.at_rest_in_water:
            q0, q1, q2, q3 = q
            cn, ce, cd = env.current_n_mps, env.current_e_mps, env.current_d_mps
            x[7] += (
                (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * cn
                + 2.0 * (q1 * q2 + q0 * q3) * ce
                + 2.0 * (q1 * q3 - q0 * q2) * cd
            )
            x[8] += (
                2.0 * (q1 * q2 - q0 * q3) * cn
                + (1.0 - 2.0 * (q1 * q1 + q3 * q3)) * ce
                + 2.0 * (q2 * q3 + q0 * q1) * cd
            )
            x[9] += (
                2.0 * (q1 * q3 + q0 * q2) * cn
                + 2.0 * (q2 * q3 - q0 * q1) * ce
                + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * cd
            )
        self.body.update_diagnostics(x)

    def _floating_depth(self, q: tuple[float, float, float, float]) -> float:
        """Depth of the CB where buoyancy of the submerged part equals the weight (fixed-point on m_d)."""
        q0, q1, q2, q3 = q
        R31 = 2.0 * (q1 * q3 - q0 * q2)
        b = self.body
        h = b.half_length_m * abs(R31) + b.half_diameter_m * sqrt(max(0.0, 1.0 - R31 * R31))
        z = h
        for _ in range(5):
            self.ocean.sample(0.0, 0.0, max(0.0, z), 0.0, self.env)
            f = min(1.0, self.total_mass_kg() / self.displaced_mass_kg())
            z = f * 2.0 * h - h
        return z

    def _refresh_truth(self) -> None:
        t = self.truth
        x = self.x
        b = self.body
        env = self.env
        q0, q1, q2, q3 = x[IQ0], x[IQ1], x[IQ2], x[IQ3]
        u, v, w = x[7], x[8], x[9]
        t.t_s = self.t_s
        t.x_m, t.y_m, t.z_m = x[IX], x[IY], x[IZ]
        t.q0, t.q1, t.q2, t.q3 = q0, q1, q2, q3
        t.roll_rad, t.pitch_rad, t.heading_rad = euler_from_quaternion(q0, q1, q2, q3)
        t.u_mps, t.v_mps, t.w_mps = u, v, w
        t.p_rps, t.q_rps, t.r_rps = x[10], x[11], x[12]
        t.speed_through_water_mps = b.speed_through_water_mps
        t.vx_mps = (
            (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * u
            + 2.0 * (q1 * q2 - q0 * q3) * v
            + 2.0 * (q1 * q3 + q0 * q2) * w
        )
        t.vy_mps = (
            2.0 * (q1 * q2 + q0 * q3) * u
            + (1.0 - 2.0 * (q1 * q1 + q3 * q3)) * v
            + 2.0 * (q2 * q3 - q0 * q1) * w
        )
        t.vz_mps = (
            2.0 * (q1 * q3 - q0 * q2) * u
            + 2.0 * (q2 * q3 + q0 * q1) * v
            + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * w
        )
        t.r_mrx_m = self.shifter.r_mrx_m
        t.gamma_rad = self.rotator.gamma_rad
        t.m_b_kg = self.buoyancy.m_b_kg
        t.oil_volume_m3 = self.buoyancy.oil_volume_m3
        t.drop_weight_released = self.drop_weight.released
        t.pressure_dbar = env.pressure_dbar
        t.temperature_c = env.temperature_c
        t.salinity_psu = env.salinity_psu
        t.conductivity_s_per_m = env.conductivity_s_per_m
        t.density_kg_m3 = env.density_kg_m3
        t.current_n_mps = env.current_n_mps
        t.current_e_mps = env.current_e_mps
        t.leak = self.leak
        bat = self.battery
        t.battery_energy_wh = bat.energy_wh
        t.battery_voltage_v = bat.voltage_v
        t.battery_current_a = bat.current_a
        t.submerged_fraction = b.submerged_fraction
        t.at_surface = b.submerged_fraction < 1.0
        t.net_mass_kg = self.total_mass_kg() - self.displaced_mass_kg()
        t.alpha_rad = b.alpha_rad
        t.beta_rad = b.beta_rad


def _default_ocean(seed: int) -> OceanLike:
    """The real ocean (sim.ocean) when it exists, else still uniform water."""
    try:
        from sim.ocean import Ocean
    except ModuleNotFoundError as exc:
        if exc.name != "sim.ocean":
            raise
        return UniformWater()
    ocean: OceanLike = Ocean(seed=seed)
    return ocean

"""The DUV's actuators and battery: rate- and range-limited first-order systems tracking a target.

The firmware sends targets over CAN (ballast mass, moving-mass position, rotation angle, drop-weight release);
each actuator approaches its target as ``x_dot = clip((target - x) / tau, rate limits)`` within its range and
draws electric power while it moves. Power flows into :class:`Battery`. Fault hooks for the HIL: ``jam()`` /
``stuck`` (the actuator stops where it is and draws no power), :attr:`Battery.sag_factor`. On a mixed bench
(a real node on the bus, docs/hil.md "Mixed bench") ``external`` is set: the actuator no longer moves by
itself nor draws from the simulated battery, and ``follow(...)`` sets its state from the real node's status
frame.
All state is plain floats; :meth:`advance` allocates nothing.
"""

from __future__ import annotations

from math import pi

from sim.parameters import (
    BatteryParams,
    BuoyancyEngineParams,
    DropWeightParams,
    RotatorParams,
    ShifterParams,
)

PA_PER_DBAR = 1.0e4
TWO_PI = 2.0 * pi


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    a = (angle_rad + pi) % TWO_PI - pi
    return pi if a == -pi else a


class BuoyancyEngine:
    """Oil pump and bleed valve; the state is the ballast mass m_b [kg] (+ = heavier, less oil outside).

    Oil outside (in the external bladder) makes the vehicle lighter: m_b = -rho_conv (V_ext - V_mid).
    Pumping oil out (m_b falling) works against sea pressure: the flow falls linearly from
    ``pump_rate_surface`` at p = 0 to ``pump_rate_rated`` at ``rated_pressure`` and stalls beyond it; the
    electric power is (p + 1 atm) Q / efficiency + overhead, so the energy per litre grows with depth.
    Bleeding oil back (m_b rising) is faster (``bleed_rate``) and costs only the valve power.
    """

    def __init__(
        self,
        params: BuoyancyEngineParams,
        m_b_min_kg: float,
        m_b_max_kg: float,
        rho_conv: float,
        m_b0_kg: float = 0.0,
    ) -> None:
        self.p = params
        self.m_b_min_kg = m_b_min_kg
        self.m_b_max_kg = m_b_max_kg
        self.rho_conv = rho_conv
        self.m_b_kg = min(m_b_max_kg, max(m_b_min_kg, m_b0_kg))
        self.target_m_b_kg = self.m_b_kg
        self.stuck = False
        #: Mixed bench: a real engine's feedback sets m_b (:meth:`follow`); :meth:`advance` moves nothing.
        self.external = False
        self.power_w = 0.0
        self.rate_kg_per_s = 0.0
        self.pumped_volume_m3 = 0.0  # total oil pumped out (odometer)
        self.saturated_steps = 0  # steps at the pump or bleed rate limit (a tracking-quality measure)

    @property
    def oil_volume_m3(self) -> float:
        """Oil in the external bladder [m^3] (0 at m_b_max)."""
        return (self.m_b_max_kg - self.m_b_kg) / self.rho_conv

    def jam(self) -> None:
        """Fault: the pump and valve stop; m_b stays where it is."""
        self.stuck = True

    def follow(self, oil_volume_m3: float) -> None:
        """Mixed bench: the real engine reports ``oil_volume_m3`` outside; m_b follows (clipped)."""
        m_b = self.m_b_max_kg - self.rho_conv * oil_volume_m3
        self.m_b_kg = min(self.m_b_max_kg, max(self.m_b_min_kg, m_b))

    def set_target(self, m_b_kg: float) -> None:
        """Target ballast [kg]; clipped to the range."""
        self.target_m_b_kg = min(self.m_b_max_kg, max(self.m_b_min_kg, m_b_kg))

    def pump_rate_m3_per_s(self, pressure_pa: float) -> float:
        """Pump flow at this sea pressure (linear fall to the rated pressure, stall above)."""
        p = self.p
        if pressure_pa >= p.rated_pressure:
            return 0.0
        frac = max(0.0, pressure_pa) / p.rated_pressure
        return p.pump_rate_surface + (p.pump_rate_rated - p.pump_rate_surface) * frac

    def advance(self, dt_s: float, pressure_dbar: float) -> None:
        """Move m_b towards the target for ``dt_s`` at sea pressure ``pressure_dbar``; sets ``power_w``."""
        self.power_w = 0.0
        self.rate_kg_per_s = 0.0
        if self.stuck or self.external:
            return
        p = self.p
        err = self.target_m_b_kg - self.m_b_kg
        if err == 0.0:
            return
        rate = err / p.time_constant
        wanted = rate
        pressure_pa = pressure_dbar * PA_PER_DBAR
        if rate < 0.0:  # lighter: pump oil out against the sea
            q_max = self.pump_rate_m3_per_s(pressure_pa)
            rate = max(rate, -q_max * self.rho_conv)
            q = -rate / self.rho_conv
            if q > 0.0:
                self.power_w = (max(0.0, pressure_pa) + 1.0e5) * q / p.pump_efficiency + p.pump_overhead_power
            self.pumped_volume_m3 += q * dt_s
        else:  # heavier: open the valve, sea pressure pushes oil back inside
            rate = min(rate, p.bleed_rate * self.rho_conv)
            self.power_w = p.valve_power
        new = self.m_b_kg + rate * dt_s
        # Do not overshoot the target within one step.
        if (rate > 0.0 and new > self.target_m_b_kg) or (rate < 0.0 and new < self.target_m_b_kg):
            new = self.target_m_b_kg
        self.m_b_kg = min(self.m_b_max_kg, max(self.m_b_min_kg, new))
        self.rate_kg_per_s = rate
        if rate != wanted:
            self.saturated_steps += 1


class MassShifter:
    """Moving-mass linear drive; state r_mrx [m] measured from the trim position."""

    def __init__(self, params: ShifterParams, r_min_m: float, r_max_m: float, r0_m: float = 0.0) -> None:
        self.p = params
        self.r_min_m = r_min_m
        self.r_max_m = r_max_m
        self.r_mrx_m = min(r_max_m, max(r_min_m, r0_m))
        self.target_r_mrx_m = self.r_mrx_m
        self.stuck = False
        #: Mixed bench: a real drive's feedback sets r_mrx (:meth:`follow`); :meth:`advance` moves nothing.
        self.external = False
        self.power_w = 0.0
        self.rate_mps = 0.0
        self.saturated_steps = 0  # steps at the rate limit (a tracking-quality measure)

    def jam(self) -> None:
        """Fault: the drive stops where it is."""
        self.stuck = True

    def follow(self, r_mrx_m: float) -> None:
        """Mixed bench: the real drive reports its position [m]; clipped to the travel."""
        self.r_mrx_m = min(self.r_max_m, max(self.r_min_m, r_mrx_m))

    def set_target(self, r_mrx_m: float) -> None:
        """Target position [m]; clipped to the travel."""
        self.target_r_mrx_m = min(self.r_max_m, max(self.r_min_m, r_mrx_m))

    def advance(self, dt_s: float) -> None:
        """Move towards the target for ``dt_s``; sets ``power_w``."""
        self.power_w = 0.0
        self.rate_mps = 0.0
        if self.stuck or self.external:
            return
        err = self.target_r_mrx_m - self.r_mrx_m
        if err == 0.0:
            return
        vmax = self.p.speed_max
        rate = min(vmax, max(-vmax, err / self.p.time_constant))
        step = rate * dt_s
        if abs(step) >= abs(err):
            step = err
        self.r_mrx_m = min(self.r_max_m, max(self.r_min_m, self.r_mrx_m + step))
        self.rate_mps = rate
        if abs(rate) < vmax:
            self.power_w = self.p.power * abs(rate) / vmax
        else:
            self.power_w = self.p.power
            self.saturated_steps += 1


class MassRotator:
    """Eccentric-mass rotation drive; state gamma [rad] in (-pi, pi], continuous, turns the shortest way."""

    def __init__(self, params: RotatorParams, gamma0_rad: float = 0.0) -> None:
        self.p = params
        self.gamma_rad = wrap_pi(gamma0_rad)
        self.target_gamma_rad = self.gamma_rad
        self.stuck = False
        #: Mixed bench: a real drive's feedback sets gamma (:meth:`follow`); :meth:`advance` moves nothing.
        self.external = False
        self.power_w = 0.0
        self.rate_rps = 0.0
        self.saturated_steps = 0  # steps at the rate limit (a tracking-quality measure)

    def jam(self) -> None:
        """Fault: the drive stops where it is."""
        self.stuck = True

    def follow(self, gamma_rad: float) -> None:
        """Mixed bench: the real drive reports its angle [rad] (any value; wrapped)."""
        self.gamma_rad = wrap_pi(gamma_rad)

    def set_target(self, gamma_rad: float) -> None:
        """Target angle [rad] (any value; wrapped)."""
        self.target_gamma_rad = wrap_pi(gamma_rad)

    def advance(self, dt_s: float) -> None:
        """Turn towards the target the shortest way for ``dt_s``; sets ``power_w``."""
        self.power_w = 0.0
        self.rate_rps = 0.0
        if self.stuck or self.external:
            return
        err = wrap_pi(self.target_gamma_rad - self.gamma_rad)
        if err == 0.0:
            return
        wmax = self.p.rate_max
        rate = min(wmax, max(-wmax, err / self.p.time_constant))
        step = rate * dt_s
        if abs(step) >= abs(err):
            step = err
        self.gamma_rad = wrap_pi(self.gamma_rad + step)
        self.rate_rps = rate
        if abs(rate) < wmax:
            self.power_w = self.p.power * abs(rate) / wmax
        else:
            self.power_w = self.p.power
            self.saturated_steps += 1


class DropWeight:
    """Emergency drop weight: once released the vehicle loses ``mass_kg`` at ``position`` (irreversible)."""

    def __init__(self, params: DropWeightParams) -> None:
        self.mass_kg = params.mass
        self.position = params.position
        self.released = False

    def release(self) -> None:
        """Release the weight (idempotent)."""
        self.released = True


class Battery:
    """Energy store: E_dot = -P; voltage = sag * (V_empty + (V_full - V_empty) SoC) - R_int I, I = P / V.

    ``sag_factor`` (1.0 healthy) is the HIL's fault hook for a weak pack. The current uses the previous step's
    voltage, which avoids solving the quadratic P = V I every step (the voltage changes slowly).
    """

    def __init__(self, params: BatteryParams, energy_wh: float | None = None) -> None:
        self.p = params
        self.energy_wh = params.capacity if energy_wh is None else min(params.capacity, max(0.0, energy_wh))
        self.sag_factor = 1.0
        self.current_a = 0.0
        self.power_w = 0.0
        self.voltage_v = self._open_circuit_v()
        self.consumed_wh = 0.0

    @property
    def state_of_charge(self) -> float:
        """Remaining fraction of the capacity, [0, 1]."""
        return self.energy_wh / self.p.capacity

    def _open_circuit_v(self) -> float:
        p = self.p
        return self.sag_factor * (p.v_empty + (p.v_full - p.v_empty) * self.state_of_charge)

    def advance(self, dt_s: float, load_w: float) -> None:
        """Draw ``load_w`` (actuators; the hotel load is added here) for ``dt_s``."""
        power = load_w + self.p.hotel_power
        self.power_w = power
        if self.energy_wh <= 0.0:
            self.energy_wh = 0.0
            self.current_a = 0.0
            self.voltage_v = 0.0
            return
        v_prev = self.voltage_v if self.voltage_v > 1.0 else self._open_circuit_v()
        self.current_a = power / v_prev
        used_wh = power * dt_s / 3600.0
        self.energy_wh = max(0.0, self.energy_wh - used_wh)
        self.consumed_wh += used_wh
        self.voltage_v = max(0.0, self._open_circuit_v() - self.p.r_internal * self.current_a)

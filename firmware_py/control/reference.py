"""Reference filters: turn setpoint steps into smooth references with the derivatives backstepping needs.

A backstepping law of relative degree n needs the reference and n derivatives. A step fed directly would ask
for infinite actuator rates; these critically damped filters (poles at -omega) shape it instead, with the
position error clipped so that the reference rate never exceeds a feasible maximum. Allocation-free floats.
"""

from __future__ import annotations

from .saturation import clamp, wrap_pi


class ThirdOrderReference:
    """y_r with y_r', y_r'', y_r''' tracking a target y_d (with rate y_d') through poles (s + omega)^3.

    ``angle=True`` wraps the position error to [-pi, pi) (heading). With ``omega == 0`` the filter is a pass-
    through: y_r = y_d, y_r' = y_d', higher derivatives zero.
    """

    __slots__ = ("_angle", "_e_max", "_omega", "d1", "d2", "d3", "y")

    def __init__(self, omega_rad_s: float, rate_max: float, angle: bool = False) -> None:
        self._omega = omega_rad_s
        self._angle = angle
        # Steady reference rate under a clipped error E is omega E / 3: clip E so that it equals rate_max.
        self._e_max = 3.0 * rate_max / omega_rad_s if omega_rad_s > 0.0 else 0.0
        self.y = 0.0
        self.d1 = 0.0
        self.d2 = 0.0
        self.d3 = 0.0

    def reset(self, y: float, d1: float = 0.0) -> None:
        """Start at the vehicle's present value and rate (bumpless transfer)."""
        self.y = y
        self.d1 = d1
        self.d2 = 0.0
        self.d3 = 0.0

    def step(self, y_d: float, y_d_dot: float, dt_s: float) -> None:
        """Advance one step towards y_d (semi-implicit Euler: stable for omega * dt << 1)."""
        w = self._omega
        if w <= 0.0:
            self.y = y_d
            self.d1 = y_d_dot
            self.d2 = 0.0
            self.d3 = 0.0
            return
        e = self.y - y_d
        if self._angle:
            e = wrap_pi(e)
        e = clamp(e, -self._e_max, self._e_max)
        self.d3 = -w * w * w * e - 3.0 * w * w * (self.d1 - y_d_dot) - 3.0 * w * self.d2
        self.d2 += self.d3 * dt_s
        self.d1 += self.d2 * dt_s
        self.y += self.d1 * dt_s
        if self._angle:
            self.y = wrap_pi(self.y)


class SecondOrderReference:
    """y_r with y_r', y_r'' tracking y_d through poles (s + omega)^2 (speed); ``omega == 0``: pass-through."""

    __slots__ = ("_omega", "d1", "d2", "y")

    def __init__(self, omega_rad_s: float) -> None:
        self._omega = omega_rad_s
        self.y = 0.0
        self.d1 = 0.0
        self.d2 = 0.0

    def reset(self, y: float, d1: float = 0.0) -> None:
        """Start at the vehicle's present value and rate (bumpless transfer)."""
        self.y = y
        self.d1 = d1
        self.d2 = 0.0

    def step(self, y_d: float, y_d_dot: float, dt_s: float) -> None:
        """Advance one step towards y_d."""
        w = self._omega
        if w <= 0.0:
            self.y = y_d
            self.d1 = y_d_dot
            self.d2 = 0.0
            return
        self.d2 = -w * w * (self.y - y_d) - 2.0 * w * (self.d1 - y_d_dot)
        self.d1 += self.d2 * dt_s
        self.y += self.d1 * dt_s

"""Command filter of command-filtered backstepping: a virtual control made feasible for its actuator.

A backstepping chain needs the derivative of every virtual control. Differentiating the law analytically is
long and, worse, ignores the actuators' limits. The command filter (Farrell, Polycarpou, Sharma and Dong,
"Command filtered backstepping", IEEE TAC 2009) passes the raw virtual control x_c through a critically
damped second-order filter whose output x_f stays within the actuator's range and whose rate x_f' stays
within a rate limit; x_f and x_f' are then exact, feasible quantities the next step of the chain uses:

    x_f'' = 2 zeta omega ( S_R( omega / (2 zeta) (S_M(x_c) - x_f) ) - x_f' )

S_M clamps to [lo, hi] and S_R to [-rate_max, rate_max]. Plain floats, allocation-free.
"""

from __future__ import annotations

from .saturation import clamp


class CommandFilter:
    """Magnitude- and rate-limited second-order filter; ``y`` and ``d1`` are the feasible command and rate."""

    __slots__ = ("_hi", "_k", "_lo", "_omega", "_rate", "d1", "saturated", "y")

    def __init__(self, omega_rad_s: float, lo: float, hi: float, rate_max: float) -> None:
        self._omega = omega_rad_s
        self._k = 2.0 * omega_rad_s  # 2 zeta omega with zeta = 1 (critically damped)
        self._lo = lo
        self._hi = hi
        self._rate = rate_max
        self.y = 0.0
        self.d1 = 0.0
        #: True when the last step's rate or range limit was active (the raw command was not feasible).
        self.saturated = False

    def reset(self, y: float, d1: float = 0.0) -> None:
        """Start at the actuator's present value (bumpless)."""
        self.y = clamp(y, self._lo, self._hi)
        self.d1 = clamp(d1, -self._rate, self._rate)
        self.saturated = False

    def step(self, x_c: float, dt_s: float) -> None:
        """Advance one step towards the raw command ``x_c`` (semi-implicit Euler; omega dt << 1)."""
        xm = clamp(x_c, self._lo, self._hi)
        v = 0.5 * self._omega * (xm - self.y)  # omega / (2 zeta) (x_c - x_f)
        vr = clamp(v, -self._rate, self._rate)
        self.saturated = vr != v or xm != x_c
        self.d1 += self._k * (vr - self.d1) * dt_s
        self.d1 = clamp(self.d1, -self._rate, self._rate)
        y = self.y + self.d1 * dt_s
        if y > self._hi:
            y = self._hi
            self.d1 = 0.0
        elif y < self._lo:
            y = self._lo
            self.d1 = 0.0
        self.y = y


class ActuatorLead:
    """Lead-lag ``(1 + tau s) / (1 + tau_f s)`` on a commanded actuator rate: undoes the actuator's lag.

    The flight software integrates the commanded rate into the actuator's target and the actuator approaches
    its target as a first-order lag ``tau`` (``x' = (target - x) / tau``, then rate-limited), so the position
    moves at ``rate / (1 + tau s)``: at the pitch loop's crossover the lag costs ``atan(omega tau)`` of phase.
    Passing the rate through this lead makes the position move at the asked rate up to ``1 / tau_f``
    (docs/control.md, "Actuator dynamics": the margin it buys). ``tau`` = 0 is a pass-through.
    """

    __slots__ = ("_gain", "_tau_f", "x")

    def __init__(self, tau_s: float, ratio: float) -> None:
        self._tau_f = tau_s * ratio
        self._gain = 1.0 / ratio if tau_s > 0.0 else 1.0
        #: The lag part's state (the low-passed rate).
        self.x = 0.0

    def reset(self, rate: float = 0.0) -> None:
        """Start in steady state at ``rate`` (bumpless)."""
        self.x = rate

    def step(self, rate: float, dt_s: float) -> float:
        """The led rate for this step's commanded ``rate``."""
        if self._tau_f <= 0.0:
            self.x = rate
            return rate
        a = dt_s / (self._tau_f + dt_s)  # backward Euler: stable for any dt
        x = self.x + a * (rate - self.x)
        self.x = x
        return x + self._gain * (rate - x)

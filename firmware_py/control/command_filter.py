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


class ActuatorLagMonitor:
    """In-flight estimate of an actuator's lag from its target and its reported position (issue 30).

    The design assumes ``x' = (target - x) / tau`` while the actuator is off its rate limit. Each step with a
    clear lag (``|target - x|`` above ``floor``) and a reported rate well inside the limit adds to a
    recursive least-squares fit of ``tau`` in ``target - x = tau x'`` with forgetting time ``window_s``.
    :attr:`exceeded` is set once the fit has seen enough motion (``min_excitation``) and the estimate is above
    ``tau_design (1 + margin)``: the lead was designed for a faster actuator, and the pitch loop's margin is
    the nominal one only up to about twice the design lag (docs/control.md, "Actuator dynamics"). Floats only:
    nothing is allocated per step. Not yet wired into the flight software (no event): a check to build on.
    """

    __slots__ = (
        "_den",
        "_floor",
        "_margin",
        "_min_exc",
        "_num",
        "_rate_max",
        "_tau_d",
        "_window",
        "_x_prev",
        "exceeded",
        "tau_s",
    )

    def __init__(
        self,
        tau_design_s: float,
        rate_max: float,
        floor: float,
        margin: float = 0.5,
        window_s: float = 600.0,
        min_excitation: float = 0.0,
    ) -> None:
        self._tau_d = tau_design_s
        self._rate_max = rate_max
        self._floor = floor
        self._margin = margin
        self._window = window_s
        self._min_exc = min_excitation if min_excitation > 0.0 else 100.0 * rate_max * rate_max
        self._num = 0.0
        self._den = 0.0
        self._x_prev = float("nan")
        #: The estimated lag [s] (NaN until the fit has seen enough motion).
        self.tau_s = float("nan")
        #: True once the estimate exceeds the design's lag by the margin.
        self.exceeded = False

    def step(self, target: float, position: float, dt_s: float) -> None:
        """Feed one step's target (sent) and reported position."""
        xp = self._x_prev
        self._x_prev = position
        if xp != xp or dt_s <= 0.0:  # no previous position yet (NaN)
            return
        rate = (position - xp) / dt_s
        err = target - position
        if abs(err) < self._floor or abs(rate) > 0.8 * self._rate_max:
            return  # no lag to see, or rate-limited (the lag model does not hold there)
        f = 1.0 - dt_s / self._window
        self._num = f * self._num + err * rate * dt_s
        self._den = f * self._den + rate * rate * dt_s
        if self._den >= self._min_exc * dt_s and self._den > 0.0:
            self.tau_s = self._num / self._den
            self.exceeded = self.tau_s > self._tau_d * (1.0 + self._margin)

"""An allocation-free PID term: conditional-integration anti-windup, injectable dt (simple-pid style)."""

from __future__ import annotations


class PidTerm:
    """u = kp e + ki I + kd e_dot, I = integral of e; the caller supplies e_dot (a measured rate: no kick)."""

    __slots__ = ("integral", "kd", "ki", "kp")

    def __init__(self, kp: float, ki: float, kd: float) -> None:
        self.kp = kp
        self.ki = ki
        self.kd = kd
        self.integral = 0.0

    def output(self, error: float, error_rate: float) -> float:
        """The term's value for the present integral (call before :meth:`integrate`)."""
        return self.kp * error + self.ki * self.integral + self.kd * error_rate

    def integrate(self, error: float, dt_s: float, saturated_high: bool, saturated_low: bool) -> None:
        """Accumulate ``error`` unless the output is saturated in the direction the error would push it."""
        push = self.ki * error
        if (push > 0.0 and saturated_high) or (push < 0.0 and saturated_low):
            return
        self.integral += error * dt_s

    def preset(self, output: float, error: float = 0.0, error_rate: float = 0.0) -> None:
        """Bumpless transfer: choose the integral so that the term outputs ``output`` now."""
        if self.ki != 0.0:
            self.integral = (output - self.kp * error - self.kd * error_rate) / self.ki
        else:
            self.integral = 0.0

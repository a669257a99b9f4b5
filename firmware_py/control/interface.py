"""The one interface the firmware core calls every controller through (10 Hz, allocation-free)."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from .types import ActuatorRates, NavState, Setpoint


class AttitudeController(Protocol):
    """A controller of y_d = (theta, psi, u) (or, vertical, of the depth rate) through the actuator rates."""

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless transfer on a mode change: start from the vehicle's present state."""

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write saturated rates into ``out``; never allocates, never raises."""


@runtime_checkable
class ReportsBuoyancyOffset(Protocol):
    """A law that estimates the hull's buoyancy offset b (net mass ~ m_b - b)."""

    @property
    def buoyancy_offset_kg(self) -> float:
        """The present estimate [kg]."""


@runtime_checkable
class LearnsBuoyancyOffset(ReportsBuoyancyOffset, Protocol):
    """... and can start its estimate from another law's."""

    def adopt_buoyancy_offset(self, b_kg: float) -> None:
        """Start the estimate at ``b_kg`` (a handover from the law that flew before)."""


@runtime_checkable
class BoundsBallast(Protocol):
    """A law that may hold its ballast target back from an engine slower than the parameters say."""

    @property
    def engine_bound(self) -> bool:
        """True while the law commands less ballast motion than it wants (the engine's achieved rate)."""

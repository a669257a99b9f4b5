"""The controllers: the glide backstepping law, the paper's MIMO law (sympy-derived), a PID baseline, Argo.

All share :class:`AttitudeController` (``reset(nav, rates)``, ``step(nav, sp, dt_s, out)``); see
docs/control.md for the derivation, the gains and the singular-attitude handling.
"""

from __future__ import annotations

from .backstepping import BacksteppingController, SolveMode
from .command_filter import CommandFilter
from .factory import KINDS, make_controller
from .gains import BacksteppingGains, GlideBacksteppingGains, PidGains, VerticalGains
from .glide_backstepping import GlideBacksteppingController
from .interface import AttitudeController
from .model import ActuatorLimits, ControlModel
from .pid import PidController
from .types import ActuatorRates, NavState, Setpoint
from .vertical import VerticalController

__all__ = [
    "KINDS",
    "ActuatorLimits",
    "ActuatorRates",
    "AttitudeController",
    "BacksteppingController",
    "BacksteppingGains",
    "CommandFilter",
    "ControlModel",
    "GlideBacksteppingController",
    "GlideBacksteppingGains",
    "NavState",
    "PidController",
    "PidGains",
    "Setpoint",
    "SolveMode",
    "VerticalController",
    "VerticalGains",
    "make_controller",
]

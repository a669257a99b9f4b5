"""Build a controller by name.

The mission's ``[controller] kind`` (``backstepping``, the default, or ``pid``; ``duv run --controller``
overrides it) selects the glide controller; the vertical (Argo) legs always fly ``vertical``. No firmware
parameter selects it: the choice is part of the mission, fixed for the whole run.
"""

from __future__ import annotations

from userinput.errors import ConfigError

from .backstepping import BacksteppingController
from .gains import BacksteppingGains, GlideBacksteppingGains, PidGains, VerticalGains
from .glide_backstepping import GlideBacksteppingController
from .interface import AttitudeController
from .model import ActuatorLimits, ControlModel
from .pid import PidController
from .vertical import VerticalController

#: Accepted ``kind`` values: ``backstepping`` is the glide law that flies the plant (command-filtered
#: adaptive backstepping, three chains); ``mimo`` the paper's literal 2x2 MIMO law (kept as the reference
#: derivation; it does not fly the full plant, see docs/control.md); ``pid`` the conventional baseline.
KINDS: tuple[str, ...] = ("backstepping", "mimo", "pid", "vertical")

_GAINS: dict[str, type] = {
    "backstepping": GlideBacksteppingGains,
    "mimo": BacksteppingGains,
    "pid": PidGains,
    "vertical": VerticalGains,
}


def make_controller(
    kind: str,
    model: ControlModel | None = None,
    gains: GlideBacksteppingGains | BacksteppingGains | PidGains | VerticalGains | None = None,
    limits: ActuatorLimits | None = None,
) -> AttitudeController:
    """A controller of the given kind; ``gains`` default to the kind's defaults and must match the kind."""
    if kind not in _GAINS:
        raise ConfigError("controller", "kind", f"must be one of {', '.join(KINDS)} (got {kind!r})")
    m = model if model is not None else ControlModel()
    gtype = _GAINS[kind]
    if gains is None:
        gains = gtype()
    if not isinstance(gains, gtype):
        raise ConfigError(
            "controller", "gains", f"kind {kind!r} needs {gtype.__name__} (got {type(gains).__name__})"
        )
    if isinstance(gains, GlideBacksteppingGains):
        return GlideBacksteppingController(m, gains, limits)
    if isinstance(gains, BacksteppingGains):
        return BacksteppingController(m, gains, limits)
    if isinstance(gains, PidGains):
        return PidController(m, gains, limits)
    assert isinstance(gains, VerticalGains)
    return VerticalController(m, gains, limits)

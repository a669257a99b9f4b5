"""The PARAM_* protocol over the flight software's parameter store (index = schema order).

PARAM_REQUEST_LIST answers with every PARAM_VALUE, :data:`PARAMS_PER_SERVICE` per service call;
PARAM_REQUEST_READ by index or name; PARAM_SET goes through ``fw.set_param`` (the schema's range, NaN and inf
refused there) and is answered with the value in force. A reboot-required parameter is refused live with a
STATUSTEXT saying so (PARAM_VALUE then still reports the value in force). A name from the link is echoed in a
STATUSTEXT only after :func:`printable` (control characters and bytes beyond ASCII become ``?``: a ground
station's console must not receive terminal escapes).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Final

import numpy as np

import protocol.mavlink as pm
from firmware_py.core.interface import FlightCore
from firmware_py.core.results import CommandResult
from firmware_py.mavlink.counters import EndpointCounters
from protocol.enums import Severity

_mod = pm.mavlink_module()

#: PARAM_VALUE messages sent per service call while answering PARAM_REQUEST_LIST (paces the burst).
PARAMS_PER_SERVICE: Final[int] = 10

TextFn = Callable[[Severity | int, str], None]


def printable(text: str, limit: int = 16) -> str:
    """``text`` with each character outside printable ASCII (0x20-0x7e) made ``?``, cut to ``limit``."""
    return "".join(c if " " <= c <= "~" else "?" for c in text[:limit])


def float32_as_typed(value: float) -> float:
    """The decimal the operator most likely typed for a float32 on the wire (0.1f -> 0.1, not 0.10000000149).

    Without this a value at a schema bound (e.g. 0.171) arrives just above it and would be refused.
    """
    return float(str(np.float32(value)))


class ParameterService:
    """Answers PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET; ``text`` sends a STATUSTEXT."""

    def __init__(self, fw: FlightCore, mav: Any, counters: EndpointCounters, text: TextFn) -> None:
        self.fw = fw
        self._mav = mav
        self.counters = counters
        self._text = text
        self._defs = tuple(fw.params.defs.values())  # index = schema order (fixed at build time)
        #: Index of the next PARAM_VALUE of a PARAM_REQUEST_LIST answer, -1 idle.
        self.next_index = -1

    def request_list(self) -> None:
        """Start (or restart) sending every parameter."""
        self.next_index = 0

    def _param_value(self, index: int) -> None:
        params = self.fw.params
        d = self._defs[index]
        ptype = _mod.MAV_PARAM_TYPE_INT32 if d.type is int else _mod.MAV_PARAM_TYPE_REAL32
        self._mav.send(
            self._mav.param_value_encode(
                d.name.encode("ascii"), float(params.get(d.name)), int(ptype), len(params.defs), index
            )
        )

    def send_burst(self) -> None:
        """Up to :data:`PARAMS_PER_SERVICE` PARAM_VALUEs of a pending list answer."""
        i = self.next_index
        if i < 0:
            return
        n = len(self.fw.params.defs)
        end = min(n, i + PARAMS_PER_SERVICE)
        for k in range(i, end):
            self._param_value(k)
        self.next_index = -1 if end >= n else end

    def read(self, msg: Any) -> None:
        """PARAM_REQUEST_READ by index (>= 0) or name; unknown ones get a STATUSTEXT."""
        params = self.fw.params
        index = int(msg.param_index)
        if index >= 0:
            if index < len(params.defs):
                self._param_value(index)
            else:
                self._text(Severity.WARNING, f"no parameter index {index}")
            return
        name = str(msg.param_id)
        if name in params.index:
            self._param_value(params.index[name])
        else:
            self._text(Severity.WARNING, f"unknown parameter {printable(name)}")

    def set(self, t_s: float, msg: Any) -> None:
        """PARAM_SET through ``fw.set_param``; answered with the value in force."""
        params = self.fw.params
        name = str(msg.param_id)
        c = self.counters
        if name not in params.index:
            c.params_rejected += 1
            self._text(Severity.WARNING, f"unknown parameter {printable(name)}")
            return
        value = float32_as_typed(float(msg.param_value))
        result = self.fw.set_param(t_s, name, value)
        if result is CommandResult.ACCEPTED:
            c.params_set += 1
        else:
            c.params_rejected += 1
            d = params.defs[name]
            if d.reboot and d.check(value) is CommandResult.ACCEPTED:
                # valid, but read at start-up only (set it in the --params file): say so; the old value stays
                self._text(Severity.WARNING, f"{name}={value:g}: reboot-required, refused")
            else:
                self._text(Severity.WARNING, f"{name}={value:g} rejected: [{d.min:g}, {d.max:g}]")
        self._param_value(params.index[name])  # the value now in force (unchanged when rejected)

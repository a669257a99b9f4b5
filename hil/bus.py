"""Open a python-can bus by name, the way the harness and the node processes take it from the command line.

``virtual`` (or ``virtual:NAME``) is python-can's in-process bus; ``lockstep`` (or ``lockstep:NAME``) is
:class:`~hil.lockstep_bus.LockstepBus`, the same contract without locks or copies for the single-threaded
lockstep (fleet runs use it); ``socketcan:CHANNEL`` is a real SocketCAN interface (``vcan0`` in CI,
``can0`` on a bench). The same node code runs on any of them (transport chosen by name, python-can's way).
"""

from __future__ import annotations

from typing import Any

import can

from hil.lockstep_bus import LockstepBus
from protocol.errors import ConfigError

#: Interfaces the harness accepts. udp_multicast is deliberately absent: it sends to the real network.
SUPPORTED = ("virtual", "lockstep", "socketcan")
#: The in-process ones (every node in this process, in one thread).
IN_PROCESS = ("virtual", "lockstep")


class SharedMessage(can.Message):
    """A frame that is never mutated after it is sent, so receivers may share it instead of deep-copying.

    python-can's virtual bus deep-copies every frame for every receiver (~7 us each here); our nodes build a
    fresh message per send and never touch it again, so the copy buys nothing. Real interfaces ignore this.
    """

    __slots__ = ()

    def __deepcopy__(self, memo: dict[int, Any] | None = None) -> SharedMessage:
        return self


def parse_bus_spec(spec: str, source: str = "--bus") -> tuple[str, str]:
    """Split ``interface[:channel]`` and validate it; returns (interface, channel)."""
    interface, _, channel = spec.partition(":")
    if interface not in SUPPORTED:
        allowed = "must be one of virtual, virtual:NAME, lockstep, lockstep:NAME, socketcan:CHANNEL"
        raise ConfigError(source, spec, f"{allowed} (got '{spec}')")
    if interface == "socketcan" and not channel:
        raise ConfigError(source, spec, "socketcan needs a channel, e.g. socketcan:vcan0")
    return interface, channel or "duv"


def open_bus(spec: str, *, receive_own_messages: bool = False) -> can.BusABC:
    """Open the bus named by ``spec``; a missing SocketCAN interface is a ConfigError, not a traceback."""
    interface, channel = parse_bus_spec(spec)
    try:
        if interface == "lockstep":
            return LockstepBus(channel=channel, receive_own_messages=receive_own_messages)
        if interface == "virtual":
            return can.Bus(
                interface="virtual",
                channel=channel,
                preserve_timestamps=True,
                receive_own_messages=receive_own_messages,
            )
        return can.Bus(interface="socketcan", channel=channel, receive_own_messages=receive_own_messages)
    except (OSError, can.CanError) as exc:
        raise ConfigError("--bus", spec, f"cannot open {interface} channel '{channel}': {exc}") from exc

"""Open a python-can bus by name, the way the harness and the node processes take it from the command line.

``--bus INTERFACE[:CHANNEL][@BITRATE]`` (:mod:`firmware_py.can_bus`): any interface python-can knows
(``socketcan:vcan0`` in CI, ``pcan:PCAN_USBBUS1@500000``, ``slcan:/dev/ttyACM0@500000``, ``kvaser:0``,
``socketcand:can0`` with its host in ``--bus-config``...), with python-can's configuration (``--bus-config
FILE``, ``CAN_INTERFACE``/``CAN_CHANNEL``/``CAN_BITRATE``, ``~/.canrc``) for the rest. Two in-process names
are the harness's own: ``virtual`` (or ``virtual:NAME``) is python-can's in-process bus with the senders'
timestamps kept; ``lockstep`` (or ``lockstep:NAME``) is :class:`~hil.lockstep_bus.LockstepBus`, the same
contract without locks or copies for the single-threaded lockstep (fleet runs use it). ``udp_multicast`` is
refused (it goes to the real network). The same node code runs on any of them (transport chosen by name).
"""

from __future__ import annotations

from typing import Any

import can

from firmware_py.can_bus import BusSpec, open_can_bus, parse_spec
from hil.lockstep_bus import LockstepBus

#: The in-process ones (every node in this process, in one thread).
IN_PROCESS = ("virtual", "lockstep")
#: Names the harness adds to python-can's list.
_OURS = frozenset({"lockstep"})


class SharedMessage(can.Message):
    """A frame that is never mutated after it is sent, so receivers may share it instead of deep-copying.

    python-can's virtual bus deep-copies every frame for every receiver (~7 us each here); our nodes build a
    fresh message per send and never touch it again, so the copy buys nothing. Real interfaces ignore this.
    """

    __slots__ = ()

    def __deepcopy__(self, memo: dict[int, Any] | None = None) -> SharedMessage:
        return self


def parse_bus(spec: str, source: str = "--bus") -> BusSpec:
    """``INTERFACE[:CHANNEL][@BITRATE]`` checked against python-can's interfaces plus ``lockstep``."""
    return parse_spec(spec, source, _OURS)


def parse_bus_spec(spec: str, source: str = "--bus") -> tuple[str, str]:
    """Split and validate ``spec``; returns (interface, channel) (channel ``duv`` when an in-process one has
    none, ``""`` when python-can's configuration is to supply it)."""
    bs = parse_bus(spec, source)
    if bs.interface in IN_PROCESS:
        return bs.interface, bs.channel or "duv"
    return bs.interface, bs.channel


def is_in_process(spec: str | None) -> bool:
    """True for ``virtual``/``lockstep`` (every node in this process); None means python-can's config."""
    return spec is not None and spec.split(":", 1)[0].split("@", 1)[0] in IN_PROCESS


def open_bus(
    spec: str | None, *, receive_own_messages: bool = False, config_file: str | None = None
) -> can.BusABC:
    """Open the bus named by ``spec`` (None: python-can's configuration, with ``config_file``).

    Anything that fails to open is a ConfigError naming the interface, the channel and python-can's reason.
    """
    if spec is None:
        return open_can_bus(None, config_file, receive_own_messages=receive_own_messages)
    bs = parse_bus(spec)
    channel = bs.channel or "duv"
    if bs.interface == "lockstep":
        return LockstepBus(channel=channel, receive_own_messages=receive_own_messages)
    if bs.interface == "virtual":
        return can.Bus(
            interface="virtual",
            channel=channel,
            preserve_timestamps=True,
            receive_own_messages=receive_own_messages,
        )
    return open_can_bus(bs, config_file, receive_own_messages=receive_own_messages)


def open_node_bus_from(spec: str | None, config_file: str | None) -> can.BusABC:
    """:func:`open_bus` as a node process opens its bus: the spec and python-can's configuration file.

    The default of the node runners' ``open_node_bus`` (tests pass their own bus instead)."""
    return open_bus(spec, config_file=config_file)

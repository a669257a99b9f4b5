"""The vehicle's CAN interface, chosen by name: any interface python-can knows, on the bench or on board.

``--bus INTERFACE[:CHANNEL][@BITRATE]`` names it: ``socketcan:can0``, ``pcan:PCAN_USBBUS1@500000``,
``kvaser:0@250000``, ``slcan:/dev/ttyACM0@500000``, ``gs_usb:0``, ``vector:0``, ``socketcand:can0``, ...
The interface list is python-can's own (``can.VALID_INTERFACES``, plugins included), not ours; ``BITRATE`` is
the CAN bit rate [bit/s]. Everything else an interface takes (``host``/``port`` of socketcand,
``tty_baudrate`` of slcan, ``app_name`` of vector, ...) comes from python-can's configuration: ``--bus-config
FILE`` (its INI format, section ``[default]``), its environment variables ``CAN_INTERFACE``, ``CAN_CHANNEL``,
``CAN_BITRATE``, ``CAN_CONFIG`` and its config files (``~/can.conf``, ``~/.canrc``, ``can.ini``). What the
command line names wins over the configuration; with no ``--bus`` at all the configuration alone decides.

``udp_multicast`` is refused: it sends every frame to the real network, which a flight bus must never do.
A failure to open is one line naming the spec, the interface, the channel and the adapter's own reason, e.g.
``--bus kvaser:0: cannot open: interface 'kvaser' channel '0': the vendor library is not installed (...)``
(a :class:`ConfigError`, exit 2): a missing vendor library (python-can's drivers raise NameError, ImportError,
OSError or CanInterfaceNotImplementedError for it), a missing serial port, a missing network interface, a
bitrate the adapter refuses.

This is the one module of the flight software that imports python-can (the CAN driver layer); the core
(:mod:`firmware_py.core.flight`) never does.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Final

import can
import can.util

from userinput.errors import ConfigError

#: Refused, whatever configuration names it, and why.
REFUSED: Final[dict[str, str]] = {
    "udp_multicast": "sends every frame to the real network (IP multicast); use virtual, lockstep or a CAN "
    "interface",
}
#: Interfaces with no default channel in python-can (it would fail later with a less helpful message).
NEEDS_CHANNEL: Final[dict[str, str]] = {
    "socketcan": "socketcan:vcan0",
    "slcan": "slcan:/dev/ttyACM0",
    "serial": "serial:/dev/ttyUSB0",
}
#: What a bus spec looks like (for error messages).
SPEC_FORM: Final[str] = "INTERFACE[:CHANNEL][@BITRATE]"


def known_interfaces() -> frozenset[str]:
    """Every interface name python-can accepts here (its built-ins and installed plugins)."""
    return frozenset(can.VALID_INTERFACES)


@dataclass(frozen=True)
class BusSpec:
    """A parsed ``INTERFACE[:CHANNEL][@BITRATE]``; empty fields are left to python-can's configuration."""

    interface: str = ""
    channel: str = ""
    bitrate: int | None = None
    #: The text it came from (for error messages).
    text: str = ""
    #: Extra keyword arguments for ``can.Bus`` (e.g. ``receive_own_messages``).
    kwargs: dict[str, Any] = field(default_factory=dict)


def parse_spec(text: str, source: str = "--bus", extra: frozenset[str] = frozenset()) -> BusSpec:
    """Split ``INTERFACE[:CHANNEL][@BITRATE]`` and check the interface against python-can's list.

    ``extra``: names a caller adds on top of python-can's (the harness's ``lockstep``). The channel may
    itself contain ``:`` (``slcan:/dev/ttyUSB0``); ``@BITRATE`` is the last ``@`` followed only by digits.
    """
    body, at, rate = text.rpartition("@")
    bitrate: int | None = None
    if at and rate.isdigit():
        bitrate = int(rate)
        if not 1_000 <= bitrate <= 8_000_000:
            raise ConfigError(source, text, f"BITRATE must be in [1000, 8000000] bit/s (got {bitrate})")
    elif at and "/" not in rate:  # "kvaser:0@500k": a bitrate that is not one (a path may hold an '@')
        raise ConfigError(
            source, text, f"must be {SPEC_FORM}: BITRATE is an integer in bit/s, e.g. @500000 (got '{rate}')"
        )
    else:
        body = text
    interface, _, channel = body.partition(":")
    if interface in REFUSED:
        raise ConfigError(source, text, f"{interface} is refused: {REFUSED[interface]}")
    valid = known_interfaces() | extra
    if interface not in valid:
        names = ", ".join(sorted(valid - set(REFUSED)))
        raise ConfigError(
            source,
            text,
            f"must be {SPEC_FORM} with INTERFACE one of python-can's: {names} (got '{interface}')",
        )
    return BusSpec(interface=interface, channel=channel, bitrate=bitrate, text=text)


def resolve(spec: BusSpec | None, config_file: str | None = None, source: str = "--bus") -> dict[str, Any]:
    """The keyword arguments for ``can.Bus``: the spec's fields over python-can's configuration.

    python-can's ``load_config`` merges, first value wins: what we pass, then ``can.rc``, the environment
    (``CAN_INTERFACE``...), then ``config_file`` and its default files.
    """
    given: dict[str, Any] = {}
    if spec is not None:
        given.update(spec.kwargs)
        if spec.interface:
            given["interface"] = spec.interface
        if spec.channel:
            given["channel"] = spec.channel
        if spec.bitrate is not None:
            given["bitrate"] = spec.bitrate
    shown = spec.text if spec is not None and spec.text else (config_file or "python-can configuration")
    if not _configured_interface(given, config_file):
        raise ConfigError(
            source,
            shown,
            f"no interface: give --bus {SPEC_FORM}, --bus-config FILE or set CAN_INTERFACE",
        )
    try:
        cfg: dict[str, Any] = dict(can.util.load_config(path=config_file, config=given))
    except Exception as exc:  # python-can raises several types for a bad file or value; all are bad input
        where = config_file or "python-can configuration"
        raise ConfigError(where, "interface", f"python-can could not read it: {exc}") from None
    interface = cfg.get("interface")
    if interface in REFUSED:
        raise ConfigError(source, shown, f"{interface} is refused: {REFUSED[interface]}")
    if interface in NEEDS_CHANNEL and not cfg.get("channel"):
        raise ConfigError(source, shown, f"{interface} needs a channel, e.g. {NEEDS_CHANNEL[interface]}")
    return cfg


def _configured_interface(given: dict[str, Any], config_file: str | None) -> str:
    """The interface some source names, in python-can's order ("" when none does)."""
    try:
        sources = [given, can.rc, can.util.load_environment_config(), can.util.load_file_config(config_file)]
    except Exception:  # an unreadable file: load_config reports it below
        return "?"
    for src in sources:
        name = src.get("interface") or src.get("bustype")
        if name:
            return str(name)
    return ""


def open_can_bus(
    spec: BusSpec | None, config_file: str | None = None, source: str = "--bus", **kwargs: Any
) -> can.BusABC:
    """Open the bus ``spec`` names (None: python-can's configuration alone); ConfigError when it cannot."""
    if spec is not None and kwargs:
        spec = BusSpec(spec.interface, spec.channel, spec.bitrate, spec.text, {**spec.kwargs, **kwargs})
    elif kwargs:
        spec = BusSpec(kwargs=dict(kwargs))
    cfg = resolve(spec, config_file, source)
    interface = cfg["interface"]
    given = cfg.get("channel")
    # python-can turns a numeric channel into an int: "kvaser:0" has channel 0, which is a channel
    channel = "(none: the driver's default)" if given is None or given == "" else str(given)
    if spec is not None and spec.text:
        where = f"{source} {spec.text}"
    else:
        where = f"--bus-config {config_file}" if config_file else "python-can configuration"
    # drivers log at import ("Kvaser canlib is unavailable."); the outcome is ours to report in one line
    quiet = logging.getLogger("can")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        return can.Bus(**cfg)
    except Exception as exc:  # every driver failure is the user's to fix on the bench: one line, exit 2
        raise open_error(where, interface, channel, adapter_reason(exc)) from None
    finally:
        quiet.setLevel(level)


#: errno values whose OS text alone does not tell a bench engineer what is wrong, and what it means.
_ERRNO_HINTS: Final[dict[int, str]] = {
    97: "this kernel has no SocketCAN (modprobe can; in a container, the host's kernel decides)",
    19: "no such network interface (ip link show; for a test bus: ip link add dev vcan0 type vcan)",
    13: "permission denied (the device's group, e.g. dialout for a serial adapter)",
}


def adapter_reason(exc: BaseException) -> str:
    """The adapter's own reason for a failed open, as one line (python-can's words, plus what they mean).

    python-can's drivers report a missing vendor library in several ways: kvaser leaves its CANlib functions
    undefined (NameError), pcan raises OSError("pcanbasic library not found."), the importers raise
    CanInterfaceNotImplementedError (gs_usb: "No module named 'usb'"; vector: "only supported on Windows").
    """
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, NameError):
        return f"the vendor library is not installed (python-can's driver: {text})"
    if isinstance(exc, ImportError):
        return f"the driver's Python module is missing ({text})"
    errno = getattr(exc, "errno", None)
    if isinstance(errno, int) and errno in _ERRNO_HINTS:
        return f"{text}: {_ERRNO_HINTS[errno]}"
    return text


def open_error(where: str, interface: str, channel: str, reason: str) -> ConfigError:
    """A ConfigError whose one line is ``WHERE: cannot open: interface 'I' channel 'C': REASON``."""
    err = ConfigError(where, f"interface '{interface}' channel '{channel}'", reason)
    # the bench's form, not ConfigError's "field '...'": the spec is what the engineer typed
    err.args = (f"{where}: cannot open: interface '{interface}' channel '{channel}': {err.allowed}",)
    return err

"""``python -m firmware_py``: the flight software executable (also ``duv fsw``).

    python -m firmware_py --mission FILE [--bus INTERFACE[:CHANNEL][@BITRATE]] [--bus-config FILE]
        [--params FILE] [--log-dir DIR] [--mavlink udpout:HOST:PORT|udp:HOST:PORT] [--key KEYFILE]
        [--signing-store FILE] [--reset-signing-store] [--system-id N] [--gcs-system-id N]
        [--clock monotonic|sync] [--duration S] [--arm-at-start auto|operator|mission]

See :mod:`firmware_py.main_loop` and docs/firmware.md ("The executable"). Exit codes: 0 done or stopped by
SIGTERM/SIGINT, 1 the plant never sent SYNC (``--clock sync``), 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import NoReturn

from firmware_py.can_bus import SPEC_FORM, parse_spec
from firmware_py.main_loop import ARM_AT_START, CLOCKS, FswConfig, StopFlag, run
from userinput.errors import ConfigError


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The executable's options (``duv fsw`` registers the same)."""
    p.add_argument("--mission", required=True, help="mission TOML file")
    p.add_argument(
        "--bus",
        default=None,
        metavar=SPEC_FORM,
        help="any python-can interface, e.g. socketcan:can0, pcan:PCAN_USBBUS1@500000, slcan:/dev/ttyACM0; "
        "default: python-can's configuration (CAN_INTERFACE, CAN_CHANNEL, CAN_BITRATE, ~/.canrc)",
    )
    p.add_argument("--bus-config", default=None, metavar="FILE", help="python-can config file (INI)")
    p.add_argument("--params", default=None, metavar="FILE", help="parameters TOML ([params] NAME = value)")
    p.add_argument("--log-dir", default=None, metavar="DIR", help="onboard log directory (onboard.log)")
    p.add_argument(
        "--mavlink",
        default=None,
        metavar="udpout:HOST:PORT|udp:HOST:PORT",
        help="MAVLink endpoint: send to a ground station (udpout) or listen (udp)",
    )
    p.add_argument("--key", default=None, metavar="KEYFILE", help="MAVLink 2 signing key for --mavlink")
    add_signing_store_arguments(p)
    p.add_argument("--system-id", type=int, default=1, help="MAVLink system id (default 1)")
    p.add_argument(
        "--gcs-system-id",
        type=int,
        default=255,
        metavar="N",
        help="the ground station's MAVLink system id: only its accepted frames move the reply address "
        "(default 255)",
    )
    p.add_argument(
        "--clock",
        choices=CLOCKS,
        default="monotonic",
        help="monotonic: tick at 10 Hz on the wall clock (vehicle, bench; default); sync: follow the plant's "
        "SYNC frames (lockstep simulation)",
    )
    p.add_argument("--duration", type=float, default=float("inf"), metavar="S", help="stop after S s")
    p.add_argument(
        "--arm-at-start",
        choices=ARM_AT_START,
        default="mission",
        help="auto: arm once the pre-arm checks pass; operator: boot disarmed and wait for the arm command "
        "(MAV_CMD_COMPONENT_ARM_DISARM); mission: what the file's [arming] at_start says, operator when it "
        "says nothing (default)",
    )


def add_signing_store_arguments(p: argparse.ArgumentParser) -> None:
    """``--signing-store FILE`` and ``--reset-signing-store`` (every entry point that takes ``--key``)."""
    p.add_argument(
        "--signing-store",
        default=None,
        metavar="FILE",
        help="signing timestamps kept across restarts (replay protection); default KEYFILE.sysN.store beside "
        "the key (N: the system id); created when missing, a damaged one refuses to start",
    )
    p.add_argument(
        "--reset-signing-store",
        action="store_true",
        help="start the signing store afresh (deliberately: signed frames captured in the last minute could "
        "then be replayed)",
    )


def config_from_args(args: argparse.Namespace) -> FswConfig:
    """Validate the parsed options into an :class:`FswConfig` (ConfigError on bad input)."""
    return FswConfig(
        mission=args.mission,
        bus=parse_spec(args.bus) if args.bus is not None else None,
        bus_config=args.bus_config,
        params=args.params,
        log_dir=args.log_dir,
        mavlink=args.mavlink,
        key=args.key,
        system_id=args.system_id,
        signing_store=args.signing_store,
        reset_signing_store=args.reset_signing_store,
        gcs_system_id=args.gcs_system_id,
        clock=args.clock,
        duration_s=args.duration,
        arm_at_start=args.arm_at_start,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Parse, install the SIGTERM/SIGINT handler (blocking them: :class:`StopFlag`), run, restore it."""
    parser = _OneLineParser(prog="python -m firmware_py", description="DUV flight software")
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        cfg = config_from_args(args)
        stop = StopFlag()
        stop.install()
        try:
            return run(cfg, stop)
        finally:
            stop.uninstall()
    except ConfigError as exc:
        print(f"firmware_py: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

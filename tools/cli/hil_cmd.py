"""``duv hil plant|firmware|safety --bus INTERFACE[:CHANNEL][@BITRATE]``: one HIL node per OS process.

``duv run MISSION --bus socketcan:vcan0`` starts the firmware and safety processes itself and runs the plant;
these subcommands start them one by one (e.g. the firmware against a bench bus, the plant elsewhere). The
firmware node is the flight executable's loop (``python -m firmware_py``, :mod:`firmware_py.main_loop`).
Without ``--bus``, python-can's configuration names the bus (``--bus-config``, ``CAN_INTERFACE``...).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError

_BUS_HELP = "INTERFACE[:CHANNEL][@BITRATE]: any python-can interface (socketcan:vcan0, pcan:PCAN_USBBUS1)"
_BUS_CONFIG_HELP = "python-can config file (INI, [default] section) for what --bus does not say"


def register(sub: Any) -> None:
    from firmware_py.__main__ import add_signing_store_arguments

    p = sub.add_parser("hil", help="run one HIL node as its own process (plant, firmware or safety)")
    nodes = p.add_subparsers(dest="node", metavar="NODE", parser_class=type(p))
    nodes.required = True
    plant = nodes.add_parser("plant", help="the plant (owns simulated time); writes the run's outputs")
    plant.add_argument("mission")
    plant.add_argument("--bus", required=True, help=_BUS_HELP)
    plant.add_argument("--bus-config", default=None, metavar="FILE", help=_BUS_CONFIG_HELP)
    plant.add_argument("--out", type=Path, default=None)
    plant.add_argument("--seed", type=int, default=0)
    plant.set_defaults(func=_plant)
    fw = nodes.add_parser("firmware", help="the flight software node")
    fw.add_argument("--bus", default=None, help=_BUS_HELP)
    fw.add_argument("--bus-config", default=None, metavar="FILE", help=_BUS_CONFIG_HELP)
    fw.add_argument("--mission", required=True)
    fw.add_argument(
        "--realtime", type=float, default=None, metavar="S", help="tick on the wall clock for S s"
    )
    fw.add_argument(
        "--mavlink",
        default=None,
        metavar="udpout:HOST:PORT|udp:HOST:PORT",
        help="also run the MAVLink endpoint: send to a ground station (udpout) or listen (udp)",
    )
    fw.add_argument("--key", default=None, metavar="KEYFILE", help="MAVLink 2 signing key for --mavlink")
    add_signing_store_arguments(fw)
    fw.set_defaults(func=_firmware)
    safety = nodes.add_parser("safety", help="the independent safety node (watchdog, drop weight)")
    safety.add_argument("--bus", default=None, help=_BUS_HELP)
    safety.add_argument("--bus-config", default=None, metavar="FILE", help=_BUS_CONFIG_HELP)
    safety.add_argument("--max-depth", type=float, default=4000.0, help="depth that trips the release [m]")
    safety.add_argument("--timeout", type=float, default=30.0, help="firmware silence that trips it [s]")
    safety.add_argument(
        "--bench-inhibit",
        action="store_true",
        help="the bench jumper: trip and report ('would release: ...') but never send the release",
    )
    safety.set_defaults(func=_safety)


def _plant(args: argparse.Namespace) -> int:
    from tools.run_mission import run_mission
    from userinput.toml_file import read_toml

    read_toml(args.mission)  # a bad file is one line, exit 2, before anything starts
    out = args.out if args.out is not None else Path("out") / Path(args.mission).stem
    summary = run_mission(
        args.mission, out, seed=args.seed, bus=args.bus, spawn=False, bus_config=args.bus_config
    )
    print(f"{summary['result']}: outputs in {out}/")
    return 0 if summary["result"] == "pass" else 1


def _firmware(args: argparse.Namespace) -> int:
    from hil.node_process import run_firmware

    if args.key and not args.mavlink:
        raise ConfigError("--key", args.key, "signs the MAVLink link: give --mavlink too")
    return run_firmware(
        args.bus,
        args.mission,
        mavlink=args.mavlink,
        key_path=args.key,
        bus_config=args.bus_config,
        realtime_s=args.realtime,
        signing_store=args.signing_store,
        reset_signing_store=args.reset_signing_store,
    )


def _safety(args: argparse.Namespace) -> int:
    from hil.bus import parse_bus_spec
    from hil.node_process import run_safety

    if args.bus is not None:
        parse_bus_spec(args.bus)
    return run_safety(
        args.bus, args.max_depth, args.timeout, bus_config=args.bus_config, bench_inhibit=args.bench_inhibit
    )

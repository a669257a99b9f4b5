"""``duv hil plant|firmware|safety --bus socketcan:CHANNEL``: one HIL node per OS process.

``duv run MISSION --bus socketcan:vcan0`` starts the firmware and safety processes itself and runs the plant;
these subcommands start them one by one (e.g. the firmware against a bench bus, the plant elsewhere).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from protocol.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("hil", help="run one HIL node as its own process (plant, firmware or safety)")
    nodes = p.add_subparsers(dest="node", metavar="NODE", parser_class=type(p))
    nodes.required = True
    plant = nodes.add_parser("plant", help="the plant (owns simulated time); writes the run's outputs")
    plant.add_argument("mission")
    plant.add_argument("--bus", required=True, help="socketcan:CHANNEL or virtual:NAME")
    plant.add_argument("--out", type=Path, default=None)
    plant.add_argument("--seed", type=int, default=0)
    plant.set_defaults(func=_plant)
    fw = nodes.add_parser("firmware", help="the flight software node")
    fw.add_argument("--bus", required=True)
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
    fw.set_defaults(func=_firmware)
    safety = nodes.add_parser("safety", help="the independent safety node (watchdog, drop weight)")
    safety.add_argument("--bus", required=True)
    safety.add_argument("--max-depth", type=float, default=4000.0, help="depth that trips the release [m]")
    safety.add_argument("--timeout", type=float, default=30.0, help="firmware silence that trips it [s]")
    safety.set_defaults(func=_safety)


def _plant(args: argparse.Namespace) -> int:
    from protocol.toml_file import read_toml
    from tools.run_mission import run_mission

    read_toml(args.mission)  # a bad file is one line, exit 2, before anything starts
    out = args.out if args.out is not None else Path("out") / Path(args.mission).stem
    summary = run_mission(args.mission, out, seed=args.seed, bus=args.bus, spawn=False)
    print(f"{summary['result']}: outputs in {out}/")
    return 0 if summary["result"] == "pass" else 1


def _firmware(args: argparse.Namespace) -> int:
    from hil.bus import parse_bus_spec
    from hil.node_process import run_firmware, run_firmware_realtime

    parse_bus_spec(args.bus)
    if args.key and not args.mavlink:
        raise ConfigError("--key", args.key, "signs the MAVLink link: give --mavlink too")
    if args.realtime is not None:
        return run_firmware_realtime(
            args.bus, args.mission, args.realtime, mavlink=args.mavlink, key_path=args.key
        )
    return run_firmware(args.bus, args.mission, mavlink=args.mavlink, key_path=args.key)


def _safety(args: argparse.Namespace) -> int:
    from hil.bus import parse_bus_spec
    from hil.node_process import run_safety

    parse_bus_spec(args.bus)
    return run_safety(args.bus, args.max_depth, args.timeout)

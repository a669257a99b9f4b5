"""``duv hil plant|firmware|safety|node --bus INTERFACE[:CHANNEL][@BITRATE]``: one HIL node per OS process.

``duv run MISSION --bus socketcan:vcan0`` starts the firmware and safety processes itself and runs the plant;
these subcommands start them one by one (e.g. the firmware against a bench bus, the plant elsewhere). The
firmware node is the flight executable's loop (``python -m firmware_py``, :mod:`firmware_py.main_loop`).
Without ``--bus``, python-can's configuration names the bus (``--bus-config``, ``CAN_INTERFACE``...).
Mixed bench: ``duv hil plant --real buoyancy`` (or ``--simulate NODES``) leaves a node to real hardware, and
``duv hil node buoyancy`` is a stand-in for that hardware (docs/hil.md, "Mixed bench").
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError

_BUS_HELP = "INTERFACE[:CHANNEL][@BITRATE]: any python-can interface (socketcan:vcan0, pcan:PCAN_USBBUS1)"
_BUS_CONFIG_HELP = "python-can config file (INI, [default] section) for what --bus does not say"
_NODE_LIST = "buoyancy, mass, depth, ahrs, ctd, gps, power, leak"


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
    which = plant.add_mutually_exclusive_group()
    which.add_argument(
        "--simulate",
        default=None,
        metavar="NODES",
        help="mixed bench: simulate only these nodes (comma-separated: "
        + _NODE_LIST
        + "); the rest are real",
    )
    which.add_argument(
        "--real", default=None, metavar="NODES", help="mixed bench: these nodes are real (the rest simulated)"
    )
    plant.add_argument(
        "--realtime", action="store_true", help="pace the plant to the wall clock (a real node runs on it)"
    )
    plant.set_defaults(func=_plant)
    node = nodes.add_parser(
        "node", help="a stand-in real node that speaks only its own frames (mixed bench, hil/standin_node.py)"
    )
    node.add_argument("name", choices=["buoyancy"], help="the node it stands in for")
    node.add_argument("--bus", default=None, help=_BUS_HELP)
    node.add_argument("--bus-config", default=None, metavar="FILE", help=_BUS_CONFIG_HELP)
    node.add_argument(
        "--clock",
        choices=["monotonic", "sync"],
        default="monotonic",
        help="monotonic: its own 10 Hz on the wall clock, as a real node; sync: follow the plant's SYNC time",
    )
    node.add_argument(
        "--rate-scale", type=float, default=0.5, metavar="X", help="pump/bleed rates x the simulated engine's"
    )
    node.add_argument("--duration", type=float, default=float("inf"), metavar="S", help="stop after S s")
    node.add_argument(
        "--idle-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="clock sync: stop S s after the last frame seen",
    )
    node.set_defaults(func=_node)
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
    from sim.can_node import real_nodes
    from tools.run_mission import run_mission
    from userinput.toml_file import read_toml

    real = real_nodes(args.simulate, args.real)  # a bad node name: one line, exit 2
    read_toml(args.mission)  # a bad file is one line, exit 2, before anything starts
    out = args.out if args.out is not None else Path("out") / Path(args.mission).stem
    if real:
        print(f"[plant] real nodes on the bus: {', '.join(sorted(n.lower() for n in real))}", flush=True)
    summary = run_mission(
        args.mission,
        out,
        seed=args.seed,
        bus=args.bus,
        spawn=False,
        bus_config=args.bus_config,
        realtime=args.realtime,
        real_nodes=real,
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


def _node(args: argparse.Namespace) -> int:
    import math

    from hil.bus import parse_bus_spec
    from hil.standin_node import run_standin

    if args.bus is not None:
        parse_bus_spec(args.bus)
    if not (args.duration > 0.0):
        raise ConfigError("--duration", str(args.duration), "must be > 0 s")
    if not (math.isfinite(args.idle_timeout) and args.idle_timeout > 0.0):
        raise ConfigError("--idle-timeout", str(args.idle_timeout), "must be a finite number > 0 s")
    return run_standin(
        args.bus,
        args.name,
        clock=args.clock,
        rate_scale=args.rate_scale,
        duration_s=args.duration,
        idle_timeout_s=args.idle_timeout,
        bus_config=args.bus_config,
    )

"""``duv run MISSION [--bus lockstep|virtual|socketcan:CH] [--out DIR] [--seed N]``: a mission in the HIL.

Exit 0 when the mission's own checks pass, 1 when they fail, 2 on bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser(
        "run", help="run a mission in the lockstep HIL harness (summary, rrd, CAN log, report)"
    )
    p.add_argument("mission", help="mission TOML file, e.g. missions/paper_dual_mode.toml")
    p.add_argument(
        "--bus",
        default=None,
        help="lockstep (in-process, no locks or copies; the default), virtual (python-can's in-process bus, "
        "frame-identical), or any python-can INTERFACE[:CHANNEL][@BITRATE] such as socketcan:vcan0 "
        "(firmware and safety node as their own processes)",
    )
    p.add_argument(
        "--bus-config", default=None, metavar="FILE", help="python-can config file (INI) for such a bus"
    )
    p.add_argument("--out", type=Path, default=None, help="output directory (default: out/<mission name>)")
    p.add_argument("--seed", type=int, default=0, help="seed of the ocean and sensor noise (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--realtime", action="store_true", help="pace to the wall clock (bench); report jitter")
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        metavar="N",
        help="pace at N x real time (--realtime is N = 1; default: lockstep, as fast as it goes)",
    )
    p.add_argument(
        "--mavlink",
        default=None,
        metavar="udpout:HOST:PORT|udp:HOST:PORT",
        help="live MAVLink while the run goes on (duv gcs, MAVProxy, QGroundControl watch and command)",
    )
    p.add_argument(
        "--link",
        choices=("bench", "surface"),
        default="bench",
        help="ground link model: bench (always on, default) or surface (only at the surface, ~300 B/s); "
        "with --mavlink the live link too",
    )
    p.add_argument(
        "--loss",
        type=float,
        default=0.0,
        metavar="P",
        help="share of the live --mavlink link's datagrams lost each way, seeded by --seed (0 to 0.9)",
    )
    p.add_argument(
        "--station",
        choices=("auto", "process", "inline"),
        default="auto",
        help="the ground station recording telemetry.rrd: its own process (a second core decodes beside the "
        "run) or inline in the lockstep loop; the recording is the same. auto (default): its own process "
        "for a run that may last over 3600 s simulated on a machine with two cores or more",
    )
    p.add_argument(
        "--plant",
        default=None,
        metavar="FILE",
        help="plant variation (TOML: [scale] hydro_longitudinal, hydro_lateral, added_mass, ...; [offset] "
        "buoyancy_kg, ...) over the mission's own [plant] table; the firmware's constants stay",
    )
    p.add_argument(
        "--ocean",
        default=None,
        metavar="FILE",
        help="ocean variation (TOML: [current] speed_mps, toward_deg or a depth profile; [eddy] ...)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="one variation value on top of the files, e.g. plant.scale.hydro_lateral=0.7 or "
        "ocean.current.speed_mps=0.3 (repeatable; what a campaign's failed case prints to reproduce it)",
    )
    p.add_argument(
        "--controller",
        default=None,
        metavar="KIND",
        help="fly this controller instead of the mission's [controller] kind (pid or backstepping)",
    )
    p.set_defaults(func=run)


def parse_set_options(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` strings -> {KEY: value}; values are TOML scalars (0.7, true, "text")."""
    import tomllib

    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError("--set", item[:80], "must be KEY=VALUE, e.g. plant.scale.hydro_lateral=0.7")
        try:
            out[key.strip()] = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise ConfigError(
                "--set", item[:80], "VALUE must be a number, true/false or a quoted string"
            ) from None
    return out


def run(args: argparse.Namespace) -> int:
    from hil.bus import IN_PROCESS
    from hil.fleet import is_fleet_file
    from tools.run_mission import run_mission
    from userinput.toml_file import read_toml

    read_toml(args.mission)  # any undecodable, invalid or too deeply nested file: one line, exit 2, first
    out = args.out if args.out is not None else Path("out") / Path(args.mission).stem
    if is_fleet_file(args.mission):  # several vehicles: each its own bus and firmware (duv fleet)
        from tools.cli import fleet_cmd

        bus = args.bus if args.bus is not None else "lockstep"
        if bus not in IN_PROCESS:
            raise ConfigError(
                "--bus", bus, "a fleet runs on in-process buses (virtual or lockstep), in lockstep"
            )
        if args.realtime:
            raise ConfigError("--realtime", args.mission, "a fleet runs in lockstep; pace it with --speed N")
        fleet_args = argparse.Namespace(
            fleet=args.mission,
            out=str(out),
            max_duration=None,
            workers=2,
            bus=bus,
            link=args.link,
            quiet=args.quiet,
            scheduler=None,
            mavlink=args.mavlink,
            speed=args.speed,
        )
        return int(fleet_cmd.run(fleet_args))
    summary = run_mission(
        args.mission,
        out,
        seed=args.seed,
        bus=args.bus if args.bus is not None else "lockstep",
        quiet=args.quiet,
        realtime=args.realtime,
        link=args.link,
        bus_config=args.bus_config,
        mavlink=args.mavlink,
        speed=args.speed,
        plant=args.plant,
        ocean=args.ocean,
        controller=args.controller,
        overrides=parse_set_options(args.set),
        station_process={"auto": None, "process": True, "inline": False}[args.station],
        loss=args.loss,
    )
    for name, c in summary["checks"].items():
        print(f"  {'ok  ' if c['ok'] else 'FAIL'} {name}: {c['value']} ({c['limit']})")
    files = ", ".join(sorted(p.name for p in out.iterdir() if not p.name.startswith(".")))
    print(
        f"{summary['result']}: {summary['sim_time_s']:.0f} s simulated in {summary['wall_time_s']:.1f} s "
        f"({summary['rtf']}x real time); outputs in {out}/: {files}"
    )
    return 0 if summary["result"] == "pass" else 1

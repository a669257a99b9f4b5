"""``duv can budget|decode|docs|check``: the CAN database's bus budget, a candump decoder, generated docs,
and the bench's bus health check (tools/can_check.py)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("can", help="CAN database tools (budget, decode, docs, check)")
    can_sub = p.add_subparsers(dest="can_command", metavar="ACTION")
    can_sub.required = True

    b = can_sub.add_parser("budget", help="bus load of the declared frame set (worst-case bit stuffing)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=run_budget)

    d = can_sub.add_parser("decode", help="decode a candump log with the hot codecs (counter/CRC checked)")
    d.add_argument("file", metavar="FILE", help="candump text log ('-' for stdin)")
    d.set_defaults(func=run_decode)

    g = can_sub.add_parser(
        "docs", help="regenerate the CAN tables in docs/protocol.md and protocol/can/frames.py"
    )
    g.add_argument("--check", action="store_true", help="only check they are current (exit 1 if not)")
    g.set_defaults(func=run_docs)

    c = can_sub.add_parser(
        "check",
        help="listen (never send) and report each node, frame rates against the DBC, rejects, error frames, "
        "bus load; exit 1 if a needed node is missing or unhealthy",
    )
    src = c.add_mutually_exclusive_group(required=True)
    src.add_argument("--bus", metavar="INTERFACE[:CHANNEL][@BITRATE]", help="the bus to listen to")
    src.add_argument("--log", metavar="FILE", help="a candump log instead (e.g. a run's can.log)")
    c.add_argument("--bus-config", metavar="FILE", help="python-can config file (INI) for --bus")
    c.add_argument("--seconds", type=float, default=10.0, help="listening window [s] (default 10)")
    c.add_argument("--mission", metavar="FILE", help="mission file (validated; its nodes are the firmware's)")
    c.add_argument(
        "--need",
        metavar="NODES",
        help="comma-separated nodes that must be healthy (default: the senders of every frame the firmware "
        "subscribes to)",
    )
    c.add_argument("--bitrate", type=int, help="bit rate [bit/s] of a --log's bus, for the load")
    c.set_defaults(func=run_check)


def run_budget(args: argparse.Namespace) -> int:
    from protocol.can.budget import MAX_LOAD_500K, budget_report

    report = budget_report()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    frames: list[dict[str, Any]] = report["frames"]  # type: ignore[assignment]
    print(f"{'id':>5}  {'frame':<24} {'bytes':>5} {'rate_hz':>8} {'bits':>5} {'load_bps':>9}")
    for f in frames:
        print(
            f"{f['id']:>5}  {f['name']:<24} {f['bytes']:>5} {f['rate_hz']:>8.2f} {f['worst_case_bits']:>5}"
            f" {f['load_bps']:>9.0f}"
        )
    load: dict[str, float] = report["load"]  # type: ignore[assignment]
    print(f"total {report['total_bps']:.0f} bit/s, {report['frames_per_s']:.1f} frames/s")
    for rate, share in load.items():
        print(f"load at {int(rate) // 1000} kbit/s: {100 * share:.1f} %")
    print(f"limit at 500 kbit/s: {100 * MAX_LOAD_500K:.0f} %")
    return 0


def _format_values(codec: Any, values: list[float]) -> str:
    parts = []
    for spec, value in zip(codec.signals, values, strict=True):
        label = spec.choices.get(round(value)) if spec.choices else None
        text = f"{value:.10g}"
        if label is not None:
            text += f" ({label})"
        elif spec.unit:
            text += f" {spec.unit}"
        parts.append(f"{spec.name}={text}")
    return " ".join(parts)


def run_decode(args: argparse.Namespace) -> int:
    from protocol.can import CanReceiver, Status, accepted, parse_candump_line

    path = Path(args.file)
    try:
        text = sys.stdin.read() if args.file == "-" else path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ConfigError(args.file, "FILE", f"must be a readable candump log ({exc.strerror})") from None
    rx = CanReceiver()
    by_id = {h.codec.frame_id: (name, h.codec) for name, h in rx.health.items()}
    bad_lines = 0
    frames = 0
    out = sys.stdout
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        parsed = parse_candump_line(line)
        if parsed is None:
            bad_lines += 1
            print(
                f"{args.file}:{lineno}: not a candump data frame, skipped: {line.strip()[:80]}",
                file=sys.stderr,
            )
            continue
        frames += 1
        t_s, channel, frame_id, data = parsed
        status = rx.feed(frame_id, data, t_s)
        head = f"({t_s:.6f}) {channel} {frame_id:03X}"
        if status == Status.UNKNOWN_ID:
            out.write(f"{head} UNKNOWN_ID [{len(data)}] {data.hex().upper()}\n")
            continue
        name, codec = by_id[frame_id]
        tail = f" counter={codec.last_counter}" if codec.has_crc and accepted(status) else ""
        if accepted(status):
            out.write(
                f"{head} {name} {_format_values(codec, rx.values[name])} [{Status(status).name}]{tail}\n"
            )
        else:
            out.write(f"{head} {name} [{Status(status).name}] {data.hex().upper()}\n")
    summary = ", ".join(f"{Status(i).name}={n}" for i, n in enumerate(rx.counts) if n)
    print(f"{frames} frames, {bad_lines} bad lines; {summary or 'nothing decoded'}", file=sys.stderr)
    return 0


def run_docs(args: argparse.Namespace) -> int:
    from protocol.can.docs import DOC_PATH, stale_outputs, write_outputs

    if args.check:
        stale = stale_outputs()
        for path in stale:
            print(f"duv can docs: {path} is out of date; run 'duv can docs'", file=sys.stderr)
        return 1 if stale else 0
    try:
        changed = write_outputs()
    except (OSError, ValueError) as exc:
        raise ConfigError(str(DOC_PATH), "CAN tables", str(exc)) from None
    for path in changed:
        print(f"rewrote {path}")
    return 0


def run_check(args: argparse.Namespace) -> int:
    from tools import can_check

    seconds = can_check.finite_seconds(args.seconds)
    if args.mission is not None:
        from firmware_py.core.mission import load_mission

        load_mission(args.mission)  # bad file: ConfigError, exit 2
    need = can_check.parse_need(args.need) if args.need is not None else can_check.needed_nodes()
    if args.bitrate is not None and not 1_000 <= args.bitrate <= 8_000_000:
        raise ConfigError("--bitrate", str(args.bitrate), "must be in [1000, 8000000] bit/s")
    if args.log is not None:
        try:
            with open(args.log, encoding="utf-8", errors="replace") as f:
                result = can_check.analyse(
                    can_check.frames_from_log(f, args.log),
                    seconds,
                    need,
                    source=args.log,
                    bitrate_bps=args.bitrate,
                    bitrate_from="--bitrate" if args.bitrate else "unknown",
                    listen_only="a log: nothing is opened",
                )
        except OSError as exc:
            raise ConfigError(args.log, "--log", f"must be a readable candump log ({exc.strerror})") from None
        can_check.format_result(result, sys.stdout)
        return result.exit_code
    bus, spec_text, bitrate, bitrate_from, listen = _open_listen_only(args.bus, args.bus_config)
    try:
        result = can_check.analyse(
            can_check.frames_from_bus(bus, seconds),
            seconds,
            need,
            source=spec_text,
            bitrate_bps=bitrate,
            bitrate_from=bitrate_from,
            listen_only=listen,
        )
    finally:
        bus.shutdown()
    can_check.format_result(result, sys.stdout)
    return result.exit_code


def _open_listen_only(text: str, config_file: str | None) -> tuple[Any, str, int | None, str, str]:
    """Open ``text`` listen-only where python-can can; returns (bus, text, bit rate, its source, mode)."""
    import can

    from firmware_py.can_bus import open_can_bus, resolve
    from hil.bus import open_bus, parse_bus
    from tools import can_check

    spec = parse_bus(text)
    kwargs, mode = can_check.listen_only_kwargs(spec.interface)
    if spec.interface in ("virtual", "lockstep"):
        bus = open_bus(text)
        return bus, text, spec.bitrate, "--bus" if spec.bitrate else "unknown", mode
    cfg = resolve(spec, config_file)
    bitrate = cfg.get("bitrate")
    source = "--bus" if spec.bitrate else ("python-can configuration" if bitrate else "adapter default")
    bus = open_can_bus(spec, config_file, **kwargs)
    if spec.interface == "pcan":
        try:
            bus.state = can.BusState.PASSIVE
        except Exception as exc:  # the driver refuses: say so rather than listen actively unannounced
            mode = f"not set ({exc}): receive only (this tool never sends)"
    return bus, text, int(bitrate) if bitrate else None, source, mode

"""``duv can budget|decode|docs``: the CAN database's bus budget, a candump decoder, generated docs."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("can", help="CAN database tools (budget, decode, docs)")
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
    from protocol.can import Receiver, Status, accepted, parse_candump_line

    path = Path(args.file)
    try:
        text = sys.stdin.read() if args.file == "-" else path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ConfigError(args.file, "FILE", f"must be a readable candump log ({exc.strerror})") from None
    rx = Receiver()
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

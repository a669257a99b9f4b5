"""``duv bench [--json] [--only NAME ...] [--quick] [--peers DIR] [--history FILE [--trend PNG]]``.

Runs the benchmarks and prints their figures; ``--peers DIR`` also times the peer simulators checked out in
DIR (tools/bench/peers.py); ``--history`` appends the figures with the commit and machine to a JSON-lines
file and ``--trend`` redraws its plot (tools/bench/history.py).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("bench", help="run the benchmarks (names carry units)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.add_argument("--only", action="append", default=[], metavar="NAME", help="run only this group (repeat)")
    p.add_argument("--quick", action="store_true", help="fewer repeats (for smoke tests)")
    p.add_argument("--peers", type=Path, metavar="DIR", help="also time the peer simulators cloned in DIR")
    p.add_argument("--history", type=Path, metavar="FILE", help="append the figures to this JSON-lines file")
    p.add_argument("--trend", type=Path, metavar="PNG", help="with --history: redraw the trend plot")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tools.bench import available

    groups = available()
    unknown = [name for name in args.only if name not in groups]
    if unknown:
        raise ConfigError("--only", unknown[0], f"must be one of {', '.join(sorted(groups))}")
    if args.trend is not None and args.history is None:
        raise ConfigError("--trend", str(args.trend), "needs --history FILE (the records it draws)")
    if args.peers is not None and not args.peers.is_dir():
        raise ConfigError(
            "--peers", str(args.peers), "must be a directory (the peers' clones, see docs/hil.md)"
        )
    for option, path in (("--history", args.history), ("--trend", args.trend)):
        # checked before the benchmarks run: a bad path used to be a traceback after minutes of timing
        if path is not None and (path.is_dir() or any(p.exists() and not p.is_dir() for p in path.parents)):
            raise ConfigError(option, str(path), "must name a file (not a directory, not below a file)")
    selected = args.only or list(groups)
    results: dict[str, float] = {}
    for name in selected:
        if not args.json:
            print(f"[bench] {name} ...", file=sys.stderr, flush=True)
        results.update(groups[name](args.quick))
    if args.peers is not None:
        from tools.bench.peers import run_peers

        print("[bench] peers ...", file=sys.stderr, flush=True)
        results.update({f"peers_{k}": v for k, v in run_peers(args.peers, args.quick).items()})
    if args.history is not None:
        from tools.bench import history

        history.append(args.history, results)
        if args.trend is not None:
            history.plot(args.history, args.trend)
    if args.json:
        print(json.dumps(results, indent=2, sort_keys=True))
    else:
        width = max((len(k) for k in results), default=0)
        for key, value in results.items():
            print(f"{key:<{width}}  {value:.6g}")
    return 0

"""``duv bench [--json] [--only NAME ...] [--quick]``: run the benchmarks and print their figures."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from protocol.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser("bench", help="run the benchmarks (names carry units)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.add_argument("--only", action="append", default=[], metavar="NAME", help="run only this group (repeat)")
    p.add_argument("--quick", action="store_true", help="fewer repeats (for smoke tests)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tools.bench import available

    groups = available()
    unknown = [name for name in args.only if name not in groups]
    if unknown:
        raise ConfigError("--only", unknown[0], f"must be one of {', '.join(sorted(groups))}")
    selected = args.only or list(groups)
    results: dict[str, float] = {}
    for name in selected:
        if not args.json:
            print(f"[bench] {name} ...", file=sys.stderr, flush=True)
        results.update(groups[name](args.quick))
    if args.json:
        print(json.dumps(results, indent=2, sort_keys=True))
    else:
        width = max((len(k) for k in results), default=0)
        for key, value in results.items():
            print(f"{key:<{width}}  {value:.6g}")
    return 0

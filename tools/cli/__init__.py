"""The ``duv`` command line.

Each subcommand lives in its own module with a ``register(subparsers)`` function; the list below wires them.
Bad input anywhere (a :class:`userinput.errors.ConfigError`, or an argparse error) gives one line on stderr
and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

from userinput.errors import ConfigError

#: Modules that add subcommands, in the order ``duv --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "tools.cli.demo_cmd",
    "tools.cli.sim_cmd",
    "tools.cli.can_cmd",
    "tools.cli.mavlink_cmd",
    "tools.cli.mission_cmd",
    "tools.cli.run_cmd",
    "tools.cli.hil_cmd",
    "tools.cli.fsw_cmd",
    "tools.cli.replay_cmd",
    "tools.cli.gcs_cmd",
    "tools.cli.view_cmd",
    "tools.cli.bench_cmd",
    "tools.cli.fleet_cmd",
    "tools.cli.fields_cmd",
    "tools.cli.campaign_cmd",
    "tools.cli.fuzz_cmd",
)

EXIT_OK = 0
EXIT_FAIL = 1
EXIT_USAGE = 2


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line (``duv sim open-loop: error: ...``) and exit 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full ``duv`` parser with every registered subcommand."""
    parser = OneLineParser(prog="duv", description="DUV flight software, plant, HIL harness and tools.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # a subcommand not written yet; the others still work
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``duv``; returns the process exit code."""
    try:
        parser = build_parser()  # importing the subcommands reads the environment (DUV_NATIVE)
        args = parser.parse_args(argv)
        code = int(args.func(args))
    except ConfigError as exc:
        print(f"duv: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("duv: interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

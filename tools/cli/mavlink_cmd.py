"""``duv mavlink regen [--check]`` and ``duv mavlink keygen FILE [--force]``.

``regen`` loads protocol/mavlink/codegen.py by path rather than importing the package: the package imports
the generated module, and regeneration must work even when that module is missing or broken.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("mavlink", help="MAVLink dialect: regenerate the Python module, make signing keys")
    msub = p.add_subparsers(dest="mavlink_command", metavar="ACTION", parser_class=type(p))
    msub.required = True

    regen = msub.add_parser("regen", help="regenerate protocol/mavlink/_generated/duv.py from duv.xml")
    regen.add_argument(
        "--check", action="store_true", help="only check the committed module is current (exit 1)"
    )
    regen.set_defaults(func=run_regen)

    keygen = msub.add_parser("keygen", help="write a new MAVLink 2 signing key (64 hex chars, mode 0600)")
    keygen.add_argument("file", metavar="FILE", help="key file to create")
    keygen.add_argument("--force", action="store_true", help="overwrite an existing file")
    keygen.set_defaults(func=run_keygen)


def _load_codegen() -> ModuleType:
    spec = importlib.util.find_spec("protocol")
    assert spec is not None and spec.origin is not None
    path = Path(spec.origin).parent / "mavlink" / "codegen.py"
    mod_spec = importlib.util.spec_from_file_location("_duv_mavlink_codegen", path)
    assert mod_spec is not None and mod_spec.loader is not None
    module = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(module)
    return module


def run_regen(args: argparse.Namespace) -> int:
    codegen = _load_codegen()
    if args.check:
        if codegen.is_up_to_date():
            print(f"{codegen.GENERATED_PY} is up to date with {codegen.DIALECT_XML.name}")
            return 0
        print(f"{codegen.GENERATED_PY} is stale: run `duv mavlink regen`", file=sys.stderr)
        return 1
    changed = codegen.regenerate()
    print(f"{codegen.GENERATED_PY}: {'regenerated' if changed else 'unchanged'}")
    return 0


def run_keygen(args: argparse.Namespace) -> int:
    from protocol.mavlink.signing import generate_key

    generate_key(args.file, force=args.force)
    print(f"{args.file}: new 32-byte signing key (64 hex characters, mode 0600)")
    return 0

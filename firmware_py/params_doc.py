"""Generate the firmware parameter table of docs/parameters.md from the schemas in
:mod:`firmware_py.core.params`.

``python -m firmware_py.params_doc [--check] [FILE]`` rewrites (``--check``: verifies) the lines between
:data:`BEGIN` and :data:`END`; the rest of the file belongs to the plant's documentation. Host-side only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from firmware_py.core.params import SCHEMAS

BEGIN = "<!-- BEGIN FIRMWARE PARAMETERS (generated) -->"
END = "<!-- END FIRMWARE PARAMETERS -->"
DEFAULT_FILE = Path(__file__).resolve().parent.parent / "docs" / "parameters.md"

_SUBSYSTEM_TITLES = {
    "SCH": "Scheduler",
    "EST": "Estimator",
    "FS": "Failsafes",
    "MIS": "Mission sequencer",
    "ACT": "Actuator targets",
    "LOG": "Onboard log",
}


def _fmt(x: float) -> str:
    return f"{x:g}"


def render() -> str:
    """The generated Markdown (without the markers)."""
    lines = [
        "Generated from `firmware_py/core/params.py` by `python -m firmware_py.params_doc`; "
        "do not edit by hand.",
        "Names are at most 16 characters (the MAVLink PARAM id limit).",
        "",
        "*applied*: **live**: a PARAM_SET takes effect at once in the component that uses the value;",
        "**reboot**: the value is read at start-up only (give it in the `--params` file); a PARAM_SET of it",
        "is refused with a STATUSTEXT saying so and PARAM_VALUE keeps reporting the value in force.",
        "*wire*: the CAN signal or MAVLink field the value reaches besides PARAM_VALUE; its range lies",
        "inside that field's, as the DBC or the dialect declares it (`firmware_py/wire_limits.py`).",
        "",
    ]
    for prefix, defs in SCHEMAS.items():
        lines.append(f"### {_SUBSYSTEM_TITLES[prefix]} (`{prefix}_*`)")
        lines.append("")
        lines.append("| name | type | default | min | max | unit | applied | wire | description |")
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for d in defs:
            wire = ", ".join(f"{'CAN' if w[0] == 'can' else 'MAVLink'} {w[1]}.{w[2]}" for w in d.wire)
            row = [
                f"`{d.name}`",
                d.type.__name__,
                _fmt(d.default),
                _fmt(d.min),
                _fmt(d.max),
                d.unit or "-",
                "reboot" if d.reboot else "live",
                wire or "-",
                d.description,
            ]
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join(lines)


def splice(text: str, generated: str) -> str | None:
    """``text`` with the block between the markers replaced; None when the markers are missing."""
    start = text.find(BEGIN)
    end = text.find(END)
    if start < 0 or end < start:
        return None
    return text[: start + len(BEGIN)] + "\n" + generated + "\n" + text[end:]


def main(argv: list[str] | None = None) -> int:
    """Write or check the table; exit 1 when ``--check`` finds it stale, 2 when the markers are missing."""
    ap = argparse.ArgumentParser(prog="python -m firmware_py.params_doc", description=__doc__)
    ap.add_argument("file", nargs="?", type=Path, default=DEFAULT_FILE)
    ap.add_argument("--check", action="store_true", help="fail if the table is not current")
    args = ap.parse_args(argv)
    path: Path = args.file
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        print(f"{path}: cannot read: {exc.strerror}", file=sys.stderr)
        return 2
    new = splice(text, render())
    if new is None:
        print(f"{path}: markers {BEGIN!r} ... {END!r} not found", file=sys.stderr)
        return 2
    if args.check:
        if new != text:
            print(
                f"{path}: firmware parameter table is stale; run python -m firmware_py.params_doc",
                file=sys.stderr,
            )
            return 1
        return 0
    if new != text:
        path.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

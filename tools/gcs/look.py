"""Render a recording with the ground-station blueprint to PNG in Rerun's headless viewer (``make look``).

``rerun --bind 127.0.0.1 --headless --window-size 1600x1000 --screenshot-to PNG FILE.rrd``: the native viewer
draws offscreen with a software Vulkan driver (Debian's mesa-vulkan-drivers, llvmpipe; about 6 s) and exits
after the screenshot. The blueprint stored in the file fixes the layout.

    python -m tools.gcs.look RUN/telemetry.rrd RUN/look.png
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

WINDOW = "1600x1000"


class RenderError(RuntimeError):
    """The viewer could not render (no binary, no Vulkan driver, timed out): the message says which."""


def rerun_binary() -> str:
    """The ``rerun`` executable beside this Python (the venv's), else the one on PATH."""
    beside = Path(sys.executable).with_name("rerun")
    if beside.exists():
        return str(beside)
    found = shutil.which("rerun")
    if found is None:
        raise RenderError("no rerun executable (pip install rerun-sdk)")
    return found


def render(rrd: Path, png: Path, *, window: str = WINDOW, timeout_s: float = 180.0) -> Path:
    """Write ``png`` from ``rrd``; RenderError when the viewer fails."""
    if not rrd.exists():
        raise RenderError(f"{rrd}: no such recording")
    png.unlink(missing_ok=True)
    cmd = [
        rerun_binary(),
        "--bind",
        "127.0.0.1",
        "--headless",
        "--window-size",
        window,
        "--screenshot-to",
        str(png),
        str(rrd),
    ]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        raise RenderError(f"the headless viewer did not finish in {timeout_s:g} s") from None
    if proc.returncode != 0 or not png.exists():
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        raise RenderError(
            f"the headless viewer failed (exit {proc.returncode}; needs mesa-vulkan-drivers): "
            + " | ".join(tail)
        )
    return png


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.gcs.look RRD PNG``."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m tools.gcs.look FILE.rrd OUT.png", file=sys.stderr)
        return 2
    try:
        out = render(Path(args[0]), Path(args[1]))
    except RenderError as exc:
        print(f"look: {exc}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

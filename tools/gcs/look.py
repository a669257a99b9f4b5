"""Render a recording with the ground-station blueprint to PNG in Rerun's headless viewer (``make look``).

The viewer runs headless (software Vulkan from Debian's mesa-vulkan-drivers, llvmpipe), opens the file and is
asked for screenshots through its gRPC API (``rerun.experimental.ViewerClient``) until two in a row are
identical: the one-shot ``rerun --headless --screenshot-to`` catches the views before a long recording has
finished loading (empty plots, "Loading..." in the event log). The blueprint stored in the file fixes the
layout; the headless window is 1920 x 1080.

    python -m tools.gcs.look RUN/telemetry.rrd RUN/look.png
"""

from __future__ import annotations

import contextlib
import shutil
import socket
import sys
import time
from pathlib import Path

#: Seconds between screenshots while waiting for the picture to settle, and the most to wait.
SETTLE_EVERY_S = 2.0
SETTLE_MAX_S = 90.0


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


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def render(rrd: Path, png: Path, *, settle_max_s: float = SETTLE_MAX_S) -> Path:
    """Write ``png`` from ``rrd`` once the view has settled; RenderError when the viewer fails."""
    import rerun.experimental as rrx

    if not rrd.exists():
        raise RenderError(f"{rrd}: no such recording")
    png.unlink(missing_ok=True)
    try:
        viewer = rrx.ViewerClient.spawn(
            headless=True, port=_free_port(), hide_welcome_screen=True, executable_path=rerun_binary()
        )
    except Exception as exc:  # the viewer's own errors (no Vulkan, no display stack) come in many types
        raise RenderError(f"the headless viewer did not start (needs mesa-vulkan-drivers): {exc}") from None
    try:
        viewer.open(str(rrd.resolve()))
        deadline = time.monotonic() + settle_max_s
        previous = b""
        while True:
            time.sleep(SETTLE_EVERY_S)  # let it load and paint (a tool, not a test)
            shot = bytes(viewer.take_screenshot())
            if shot == previous or time.monotonic() > deadline:
                break
            previous = shot
    except Exception as exc:
        raise RenderError(f"the headless viewer failed: {exc}") from None
    finally:
        with contextlib.suppress(Exception):  # already gone
            viewer.quit()
    png.write_bytes(shot)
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

"""``duv view FILE.rrd``: open a finished recording (``duv run``'s telemetry.rrd) with its blueprint.

Without a flag it starts Rerun's native viewer when a display exists (``DISPLAY`` / ``WAYLAND_DISPLAY``) and
serves the web viewer on 127.0.0.1 otherwise; ``--web`` always serves (open the printed URL in a browser on
this machine, or through an SSH tunnel), ``--spawn`` always starts the native viewer. ``duv gcs --serve
FILE.rrd`` is the same as ``duv view FILE.rrd --web``. The blueprint is the one stored in the file (every
recording the ground station writes carries it), so the panels are those of the live view.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from userinput.errors import ConfigError


def register(sub: Any) -> None:
    p = sub.add_parser(
        "view", help="open a recording (RUN/telemetry.rrd) in Rerun's viewer, with the blueprint"
    )
    p.add_argument("file", metavar="FILE.rrd", help="a Rerun recording, e.g. RUN/telemetry.rrd")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--web", action="store_true", help="serve the web viewer on 127.0.0.1 (print the URL)")
    how.add_argument("--spawn", action="store_true", help="start the native viewer (needs a display)")
    add_web_ports(p)
    p.add_argument(
        "--duration",
        type=float,
        default=math.inf,
        metavar="S",
        help="--web: stop serving after S seconds (default: until Ctrl-C)",
    )
    p.set_defaults(func=run)


def add_web_ports(p: argparse.ArgumentParser) -> None:
    """``--web-port`` / ``--grpc-port`` (shared with ``duv gcs``)."""
    p.add_argument(
        "--web-port", type=int, default=9090, metavar="P", help="web viewer HTTP port (default 9090)"
    )
    p.add_argument("--grpc-port", type=int, default=9876, metavar="P", help="Rerun gRPC port (default 9876)")


def has_display() -> bool:
    """True when a native window could open (an X11 or Wayland display is named)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(args: argparse.Namespace) -> int:
    """Dispatch ``duv view``."""
    from tools.gcs.web import check_recording

    rrd = Path(args.file)
    check_recording(rrd)
    if args.spawn or (not args.web and has_display()):
        return spawn_native(rrd)
    return serve_file(rrd, args.web_port, args.grpc_port, args.duration)


def spawn_native(rrd: Path) -> int:
    """Start the native viewer on ``rrd`` (detached: the command returns, the window stays)."""
    from tools.gcs.look import rerun_binary

    if not has_display():
        raise ConfigError("--spawn", "display", "no DISPLAY or WAYLAND_DISPLAY here: use --web")
    subprocess.Popen(
        [rerun_binary(), str(rrd.resolve())],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    print(f"viewer: {rrd} opened in the native Rerun viewer", file=sys.stderr)
    return 0


def serve_file(rrd: Path, web_port: int, grpc_port: int, duration_s: float) -> int:
    """Serve ``rrd`` in the web viewer on 127.0.0.1 until ``duration_s`` (wall) or Ctrl-C / SIGTERM."""
    import signal

    from tools.gcs.web import WebViewer

    if not duration_s > 0:
        raise ConfigError("--duration", "S", f"must be positive (got {duration_s})")

    def _stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # SIGTERM stops like Ctrl-C: the finally below closes the server

    signal.signal(signal.SIGTERM, _stop)
    web = WebViewer(web_port, grpc_port, rrd=rrd)
    try:
        print(f"web viewer: {web.url}", file=sys.stderr, flush=True)
        print(f"serving {rrd} (Ctrl-C stops)", file=sys.stderr, flush=True)
        t0 = time.monotonic()
        while time.monotonic() - t0 < duration_s and web.proc.poll() is None:
            time.sleep(0.2)  # the server does the work; this only waits for the end
    except KeyboardInterrupt:
        pass
    finally:
        web.close()
    return 0

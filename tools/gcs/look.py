"""Render a recording with the ground-station blueprint to PNG in Rerun's headless viewer (``make look``).

The viewer runs headless (software Vulkan from Debian's mesa-vulkan-drivers, llvmpipe), opens the file and is
asked for screenshots through its gRPC API (``rerun.experimental.ViewerClient``) until two in a row are
identical: the one-shot ``rerun --headless --screenshot-to`` catches the views before a long recording has
finished loading (empty plots, "Loading..." in the event log). The blueprint stored in the file fixes the
layout; the headless window is 1920 x 1080. ``--view map`` renders the map alone instead (docs/gcs_map.png): a
copy of the recording's map entities (track, estimate, waypoints) is written to a temporary file with the
map-only blueprint, since the 0.41 viewer does not apply a separately opened blueprint file (.rbl) to a
recording it loaded from a file (it shows its catalogue page instead).

    python -m tools.gcs.look RUN/telemetry.rrd RUN/look.png [--view map]
"""

from __future__ import annotations

import contextlib
import shutil
import socket
import sys
import tempfile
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


#: What ``--view`` may name: the recording's own blueprint, or the map alone.
VIEWS = ("all", "map")


def render(rrd: Path, png: Path, *, settle_max_s: float = SETTLE_MAX_S, view: str = "all") -> Path:
    """Write ``png`` from ``rrd`` once the view has settled; RenderError when the viewer fails.

    ``view``: ``all`` (the blueprint stored in the file) or ``map`` (:func:`build_map_blueprint`).
    """
    import rerun.experimental as rrx

    if view not in VIEWS:
        raise RenderError(f"--view {view!r}: must be one of {', '.join(VIEWS)}")
    if not rrd.exists():
        raise RenderError(f"{rrd}: no such recording")
    with tempfile.TemporaryDirectory(prefix="duv-look-") as tmp:
        if view == "map":
            rrd = map_copy(rrd, Path(tmp) / "map.rrd")
        return _render(rrx, rrd, png, settle_max_s)


def map_copy(rrd: Path, out: Path) -> Path:
    """The map entities of a one-vehicle recording ``rrd`` re-logged into ``out`` with the map blueprint."""
    import rerun as rr

    from tools.gcs.blueprint import build_map_blueprint
    from tools.gcs.entities import E
    from tools.gcs.recorder import RerunRecorder
    from tools.gcs.rrd_read import read_geo_points

    rec = rr.RecordingStream("duv", send_properties=False)
    rec.save(str(out), default_blueprint=build_map_blueprint())
    recorder = RerunRecorder(rec, flush_rows=0)
    for t, rows in zip(*read_geo_points(rrd, E.WAYPOINTS), strict=True):
        recorder.waypoints(float(t), [(float(a), float(b)) for a, b in rows])
    for t, rows in zip(*read_geo_points(rrd, E.GEO_POSITION), strict=True):
        recorder.geo(float(t), float(rows[0, 0]), float(rows[0, 1]))
    recorder.close()
    rec.disconnect()
    return out


def _render(rrx: object, rrd: Path, png: Path, settle_max_s: float) -> Path:

    if not rrd.exists():
        raise RenderError(f"{rrd}: no such recording")
    png.unlink(missing_ok=True)
    try:
        viewer = rrx.ViewerClient.spawn(  # type: ignore[attr-defined]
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
    view = "all"
    if len(args) == 4 and args[2] == "--view":
        view = args[3]
        args = args[:2]
    if len(args) != 2 or view not in VIEWS:
        print(f"usage: python -m tools.gcs.look FILE.rrd OUT.png [--view {'|'.join(VIEWS)}]", file=sys.stderr)
        return 2
    try:
        out = render(Path(args[0]), Path(args[1]), view=view)
    except RenderError as exc:
        print(f"look: {exc}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

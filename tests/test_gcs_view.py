"""Viewing a finished recording: ``duv gcs --serve FILE.rrd`` and ``duv view FILE.rrd``.

GIVEN a recording written by the ground station's recorder (with its blueprint), WHEN ``duv gcs --serve
FILE.rrd`` runs, THEN Rerun's web viewer on 127.0.0.1 (only) serves it: Debian's chromium, driven by
Playwright, shows the blueprint's time-series panels with plotted lines (the measure of
tests/test_gcs_web.py, at least four of nine plot tiles with coloured pixels); a recording with the same
blueprint but no series fails that measure (the check can fail). Bad input (no file, not a recording) is one
line and exit 2, before any server starts; ``duv view`` without a display serves the web viewer too.
"""

from __future__ import annotations

import importlib.util
import math
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from tools.gcs.blueprint import TIME_SERIES
from tools.gcs.entities import E
from tools.gcs.lockstep import open_recording
from tools.gcs.recorder import RerunRecorder

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
needs_browser = pytest.mark.skipif(
    not CHROMIUM.exists() or importlib.util.find_spec("playwright") is None,
    reason="needs /usr/bin/chromium (apt-get install -y chromium) and playwright",
)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def write_recording(path: Path, *, series: bool = True, seconds: int = 600) -> Path:
    """A small recording through the station's recorder: every panel's series (``series``), the mode and
    armed timeline, the track in lat/lon and one waypoint."""
    rec = open_recording(path, name="view-test", seed=1)
    r = RerunRecorder(rec, flush_rows=0)
    r.waypoints(0.0, [(18.004, 116.002)])
    for i in range(seconds):
        t = float(i)
        if series:
            for k, (_, paths) in enumerate(TIME_SERIES):
                for j, entity in enumerate(paths):
                    r.scalar(entity, t, 10.0 * math.sin(t / (40.0 + 7 * k + 3 * j)))
        r.scalar(E.MODE, t, float(1 + (i // 120) % 6))
        r.scalar(E.ARMED, t, 1.0 if i > 5 else 0.0)
        r.geo(t, 18.0 + 1e-5 * i, 116.0 + 5e-6 * i)
    r.text(1.0, "mode SURFACE", "INFO")
    r.close()
    rec.disconnect()
    return path


def _duv(*args: str, **kw: object) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    return subprocess.Popen(
        [sys.executable, "-m", "tools", *args], cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True, **kw
    )  # type: ignore[call-overload]


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["gcs", "--serve", "{tmp}/none.rrd"], "no such recording"),
        (["gcs", "--serve", "{tmp}/report.png"], "must be a Rerun recording (.rrd)"),
        (["view", "{tmp}/bad.rrd"], "is not a Rerun recording"),
        (["view", "{tmp}/none.rrd", "--web"], "no such recording"),
    ],
)
def test_bad_recordings_are_one_line_and_exit_2(tmp_path: Path, argv: list[str], says: str) -> None:
    (tmp_path / "report.png").write_bytes(b"\x89PNG")
    (tmp_path / "bad.rrd").write_bytes(b"not a recording")
    p = _duv(*(a.format(tmp=tmp_path) for a in argv))
    _, err = p.communicate(timeout=60)
    assert p.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and says in lines[0] and "FILE" in lines[0], err


def test_duv_view_without_a_display_serves_the_file_on_localhost(tmp_path: Path) -> None:
    rrd = write_recording(tmp_path / "telemetry.rrd", seconds=60)
    web, grpc = _free_port(), _free_port()
    p = _duv("view", str(rrd), "--web-port", str(web), "--grpc-port", str(grpc), "--duration", "60")
    try:
        assert p.stderr is not None
        line = p.stderr.readline()
        assert line.startswith(f"web viewer: http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{grpc}/"), (
            line
        )
        with urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=10) as page:
            assert b"Rerun" in page.read()
    finally:
        p.terminate()  # SIGTERM: the server is stopped with it
        p.wait(timeout=30)
    assert p.returncode == 0
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        assert s.connect_ex(("127.0.0.1", web)) != 0, "the web server outlived duv view"


def _serve_and_count_tiles(rrd: Path, shot: Path) -> int:
    from playwright.sync_api import sync_playwright

    from tests.test_gcs_web import CHROMIUM_ARGS, _listening_addresses, plot_tiles_with_series, shutil_which

    web, grpc = _free_port(), _free_port()
    p = _duv(
        "gcs", "--serve", str(rrd), "--web-port", str(web), "--grpc-port", str(grpc), "--duration", "120"
    )
    best = 0
    try:
        assert p.stderr is not None
        line = p.stderr.readline()
        assert line.startswith("web viewer: http://127.0.0.1:"), line
        if shutil_which("ss"):
            assert _listening_addresses((web, grpc)) == {"127.0.0.1"}
        url = line.split(": ", 1)[1].strip()
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            try:
                page = browser.new_page(viewport={"width": 1600, "height": 900})
                page.goto(url)
                deadline = time.monotonic() + 40.0
                while time.monotonic() < deadline:
                    page.wait_for_timeout(2000)  # a wall-clock server and browser: let it paint
                    page.screenshot(path=str(shot))
                    best = max(best, plot_tiles_with_series(shot))
                    if best >= 4:
                        break
            finally:
                browser.close()
    finally:
        p.terminate()
        p.wait(timeout=30)
    return best


@pytest.mark.slow  # chromium with software WebGL on 2 shared cores: ~50 s
@needs_browser
def test_gcs_serve_file_shows_the_recording_in_the_browser(tmp_path: Path) -> None:
    rrd = write_recording(tmp_path / "telemetry.rrd")
    tiles = _serve_and_count_tiles(rrd, tmp_path / "served.png")
    assert tiles >= 4, f"only {tiles} of 9 plot tiles show series; see {tmp_path / 'served.png'}"


@pytest.mark.slow
@needs_browser
def test_the_measure_fails_on_a_served_recording_without_series(tmp_path: Path) -> None:
    rrd = write_recording(tmp_path / "empty.rrd", series=False)
    assert _serve_and_count_tiles(rrd, tmp_path / "empty.png") < 4

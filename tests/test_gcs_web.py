"""``duv gcs --serve``: Rerun's web viewer on 127.0.0.1, opened in headless Chromium, shows our panels.

GIVEN ``duv gcs --serve`` listening for a vehicle, and the vehicle's MAVLink endpoint sending to it (stepped
in simulated time, a dive profile), WHEN Debian's chromium (driven by Playwright, never a downloaded browser)
opens the printed URL, THEN the viewer renders the blueprint's time-series panels with plotted lines: at
least four of the nine plot tiles hold coloured (series) pixels, which neither Rerun's welcome page nor
empty panels have. The same measure on a viewer pointed at a dead proxy must fail (the check can fail).
Both servers must listen on 127.0.0.1 only.
"""

from __future__ import annotations

import importlib.util
import math
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.udp_link import UdpLink
from tests.helpers.mavlink_bench import feed_sensors, paper_flight_software

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
WALL_LIMIT_S = 120.0
#: Software WebGL (SwiftShader inside Debian's chromium): no GPU on a CI runner.
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"]

pytestmark = [
    pytest.mark.skipif(not CHROMIUM.exists(), reason="no /usr/bin/chromium (apt-get install -y chromium)"),
    pytest.mark.skipif(importlib.util.find_spec("playwright") is None, reason="playwright is not installed"),
]


def _free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def plot_tiles_with_series(png: Path, min_pixels: int = 150) -> int:
    """How many of the 3 x 3 tiles of the plot area (right 60 % of the page, below the top bar) hold at
    least ``min_pixels`` saturated pixels: series lines are coloured, Rerun's chrome is grey and white."""
    import numpy as np
    from PIL import Image

    hsv = np.asarray(Image.open(png).convert("HSV"))
    h, w = hsv.shape[:2]
    coloured = (hsv[:, :, 1] > 120) & (hsv[:, :, 2] > 80)
    x0, y0 = int(0.4 * w), int(0.06 * h)
    tw, th = (w - x0) // 3, (int(0.95 * h) - y0) // 3
    n = 0
    for i in range(3):
        for j in range(3):
            tile = coloured[y0 + j * th : y0 + (j + 1) * th, x0 + i * tw : x0 + (i + 1) * tw]
            n += int(tile.sum()) >= min_pixels
    return n


def _browse(url: str, shot: Path, until: Callable[[], bool], step: Callable[[], None]) -> int:
    """Open ``url`` in headless chromium; screenshot every 2 s (while ``step`` keeps the vehicle going)
    until four tiles show series or ``until`` says stop; returns the last count."""
    from playwright.sync_api import sync_playwright

    best = 0
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1600, "height": 900})
            page.goto(url)
            next_shot = time.monotonic() + 5.0
            while not until():
                step()
                if time.monotonic() >= next_shot:
                    page.screenshot(path=str(shot))
                    best = plot_tiles_with_series(shot)
                    if best >= 4:
                        break
                    next_shot = time.monotonic() + 2.0
        finally:
            browser.close()
    return best


def _listening_addresses(ports: tuple[int, ...]) -> set[str]:
    out = subprocess.run(["ss", "-ltnH"], capture_output=True, text=True, check=False).stdout
    found = set()
    for line in out.splitlines():
        local = line.split()[3]
        host, _, port = local.rpartition(":")
        if port.isdigit() and int(port) in ports:
            found.add(host)
    return found


def test_the_web_viewer_renders_the_panels_with_live_data(tmp_path: Path) -> None:
    udp = _free_port(socket.SOCK_DGRAM)
    web, grpc = _free_port(socket.SOCK_STREAM), _free_port(socket.SOCK_STREAM)
    gcs = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "tools",
            "gcs",
            "--serve",
            "--connect",
            f"udp:127.0.0.1:{udp}",
            "--web-port",
            str(web),
            "--grpc-port",
            str(grpc),
            "--duration",
            str(WALL_LIMIT_S),
            "--quiet",
        ],
        cwd=ROOT,
        stderr=subprocess.PIPE,
        text=True,
    )
    shot = tmp_path / "gcs_web.png"
    try:
        assert gcs.stderr is not None
        line = gcs.stderr.readline()  # "web viewer: URL", printed once the server accepts connections
        assert line.startswith("web viewer: http://127.0.0.1:"), line
        url = line.split(": ", 1)[1].strip()
        if shutil_which("ss"):
            assert _listening_addresses((web, grpc)) == {"127.0.0.1"}
        fw = paper_flight_software()
        t = [0.0]
        with UdpLink(remote=("127.0.0.1", udp), local=("127.0.0.1", 0)) as link:
            endpoint = MavlinkEndpoint(fw, link)

            def step() -> None:  # 10 simulated seconds of a dive per call
                for _ in range(100):
                    t[0] = round(t[0] + 0.1, 6)
                    depth = 50.0 + 40.0 * math.sin(t[0] / 60.0)
                    feed_sensors(fw, t[0], depth_m=depth, pitch_rad=0.3 * math.sin(t[0] / 20.0))
                    fw.tick(t[0])
                    endpoint.service(t[0])
                time.sleep(0.05)  # a live vehicle: the ground station (another process) must keep up

            for _ in range(30):
                step()
            deadline = time.monotonic() + 90.0
            tiles = _browse(url, shot, lambda: time.monotonic() > deadline or gcs.poll() is not None, step)
        assert tiles >= 4, f"only {tiles} of 9 plot tiles show series; see {shot}"
    finally:
        gcs.terminate()  # duv gcs --serve stops its web server on SIGTERM
        gcs.wait(timeout=30)
    if shutil_which("ss"):
        assert not _listening_addresses((web, grpc)), "the web server outlived duv gcs"


def test_the_measure_fails_on_a_viewer_with_no_data(tmp_path: Path) -> None:
    """The constructed failure: the viewer pointed at a proxy nobody serves (Rerun's welcome page and an
    error) must not pass the measure."""
    web = _free_port(socket.SOCK_STREAM)
    dead = _free_port(socket.SOCK_STREAM)
    from tools.gcs.look import rerun_binary
    from tools.gcs.web import stop_group

    grpc = str(_free_port(socket.SOCK_STREAM))
    server = subprocess.Popen(
        [rerun_binary(), "--serve-web", "--bind", "127.0.0.1", "--port", grpc, "--web-viewer-port", str(web)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    shot = tmp_path / "empty.png"
    try:
        deadline = time.monotonic() + 30.0
        while not _accepts(web) and time.monotonic() < deadline:
            time.sleep(0.1)
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{dead}/proxy"
        stop = time.monotonic() + 20.0
        tiles = _browse(url, shot, lambda: time.monotonic() > stop, lambda: time.sleep(0.1))
    finally:
        stop_group(server)
    assert shot.exists() and tiles < 4


def _accepts(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.5)
        return s.connect_ex(("127.0.0.1", port)) == 0


def shutil_which(name: str) -> bool:
    import shutil

    return shutil.which(name) is not None

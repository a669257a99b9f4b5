"""``duv gcs --serve``: Rerun's web viewer on 127.0.0.1, fed live by the ground station, with our blueprint.

Rerun's own server (``rerun --serve-web --bind 127.0.0.1``, the venv's binary) hosts the web viewer over
HTTP (``--web-port``, default 9090) and a gRPC proxy (``--grpc-port``, default 9876); the ground station's
recording streams into the proxy with the blueprint as its default, and any browser on this machine opens
:attr:`WebViewer.url`. Both sockets are bound to 127.0.0.1 only (the Python SDK's ``serve_web_viewer``
would bind every interface): reach it from elsewhere through an SSH tunnel.

A finished recording (``duv gcs --serve FILE.rrd``, ``duv view FILE.rrd --web``) is handed to the same server
as a file argument: it loads the file (with the blueprint stored in it) into the proxy's buffer, and every
browser that connects is sent all of it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import time
from pathlib import Path
from typing import IO

import rerun as rr

from tools.gcs.blueprint import build_blueprint
from tools.gcs.look import rerun_binary
from userinput.errors import ConfigError

BIND = "127.0.0.1"
#: Wall seconds to wait for Rerun's server to accept connections.
START_TIMEOUT_S = 30.0


def _port_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((BIND, port))
        except OSError:
            return False
    return True


def _accepts(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.5)
        return s.connect_ex((BIND, port)) == 0


class WebViewer:
    """Rerun's web-viewer server as a child process; :meth:`recording` streams into it."""

    def __init__(
        self,
        web_port: int = 9090,
        grpc_port: int = 9876,
        log: IO[bytes] | None = None,
        rrd: Path | None = None,
    ) -> None:
        for flag, port in (("--web-port", web_port), ("--grpc-port", grpc_port)):
            if not 1 <= port <= 65535:
                raise ConfigError(flag, str(port), "must be a TCP port in [1, 65535]")
            if not _port_free(port):
                raise ConfigError(flag, str(port), f"port {port} on {BIND} is in use: pick another")
        self.web_port = web_port
        self.grpc_port = grpc_port
        if rrd is not None:
            check_recording(rrd)
        cmd = [
            rerun_binary(),
            *([str(rrd.resolve())] if rrd is not None else []),
            "--serve-web",
            "--bind",
            BIND,
            "--port",
            str(grpc_port),
            "--web-viewer-port",
            str(web_port),
        ]
        out = log if log is not None else subprocess.DEVNULL
        # its own process group: the venv's ``rerun`` is a wrapper that starts the real binary as a child,
        # and close() must stop both (terminating the wrapper alone orphans the server)
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=out, start_new_session=True
        )
        deadline = time.monotonic() + START_TIMEOUT_S
        while not (_accepts(grpc_port) and _accepts(web_port)):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise RuntimeError(f"rerun --serve-web did not start on {BIND}:{web_port}/{grpc_port}")
            time.sleep(0.1)

    @property
    def grpc_uri(self) -> str:
        """Where a recording connects (Rerun's proxy)."""
        return f"rerun+http://{BIND}:{self.grpc_port}/proxy"

    @property
    def url(self) -> str:
        """What to open in a browser: the web viewer, connected to the proxy."""
        return f"http://{BIND}:{self.web_port}/?url=rerun%2Bhttp://{BIND}:{self.grpc_port}/proxy"

    def recording(self) -> rr.RecordingStream:
        """A recording streaming into the server with the ground-station blueprint as its default."""
        rec = rr.RecordingStream("duv", send_properties=False)
        rec.connect_grpc(self.grpc_uri, default_blueprint=build_blueprint())
        return rec

    def close(self) -> None:
        """Stop the server and its children (idempotent)."""
        stop_group(self.proc)


def check_recording(rrd: Path) -> None:
    """ConfigError unless ``rrd`` is a readable Rerun recording (checked before any server starts)."""
    if rrd.suffix != ".rrd":
        raise ConfigError(str(rrd), "FILE", "must be a Rerun recording (.rrd), e.g. RUN/telemetry.rrd")
    if not rrd.is_file():
        raise ConfigError(str(rrd), "FILE", "no such recording (duv run writes RUN/telemetry.rrd)")
    with rrd.open("rb") as f:
        magic = f.read(4)
    if magic != b"RRF2":
        raise ConfigError(str(rrd), "FILE", f"is not a Rerun recording (starts {magic!r}, not b'RRF2')")


def stop_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGTERM the process group ``proc`` leads, SIGKILL it after 10 s; reap ``proc``."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=10)
            # the wrapper is gone; make sure nothing of its group is left
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            break
        except subprocess.TimeoutExpired:
            continue
    if proc.poll() is None:
        proc.wait(timeout=10)

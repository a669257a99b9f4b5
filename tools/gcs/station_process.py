"""``duv run``'s ground station in its own process: the vehicle's MAVLink bytes through a pipe.

In ``duv run`` the ground station only listens (it sends nothing up unless an operator asks), so its work,
decoding every MAVLink message and logging it to Rerun, is off the lockstep's critical path: nothing the
vehicle does waits for it. :class:`StationPipe` is the harness's end: it collects the datagrams that reach
the ground and writes them to the station process's stdin in batches; the process
(``python -m tools.gcs.station_process RRD NAME SEED``) runs the same
:class:`~tools.gcs.station.GroundStation` and recorder as the in-process one and writes telemetry.rrd when its
input ends. The recording holds the same messages, values and times: the bytes are the vehicle's, the
recording's times are the messages' ``time_boot_ms`` (simulated), and the station's own clock only signs
what it sends. On a second core the decoding runs beside the simulation instead of inside it.
"""

from __future__ import annotations

import contextlib
import queue
import subprocess
import sys
import threading
from pathlib import Path
from typing import Final

#: Bytes held before they are written to the pipe (~2 s of simulated telemetry at the default rates).
BATCH_BYTES: Final[int] = 1 << 16
#: Batches that may wait for the pipe (16 MB; the paper mission sends ~4 MB of telemetry in all).
QUEUE_BATCHES: Final[int] = 256


class StationProcessError(RuntimeError):
    """The ground station process failed (telemetry.rrd is not complete)."""


class StationPipe:
    """The harness's end of the station process: :meth:`feed` datagrams, :meth:`close` to finish the file.

    The batches go down the pipe from a writer thread, so the lockstep never waits on the pipe: while the
    station process starts (importing Rerun takes ~1 s) or falls behind for a moment, up to
    :data:`QUEUE_BATCHES` batches wait in memory instead of blocking the simulation. Past that bound the
    lockstep does wait (back-pressure), so a station that cannot keep up costs time, never data or unbounded
    memory. The thread releases the GIL while it writes; it holds no state the lockstep reads.
    """

    def __init__(
        self, rrd_path: Path, *, name: str, seed: int, waypoints: list[tuple[float, float]] | None = None
    ) -> None:
        self.rrd_path = rrd_path
        self._buf = bytearray()
        self.bytes_sent = 0
        wp = ";".join(f"{a!r},{b!r}" for a, b in waypoints or [])
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "tools.gcs.station_process", str(rrd_path), name, str(seed), wp],
            stdin=subprocess.PIPE,
        )
        self._queue: queue.Queue[bytes | None] = queue.Queue(maxsize=QUEUE_BATCHES)
        self._broken = False
        self._writer = threading.Thread(target=self._write_batches, name="station-pipe", daemon=True)
        self._writer.start()
        self._finished = False

    def feed(self, data: bytes) -> None:
        """One datagram that reached the ground (queued for the pipe when the batch is full)."""
        buf = self._buf
        buf += data
        if len(buf) >= BATCH_BYTES:
            self._hand_over()

    def _hand_over(self) -> None:
        if self._broken:
            raise self._early_exit()
        self.bytes_sent += len(self._buf)
        self._queue.put(bytes(self._buf))
        self._buf.clear()

    def _write_batches(self) -> None:
        stdin = self._proc.stdin
        assert stdin is not None
        while True:
            batch = self._queue.get()
            if batch is None:
                break
            if self._broken:
                continue  # keep draining so the lockstep never blocks on a dead process
            try:
                stdin.write(batch)
            except (BrokenPipeError, OSError, ValueError):
                self._broken = True
        with contextlib.suppress(BrokenPipeError, OSError, ValueError):  # a dead process: its code says why
            stdin.close()

    def _early_exit(self) -> StationProcessError:
        return StationProcessError(
            f"ground station process for {self.rrd_path} exited early (code {self._proc.poll()})"
        )

    def finish_input(self) -> None:
        """Send what is held and end the input; the process then writes the recording (see :meth:`close`)."""
        if self._finished:
            return
        self._finished = True
        if self._buf and not self._broken:
            self._hand_over()
        self._queue.put(None)

    def close(self) -> None:
        """End the input (if not yet) and wait for the process to write the recording."""
        self.finish_input()
        self._writer.join()
        code = self._proc.wait()
        if code != 0:
            raise StationProcessError(f"ground station process for {self.rrd_path} failed (exit code {code})")
        if self._broken:
            raise self._early_exit()


class _ListenOnly:
    """The station's link in the process: nothing arrives through it (input is stdin), sends go nowhere."""

    def send(self, data: bytes) -> None:
        pass

    def recv(self) -> bytes | None:
        return None


def record(
    stream: object,
    rrd_path: Path,
    *,
    name: str,
    seed: int,
    chunk: int = BATCH_BYTES,
    waypoints: list[tuple[float, float]] | None = None,
) -> int:
    """Decode the MAVLink byte ``stream`` (a binary file) into ``rrd_path``; returns the messages handled."""
    from tools.gcs.recorder import RerunRecorder
    from tools.gcs.recording import SIM_EPOCH_UNIX_S, open_recording
    from tools.gcs.station import GroundStation

    recording = open_recording(rrd_path, name=name, seed=seed)
    recorder = RerunRecorder(recording, flush_rows=0)  # one chunk per entity at close, as in process
    if waypoints:
        recorder.waypoints(0.0, waypoints)
    station = GroundStation(_ListenOnly(), recorder=recorder, clock_unix_s=lambda: SIM_EPOCH_UNIX_S)
    read = stream.read1 if hasattr(stream, "read1") else stream.read  # type: ignore[attr-defined]
    n = 0
    while True:
        data = read(chunk)
        if not data:
            break
        n += station.feed(data)
    recorder.close()
    recording.disconnect()
    return n


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.gcs.station_process RRD NAME SEED``: stdin's MAVLink bytes into RRD."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (3, 4) or not args[2].lstrip("-").isdigit():
        print("usage: python -m tools.gcs.station_process RRD NAME SEED [LAT,LON;...]", file=sys.stderr)
        return 2
    waypoints = [
        (float(a), float(b))
        for a, b in (p.split(",") for p in (args[3] if len(args) == 4 else "").split(";") if p)
    ]
    record(sys.stdin.buffer, Path(args[0]), name=args[1], seed=int(args[2]), waypoints=waypoints)
    return 0


if __name__ == "__main__":
    sys.exit(main())

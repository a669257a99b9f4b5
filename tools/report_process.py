"""``duv run``'s report.png drawn in its own process, warmed up while the mission flies.

matplotlib's first figure in a process costs about twice a later one (fonts, glyph caches, the 3-D axes'
machinery): ~1-1.5 s of a paper mission's ~8 s on this machine, all of it after the last step, where nothing
else runs beside it. With a second core (the condition under which the ground station gets its own process,
``tools.run_mission.use_station_process``), :class:`ReportProcess` starts ``python -m tools.report_process
PNG`` at the start of the run; the child imports matplotlib and draws a throw-away report while the lockstep
runs on the other core, then waits. At the end the run hands it the trace columns and the title
(:meth:`ReportProcess.render`) and the child draws report.png with the same :func:`tools.report.write_report`,
while the parent writes its other outputs. :meth:`ReportProcess.wait` returns once report.png is complete.
If the child fails, ``wait`` draws the report in this process instead (one line on stderr): a run never
ends without its report.
"""

from __future__ import annotations

import contextlib
import io
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np

#: Rows of the throw-away report the child draws to warm up (about a paper mission's 1 Hz trace).
WARMUP_ROWS = 9000


class ReportProcess:
    """The parent's end: start it early, :meth:`render` at the end, :meth:`wait` before the outputs move."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "tools.report_process", str(path)], stdin=subprocess.PIPE
        )
        self._job: tuple[dict[str, np.ndarray], str] | None = None

    def render(self, columns: dict[str, np.ndarray], title: str) -> None:
        """Hand over the trace columns and the title; the child draws while the caller goes on."""
        self._job = (columns, title)
        assert self._proc.stdin is not None
        try:
            pickle.dump((title, columns), self._proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            self._proc.stdin.close()
        except OSError:
            pass  # a broken pipe: the child is gone, and wait() draws the report here

    def wait(self) -> None:
        """Return once report.png is written (by the child, or here if the child failed)."""
        if self._proc.stdin is not None and not self._proc.stdin.closed:
            with contextlib.suppress(OSError):  # a broken pipe: the child is gone
                self._proc.stdin.close()
        code = self._proc.wait()
        if self._job is None:
            return
        if code != 0 or not self.path.is_file():
            print(f"[run] the report process failed (exit {code}); drawing report.png here", file=sys.stderr)
            from tools.report import write_report

            write_report(self._job[0], self.path, self._job[1])

    def kill(self) -> None:
        """Stop the child without a report (the run ended before its outputs)."""
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()


def _warm_up() -> None:
    """Draw a report of the right size into memory, so the real one finds matplotlib's caches filled."""
    from hil.trace import COLUMNS
    from tools.report import write_report

    t = np.arange(WARMUP_ROWS, dtype=float)
    columns = {name: np.sin(t / (100.0 + i)) for i, name in enumerate(COLUMNS)}
    columns["t_s"] = t
    columns["mode"] = (t // 900.0) % 11.0  # a dozen mode stretches: the shading's code paths warm up too
    write_report(columns, io.BytesIO(), "warm-up")


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.report_process PNG``: warm up, read (title, columns) from stdin, draw PNG."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or not args[0].endswith(".png"):
        print(
            "usage: python -m tools.report_process PNG (the run's report.png; it reads stdin)",
            file=sys.stderr,
        )
        return 2
    path = Path(args[0])
    # Behind the ground station process on the second core: its decoding keeps pace with the lockstep, and a
    # station that falls behind is what the run waits for at its end. The warm-up takes what is left.
    os.nice(10)
    _warm_up()
    try:
        title, columns = pickle.load(sys.stdin.buffer)
    except EOFError:  # the run ended without a report (it failed early): nothing to draw
        return 0
    from tools.report import write_report

    write_report(columns, path, title)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

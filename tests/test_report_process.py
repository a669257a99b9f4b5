"""tools/report_process.py: report.png drawn by a warmed-up child, the same bytes, never lost."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hil.trace import COLUMNS
from tools.report import write_report
from tools.report_process import ReportProcess


def _columns(n: int = 400) -> dict[str, np.ndarray]:
    t = np.arange(n, dtype=float)
    cols = {name: np.cos(t / (30.0 + i)) * (i + 1) for i, name in enumerate(COLUMNS)}
    cols["t_s"] = t
    return cols


def test_the_child_draws_the_same_png_as_this_process(tmp_path: Path) -> None:
    cols = _columns()
    proc = ReportProcess(tmp_path / "child.png")
    proc.render(cols, "a title")
    proc.wait()
    write_report(cols, tmp_path / "here.png", "a title")
    child = (tmp_path / "child.png").read_bytes()
    assert child[:8] == b"\x89PNG\r\n\x1a\n"
    assert child == (tmp_path / "here.png").read_bytes()


def test_a_dead_child_means_the_report_is_drawn_here(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    proc = ReportProcess(tmp_path / "r.png")
    proc.kill()  # gone before the run ends (killed, crashed)
    proc.render(_columns(), "t")
    proc.wait()
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "the report process failed" in capsys.readouterr().err


def test_a_run_that_ends_without_a_report_leaves_no_file(tmp_path: Path) -> None:
    proc = ReportProcess(tmp_path / "r.png")
    proc.wait()  # no render: the child reads end of input and exits 0
    assert not (tmp_path / "r.png").exists()


def test_the_child_without_its_one_argument_is_a_usage_line() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "tools.report_process"],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "usage: python -m tools.report_process PNG (the run's report.png; it reads stdin)"
    ]

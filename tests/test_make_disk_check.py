"""`make disk-check`: a fresh venv needs room; a full disk is one line and exit 2 before pip starts."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="no make on this machine")


def _check(**env: str) -> subprocess.CompletedProcess[str]:
    args = ["make", "--no-print-directory", "-s", "disk-check", *(f"{k}={v}" for k, v in env.items())]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=60, check=False)


def test_enough_room_passes_silently() -> None:
    out = _check(VENV_NEED_MB="1", TMP_NEED_MB="1")
    assert out.returncode == 0 and out.stderr == ""


CASES = [("VENV_NEED_MB", "a fresh .venv needs"), ("TMP_NEED_MB", "pip needs")]


@pytest.mark.parametrize(("knob", "where"), CASES)
def test_too_little_room_is_one_line_and_exit_2(knob: str, where: str) -> None:
    out = _check(**{"VENV_NEED_MB": "1", "TMP_NEED_MB": "1", knob: str(10**12)})
    assert out.returncode == 2
    first = out.stderr.splitlines()[0]
    assert first.startswith("make venv: ") and where in first and knob in first and "MB free" in first

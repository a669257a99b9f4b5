"""The layering in the README is a contract: firmware_py never imports sim, hil or tools; protocol imports
nothing of ours. import-linter checks the static imports; this test runs it so pytest enforces it too."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold() -> None:
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    proc = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "broken" not in proc.stdout.lower().replace("0 broken", "")


def test_firmware_sources_name_no_forbidden_package() -> None:
    """A belt to import-linter's braces: no dynamic import by string either."""
    for path in (ROOT / "firmware_py").rglob("*.py"):
        text = path.read_text()
        for banned in ("import sim", "from sim", "import hil", "from hil", "import tools", "from tools"):
            assert banned not in text, f"{path} mentions '{banned}'"

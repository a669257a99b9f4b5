"""Output directories that appear whole or not at all.

Every long job (``duv run``, ``duv fleet``, ``duv fields``) writes into a hidden temporary directory beside
its output directory and moves it into place only when everything is written, so a failed or interrupted
run leaves nothing half-written, and the previous output stays until the new one is complete.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def staged_dir(out_dir: Path) -> Iterator[Path]:
    """Yield a fresh temporary directory: on success it replaces ``out_dir``; on an exception it goes."""
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        yield tmp
        os.chmod(tmp, 0o755)  # mkdtemp makes it private; the finished output is an ordinary directory
        if out_dir.exists():
            shutil.rmtree(out_dir)
        tmp.rename(out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)

"""Repository files the fuzz targets start from (stock missions, scenarios, parameter sets)."""

from __future__ import annotations

from pathlib import Path
from typing import Final

ROOT: Final[Path] = Path(__file__).resolve().parents[2]
MISSION: Final[Path] = ROOT / "missions" / "hil_short_argo.toml"

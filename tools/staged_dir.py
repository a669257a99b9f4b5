"""Output directories that appear whole or not at all, and never replace what is not ours.

The implementation and the rule (a marker file, checks before any work, staging folders removed on signals
and after crashes) live in :mod:`tools.output_dir`; this module keeps the name the writers import.
"""

from __future__ import annotations

from tools.output_dir import MARKER, check_out_dir, is_ours, staged_dir

__all__ = ["MARKER", "check_out_dir", "is_ours", "staged_dir"]

"""Comparing missions and items: NaN equals NaN, floats within ``rel`` (degree-radian conversions)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any


def same(a: Any, b: Any, rel: float = 1e-12) -> bool:
    """Deep equality of dataclasses, tuples and numbers; NaN == NaN; floats within ``rel``."""
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        if type(a) is not type(b):
            return False
        return all(same(getattr(a, f.name), getattr(b, f.name), rel) for f in dataclasses.fields(a))
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(same(x, y, rel) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        fa, fb = float(a), float(b)
        if math.isnan(fa) or math.isnan(fb):
            return math.isnan(fa) and math.isnan(fb)
        return math.isclose(fa, fb, rel_tol=rel, abs_tol=rel)
    return bool(a == b)


def first_difference(a: Any, b: Any, rel: float = 1e-12) -> str:
    """Where ``a`` and ``b`` differ first (for assertion messages)."""
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            if not same(x, y, rel):
                return f"[{i}]: {x!r} != {y!r}"
        return f"lengths {len(a)} != {len(b)}"
    return f"{a!r} != {b!r}"

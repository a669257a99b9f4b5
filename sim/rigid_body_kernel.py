"""How the rigid body's RK4 step runs: compiled natively, compiled by numba, or interpreted; the same bits.

The arithmetic is :mod:`sim.rigid_body_math` (:func:`~sim.rigid_body_math.rates`,
:func:`~sim.rigid_body_math.rk4`). ``DUV_PLANT_KERNEL`` chooses how it runs, once per process:

- ``native`` (the default when the native build is loaded, ``make native``): the module compiled to C with the
  rest of the build. :class:`~sim.dynamics.RigidBody` then calls it directly, the state going in and out as a
  C struct of 13 doubles; no numba import, no kernel to load.
- ``numba`` (the default otherwise): compiled on first use from the module's source and cached on disk next
  to it (``__pycache__``; numba's user-wide cache directory when that is read-only), so only the first run on
  a fresh clone pays the compilation (~1 s here; a process loads the cached code in ~0.3 s). Where no cache
  directory is writable each process compiles it.
- ``python``: the same source, interpreted (also what ``numba`` falls back to when numba does not import).

All three give the same bits: no fast-math, no fused multiply-add, ``sqrt`` correctly rounded and
``sin``/``cos``/``atan2``/``asin`` the C library's, as in CPython. ``tests/test_plant_kernel.py`` checks the
compiled kernels against the interpreted source, and the mission's can.log and trace are byte-identical.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any, Final, TypeVar, cast

import duv_native
from sim import rigid_body_math
from sim.rigid_body_math import G_MPS2, State
from userinput.errors import ConfigError

#: ``native`` (the native build), ``numba`` (compiled from the source), ``python`` (the source, interpreted).
KERNELS: Final = ("native", "numba", "python")

_F = TypeVar("_F", bound=Callable[..., Any])
_SOURCE: Final = Path(__file__).with_name("rigid_body_math.py")


def source_module(name: str = "sim._rigid_body_math_source") -> ModuleType:
    """A fresh copy of :mod:`sim.rigid_body_math` run from its source, even when the native build compiled it
    (numba compiles Python functions; the tests compare the compiled kernels with these). It is registered in
    ``sys.modules`` as ``name``: numba's disk cache finds a function's globals through its module's name."""
    spec = importlib.util.spec_from_file_location(name, _SOURCE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _jit(f: _F) -> _F:
    import numba

    try:  # nogil: a Dask worker's other threads may run while a step computes; cache: compile once per clone
        return cast(_F, numba.njit(cache=True, nogil=True)(f))
    except RuntimeError:  # no writable cache directory (a read-only checkout): compile in every process
        return cast(_F, numba.njit(nogil=True)(f))


def _choose() -> tuple[str, Callable[..., State], Callable[..., State]]:
    default = "native" if duv_native.STATUS.active else "numba"
    wanted = os.environ.get("DUV_PLANT_KERNEL", default)
    if wanted not in KERNELS:
        raise ConfigError(
            "environment", "DUV_PLANT_KERNEL", f"must be one of {', '.join(KERNELS)} (got {wanted!r})"
        )
    if wanted == "native":
        if not duv_native.STATUS.active:
            raise ConfigError(
                "environment",
                "DUV_PLANT_KERNEL",
                f"native needs the native build (make native); it is not loaded: {duv_native.STATUS.reason}",
            )
        return "native", rigid_body_math.rates, rigid_body_math.rk4
    source = source_module(
        "sim._rigid_body_math_numba" if wanted == "numba" else "sim._rigid_body_math_source"
    )
    if wanted == "numba":
        try:
            import numba  # noqa: F401
        except ImportError:  # an install without numba: interpreted, the same results
            return "python", source.rates, source.rk4
        # rk4 calls rates through the module's globals: numba must find the compiled one there
        source.rates = _jit(source.rates)  # type: ignore[attr-defined]  # a module made from a file
        return "numba", source.rates, _jit(source.rk4)
    return "python", source.rates, source.rk4


#: The kernel this process runs (``native``, ``numba`` or ``python``), chosen once at import.
KERNEL: str
#: dx/dt of a state (see :func:`sim.rigid_body_math.rates`), run as :data:`KERNEL` says.
rates: Callable[..., State]
#: One RK4 step (see :func:`sim.rigid_body_math.rk4`), run as :data:`KERNEL` says.
rk4: Callable[..., State]
KERNEL, rates, rk4 = _choose()

__all__ = ["G_MPS2", "KERNEL", "KERNELS", "State", "rates", "rk4", "source_module"]

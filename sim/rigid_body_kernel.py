"""How the rigid body's RK4 step runs: compiled by the native build, or interpreted; the same bits.

The arithmetic is :mod:`sim.rigid_body_math` (:func:`~sim.rigid_body_math.rates`,
:func:`~sim.rigid_body_math.rk4`), and :class:`~sim.dynamics.RigidBody` calls it directly. Under the native
build (``make native``, mypyc) that module is compiled with the rest of the per-step path, so the call is
compiled to compiled with the state going in and out as a C struct of 13 doubles; without it the same source
is interpreted. There is no other kernel: the project's one accelerator is the mypyc build
(docs/architecture.md, "Accelerator", says why numba's plant kernel was deleted).

Both give the same bits: no fast-math, no fused multiply-add, ``sqrt`` correctly rounded and
``sin``/``cos``/``atan2``/``asin`` the C library's, as in CPython. ``tests/test_plant_kernel.py`` checks the
compiled kernel against the interpreted source, and the mission's can.log and trace are byte-identical.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Final

import duv_native
from sim.rigid_body_math import G_MPS2, State, rates, rk4

#: ``native`` (sim.rigid_body_math compiled by the native build) or ``python`` (its source, interpreted).
KERNELS: Final = ("native", "python")

_SOURCE: Final = Path(__file__).with_name("rigid_body_math.py")


def source_module(name: str = "sim._rigid_body_math_source") -> ModuleType:
    """A fresh copy of :mod:`sim.rigid_body_math` run from its source, even when the native build compiled it
    (the tests compare the compiled kernel with it). It is registered in ``sys.modules`` as ``name``."""
    spec = importlib.util.spec_from_file_location(name, _SOURCE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


#: The kernel this process runs: ``native`` when the native build is loaded, else ``python``.
KERNEL: Final[str] = "native" if duv_native.STATUS.active else "python"

__all__ = ["G_MPS2", "KERNEL", "KERNELS", "State", "rates", "rk4", "source_module"]

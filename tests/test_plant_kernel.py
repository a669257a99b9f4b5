"""The plant's RK4 kernel: sim.rigid_body_math, compiled by the native build or interpreted; the same bits.

There is one accelerator (the mypyc build, docs/architecture.md "Accelerator"): numba's plant kernel is gone,
and no step of the plant imports numba.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import cast

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import duv_native
from sim import rigid_body_kernel as kernel
from sim import rigid_body_math
from sim.rigid_body_math import State
from tools.bench.plant_bench import _plant

ROOT = Path(__file__).resolve().parents[1]

_FLOAT = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False, allow_infinity=False)


def _body_tuples() -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    body = _plant().body  # type: ignore[attr-defined]
    return body._inputs, body._solve, body._coef


SOURCE = kernel.source_module()  # the functions interpreted, whatever this process compiled


def test_the_kernel_is_native_exactly_when_the_native_build_runs() -> None:
    assert kernel.rk4 is rigid_body_math.rk4 and kernel.rates is rigid_body_math.rates
    if duv_native.STATUS.active:
        assert kernel.KERNEL == "native"
        assert not hasattr(rigid_body_math.rk4, "__code__") and rigid_body_math.__file__.endswith(".so")
    else:
        assert kernel.KERNEL == "python"
        assert hasattr(rigid_body_math.rk4, "__code__")  # a Python function: the source runs


def _state(state: list[float], depth: float) -> State:
    x = list(state)
    x[2] = depth  # across the free surface (the submerged fraction's branches)
    q = math.sqrt(sum(v * v for v in x[3:7])) or 1.0
    x[3:7] = [v / q for v in x[3:7]]
    return cast(State, tuple(x))


@settings(max_examples=300, deadline=None)
@given(
    st.lists(_FLOAT, min_size=13, max_size=13),
    st.floats(min_value=-3.0, max_value=3.0),
    st.floats(min_value=-0.5, max_value=0.5),
)
def test_the_kernel_is_the_interpreted_source_bit_for_bit(
    state: list[float], depth: float, current: float
) -> None:
    inputs, solve, coef = _body_tuples()
    x = _state(state, depth)
    env = (*inputs[:5], current, -current, 0.0, *inputs[8:])
    for hydro in (True, False):
        assert kernel.rates(x, env, solve, coef, hydro, hydro) == SOURCE.rates(
            x, env, solve, coef, hydro, hydro
        )
        args = (x, 0.1, env, solve, coef, hydro, hydro)
        try:
            want = SOURCE.rk4(*args)
        except ZeroDivisionError:  # a drawn state whose step degenerates: the kernel must fail alike
            with pytest.raises(ZeroDivisionError):
                kernel.rk4(*args)
        else:
            assert kernel.rk4(*args) == want


_RUN = r"""
import json, sys
from tools.bench.plant_bench import _plant
from sim import rigid_body_kernel
p = _plant()
for _ in range(3000):
    p.step()
print(json.dumps({"kernel": rigid_body_kernel.KERNEL, "x": [repr(v) for v in p.x],
                  "numba_imported": "numba" in sys.modules}))
"""


def _run(native: str) -> dict[str, object]:
    env = dict(os.environ, DUV_NATIVE=native)
    out = subprocess.run(
        [sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout)  # type: ignore[no-any-return]


def test_a_plant_run_is_identical_compiled_or_interpreted_and_never_imports_numba() -> None:
    interpreted = _run("0")
    assert interpreted["kernel"] == "python"
    assert interpreted["numba_imported"] is False
    if duv_native.STATUS.active:  # and the native build's kernel
        native = _run("1")
        assert (native["kernel"], native["numba_imported"]) == ("native", False)
        assert native["x"] == interpreted["x"]
    depth = float(interpreted["x"][2])  # type: ignore[index]
    assert depth > 50.0  # 300 s of a sinking hull: the comparison covers a real trajectory

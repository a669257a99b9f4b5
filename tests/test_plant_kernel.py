"""The plant's compiled RK4 kernels (native, numba): the defaults, and the same bits as the source."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

import duv_native
from sim import rigid_body_kernel as kernel
from sim import rigid_body_math
from tools.bench.plant_bench import _plant

ROOT = Path(__file__).resolve().parents[1]

_FLOAT = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False, allow_infinity=False)


def _body_tuples() -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    body = _plant().body  # type: ignore[attr-defined]
    return body._inputs, body._solve, body._coef


SOURCE = kernel.source_module()  # the functions interpreted, whatever this process compiled


def test_a_compiled_kernel_is_the_default() -> None:
    """Native with the native build, else numba (pinned): a silent fall-back to Python would cost ~2x."""
    if duv_native.STATUS.active:
        assert kernel.KERNEL == "native"
        assert kernel.rk4 is rigid_body_math.rk4
        assert not hasattr(rigid_body_math, "__code__") and rigid_body_math.__file__.endswith(".so")
    else:
        assert kernel.KERNEL == "numba"
        assert hasattr(kernel.rk4, "py_func")


@settings(max_examples=300, deadline=None)
@given(
    st.lists(_FLOAT, min_size=13, max_size=13),
    st.floats(min_value=-3.0, max_value=3.0),
    st.floats(min_value=-0.5, max_value=0.5),
)
def test_compiled_rates_are_the_interpreted_rates_bit_for_bit(
    state: list[float], depth: float, current: float
) -> None:
    inputs, solve, coef = _body_tuples()
    x = list(state)
    x[2] = depth  # across the free surface (the submerged fraction's branches)
    q = math.sqrt(sum(v * v for v in x[3:7])) or 1.0
    x[3:7] = [v / q for v in x[3:7]]
    env = (*inputs[:5], current, -current, 0.0, *inputs[8:])
    for hydro in (True, False):
        args = (tuple(x), env, solve, coef, hydro, hydro)
        assert kernel.rates(*args) == SOURCE.rates(*args)


_RUN = r"""
import json, sys
from tools.bench.plant_bench import _plant
from sim import rigid_body_kernel
p = _plant()
for _ in range(3000):
    p.step()
print(json.dumps({"kernel": rigid_body_kernel.KERNEL, "x": [repr(v) for v in p.x]}))
"""


def _run(kernel_name: str) -> dict[str, object]:
    env = dict(os.environ, DUV_PLANT_KERNEL=kernel_name)
    out = subprocess.run(
        [sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout)  # type: ignore[no-any-return]


def test_a_plant_run_is_identical_with_the_kernel_compiled_or_interpreted() -> None:
    compiled = _run("numba")
    interpreted = _run("python")
    assert (compiled["kernel"], interpreted["kernel"]) == ("numba", "python")
    assert compiled["x"] == interpreted["x"]
    if duv_native.STATUS.active:  # and the native build's kernel
        native = _run("native")
        assert native["kernel"] == "native"
        assert native["x"] == interpreted["x"]
    depth = float(compiled["x"][2])  # type: ignore[index]
    assert depth > 50.0  # 300 s of a sinking hull: the comparison covers a real trajectory


def _duv_run_stderr(**env: str) -> list[str]:
    """stderr lines of ``duv run`` of a short mission with ``env`` added, which must exit 2."""
    out = subprocess.run(
        [sys.executable, "-m", "tools", "run", "missions/hil_short_argo.toml"],
        cwd=ROOT,
        env=dict(os.environ, **env),
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    return out.stderr.strip().splitlines()


def test_native_without_the_native_build_is_a_one_line_error() -> None:
    assert _duv_run_stderr(DUV_PLANT_KERNEL="native", DUV_NATIVE="0") == [
        "duv: error: environment: field 'DUV_PLANT_KERNEL': native needs the native build (make native); "
        "it is not loaded: DUV_NATIVE=0"
    ]


def test_an_unknown_kernel_is_a_one_line_error() -> None:
    assert _duv_run_stderr(DUV_PLANT_KERNEL="fortran") == [
        "duv: error: environment: field 'DUV_PLANT_KERNEL': must be one of native, numba, python "
        "(got 'fortran')"
    ]


def test_without_a_cache_directory_the_kernel_is_still_compiled() -> None:
    """A read-only checkout (as the CI VM mounts it) has no cache locator: numba compiles in each process."""
    namespace: dict[str, object] = {}
    exec("def f(x):\n    return 0.5 * x + 1.0\n", namespace)  # no source file: numba finds no cache locator
    f = kernel._jit(namespace["f"])  # type: ignore[type-var]
    assert f(3.0) == 2.5
    assert hasattr(f, "py_func")  # a numba dispatcher, not the Python function handed in


def test_building_a_plant_loads_the_kernel_before_the_first_step() -> None:
    """A paced or real-time run must not stall at its first step while numba loads (its live link is up)."""
    code = (
        "from sim import rigid_body_kernel as k\n"
        "before = len(k.rk4.signatures)\n"
        "from tools.bench.plant_bench import _plant\n"
        "p = _plant()\n"
        "print(before, len(k.rk4.signatures), p.steps)\n"
    )
    env = dict(os.environ, DUV_PLANT_KERNEL="numba")  # the kernel that loads (native has nothing to load)
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["0", "1", "0"]  # loaded by the constructor, no step taken

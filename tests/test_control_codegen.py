"""The generated backstepping code is exactly what the sympy derivation produces, and agrees with it."""

from __future__ import annotations

import math

import numpy as np
import pytest

sympy = pytest.importorskip("sympy")

from firmware_py.control._backstepping_gen import LAW_OUTPUTS, backstepping_terms  # noqa: E402
from firmware_py.control.model import ControlModel  # noqa: E402
from tools.codegen import backstepping_derivation as bd  # noqa: E402
from tools.codegen._simplified_rhs_gen import simplified_rhs  # noqa: E402


@pytest.fixture(scope="module")
def derivation() -> bd.Derivation:
    return bd.derive()


def test_committed_generated_code_is_byte_identical_to_a_fresh_generation() -> None:
    generated = bd.generate()
    assert set(generated) == {bd.LAW_PATH, bd.RHS_PATH}
    for path, text in generated.items():
        assert path.read_text() == text, (
            f"{path} is stale: run python -m tools.codegen.backstepping_derivation"
        )
    assert bd.main(["--check"]) == 0


def _random_point(rng: np.random.Generator) -> tuple[list[float], list[float], list[float], list[float]]:
    x = [
        rng.uniform(-0.5, 0.5),  # phi
        rng.uniform(-1.2, 1.2),  # theta (away from +-90 deg)
        rng.uniform(-3, 3),  # psi
        rng.uniform(0.05, 0.8),  # u
        rng.uniform(-0.05, 0.05),
        rng.uniform(-0.05, 0.05),
        rng.uniform(-0.1, 0.1),
        rng.uniform(-0.1, 0.1),
        rng.uniform(-0.1, 0.1),
        rng.uniform(-0.2, 0.17),
        rng.uniform(-math.pi, math.pi),
        rng.uniform(-1.5, 1.5),
    ]
    ref = [float(v) for v in rng.uniform(-1.0, 1.0, size=11)]
    c = [float(v) for v in rng.uniform(0.5, 3.0, size=8)]
    k = ControlModel().gen_params()
    k = [v * float(rng.uniform(0.8, 1.2)) for v in k]  # not only the default constants
    return x, ref, c, k


def test_generated_law_agrees_with_sympy_at_random_points(derivation: bd.Derivation) -> None:
    d = derivation
    f = sympy.lambdify([d.x, d.ref, d.c, d.k], list(d.law), modules="math")
    rng = np.random.default_rng(20220921)
    out = [0.0] * len(LAW_OUTPUTS)
    for _ in range(50):
        x, ref, c, k = _random_point(rng)
        expected = f(x, ref, c, k)
        backstepping_terms(x, ref, c, k, out)
        for name, got, want in zip(LAW_OUTPUTS, out, expected, strict=True):
            assert got == pytest.approx(want, rel=1e-9, abs=1e-9), name


def test_generated_model_agrees_with_sympy_at_random_points(derivation: bd.Derivation) -> None:
    d = derivation
    f = sympy.lambdify([d.x, d.u, d.k], list(d.rhs), modules="math")
    rng = np.random.default_rng(7)
    out = [0.0] * 12
    for _ in range(50):
        x, _, _, k = _random_point(rng)
        uc = [float(v) for v in rng.uniform(-0.01, 0.01, size=3)]
        backstep_expected = f(x, uc, k)
        simplified_rhs(x, uc, k, out)
        assert out == pytest.approx(backstep_expected, rel=1e-12, abs=1e-12)


def test_the_model_has_the_restored_signs() -> None:
    """Heavy and nose down accelerates; mass forward pitches nose down; heavy and level sinks."""
    k = ControlModel().gen_params()
    out = [0.0] * 12
    x = [0.0, -0.5, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]
    simplified_rhs(x, (0.0, 0.0, 0.0), k, out)
    x_light = list(x)
    x_light[11] = 0.0
    out_light = [0.0] * 12
    simplified_rhs(x_light, (0.0, 0.0, 0.0), k, out_light)
    assert out[3] > out_light[3]  # heavier, pointing down: more surge acceleration
    x_fwd = [0.0] * 12
    x_fwd[9] = 0.05
    simplified_rhs(x_fwd, (0.0, 0.0, 0.0), k, out)
    simplified_rhs([0.0] * 12, (0.0, 0.0, 0.0), k, out_light)
    assert out[7] < out_light[7]  # mass forward: nose-down pitch acceleration
    x_heavy = [0.0] * 12
    x_heavy[11] = 0.5
    simplified_rhs(x_heavy, (0.0, 0.0, 0.0), k, out)
    assert out[5] > 0.0  # heavy at level: heave (z down) accelerates downwards

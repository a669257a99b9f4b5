"""Derive the MIMO backstepping law for the DUV's simplified model (paper Sec. 3) with sympy; generate code.

Run ``python -m tools.codegen.backstepping_derivation`` to regenerate
``firmware_py/control/_backstepping_gen.py`` (the control law's terms) and
``tools/codegen/_simplified_rhs_gen.py`` (the simplified model, for the test simulator);
``--check`` exits 1 when a committed file differs from what the derivation produces.

The simplified model (paper Eqs. 28-39, signs restored; state x1..x12 = phi, theta, psi, u, v, w, p, q, r,
r_mrx, gamma, m_b; inputs u1..u3 = r_mrx_dot, gamma_dot, m_b_dot):

* Euler kinematics for phi, theta, psi (z down, pitch positive nose up).
* Surge ``u_dot = (-K_D0 u^2 - m_b g sin theta) / M1``: heavy (m_b > 0) and nose down (theta < 0) accelerates.
* Sway and heave with the Coriolis term ``M1 u r`` / ``M1 u q``, linear side force, lift and drag, and the
  net weight ``m_b g`` (the hull is neutral at m_b = 0).
* Roll, pitch, yaw rates: quasi-steady hydrodynamic moments (``K alpha V^2`` with ``alpha ~ w/u``,
  ``V^2 ~ u^2``), the Munk moments ``(M3 - M1) u w`` and ``(M1 - M2) u v``, and the exact gravity moments of
  the fixed mass, the moving/rotating mass at ``(x_mr0 + r_mrx, -R_mr sin gamma, R_mr cos gamma)`` and the
  ballast. Inertia is constant (``J = I_rb + I_mr0 + I_f``); gyroscopic ``(J2 - J3) q r`` terms, the gamma
  dependence of the inertia and the internal-mass momentum terms are dropped ("weak coupling").

The law: errors ``z2 = theta - theta_r``, ``z3 = psi - psi_r`` (wrapped), ``z4 = u - u_r`` against a smooth
reference (theta_r, psi_r with three derivatives, u_r with two). Chains
``z8 = z2' + c2 z2``, ``z10 = z8' + c8 z8``; ``z9 = z3' + c3 z3``, ``z11 = z9' + c9 z9``;
``z12 = z4' + c4 z4``.
Requiring ``z10' = -c10 z10``, ``z11' = -c11 z11``, ``z12' = -c12 z12`` gives equations linear in the inputs:

    z12' = a33 u3 + b3                      ->  u3
    z10' = A11 u1 + A12 u2 + A13 u3 + b1    \\
    z11' = A21 u1 + A22 u2 + A23 u3 + b2    /  ->  2x2 solve for (u1, u2)

The generated function returns the z's and these coefficients; the flight code does the (guarded) solves.
In closed loop ``z2' = -c2 z2 + z8``, ``z8' = -c8 z8 + z10``, ``z10' = -c10 z10`` (and the same for heading,
speed), so ``V = sum z^2 / 2`` has ``V' = -c2 z2^2 + z2 z8 - c8 z8^2 + z8 z10 - c10 z10^2 + ...``
(paper Eq. 62).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

ROOT = Path(__file__).resolve().parents[2]
LAW_PATH = ROOT / "firmware_py" / "control" / "_backstepping_gen.py"
RHS_PATH = ROOT / "tools" / "codegen" / "_simplified_rhs_gen.py"

STATE_NAMES: tuple[str, ...] = ("phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "r_mrx", "gamma", "m_b")
INPUT_NAMES: tuple[str, ...] = ("u1", "u2", "u3")
#: Reference: theta_r and derivatives, heading error (wrapped psi - psi_r) and psi_r derivatives, u_r and two.
REF_NAMES: tuple[str, ...] = (
    "th_r",
    "th_r1",
    "th_r2",
    "th_r3",
    "e_psi",
    "ps_r1",
    "ps_r2",
    "ps_r3",
    "u_r",
    "u_r1",
    "u_r2",
)
GAIN_NAMES: tuple[str, ...] = ("c2", "c3", "c4", "c8", "c9", "c10", "c11", "c12")
#: Model constants, in the order the generated functions expect them (ControlModel.gen_params()).
PARAM_NAMES: tuple[str, ...] = (
    "g",
    "m_rb",
    "x_rb",
    "z_rb",
    "m_mr",
    "R_mr",
    "x_mr0",
    "x_b",
    "z_b",
    "M1",
    "M2",
    "M3",
    "J1",
    "J2",
    "J3",
    "K_D0",
    "K_L0",
    "K_L",
    "K_beta",
    "K_MR",
    "K_p",
    "K_M0",
    "K_M",
    "K_q",
    "K_MY",
    "K_r",
)
#: Outputs of the generated law function, in order.
LAW_OUTPUTS: tuple[str, ...] = (
    "z2",
    "z3",
    "z4",
    "z8",
    "z9",
    "z10",
    "z11",
    "z12",
    "A11",
    "A12",
    "A13",
    "b1",
    "A21",
    "A22",
    "A23",
    "b2",
    "a33",
    "b3",
)


@dataclass(frozen=True)
class Derivation:
    """The symbols and expressions of the derivation (tests evaluate them against the generated code)."""

    x: tuple[sp.Symbol, ...]
    u: tuple[sp.Symbol, ...]
    ref: tuple[sp.Symbol, ...]
    c: tuple[sp.Symbol, ...]
    k: tuple[sp.Symbol, ...]
    rhs: tuple[sp.Expr, ...]  # x_dot = rhs(x, u, k); psi enters nowhere
    law: tuple[sp.Expr, ...]  # LAW_OUTPUTS as functions of (x, ref, c, k)


def simplified_model(
    x: tuple[sp.Symbol, ...], u: tuple[sp.Symbol, ...], k: dict[str, sp.Symbol]
) -> tuple[sp.Expr, ...]:
    """The right-hand side of the simplified model (see the module docstring for what is kept)."""
    phi, theta, _psi, uu, v, w, p, q, r, r_mrx, gamma, m_b = x
    g = k["g"]
    sphi, cphi, sth, cth = sp.sin(phi), sp.cos(phi), sp.sin(theta), sp.cos(theta)
    # Gravity direction in the body frame (z down): R^T k.
    gb = sp.Matrix([-sth, sphi * cth, cphi * cth])

    def gravity_moment(mass: sp.Expr, pos: sp.Matrix) -> sp.Matrix:
        return mass * g * pos.cross(gb)

    r_rb = sp.Matrix([k["x_rb"], 0, k["z_rb"]])
    r_mr = sp.Matrix([k["x_mr0"] + r_mrx, -k["R_mr"] * sp.sin(gamma), k["R_mr"] * sp.cos(gamma)])
    r_b = sp.Matrix([k["x_b"], 0, k["z_b"]])
    G = gravity_moment(k["m_rb"], r_rb) + gravity_moment(k["m_mr"], r_mr) + gravity_moment(m_b, r_b)

    phi_dot = p + (q * sphi + r * cphi) * sp.tan(theta)
    theta_dot = q * cphi - r * sphi
    psi_dot = (q * sphi + r * cphi) / cth
    u_dot = (-k["K_D0"] * uu**2 - m_b * g * sth) / k["M1"]
    v_dot = (-k["M1"] * uu * r + (k["K_beta"] - k["K_D0"]) * uu * v + m_b * g * sphi * cth) / k["M2"]
    w_dot = (
        k["M1"] * uu * q - (k["K_L"] + k["K_D0"]) * uu * w - k["K_L0"] * uu**2 + m_b * g * cphi * cth
    ) / k["M3"]
    p_dot = (k["K_MR"] * uu * v + k["K_p"] * p * uu**2 + G[0]) / k["J1"]
    q_dot = (
        (k["M3"] - k["M1"]) * uu * w + k["K_M0"] * uu**2 + k["K_M"] * uu * w + k["K_q"] * q * uu**2 + G[1]
    ) / k["J2"]
    r_dot = ((k["M1"] - k["M2"]) * uu * v + k["K_MY"] * uu * v + k["K_r"] * r * uu**2 + G[2]) / k["J3"]
    return (phi_dot, theta_dot, psi_dot, u_dot, v_dot, w_dot, p_dot, q_dot, r_dot, u[0], u[1], u[2])


def derive() -> Derivation:
    """Build the simplified model and the backstepping chain; return every expression."""
    x = tuple(sp.Symbol(n, real=True) for n in STATE_NAMES)
    u = tuple(sp.Symbol(n, real=True) for n in INPUT_NAMES)
    ref = tuple(sp.Symbol(n, real=True) for n in REF_NAMES)
    c = tuple(sp.Symbol(n, positive=True) for n in GAIN_NAMES)
    kd = {n: sp.Symbol(n, real=True) for n in PARAM_NAMES}
    k = tuple(kd[n] for n in PARAM_NAMES)
    rhs = simplified_model(x, u, kd)
    th_r, th_r1, th_r2, th_r3, e_psi, ps_r1, ps_r2, ps_r3, u_r, u_r1, u_r2 = ref
    c2, c3, c4, c8, c9, c10, c11, c12 = c

    # Time derivative along the model. The heading error e_psi = psi - psi_r moves as psi_dot - psi_r'.
    ref_rates = {th_r: th_r1, th_r1: th_r2, th_r2: th_r3, ps_r1: ps_r2, ps_r2: ps_r3, u_r: u_r1, u_r1: u_r2}

    def D(expr: sp.Expr) -> sp.Expr:
        out = sum((sp.diff(expr, xi) * fi for xi, fi in zip(x, rhs, strict=True)), sp.Integer(0))
        out += sp.diff(expr, e_psi) * (rhs[2] - ps_r1)
        for sym, rate in ref_rates.items():
            out += sp.diff(expr, sym) * rate
        return out

    z2 = x[1] - th_r
    z8 = D(z2) + c2 * z2
    z10 = D(z8) + c8 * z8
    e10 = D(z10) + c10 * z10  # = 0 in closed loop
    z3 = e_psi
    z9 = D(z3) + c3 * z3
    z11 = D(z9) + c9 * z9
    e11 = D(z11) + c11 * z11
    z4 = x[3] - u_r
    z12 = D(z4) + c4 * z4
    e12 = D(z12) + c12 * z12

    u1, u2, u3 = u
    for name, expr in (("z8", z8), ("z10", z10), ("z9", z9), ("z11", z11), ("z12", z12)):
        assert not expr.has(u1, u2, u3), f"{name} depends on an input: the chain is wrong"
    assert not e12.has(u1, u2), "the speed chain must see m_b_dot only"

    def linear(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
        a1, a2, a3 = (sp.diff(expr, ui) for ui in u)
        b = expr.subs({u1: 0, u2: 0, u3: 0})
        for ai in (a1, a2, a3):
            assert not ai.has(u1, u2, u3), "the last step must be linear in the inputs"
        return a1, a2, a3, b

    A11, A12, A13, b1 = linear(e10)
    A21, A22, A23, b2 = linear(e11)
    _, _, a33, b3 = linear(e12)
    law = (z2, z3, z4, z8, z9, z10, z11, z12, A11, A12, A13, b1, A21, A22, A23, b2, a33, b3)
    return Derivation(x=x, u=u, ref=ref, c=c, k=k, rhs=rhs, law=law)


class _Printer(PythonCodePrinter):  # type: ignore[misc]
    """Prints ``sin(x)`` (names imported from math) instead of ``math.sin(x)``."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": False, "standard": "python3"})

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        # Small integer powers as products: float ** raises OverflowError where * gives inf (caught later).
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= abs(int(exp)) <= 3:
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"], strict=True)
            prod = " * ".join([b] * abs(int(exp)))
            return prod if int(exp) > 0 else f"1 / ({prod})"
        return str(super()._print_Pow(expr, rational=rational))


def _function_source(
    name: str,
    doc: str,
    args: tuple[tuple[str, tuple[sp.Symbol, ...]], ...],
    exprs: tuple[sp.Expr, ...],
    out_names: tuple[str, ...],
) -> str:
    printer = _Printer()
    temps, reduced = sp.cse(list(exprs), symbols=sp.numbered_symbols("_t"), optimizations="basic")
    used: set[sp.Symbol] = set()
    for _, e in temps:
        used |= e.free_symbols
    for e in reduced:
        used |= e.free_symbols
    sig = ", ".join(f"{arg}: Sequence[float]" for arg, _ in args)
    lines = [f"def {name}({sig}, out: MutableSequence[float]) -> None:", f'    """{doc}"""']
    for arg, syms in args:
        names = ", ".join(s.name if s in used else "_" for s in syms)
        lines.append(f"    {names} = {arg}")
    for sym, e in temps:
        lines.append(f"    {sym.name} = {printer.doprint(e)}")
    for i, (oname, e) in enumerate(zip(out_names, reduced, strict=True)):
        lines.append(f"    out[{i}] = {printer.doprint(e)}  # {oname}")
    return "\n".join(lines) + "\n"


def _module_source(header: str, functions: list[str], constants: dict[str, tuple[str, ...]]) -> str:
    body = "\n".join(functions)
    used = [name for name in ("cos", "sin", "sqrt", "tan") if f"{name}(" in body]
    parts = [
        f'"""{header}\n\nGENERATED by ``python -m tools.codegen.backstepping_derivation``: do not edit."""\n',
        "from __future__ import annotations\n",
        "from collections.abc import MutableSequence, Sequence",
        f"from math import {', '.join(used)}\n",
    ]
    for cname, values in constants.items():
        parts.append(f"{cname}: tuple[str, ...] = {values!r}")
    parts.append("")
    parts.extend(functions)
    return _ruff_format("\n".join(parts) + "\n")


def _ruff_format(source: str) -> str:
    """Canonical formatting (the committed file must pass ``ruff format --check``)."""
    proc = subprocess.run(
        [sys.executable, "-m", "ruff", "format", "--stdin-filename", "gen.py", "-"],
        input=source,
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return proc.stdout


def generate() -> dict[Path, str]:
    """The generated modules' text, keyed by their path in the repository."""
    d = derive()
    law_fn = _function_source(
        "backstepping_terms",
        "Errors z and the coefficients of the closed-loop equations (see LAW_OUTPUTS).",
        (("x", d.x), ("ref", d.ref), ("c", d.c), ("k", d.k)),
        d.law,
        LAW_OUTPUTS,
    )
    law = _module_source(
        "MIMO backstepping terms for the DUV simplified model (paper Sec. 3), derived with sympy.",
        [law_fn],
        {
            "STATE_NAMES": STATE_NAMES,
            "REF_NAMES": REF_NAMES,
            "GAIN_NAMES": GAIN_NAMES,
            "PARAM_NAMES": PARAM_NAMES,
            "LAW_OUTPUTS": LAW_OUTPUTS,
        },
    )
    rhs_fn = _function_source(
        "simplified_rhs",
        "x_dot of the simplified model (STATE_NAMES order) for inputs uc = (r_mrx_dot, gamma_dot, m_b_dot).",
        (("x", d.x), ("uc", d.u), ("k", d.k)),
        d.rhs,
        STATE_NAMES,
    )
    rhs = _module_source(
        "The DUV simplified model (paper Eqs. 28-39, signs restored), derived with sympy; for simulators.",
        [rhs_fn],
        {"STATE_NAMES": STATE_NAMES, "PARAM_NAMES": PARAM_NAMES},
    )
    return {LAW_PATH: law, RHS_PATH: rhs}


def main(argv: list[str] | None = None) -> int:
    """Regenerate (default) or ``--check`` the generated modules; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if a committed file is out of date")
    args = parser.parse_args(argv)
    stale = 0
    for path, text in generate().items():
        current = path.read_text() if path.exists() else ""
        if args.check:
            if current != text:
                print(f"{path.relative_to(ROOT)}: out of date (regenerate)", file=sys.stderr)
                stale += 1
        elif current != text:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())

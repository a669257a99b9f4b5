"""Parameter files: both sets load; every kind of bad file is rejected naming file, field and range."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from sim.parameters import DATA_DIR, SCHEMA, load_params, params_from_dict
from tools.cli import main
from userinput.errors import ConfigError


def _raw(name: str = "consistent") -> dict:
    return tomllib.loads((DATA_DIR / f"{name}.toml").read_text())


def test_both_sets_load_and_keep_table_a1() -> None:
    paper = load_params("paper")
    consistent = load_params("consistent")
    # Table A1 values are identical in both sets; only the travel, trim and R_mr differ.
    for section in ("hydro", "added_mass"):
        assert getattr(paper, section) == getattr(consistent, section)
    assert paper.mass.m_rb == consistent.mass.m_rb == 170.6
    assert paper.mass.I_mr0 == consistent.mass.I_mr0 == (2.12, 15.4, 1.85)
    assert paper.mass.R_mr == 0.028 and consistent.mass.R_mr == 0.035
    assert paper.mass.r_mrx_max == 0.0171 and consistent.mass.r_mrx_max == 0.171
    assert math.isclose(paper.m_total_kg, 190.6)


def test_trim_position_is_derived_from_the_fixed_mass() -> None:
    m = load_params("consistent").mass
    # gamma = 0, r_mrx = 0, m_b = 0 must give a level hull: first moment along x vanishes.
    assert abs(m.m_rb * m.r_rb[0] + m.m_mr * m.r_mrx_trim) < 1e-3


def test_every_schema_field_is_in_both_files() -> None:
    for name in ("paper", "consistent"):
        raw = _raw(name)
        for spec in SCHEMA:
            assert spec.key in raw[spec.section], f"{name}: {spec.section}.{spec.key}"


@pytest.mark.parametrize(
    ("mutate", "field", "phrase"),
    [
        (lambda r: r.__setitem__("bogus", {}), "bogus", "unknown section"),
        (lambda r: r["mass"].__setitem__("m_xx", {"value": 1.0, "unit": "kg"}), "mass.m_xx", "unknown field"),
        (lambda r: r["mass"].pop("m_mr"), "mass.m_mr", "missing"),
        (
            lambda r: r["mass"].__setitem__("m_mr", {"value": 20.0, "unit": "g"}),
            "mass.m_mr",
            'unit must be "kg"',
        ),
        (lambda r: r["mass"].__setitem__("m_mr", {"value": 20.0}), "mass.m_mr", "must be {"),
        (
            lambda r: r["mass"].__setitem__("m_mr", {"value": 2000.0, "unit": "kg"}),
            "mass.m_mr",
            "[0.1, 200] kg",
        ),
        (lambda r: r["mass"].__setitem__("m_mr", {"value": "x", "unit": "kg"}), "mass.m_mr", "finite number"),
        (lambda r: r["mass"].__setitem__("r_rb", {"value": [0.0, 0.0], "unit": "m"}), "mass.r_rb", "3"),
        (
            lambda r: r["hydro"].__setitem__("K_p", {"value": 5.0, "unit": "kg s/rad"}),
            "hydro.K_p",
            "[-10000, 0]",
        ),
        (
            lambda r: r["battery"].__setitem__("v_empty", {"value": 30.0, "unit": "V"}),
            "battery.v_empty",
            "below",
        ),
        (
            lambda r: r["mass"].__setitem__("r_mrx_min", {"value": 0.1, "unit": "m"}),
            "mass.r_mrx_min",
            "< 0 <",
        ),
    ],
)
def test_bad_documents_are_rejected(mutate, field: str, phrase: str) -> None:
    raw = _raw()
    mutate(raw)
    with pytest.raises(ConfigError) as exc:
        params_from_dict(raw, "x.toml")
    assert exc.value.source == "x.toml"
    assert exc.value.field == field
    assert phrase in exc.value.allowed


def test_bad_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file"):
        load_params(str(tmp_path / "missing.toml"))
    broken = tmp_path / "broken.toml"
    broken.write_text("[mass\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_params(str(broken))


def test_cli_rejects_a_bad_parameter_file_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (
        (DATA_DIR / "consistent.toml")
        .read_text()
        .replace('m_mr = { value = 20.0, unit = "kg" }', 'm_mr = { value = 20.0, unit = "lb" }')
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    code = main(
        [
            "sim",
            "open-loop",
            "--params",
            str(bad),
            "--mb",
            "0",
            "--gamma",
            "0",
            "--rmrx",
            "0",
            "--duration",
            "1",
        ]
    )
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert str(bad) in err and "mass.m_mr" in err and '"kg"' in err

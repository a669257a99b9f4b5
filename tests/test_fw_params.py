"""Parameters: schema rules, validated set with result codes, TOML loading, the generated docs table."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware_py import params_doc
from firmware_py.core.params import MAX_NAME_LEN, SCHEMAS, FsParams, ParamStore, all_defs
from firmware_py.core.results import CommandResult
from tests.helpers.toy_vehicle import standin_flight_software
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent


def test_schema_rules() -> None:
    names = [d.name for d in all_defs()]
    assert len(names) == len(set(names))
    for prefix, defs in SCHEMAS.items():
        for d in defs:
            assert d.name.startswith(prefix + "_")
            assert len(d.name) <= MAX_NAME_LEN
            assert d.min <= d.default <= d.max
            assert d.description and d.type in (int, float)


def test_set_validates_and_returns_result_codes() -> None:
    p = ParamStore()
    assert p.set("FS_LEAK_S", 3.5) is CommandResult.ACCEPTED and p.get("FS_LEAK_S") == 3.5
    assert p.set("FS_LEAK_S", 61.0) is CommandResult.DENIED and p.get("FS_LEAK_S") == 3.5
    assert p.set("FS_LEAK_S", math.nan) is CommandResult.FAILED
    assert p.set("FS_LEAK_S", "3") is CommandResult.FAILED
    assert p.set("FS_LEAK_S", True) is CommandResult.FAILED
    assert p.set("LOG_CTD", 0.5) is CommandResult.FAILED
    assert p.set("LOG_CTD", 0) is CommandResult.ACCEPTED and p.get("LOG_CTD") == 0
    assert p.set("NO_SUCH_PARAM", 1.0) is CommandResult.UNSUPPORTED
    assert p.section(FsParams).FS_LEAK_S == 3.5


def test_sections_are_frozen() -> None:
    fs = ParamStore().section(FsParams)
    with pytest.raises(AttributeError):
        fs.FS_LEAK_S = 1.0  # type: ignore[misc]


def test_load_toml(tmp_path: Path) -> None:
    good = tmp_path / "p.toml"
    good.write_text("[params]\nFS_LEAK_S = 4.0\nSCH_CTD_PER_S = 1\n")
    p = ParamStore()
    p.load_toml(good)
    assert p.get("FS_LEAK_S") == 4.0 and p.get("SCH_CTD_PER_S") == 1.0
    cases = [
        ("[params]\nFS_LEAK_Z = 4.0\n", "params.FS_LEAK_Z", "unknown parameter"),
        ("[params]\nFS_LEAK_S = 4.0\nSCH_CTL_PER_S = 5.0\n", "params.SCH_CTL_PER_S", "[0.01, 1] s"),
        ("[params]\nLOG_CTD = 0.5\n", "params.LOG_CTD", "an integer"),
        ("[params]\nEST_CTD_DZ_M = 3.5\n", "params.EST_CTD_DZ_M", "[-3, 3] m"),
        ("[other]\nx = 1\n", "other", "unknown key"),
        ("[params\n", "-", "not valid TOML"),
    ]
    for text, field, allowed in cases:
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        p2 = ParamStore()
        with pytest.raises(ConfigError) as exc:
            p2.load_toml(bad)
        assert exc.value.field == field and allowed in str(exc.value) and "\n" not in str(exc.value)
        assert str(bad) in str(exc.value)
        assert p2.get("FS_LEAK_S") == 2.0, "all or nothing"


def test_flight_software_applies_a_parameter_at_once() -> None:
    fw = standin_flight_software(None)
    assert fw.set_param(0.0, "FS_LEAK_S", 7.0) is CommandResult.ACCEPTED
    assert fw.failsafes.fs.FS_LEAK_S == 7.0
    assert fw.set_param(0.0, "ACT_MB_RATE", 5.0) is CommandResult.DENIED
    assert fw.act.ACT_MB_RATE == 1.5e-3


def test_docs_table_splice_and_check(tmp_path: Path) -> None:
    doc = tmp_path / "parameters.md"
    doc.write_text(
        f"# Parameters\n\nplant text\n\n{params_doc.BEGIN}\nold\n{params_doc.END}\n\nmore plant text\n"
    )
    assert params_doc.main([str(doc), "--check"]) == 1
    assert params_doc.main([str(doc)]) == 0
    assert params_doc.main([str(doc), "--check"]) == 0
    text = doc.read_text()
    assert "plant text" in text and "more plant text" in text and "old" not in text
    for d in all_defs():
        assert f"`{d.name}`" in text
    nomarkers = tmp_path / "x.md"
    nomarkers.write_text("nothing\n")
    assert params_doc.main([str(nomarkers), "--check"]) == 2


def test_committed_docs_table_is_current() -> None:
    doc = ROOT / "docs" / "parameters.md"
    assert doc.exists(), "docs/parameters.md is missing"
    text = doc.read_text()
    assert params_doc.BEGIN in text and params_doc.END in text, (
        "docs/parameters.md lost the generated table's markers (params_doc.BEGIN / END): put them back"
    )
    assert params_doc.main([str(doc), "--check"]) == 0, "run: python -m firmware_py.params_doc"

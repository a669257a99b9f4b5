"""The committed generated module is exactly what mavgen makes of duv.xml, and the include is pymavlink's."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from protocol.mavlink import codegen


def test_committed_module_matches_the_xml() -> None:
    assert codegen.GENERATED_PY.exists()
    assert codegen.GENERATED_PY.read_text(encoding="utf-8") == codegen.generate_text(), (
        "protocol/mavlink/_generated/duv.py is stale: run `duv mavlink regen`"
    )


def test_regeneration_is_deterministic_and_path_independent(tmp_path: Path) -> None:
    # the same XML from another directory must give the same bytes (no temp paths, no dates in the output)
    moved = tmp_path / "elsewhere" / "duv.xml"
    moved.parent.mkdir()
    moved.write_bytes(codegen.DIALECT_XML.read_bytes())
    out = tmp_path / "out.py"
    assert codegen.regenerate(out, moved) is True
    first = hashlib.sha256(out.read_bytes()).hexdigest()
    assert codegen.regenerate(out, moved) is False  # second run: unchanged
    assert hashlib.sha256(out.read_bytes()).hexdigest() == first
    assert first == hashlib.sha256(codegen.GENERATED_PY.read_bytes()).hexdigest()


def test_include_resolves_to_pymavlinks_bundled_common_xml() -> None:
    import pymavlink

    bundled = codegen.bundled_definitions_dir()
    assert bundled.is_relative_to(Path(pymavlink.__file__).parent)
    assert codegen.include_closure(codegen.DIALECT_XML, bundled) == [
        "common.xml",
        "development.xml",
        "minimal.xml",
        "standard.xml",
    ]
    # no copy of common.xml lives next to duv.xml, so nothing can drift from pymavlink's
    assert not (codegen.DIALECT_XML.parent / "common.xml").exists()
    header = codegen.GENERATED_PY.read_text(encoding="utf-8")[:400]
    assert "duv.xml,development.xml,common.xml,standard.xml,minimal.xml" in header


def test_generated_module_has_every_common_message() -> None:
    from pymavlink.dialects.v20 import common

    import protocol.mavlink as pm

    ours = pm.mavlink_module().mavlink_map
    for msg_id, cls in common.mavlink_map.items():
        assert msg_id in ours and ours[msg_id].crc_extra == cls.crc_extra, cls.msgname


def test_invalid_xml_is_rejected_by_schema_validation(tmp_path: Path) -> None:
    bad = tmp_path / "duv.xml"
    text = codegen.DIALECT_XML.read_text(encoding="utf-8")
    bad.write_text(text.replace('type="float" name="conductivity"', 'type="float64" name="conductivity"'))
    assert bad.read_text() != text
    with pytest.raises(RuntimeError, match=r"(?s)mavgen failed.*float64"):
        codegen.generate_text(bad)

"""Regenerate the committed Python module for the DUV dialect with pymavlink's mavgen, reproducibly.

``duv.xml`` says ``<include>common.xml</include>``; mavgen resolves an include relative to the including file.
Rather than commit a copy of common.xml (which could drift from the installed pymavlink), generation stages
``duv.xml`` in a temporary directory next to *links to* the definitions pymavlink ships
(``pymavlink/dialects/v20/{common,standard,minimal}.xml``), so the include resolves to exactly those files.
The output names its sources by base name only, so it does not depend on the temporary path: the same
pymavlink version and the same XML give byte-identical output.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import tempfile
from pathlib import Path

#: The dialect definition (the source of truth).
DIALECT_XML: Path = Path(__file__).with_name("duv.xml")
#: The generated module, committed to the repository.
GENERATED_PY: Path = Path(__file__).parent / "_generated" / "duv.py"

_INCLUDE_RE = re.compile(r"<include>\s*([^<\s]+)\s*</include>")


def bundled_definitions_dir() -> Path:
    """The directory holding the message definitions that the installed pymavlink ships (common.xml etc.)."""
    import pymavlink

    return Path(pymavlink.__file__).parent / "dialects" / "v20"


def include_closure(xml_path: Path, search_dir: Path) -> list[str]:
    """Base names of every file ``xml_path`` includes, transitively, looked up in ``search_dir`` (sorted)."""
    seen: set[str] = set()
    todo = list(_INCLUDE_RE.findall(xml_path.read_text(encoding="utf-8")))
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo.extend(_INCLUDE_RE.findall((search_dir / name).read_text(encoding="utf-8")))
    return sorted(seen)


def generate_text(xml_path: Path = DIALECT_XML) -> str:
    """Run mavgen (wire protocol 2.0, Python3, schema validation on) on ``xml_path``; return the module text.

    Raises RuntimeError when mavgen rejects the XML (its own diagnostics are in the message).
    """
    from pymavlink.generator import mavgen

    bundled = bundled_definitions_dir()
    with tempfile.TemporaryDirectory(prefix="duv-mavgen-") as tmp:
        stage = Path(tmp)
        staged_xml = stage / xml_path.name
        staged_xml.write_bytes(xml_path.read_bytes())
        for name in include_closure(xml_path, bundled):
            os.symlink(bundled / name, stage / name)
        out_py = stage / "out" / "duv.py"
        out_py.parent.mkdir()
        opts = mavgen.Opts(str(out_py), wire_protocol="2.0", language="Python3", validate=True)
        log = io.StringIO()
        try:
            with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
                ok = mavgen.mavgen(opts, [str(staged_xml)])
        except SystemExit as exc:  # mavgen calls exit() on some validation failures
            raise RuntimeError(f"mavgen failed on {xml_path}:\n{log.getvalue()}{exc.code}") from exc
        if not ok or not out_py.exists():
            raise RuntimeError(f"mavgen failed on {xml_path}:\n{log.getvalue()}")
        return out_py.read_text(encoding="utf-8")


def regenerate(out_path: Path = GENERATED_PY, xml_path: Path = DIALECT_XML) -> bool:
    """Write the generated module to ``out_path``; return True when its content changed."""
    text = generate_text(xml_path)
    old = out_path.read_text(encoding="utf-8") if out_path.exists() else None
    if old == text:
        return False
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(text, encoding="utf-8")
    return True


def is_up_to_date(out_path: Path = GENERATED_PY, xml_path: Path = DIALECT_XML) -> bool:
    """True when the committed module equals what mavgen makes of the XML now."""
    return out_path.exists() and out_path.read_text(encoding="utf-8") == generate_text(xml_path)

"""The repository stands on its own: docs, README and comments cite only files that exist in it.

Every path-like reference in README.md and docs/*.md (a backticked or linked ``dir/file.ext``, or a bare
``NAME.md``) must resolve to a file or folder in the repository; and no doc, comment or docstring may point
outside it (the design notes it was written from are restated in docs/, not cited).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SOURCES = [
    p
    for folder in ("firmware_py", "sim", "protocol", "hil", "tools", "tests", "missions", "scenarios")
    for p in sorted((ROOT / folder).rglob("*"))
    if p.suffix in (".py", ".toml", ".md", ".sh") and "_generated" not in p.parts
]
#: Top-level folders a relative reference may start with.
TOP = {p.name for p in ROOT.iterdir() if not p.name.startswith(".")} | {".ci", ".github"}
#: A backticked or linked relative path with an extension: `tools/cli/run_cmd.py`, (docs/gcs_look.png)
PATH_REF = re.compile(r"[`(]((?:\.?[\w-]+/)+[\w.*<>-]+\.\w+)[`)#:]")
#: Design notes this project was written from; they are not in the repository.
OUTSIDE = re.compile(r"\b(DESIGN|STYLE|MODEL)\.md\b|\.\./shared|/work/shared")


def _refs(text: str) -> list[str]:
    return [m.group(1) for m in PATH_REF.finditer(text)]


def test_doc_paths_exist():
    missing = []
    for doc in DOCS:
        for ref in _refs(doc.read_text(encoding="utf-8")):
            if "*" in ref or "<" in ref or ref.split("/", 1)[0] not in TOP:
                continue  # a pattern, a placeholder, or not a repository path (e.g. a URL's tail)
            if not (ROOT / ref).exists():
                missing.append(f"{doc.relative_to(ROOT)}: {ref}")
    assert missing == []


def test_nothing_points_outside_the_repository():
    offenders = []
    for path in [*DOCS, *SOURCES, ROOT / "Makefile", ROOT / "pyproject.toml"]:
        if path == Path(__file__):
            continue
        for i, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if OUTSIDE.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()[:80]}")
    assert offenders == []


def test_the_reference_pattern_finds_what_it_should():
    text = "see `tools/cli/run_cmd.py`, [shot](docs/gcs_look.png) and `no/such/file.py`"
    assert _refs(text) == ["tools/cli/run_cmd.py", "docs/gcs_look.png", "no/such/file.py"]
    assert OUTSIDE.search("as MODEL.md says") and not OUTSIDE.search("docs/model.md")

"""The ``[[check]]`` vocabulary lives in the harness (hil/check_spec.py), the mission keeps the raw tables.

``duv mission check`` still refuses a bad check with the message it gave when firmware_py/core/mission.py
parsed
them (file, field, the nearest valid key), and the flight software loads the same file without reading them.
"""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

import pytest

import firmware_py.core.mission as fw_mission
from firmware_py.core.mission import load_mission, parse_mission
from hil.check_spec import CHECK_METRICS, Check, mission_checks, parse_checks
from tools.cli import main
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "missions" / "paper_dual_mode.toml"


def _doc() -> dict[str, Any]:
    return tomllib.loads(PAPER.read_text())


def _write(tmp_path: Path, doc: dict[str, Any]) -> Path:
    """The paper mission with its checks edited, as a file (the TOML text from the original's lines)."""
    import json

    # JSON is valid TOML for inline values: each [[check]] table rewritten as inline key = value lines
    text = PAPER.read_text().split("[[check]]", 1)[0]
    for c in doc["check"]:
        text += "\n[[check]]\n" + "".join(
            f"{k} = {{ {', '.join(f'{kk} = {json.dumps(vv)}' for kk, vv in v.items())} }}\n"
            if isinstance(v, dict)
            else f"{k} = {json.dumps(v)}\n"
            for k, v in c.items()
        )
    p = tmp_path / "m.toml"
    p.write_text(text)
    return p


def test_the_flight_software_has_no_check_vocabulary() -> None:
    for name in ("Check", "CHECK_METRICS", "BOUNDED_METRICS", "WINDOW_KEYS"):
        assert not hasattr(fw_mission, name), name
    m = load_mission(PAPER)
    # the raw tables, in file order, exactly as the file has them
    assert m.check_tables == tuple(_doc()["check"])
    checks = mission_checks(m)
    assert len(checks) == 24 and all(isinstance(c, Check) and c.metric in CHECK_METRICS for c in checks)


def test_a_bad_check_loads_in_the_vehicle_but_not_in_the_harness() -> None:
    doc = _doc()
    doc["check"][0]["metric"] = "vibes"
    m = parse_mission(doc, "m.toml")  # the vehicle never reads [[check]]
    with pytest.raises(ConfigError) as err:
        mission_checks(m)
    assert str(err.value).startswith("m.toml: field 'check[0].metric': must be one of depth_at_time, ")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda d: d["check"][0].__setitem__("metirc", d["check"][0].pop("metric")),
            "field 'check[0].metirc': unknown key; did you mean 'metric'?",
        ),
        (
            lambda d: d["check"][2].__setitem__("name", "max_depth"),
            "field 'check[4].name': must be unique ('max_depth' repeats)",  # the later one is the repeat
        ),
        (lambda d: d["check"][4].__setitem__("max_m", 1000.0), "field 'check[4].max_m': must be >= min_m"),
        (lambda d: d["check"][-1].__setitem__("metric", "event_cuont"), "did you mean 'event_count'?"),
    ],
)
def test_duv_mission_check_names_the_bad_check(
    edit: Any, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = copy.deepcopy(_doc())
    edit(doc)
    path = _write(tmp_path, doc)
    assert main(["mission", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"duv: error: {path}: ") and message in err[0], err


def test_an_unedited_rewrite_passes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The rewriting helper itself keeps a good file good (the failures above are the edits')."""
    assert main(["mission", "check", str(_write(tmp_path, _doc()))]) == 0
    assert "24 checks" in capsys.readouterr().out


def test_checks_must_be_an_array_of_tables() -> None:
    with pytest.raises(ConfigError, match=r"^s.toml: field 'check': must be an array of tables"):
        parse_checks({"name": "x"}, "s.toml")
    with pytest.raises(ConfigError, match=r"^s.toml: field 'check\[0\]': must be a table"):
        parse_checks([3], "s.toml")

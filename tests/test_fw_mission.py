"""Mission files: the stock missions load; every schema error is one line naming the file and the field."""

from __future__ import annotations

import copy
import math
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from firmware_py.core.mission import ArgoLeg, GlideLeg, SurfaceLeg, load_mission, parse_mission
from hil.check_spec import CHECK_METRICS, mission_checks
from hil.fleet import is_fleet_file
from tools.cli import main
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
#: Every mission file; fleet files (``[[vehicle]]`` tables, e.g. network_trial.toml) sit beside them.
STOCK = sorted(p for p in (ROOT / "missions").glob("*.toml") if not is_fleet_file(str(p)))
PAPER = ROOT / "missions" / "paper_dual_mode.toml"


def test_stock_missions_exist_and_load() -> None:
    names = {p.name for p in STOCK}
    assert {
        "paper_dual_mode.toml",
        "glider_course_keeping.toml",
        "argo_3500m.toml",
        "argo_3700m.toml",
    } <= names
    for path in STOCK:
        m = load_mission(path)
        assert m.legs and m.check_tables
        assert all(c.metric in CHECK_METRICS for c in mission_checks(m))


def test_paper_mission_is_the_eq63_schedule() -> None:
    m = load_mission(PAPER)
    kinds = [leg.kind for leg in m.legs]
    assert kinds == ["argo", "glide", "glide", "argo"]
    a0, g1, g2, a3 = m.legs
    assert isinstance(a0, ArgoLeg) and isinstance(g1, GlideLeg) and isinstance(g2, GlideLeg)
    assert isinstance(a3, ArgoLeg)
    assert [a0.until_t_s, g1.until_t_s, g2.until_t_s] == [300.0, 5000.0, 7000.0] and math.isnan(a3.until_t_s)
    assert a0.descent_speed_mps == 0.4 and g1.speed_mps == 0.4 and a3.ascent_speed_mps == 0.6
    assert g1.pitch_down_deg == -45.0 and g2.start == "up" and g2.pitch_up_deg == 45.0
    # heading: ramp 0.002 rad/s from the leg start, held at 3.2 rad (after 1600 s: ~1900 s mission time)
    assert g1.heading.at(0.0) == (0.0, 0.002)
    assert g1.heading.at(1000.0) == pytest.approx((2.0, 0.002))
    assert g1.heading.at(1700.0) == (3.2, 0.0)
    assert g2.heading.at(0.0) == (3.2, 0.0)
    checks = {c.name: c for c in mission_checks(m)}
    assert checks["max_depth"].get("min_m") == 1400.0 and checks["max_depth"].get("max_m") == 1600.0
    assert checks["spiral_heading_reached"].get("tol_rad") == 0.1


def _paper() -> dict[str, Any]:
    with open(PAPER, "rb") as fh:
        return tomllib.load(fh)


def _set(path: tuple[Any, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    def f(d: dict[str, Any]) -> None:
        node: Any = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return f


def _delete(path: tuple[Any, ...]) -> Callable[[dict[str, Any]], None]:
    def f(d: dict[str, Any]) -> None:
        node: Any = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]

    return f


CASES = [
    (_set(("leg", 1, "pitch_down_deg"), -75.0), "leg[1].pitch_down_deg", "[-60, -10]"),
    (_set(("leg", 1, "pitch_down_deg"), "steep"), "leg[1].pitch_down_deg", "number"),
    (_set(("leg", 2, "colour"), "red"), "leg[2].colour", "unknown key"),
    (_set(("leg", 0, "kind"), "hover"), "leg[0].kind", "argo, glide, surface"),
    (_set(("leg", 1, "bottom_m"), 40.0), "leg[1].bottom_m", "deeper than top_m"),
    (_set(("leg", 2, "until_t_s"), 4000.0), "leg[2].until_t_s", "later than"),
    (_set(("leg", 0, "target_depth_m"), 5000.0), "leg[0].target_depth_m", "[0, 1800]"),
    (_delete(("leg", 0, "ascent_speed_mps")), "leg[0].ascent_speed_mps", "required"),
    (_set(("leg", 1, "heading_deg"), 10.0), "leg[1].heading_deg", "exactly one of"),
    (
        _set(("leg", 1, "heading", "ramp_rate_deg_s"), 10.0),
        "leg[1].heading.ramp_rate_deg_s",
        "[-5.72958, 5.72958]",
    ),
    (_set(("leg", 1, "yo_count"), 1.5), "leg[1].yo_count", "integer"),
    (_delete(("limits",)), "limits", "required"),
    (_set(("limits", "max_depth_m"), -3.0), "limits.max_depth_m", "[1, 6000]"),
    (_set(("controller", "kind"), "fuzzy"), "controller.kind", "backstepping, mimo, pid"),
    (_set(("extra",), 1), "extra", "unknown key"),
    (_set(("check", 0, "metric"), "vibes"), "check[0].metric", "depth_at_time"),
    (_delete(("check", 1, "tol_deg")), "check[1].tol_deg", "required"),
    (_set(("check", 1, "mode"), "SAFE"), "check[1].mode", "unknown key"),
    (_set(("check", 7, "mode"), "PARKED"), "check[7].mode", "SURFACE"),
    (_set(("check", 2, "name"), "max_depth"), "check", "unique"),
    (_set(("check", 4, "max_m"), 1000.0), "check[4].max_m", ">= min_m"),
    (_set(("leg",), []), "leg", "at least one"),
]


@pytest.mark.parametrize(("mutate", "field", "allowed"), CASES, ids=[c[1] + ":" + c[2] for c in CASES])
def test_schema_errors_name_file_and_field(
    mutate: Callable[[dict[str, Any]], None], field: str, allowed: str
) -> None:
    data = copy.deepcopy(_paper())
    mutate(data)
    with pytest.raises(ConfigError) as exc:
        # the checks through the harness's vocabulary (hil/check_spec.py): the same messages
        mission_checks(parse_mission(data, "missions/x.toml"))
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith("missions/x.toml: field '")
    assert exc.value.field.startswith(field), msg
    assert allowed in msg, msg


def test_unparsable_toml_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n[[leg]\n")
    with pytest.raises(ConfigError) as exc:
        load_mission(bad)
    assert str(bad) in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(ConfigError):
        load_mission(tmp_path / "missing.toml")


def test_minimal_surface_and_argo_legs() -> None:
    m = parse_mission(
        {
            "name": "mini",
            "limits": {"max_depth_m": 100.0, "max_duration_s": 1000.0},
            "leg": [
                {"kind": "surface", "interval_s": 10.0},
                {"kind": "argo", "target_depth_m": 50.0, "descent_speed_mps": 0.2, "ascent_speed_mps": 0.3},
            ],
        },
        "mini",
    )
    assert isinstance(m.legs[0], SurfaceLeg) and isinstance(m.legs[1], ArgoLeg)
    assert m.legs[1].park_depth_m == 50.0 and m.controller == "backstepping" and m.check_tables == ()


def test_cli_mission_check(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["mission", "check", *map(str, STOCK)]) == 0
    out = capsys.readouterr().out
    assert "paper_dual_mode: 4 legs" in out
    data = PAPER.read_text().replace("pitch_down_deg = -45.0", "pitch_down_deg = -95.0", 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(data)
    assert main(["mission", "check", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"duv: error: {bad}: field 'leg[1].pitch_down_deg'")

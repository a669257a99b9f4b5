"""Mission files people can write (issue 29, item 7): degrees for every angle, misspelled keys named with the
nearest valid one, ``duv mission check`` over fleet files and over every file given, and missions that cannot
fit their own limits flagged before anything runs (docs/missions.md)."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_py.core.mission import (
    DEPRECATED_RAD_KEYS,
    GlideLeg,
    check_fit,
    fit_problems,
    glide_horizontal_speed,
    load_mission,
    parse_mission,
)
from hil.check_spec import mission_checks
from tests.helpers.mission_compare import same
from tools.cli import main
from tools.run_mission import load_mission_file
from userinput.errors import ConfigError
from userinput.keys import nearest

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "missions" / "paper_dual_mode.toml"
STOCK = sorted(str(p) for d in ("missions", "scenarios", "campaigns") for p in (ROOT / d).glob("*.toml"))


def _doc(path: Path = PAPER) -> dict[str, Any]:
    return tomllib.loads(path.read_text())


def _value(v: Any) -> str:
    """A TOML value: inline tables and arrays (enough for these documents; no TOML writer is installed)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(str(k))} = {_value(x)}" for k, x in v.items()) + "}"


def _write(tmp_path: Path, name: str, doc: dict[str, Any]) -> str:
    p = tmp_path / name
    p.write_text("".join(f"{json.dumps(k)} = {_value(v)}\n" for k, v in doc.items()))
    assert tomllib.loads(p.read_text()) == doc  # the writer round-trips
    return str(p)


def _argo(depth_m: float, speed_mps: float, duration_s: float) -> dict[str, Any]:
    return {
        "name": "deep",
        "limits": {"max_depth_m": 3000.0, "max_duration_s": duration_s},
        "leg": [
            {
                "kind": "argo",
                "target_depth_m": depth_m,
                "descent_speed_mps": speed_mps,
                "ascent_speed_mps": speed_mps,
            }
        ],
    }


def _glide_to(lat: float, lon: float) -> dict[str, Any]:
    return {
        "kind": "glide",
        "pitch_down_deg": -25.0,
        "pitch_up_deg": 25.0,
        "waypoint": {"lat_deg": lat, "lon_deg": lon},
        "top_m": 30.0,
        "bottom_m": 120.0,
        "yo_count": 0,
        "speed_mps": 0.35,
    }


# ---- misspelled keys -> the nearest valid one ----


@pytest.mark.parametrize(
    ("edit", "field", "hint"),
    [
        (
            lambda d: d["leg"][1].__setitem__("pitch_dwn_deg", d["leg"][1].pop("pitch_down_deg")),
            "leg[1].pitch_dwn_deg",
            "pitch_down_deg",
        ),
        (lambda d: d.__setitem__("limit", d.pop("limits")), "limit", "limits"),
        (
            lambda d: d["leg"][0].__setitem__("ascent_sped_mps", 0.6),
            "leg[0].ascent_sped_mps",
            "ascent_speed_mps",
        ),
        (
            lambda d: d["check"][0].__setitem__("metirc", d["check"][0].pop("metric")),
            "check[0].metirc",
            "metric",
        ),
        (
            lambda d: d["check"][9].__setitem__("windw", d["check"][9].pop("window")),
            "check[9].windw",
            "window",
        ),
        (lambda d: d["leg"][1]["heading"].__setitem__("hold_dg", 10.0), "leg[1].heading.hold_dg", "hold_deg"),
        (lambda d: d["controller"].__setitem__("knd", "pid"), "controller.knd", "kind"),
        (lambda d: d.__setitem__("legs", d.pop("leg")), "legs", "leg"),
    ],
)
def test_misspelled_key_names_the_nearest(edit: Any, field: str, hint: str) -> None:
    doc = _doc()
    edit(doc)
    with pytest.raises(ConfigError) as err:
        mission_checks(parse_mission(doc, "m.toml"))  # the [[check]] tables: the harness's vocabulary
    assert err.value.field == field
    assert f"did you mean '{hint}'?" in str(err.value)
    assert "\n" not in str(err.value) and str(err.value).startswith("m.toml: ")


def test_a_key_near_nothing_gets_no_guess() -> None:
    """The suggestion is not a guess at any price: a key far from every valid one is only 'unknown'."""
    doc = _doc()
    doc["leg"][0]["zzzz"] = 1.0
    with pytest.raises(ConfigError, match="unknown key") as err:
        parse_mission(doc, "m.toml")
    assert "did you mean" not in str(err.value)
    assert nearest("zzzz", ("pitch_down_deg", "top_m")) is None


def test_misspelled_choice_value_is_named() -> None:
    doc = _doc()
    doc["check"][-1]["metric"] = "event_cuont"
    with pytest.raises(ConfigError, match="did you mean 'event_count'"):
        mission_checks(parse_mission(doc, "m.toml"))


@pytest.mark.parametrize(
    ("table", "key", "field", "hint"),
    [
        (
            "plant",
            {"scale": {"hydro_longitudnal": 0.7}},
            "plant.scale.hydro_longitudnal",
            "hydro_longitudinal",
        ),
        ("plant", {"scael": {"inertia": 1.0}}, "plant.scael", "scale"),
        ("ocean", {"curent": {"speed_mps": 0.1}}, "ocean.curent", "current"),
        ("ocean", {"current": {"sped_mps": 0.1}}, "ocean.current.sped_mps", "speed_mps"),
    ],
)
def test_harness_tables_name_the_nearest(tmp_path: Path, table: str, key: Any, field: str, hint: str) -> None:
    doc = _doc()
    doc[table] = key
    path = _write(tmp_path, "m.toml", doc)
    with pytest.raises(ConfigError) as err:
        load_mission_file(path)
    assert err.value.field == field and f"did you mean '{hint}'?" in str(err.value)


def test_misspelled_check_signal_is_named(tmp_path: Path) -> None:
    doc = _doc()
    doc["check"][8]["signal"] = "pitch_eror_deg"
    with pytest.raises(ConfigError, match=r"check\[8\].signal.*did you mean 'pitch_error_deg'"):
        load_mission_file(_write(tmp_path, "m.toml", doc))


def test_misspelled_fleet_key_is_named(tmp_path: Path) -> None:
    doc = _doc(ROOT / "missions" / "network_trial_short.toml")
    for v in doc["vehicle"]:
        v["mission"] = str(ROOT / "missions" / v["mission"])
    doc["vehicle"][1]["lat_dg"] = doc["vehicle"][1].pop("lat_deg")
    path = _write(tmp_path, "fleet.toml", doc)
    with pytest.raises(ConfigError, match=r"vehicle\[1\].lat_dg.*did you mean 'lat_deg'"):
        from hil.fleet import load_fleet

        load_fleet(path)


_GLIDE_KEYS = ("pitch_down_deg", "pitch_up_deg", "top_m", "bottom_m", "speed_mps")


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(_GLIDE_KEYS), st.data())
def test_any_one_letter_slip_of_a_required_key_is_named(key: str, data: st.DataObject) -> None:
    """Drop or double one letter of a required glide key: the error names that key (not just 'required')."""
    i = data.draw(st.integers(0, len(key) - 1))
    slip = key[:i] + key[i + 1 :] if data.draw(st.booleans()) else key[:i] + key[i] + key[i:]
    doc = _doc()
    doc["leg"][1][slip] = doc["leg"][1].pop(key)
    with pytest.raises(ConfigError) as err:
        parse_mission(doc, "m.toml")
    assert err.value.field == f"leg[1].{slip}" and f"did you mean '{key}'?" in str(err.value)


# ---- degrees for every angle; the _rad keys one more release ----


def test_stock_files_use_degrees_only() -> None:
    for path in STOCK:
        text = Path(path).read_text()
        for old in DEPRECATED_RAD_KEYS.values():
            assert f"{old} =" not in text and f"{old}=" not in text, (path, old)


def test_rad_keys_still_read_with_one_line_warning(capsys: pytest.CaptureFixture[str]) -> None:
    new = load_mission(PAPER)
    assert capsys.readouterr().err == ""
    doc = _doc()
    h = doc["leg"][1]["heading"]
    h.clear()
    h.update({"start_rad": 0.0, "ramp_rate_rad_s": 0.002, "hold_rad": 3.2})
    doc["leg"][2]["heading"] = {"hold_rad": 3.2}
    c = doc["check"][3]
    c["value_rad"], c["tol_rad"] = 3.2, 0.1
    del c["value_deg"], c["tol_deg"]
    old = parse_mission(doc, "old.toml")
    old_checks, new_checks = mission_checks(old), mission_checks(new)  # hil/check_spec.py reads [[check]]
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 6  # one line per deprecated key
    assert "old.toml: field 'leg[1].heading.hold_rad': deprecated" in err[0]
    assert any("write hold_deg = 183.3464944" in line for line in err)
    assert any("write tol_deg = 5.729577951" in line for line in err)
    # the converted file flies the same setpoints to the last bit
    assert same(old.legs, new.legs, rel=0.0)  # NaN == NaN (compiled classes unbox floats: no identity)
    assert old_checks[3] == new_checks[3]
    assert new_checks[3].get("value_rad") == 3.2 and new_checks[3].get("tol_rad") == 0.1


def test_rad_and_deg_together_refused() -> None:
    doc = _doc()
    doc["leg"][2]["heading"]["hold_rad"] = 3.2
    with pytest.raises(ConfigError, match="give hold_deg only"):
        parse_mission(doc, "m.toml")


def test_rad_key_out_of_range_named_in_degrees(capsys: pytest.CaptureFixture[str]) -> None:
    doc = _doc()
    doc["leg"][2]["heading"] = {"hold_rad": 7.0}
    with pytest.raises(ConfigError, match=r"hold_rad.*\[-360, 360\] deg as hold_deg"):
        parse_mission(doc, "m.toml")


# ---- does the mission fit its own limits? ----


def test_deep_argo_in_a_short_mission_flagged() -> None:
    m = parse_mission(_argo(2000.0, 0.1, 1200.0), "deep.toml")
    with pytest.raises(ConfigError) as err:
        check_fit(m, math.nan, math.nan)
    msg = str(err.value)
    assert err.value.field == "leg[0]" and "descent to 2000 m at 0.1 m/s (20000 s)" in msg
    assert "needs >= 40000 s" in msg and "max_duration_s = 1200 s" in msg
    # the same leg with the time it needs fits
    assert fit_problems(parse_mission(_argo(2000.0, 0.1, 40001.0), "deep.toml"), math.nan, math.nan) == []


def test_time_cut_leg_does_not_count_past_its_until() -> None:
    doc = _argo(2000.0, 0.1, 1200.0)
    doc["leg"][0]["until_t_s"] = 600.0
    doc["leg"].append({"kind": "argo", "start": "ascent", "ascent_speed_mps": 0.5})
    assert fit_problems(parse_mission(doc, "cut.toml"), math.nan, math.nan) == []
    doc["leg"][1]["ascent_speed_mps"] = 0.05  # 60 m at 0.05 m/s: 1200 s from t = 600 s
    (field, what), *_ = fit_problems(parse_mission(doc, "cut.toml"), math.nan, math.nan)
    assert field == "leg[1]" and "ascent 60 m at 0.05 m/s" in what


def test_unreachable_waypoint_flagged() -> None:
    doc: dict[str, Any] = {
        "name": "far",
        "limits": {"max_depth_m": 200.0, "max_duration_s": 20000.0},
        "leg": [
            {**_glide_to(18.0, 116.0), "until_t_s": 1000.0},
            {**_glide_to(18.1, 116.0), "until_t_s": 20000.0},
        ],
    }
    m = parse_mission(doc, "far.toml")
    leg = m.legs[1]
    assert isinstance(leg, GlideLeg)
    v_h = glide_horizontal_speed(leg)
    assert 0.18 < v_h < 0.21  # the navigator's polar for a 90 m band at 25 deg, 0.35 m/s (docs/firmware.md)
    # 11.1 km between the waypoints at ~0.198 m/s: ~56,000 s > 20,000 s
    (field, what), *_ = fit_problems(m, math.nan, math.nan)
    assert field == "leg[1]" and "waypoint 11119 m away" in what and "max_duration_s = 20000 s" in what
    # near enough (2 km: ~10,000 s) it fits; the first waypoint from an unknown launch point is not counted
    doc["leg"][1]["waypoint"] = {"lat_deg": 18.018, "lon_deg": 116.0}
    assert fit_problems(parse_mission(doc, "far.toml"), math.nan, math.nan) == []
    # from a known launch point 11 km off, the first one counts
    assert fit_problems(parse_mission(doc, "far.toml"), 17.9, 116.0)[0][0] == "leg[0]"


# ---- duv mission check: every file, fleets, one line per bad file ----


def test_check_every_file_one_line_per_bad(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = str(ROOT / "missions" / "argo_shallow.toml")
    bad1 = _write(tmp_path, "deep.toml", _argo(2000.0, 0.1, 1200.0))
    doc = _doc()
    doc["leg"][1]["pitch_dwn_deg"] = doc["leg"][1].pop("pitch_down_deg")
    bad2 = _write(tmp_path, "typo.toml", doc)
    assert main(["mission", "check", bad1, good, bad2]) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert lines[0].startswith(f"duv: error: {bad1}: field 'leg[0]': cannot fit its limits")
    assert lines[1].startswith(f"duv: error: {bad2}: field 'leg[1].pitch_dwn_deg'")
    assert lines[2] == "duv mission check: 2 of 3 files bad"
    assert "argo_shallow: 2 legs" in out  # the good file between them was checked too
    assert main(["mission", "check", good, good, "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


def test_check_accepts_fleet_files(capsys: pytest.CaptureFixture[str]) -> None:
    fleets = [str(ROOT / "missions" / n) for n in ("network_trial.toml", "network_trial_short.toml")]
    assert main(["mission", "check", *fleets]) == 0
    out = capsys.readouterr().out
    assert "fleet network_trial_short: 2 vehicles" in out and "DUV2 (system 2) at 17.93, 116.1" in out


def test_fleet_vehicle_launched_too_far_flagged(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """duv2_short's waypoint is ~2 km from DUV2's launch; launched from DUV1's point it is 13 km off."""
    doc = _doc(ROOT / "missions" / "network_trial_short.toml")
    for v in doc["vehicle"]:
        v["mission"] = str(ROOT / "missions" / v["mission"])
    doc["vehicle"][1]["lat_deg"], doc["vehicle"][1]["lon_deg"] = 18.0, 116.0
    assert main(["mission", "check", _write(tmp_path, "fleet.toml", doc)]) == 2
    err = capsys.readouterr().err
    assert "duv2_short.toml: field 'leg[6]': cannot fit its limits: glide: waypoint" in err
    assert "vehicle[1] DUV2 of" in err and len(err.splitlines()) == 1


def test_start_option(capsys: pytest.CaptureFixture[str]) -> None:
    duv2 = str(ROOT / "missions" / "duv2_short.toml")
    assert main(["mission", "check", duv2, "--quiet"]) == 0
    assert main(["mission", "check", duv2, "--quiet", "--start", "17.93,116.10"]) == 0
    assert main(["mission", "check", duv2, "--quiet", "--start", "18.0,116.0"]) == 2
    assert main(["mission", "check", duv2, "--start", "north"]) == 2
    assert "--start" in capsys.readouterr().err


def test_every_stock_file_passes_check(capsys: pytest.CaptureFixture[str]) -> None:
    assert len(STOCK) >= 30
    assert main(["mission", "check", "--quiet", *STOCK]) == 0
    assert capsys.readouterr() == ("", "")

"""telemetry.rrd from ``duv run`` comes through the ground station: read it back and check it against
summary.json; render it with the blueprint through the headless viewer and check the picture is not blank.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from protocol.enums import DuvMode
from tools.gcs.entities import E
from tools.gcs.look import RenderError, render
from tools.gcs.rrd_read import count_rows, entity_paths, has_blueprint, read_scalars, read_texts
from tools.run_mission import run_mission

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("gcs_rrd") / "run"
    summary = run_mission(str(ROOT / "missions" / "hil_short_argo.toml"), out, quiet=True)
    return out / "telemetry.rrd", summary


def test_the_recording_has_every_panel_entity_and_the_blueprint(run: tuple[Path, dict[str, Any]]) -> None:
    rrd, _ = run
    paths = entity_paths(rrd)
    for entity in (
        E.DEPTH, E.PITCH, E.ROLL, E.HEADING, E.SPEED, E.M_B, E.GAMMA, E.R_MRX, E.BATTERY_V,
        E.MODE, E.EVENTS, E.TRAJECTORY, E.PATH, E.HULL, E.CTD_POINTS, E.CTD_TEMP,
    ):  # fmt: skip
        assert entity in paths, entity
    assert has_blueprint(rrd)


def test_values_agree_with_summary_json(run: tuple[Path, dict[str, Any]]) -> None:
    rrd, summary = run
    on_disk = json.loads((rrd.parent / "summary.json").read_text())
    assert on_disk["max_depth_m"] == summary["max_depth_m"]
    t, depth = read_scalars(rrd, E.DEPTH)
    # the vehicle's estimate at 1 Hz against the plant's truth: within the 0.6 dbar sensor noise, filtered
    assert depth.max() == pytest.approx(summary["max_depth_m"], abs=1.5)
    assert t[-1] == pytest.approx(summary["sim_time_s"], abs=1.0)
    assert np.all(np.diff(t) > 0)  # simulated-time timeline, in order
    # every CTD sample reached the ground station
    assert count_rows(rrd, E.CTD_TEMP, "Scalars:scalars") == summary["ctd_samples"]
    assert count_rows(rrd, E.CTD_POINTS, "Points3D:positions") == summary["ctd_samples"]


def test_mode_log_matches_summary_modes(run: tuple[Path, dict[str, Any]]) -> None:
    rrd, summary = run
    seen = [(t, text.removeprefix("mode ")) for t, text in read_texts(rrd, E.EVENTS)]
    modes = [(t, m) for t, m in seen if "->" not in m and m.isupper()]
    # the station names the mode of the first HEARTBEAT it hears: BOOT, while the boot's surface vote
    # collects its samples (about 2 s); summary.json lists the modes entered, so BOOT is not among them
    assert modes and modes[0][1] == "BOOT" and "BOOT" not in [m for _, m in modes[1:]]
    modes = modes[1:]
    assert [m for _, m in modes] == [m["mode"] for m in summary["modes"]]
    for (t, _), want in zip(modes, summary["modes"], strict=True):
        assert t == pytest.approx(want["t_s"], abs=0.15)
    _, mode_num = read_scalars(rrd, E.MODE)  # HEARTBEAT custom_mode at 1 Hz
    assert {float(DuvMode[m["mode"]]) for m in summary["modes"]} <= set(mode_num.tolist())


def test_headless_render_is_not_blank(run: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    import matplotlib.image as mpimg

    rrd, _ = run
    try:
        png = render(rrd, tmp_path / "look.png", settle_max_s=60.0)
    except RenderError as exc:
        pytest.skip(f"the Rerun viewer cannot render here: {exc}")
    img = mpimg.imread(png)
    assert img.shape[0] >= 1000 and img.shape[1] >= 1600  # the headless window, 1920 x 1080
    rgb = (img[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    assert rgb.std(axis=0).max() > 10.0  # not one flat colour
    assert len(np.unique(rgb[:: max(1, len(rgb) // 200_000)], axis=0)) > 50  # text, plots, the 3-D scene


def test_trace_recording_for_the_multi_process_topology_uses_the_same_entities(tmp_path: Path) -> None:
    from hil.trace import COLUMNS
    from tools.telemetry import write_recording

    cols = {c: np.linspace(0.0, 1.0, 30) for c in COLUMNS}
    cols["t_s"] = np.arange(30.0)
    cols["depth_m"] = np.linspace(0.0, 290.0, 30)
    events = [{"t_s": 3.0, "severity": "warning", "text": "pump slow"}]
    path = tmp_path / "telemetry.rrd"
    write_recording(path, cols, events, name="m", seed=1)
    assert {E.DEPTH, E.PITCH, E.M_B, E.TRAJECTORY, E.HULL, E.EVENTS} <= entity_paths(path)
    assert has_blueprint(path)
    t, depth = read_scalars(path, E.DEPTH)
    assert list(t) == list(range(30)) and depth[-1] == pytest.approx(290.0)
    assert read_texts(path, E.EVENTS) == [(3.0, "pump slow")]


def test_the_current_estimate_arrives_in_the_recording(run: tuple[Path, dict[str, Any]]) -> None:
    """DUV_CURRENT_ESTIMATE (0.2 Hz) reaches the recording with the firmware's estimate from the surfacing."""
    rrd, summary = run
    events = [e for e in summary["events"] if e["text"].startswith("current estimate")]
    assert len(events) == 1  # the dive's one GPS fix at surfacing
    words = events[0]["text"].split()
    north, east = float(words[2]), float(words[5])  # "current estimate N m/s north, E m/s east"
    assert math.hypot(north, east) > 0.01  # the default ocean's current, not zero
    t_n, cur_n = read_scalars(rrd, E.CURRENT_N)
    t_e, cur_e = read_scalars(rrd, E.CURRENT_E)
    assert len(t_n) == len(t_e) >= 0.2 * summary["sim_time_s"] - 2  # the 0.2 Hz stream, none lost
    before, after = t_n < events[0]["t_s"] - 5.0, t_n > events[0]["t_s"] + 5.0
    assert np.all(cur_n[before] == 0.0) and np.all(cur_e[before] == 0.0)  # none yet while submerged
    assert after.any()
    assert cur_n[after] == pytest.approx(north, rel=1e-5)
    assert cur_e[after] == pytest.approx(east, rel=1e-5)

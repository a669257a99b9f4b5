"""Fleet runs: fleet files are validated; a run writes what one ground station received from every vehicle."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil

import protocol.mavlink as pm
from hil.fleet import load_fleet
from tools.cli import main
from tools.fields.samples import load_run
from tools.gcs.lockstep import SIM_EPOCH_UNIX_S
from tools.gcs.rrd_read import entity_paths
from tools.gcs.tlog import read_tlog
from tools.run_fleet import run_fleet
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]


def test_stock_fleet_files_load() -> None:
    for name in ("network_trial.toml", "network_trial_short.toml"):
        cfg = load_fleet(str(ROOT / "missions" / name))
        assert [v.system_id for v in cfg.vehicles] == [1, 2]


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ('name = "f"\nbogus = 1\n[[vehicle]]\n', "bogus"),
        ('name = "f"\n', "vehicle"),
        (
            'name = "f"\n[[vehicle]]\nsystem_id = 1\nname = "a"\nmission = "m.toml"\nlat_deg = 18.0\n',
            "lon_deg",
        ),
        (
            'name = "f"\n[[vehicle]]\nsystem_id = 0\nname = "a"\nmission = "m.toml"\n'
            "lat_deg = 18.0\nlon_deg = 116.0\n",
            "system_id",
        ),
        (
            'name = "f"\n[[vehicle]]\nsystem_id = 1\nname = "a"\nmission = "nope.toml"\n'
            "lat_deg = 18.0\nlon_deg = 116.0\n",
            "nope.toml",
        ),
    ],
)
def test_bad_fleet_files_are_config_errors(tmp_path: Path, body: str, field: str) -> None:
    p = tmp_path / "fleet.toml"
    p.write_text(body)
    with pytest.raises(ConfigError) as err:
        load_fleet(str(p))
    assert field in str(err.value)


def test_duplicate_system_ids_are_rejected(tmp_path: Path) -> None:
    mission = ROOT / "missions" / "duv1_short.toml"
    v = f'[[vehicle]]\nsystem_id = 3\nname = "a"\nmission = "{mission}"\nlat_deg = 18.0\nlon_deg = 116.0\n'
    p = tmp_path / "fleet.toml"
    p.write_text('name = "f"\n' + v + v)
    with pytest.raises(ConfigError, match="unique"):
        load_fleet(str(p))


def test_short_fleet_piece_goes_through_one_ground_station(tmp_path: Path) -> None:
    cfg = load_fleet(str(ROOT / "missions" / "network_trial_short.toml"))
    out = tmp_path / "run"
    meta = run_fleet(cfg, out, max_duration_s=240.0, quiet=True, workers=2)
    assert json.loads((out / "fleet.json").read_text())["seed"] == cfg.seed
    assert meta["ctd_complete"] and meta["ground_station_unknown_system"] == 0
    samples, run_meta = load_run(out)
    assert run_meta.seed == cfg.seed
    for v, vs in zip(cfg.vehicles, meta["vehicles"], strict=True):
        gs = vs["ground_station"]
        # every sample the firmware logged onboard reached the ground station, none twice, no gaps
        assert gs["ctd"]["received"] == vs["onboard_ctd_samples"] >= 100  # 0.5 Hz for 240 s
        assert gs["ctd"]["sequence_gaps"] == 0 and gs["seq_lost"] == 0
        mine = samples.system_id == v.system_id
        assert mine.sum() == gs["ctd"]["written"] == gs["ctd"]["received"] - gs["ctd"]["without_position"]
        assert samples.t_s[mine].max() <= 240.0
        # positions are what the vehicle reported: its GPS fixes at the surface, near the start point
        x0, y0 = cfg.start_xy_m(v)
        assert np.hypot(samples.x_m[mine][0] - x0, samples.y_m[mine][0] - y0) < 200.0
        assert abs(samples.lat_deg[mine][0] - v.lat_deg) < 0.002
        gps = mine & (samples.position_estimated == 0)
        assert gps.any() and np.median(samples.position_error_m[gps]) < 10.0  # GPS noise, metres
        # the downlink is a standard tlog of frames from this vehicle's system id only
        records = list(read_tlog(out / f"telemetry_{v.system_id}.tlog"))
        assert len(records) == vs["downlink"]["datagrams"]
        assert {frame[5] for _, frame in records} == {v.system_id}
        stamps = [t for t, _ in records]
        assert stamps == sorted(stamps)
        # pymavlink's own tlog reader (MAVProxy's, mavlogdump's) reads it: our system id, our clock
        log = mavutil.mavlink_connection(str(out / f"telemetry_{v.system_id}.tlog"))
        beats = []
        while (hb := log.recv_match(type="HEARTBEAT")) is not None:
            beats.append((hb.get_srcSystem(), hb._timestamp - SIM_EPOCH_UNIX_S))
        log.close()
        assert len(beats) >= 20 and {sid for sid, _ in beats} == {v.system_id}  # 0.1 Hz for 240 s
        assert 0.0 <= beats[0][1] < 10.0 and beats[-1][1] <= 240.0
    # each vehicle has its own sensor noise (seed + system id): the surface samples are not identical
    a = samples.temperature_c[samples.system_id == 1][:50]
    b = samples.temperature_c[samples.system_id == 2][:50]
    assert not np.array_equal(a, b)
    assert (out / "trace_1.csv").is_file() and (out / "trace_2.csv").is_file()
    # --positions true: the same samples at the truth track's positions, exactly the reported error away
    true, _ = load_run(out, "true")
    assert true.n == samples.n and np.array_equal(true.temperature_c, samples.temperature_c)
    moved = np.hypot(true.x_m - samples.x_m, true.y_m - samples.y_m)
    assert np.allclose(moved, samples.position_error_m, atol=0.02)  # ctd.csv rounds to 1 cm
    assert not true.position_error_m.any()
    # one recording, both vehicles in it, each under its own subtree
    entities = entity_paths(out / "telemetry.rrd")
    for v in cfg.vehicles:
        assert f"/fleet/{v.name}/nav/depth_m" in entities
        assert f"/fleet/{v.name}/world/ctd" in entities


def _decoded(tlog: Path) -> list[tuple[int, str]]:
    """Every message of a tlog, with the two fields that measure the host's CPU (wall-clock execution time)
    masked: SYS_STATUS.load and DUV_SCHED_STATS.max_exec_us differ from run to run by design."""
    mav = pm.new_mavlink(255, 0)
    out: list[tuple[int, str]] = []
    for t_us, frame in read_tlog(tlog):
        for msg in mav.parse_buffer(frame) or []:
            d = msg.to_dict()
            d.pop("load", None)
            d.pop("max_exec_us", None)
            out.append((t_us, repr(d)))  # repr: NaN fields compare equal
    return out


def test_fleet_runs_are_deterministic(tmp_path: Path) -> None:
    cfg = load_fleet(str(ROOT / "missions" / "network_trial_short.toml"))
    a, b = tmp_path / "a", tmp_path / "b"
    run_fleet(cfg, a, max_duration_s=60.0, quiet=True, workers=1)
    run_fleet(cfg, b, max_duration_s=60.0, quiet=True, workers=2)
    for name in ("ctd.csv", "trace_1.csv", "trace_2.csv"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    for sid in (1, 2):
        da, db = _decoded(a / f"telemetry_{sid}.tlog"), _decoded(b / f"telemetry_{sid}.tlog")
        assert len(da) > 50 and da == db


def test_cli_fleet_prints_per_vehicle_figures_and_exits_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "cli"
    argv = ["fleet", str(ROOT / "missions" / "network_trial_short.toml"), "--out", str(out)]
    assert main([*argv, "--max-duration", "60", "--quiet", "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "DUV1 (id 1)" in text and "DUV2 (id 2)" in text and "0 gaps" in text and "fleet rtf" in text
    assert json.loads((out / "fleet.json").read_text())["bus"] == "lockstep"


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        ("[rates]\nattitude_hz = 500.0\n", "attitude_hz"),
        ("[rates]\nwarp_hz = 1.0\n", "warp_hz"),
        ("rates = 3\n", "rates"),
    ],
)
def test_bad_rates_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: str, needle: str
) -> None:
    body = (ROOT / "missions" / "network_trial_short.toml").read_text()
    head, sep, tail = body.partition("[[vehicle]]")
    p = tmp_path / "fleet.toml"
    p.write_text(head + extra + sep + tail.replace('"duv', f'"{ROOT}/missions/duv'))
    out = tmp_path / "out"
    assert main(["fleet", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err and str(p) in err
    assert not out.exists()


def test_vehicle_names_must_be_path_safe_and_unique(tmp_path: Path) -> None:
    mission = ROOT / "missions" / "duv1_short.toml"

    def vehicle(sid: int, name: str) -> str:
        return (
            f'[[vehicle]]\nsystem_id = {sid}\nname = "{name}"\nmission = "{mission}"\n'
            "lat_deg = 18.0\nlon_deg = 116.0\n"
        )

    p = tmp_path / "fleet.toml"
    p.write_text('name = "f"\n' + vehicle(1, "a/b"))
    with pytest.raises(ConfigError, match="letters, digits"):
        load_fleet(str(p))
    p.write_text('name = "f"\n' + vehicle(1, "A") + vehicle(2, "A"))
    with pytest.raises(ConfigError, match="unique"):
        load_fleet(str(p))


@pytest.mark.slow  # a fleet under the surface-only link model: ~16 CPU seconds
def test_surface_link_delivers_only_at_the_surface_and_accounts_for_every_sample(tmp_path: Path) -> None:
    cfg = load_fleet(str(ROOT / "missions" / "network_trial_short.toml"))
    out = tmp_path / "surf"
    meta = run_fleet(cfg, out, max_duration_s=1500.0, quiet=True, workers=2, link="surface")
    assert meta["link"] == "surface" and meta["ctd_complete"]
    for v, vs in zip(cfg.vehicles, meta["vehicles"], strict=True):
        link = vs["downlink"]["link"]
        ctd = vs["ground_station"]["ctd"]
        assert link["model"] == "surface" and link["dropped"] == 0
        # submerged for part of the 1500 s: samples wait onboard, none lost, none out of order
        assert ctd["received"] + ctd["still_queued_onboard"] == vs["onboard_ctd_samples"]
        assert ctd["sequence_gaps"] == 0 and ctd["received"] > 0
        trace = np.loadtxt(out / f"trace_{v.system_id}.csv", delimiter=",", skiprows=1)
        assert trace[:, 3].max() > 50.0  # it did dive
        stamps_s = np.array([t for t, _ in read_tlog(out / f"telemetry_{v.system_id}.tlog")]) / 1e6
        depth_at_send = np.interp(stamps_s - SIM_EPOCH_UNIX_S, trace[:, 0], trace[:, 3])
        assert depth_at_send.max() < 2.0  # nothing crossed the link while the hull was under water

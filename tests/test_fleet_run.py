"""hil.fleet: fleet files are validated; a fleet run writes every vehicle's CTD samples with positions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hil.fleet import load_fleet, run_fleet
from protocol.errors import ConfigError
from tools.fields.samples import load_run

ROOT = Path(__file__).resolve().parents[1]


def test_stock_fleet_files_load() -> None:
    for name in ("network_trial.toml", "network_trial_short.toml"):
        cfg = load_fleet(str(ROOT / "missions" / "fleets" / name))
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


def test_short_fleet_piece_writes_ctd_of_both_vehicles(tmp_path: Path) -> None:
    cfg = load_fleet(str(ROOT / "missions" / "fleets" / "network_trial_short.toml"))
    out = tmp_path / "run"
    meta = run_fleet(cfg, out, max_duration_s=240.0, quiet=True)
    assert json.loads((out / "fleet.json").read_text())["seed"] == cfg.seed
    samples, run_meta = load_run(out)
    assert run_meta.seed == cfg.seed
    for v in cfg.vehicles:
        mine = samples.system_id == v.system_id
        assert mine.sum() >= 100  # 0.5 Hz for 240 s
        assert samples.t_s[mine].max() <= 240.0
        # positions start where the fleet file put the vehicle (drift in 4 minutes: tens of metres)
        x0, y0 = cfg.start_xy_m(v)
        assert np.hypot(samples.x_m[mine][0] - x0, samples.y_m[mine][0] - y0) < 200.0
        assert abs(samples.lat_deg[mine][0] - v.lat_deg) < 0.002
    # each vehicle has its own sensor noise (seed + system id): the surface samples are not identical
    a = samples.temperature_c[samples.system_id == 1][:50]
    b = samples.temperature_c[samples.system_id == 2][:50]
    assert not np.array_equal(a, b)
    assert {v["system_id"] for v in meta["vehicles"]} == {1, 2}
    assert (out / "trace_1.csv").is_file() and (out / "trace_2.csv").is_file()

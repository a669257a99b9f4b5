"""The robustness campaign files compare the controllers cell by cell: each cell flown by both, same sea."""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.campaign.spec import load_campaign

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("name", "cells", "varied"),
    [
        ("robustness.toml", 27, {"plant.scale.hydro_lateral", "plant.scale.hydro_longitudinal"}),
        (
            "robustness_sea.toml",
            8,
            {"plant.offset.buoyancy_kg", "plant.scale.sensor_noise", "ocean.eddy.currents"},
        ),
    ],
)
def test_every_cell_is_flown_by_both_controllers_on_the_same_run_seed(
    name: str, cells: int, varied: set[str]
) -> None:
    camp = load_campaign(ROOT / "campaigns" / name)
    by_cell: dict[tuple[object, ...], dict[str, int]] = {}
    for case in camp.cases:
        key = tuple(sorted((k, str(v)) for k, v in case.overrides.items()))
        by_cell.setdefault(key, {})[str(case.controller)] = case.seed
    assert len(by_cell) == cells
    for seeds in by_cell.values():
        assert set(seeds) == {"pid", "backstepping"}
        assert seeds["pid"] == seeds["backstepping"]  # the same sea and sensor noise for both
    assert varied <= {k for case in camp.cases for k in case.overrides}

"""Fault scenarios: a mission, faults scheduled in simulated time, and the outcome each scenario expects.

A scenario file (``scenarios/*.toml``)::

    name = "kill_firmware"
    description = "..."
    mission = "missions/hil_short_argo.toml"   # relative to the repository root or to this file
    expect = "the safety node releases the drop weight and the vehicle surfaces"
    expect_lockstep_failure = false            # true: the run must fail with a lockstep error, fast
    [[fault]]
    kind = "kill_firmware"
    t_s = 200.0
    [[check]]                                  # same metrics as mission checks
    name = "drop_weight_by_safety"
    metric = "event_seen"
    text = "safety node: firmware silent"

Bad files give one ConfigError naming the file and field (``fault[1].percent``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from firmware_py.core.mission import Mission, load_mission
from hil.check_spec import Check, mission_checks, parse_checks
from hil.faults import BUS_KINDS, ENDPOINTS, KINDS, NODES, SENSORS, FaultSpec
from userinput.errors import ConfigError
from userinput.keys import unknown_key
from userinput.toml_file import read_toml

ROOT = Path(__file__).resolve().parents[1]
_FAULT_KEYS = {"kind", "t_s", "until_t_s", "endpoint", "node", "sensor", "percent", "value", "steps"}
_TOP_KEYS = {
    "name",
    "description",
    "mission",
    "expect",
    "expect_lockstep_failure",
    "duration_s",
    "fault",
    "check",
}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario."""

    name: str
    source: str
    description: str
    mission: Mission
    mission_path: str
    expect: str
    expect_lockstep_failure: bool
    duration_s: float | None
    faults: tuple[FaultSpec, ...]
    checks: tuple[Check, ...]


def _num(
    raw: dict[str, Any], key: str, source: str, where: str, lo: float, hi: float, default: float
) -> float:
    value = raw.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not lo <= float(value) <= hi:
        raise ConfigError(source, f"{where}.{key}", f"must be a number in [{lo:g}, {hi:g}] (got {value!r})")
    return float(value)


def _choice(raw: dict[str, Any], key: str, source: str, where: str, allowed: tuple[str, ...]) -> str:
    value = raw.get(key)
    if value not in allowed:
        raise ConfigError(source, f"{where}.{key}", f"must be one of {', '.join(allowed)} (got {value!r})")
    return str(value)


def _fault(raw: Any, source: str, i: int) -> FaultSpec:
    where = f"fault[{i}]"
    if not isinstance(raw, dict):
        raise ConfigError(source, where, "must be a table")
    unknown = sorted(set(raw) - _FAULT_KEYS)
    if unknown:
        raise unknown_key(source, f"{where}.{unknown[0]}", unknown[0], _FAULT_KEYS)
    kind = _choice(raw, "kind", source, where, KINDS)
    t_s = _num(raw, "t_s", source, where, 0.0, 1e7, math.nan)
    until = _num(raw, "until_t_s", source, where, t_s, 1e7, math.inf) if "until_t_s" in raw else math.inf
    endpoint = node = sensor = ""
    percent = value = 0.0
    steps = 0
    if kind in BUS_KINDS:
        endpoint = _choice(raw, "endpoint", source, where, ENDPOINTS) if "endpoint" in raw else "plant"
    if kind in ("bus_drop", "bus_duplicate", "bus_corrupt_crc"):
        percent = _num(raw, "percent", source, where, 0.0, 100.0, math.nan)
    if kind == "bus_delay":
        steps = int(_num(raw, "steps", source, where, 1.0, 1000.0, math.nan))
    if kind == "silence_node":
        node = _choice(raw, "node", source, where, NODES)
    if kind.startswith("sensor_"):
        sensor = _choice(raw, "sensor", source, where, SENSORS)
    if kind in ("sensor_bias",):
        value = _num(raw, "value", source, where, -1e4, 1e4, math.nan)
    if kind == "sensor_noise":
        value = _num(raw, "value", source, where, 0.0, 1000.0, math.nan)
    if kind == "battery_sag":
        value = _num(raw, "value", source, where, 0.1, 1.0, math.nan)
    return FaultSpec(kind, t_s, until, endpoint, node, sensor, percent, value, steps)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    source = str(path)
    data = read_toml(path)
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise unknown_key(source, unknown[0], unknown[0], _TOP_KEYS)
    for key in ("name", "mission", "expect"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise ConfigError(source, key, "required: a non-empty string")
    rel = Path(data["mission"])
    mission_path = next((p for p in (Path(path).parent / rel, ROOT / rel) if p.is_file()), None)
    if mission_path is None:
        raise ConfigError(source, "mission", f"no such mission file: {rel}")
    mission = load_mission(mission_path)
    mission_checks(mission)  # its own [[check]] tables too: one clear error before anything runs
    duration = (
        _num(data, "duration_s", source, "scenario", 1.0, 1e7, math.nan) if "duration_s" in data else None
    )
    raw_faults = data.get("fault", [])
    if not isinstance(raw_faults, list):
        raise ConfigError(source, "fault", "must be an array of tables ([[fault]])")
    faults = tuple(_fault(raw, source, i) for i, raw in enumerate(raw_faults))
    # Checks share the mission file's vocabulary (hil/check_spec.py), named by this file.
    checks = parse_checks(data.get("check", []), source)
    lockstep = data.get("expect_lockstep_failure", False)
    if not isinstance(lockstep, bool):
        raise ConfigError(source, "expect_lockstep_failure", "must be true or false")
    return Scenario(
        name=data["name"],
        source=source,
        description=str(data.get("description", "")),
        mission=mission,
        mission_path=str(mission_path),
        expect=data["expect"],
        expect_lockstep_failure=lockstep,
        duration_s=duration,
        faults=faults,
        checks=checks,
    )

"""Campaign files: a base mission or scenario and the factors to vary, expanded into seeded cases.

A campaign file (``campaigns/*.toml``)::

    name = "robustness"
    description = "..."
    base = "missions/paper_dual_mode.toml"   # a mission or a scenario, relative to the repo or this file
    seed = 1                                 # the campaign seed: every case's run seed derives from it
    bus = "lockstep"                         # optional: duv run's --bus for every case
    [sampling]                               # optional; default: the full grid
    kind = "random"                          # or "grid"
    cases = 40                               # random: how many cases to draw (seeded by the campaign seed)
    [factors]                                # each a list of values
    controller = ["pid", "backstepping"]
    "plant.scale.hydro_lateral" = [0.7, 1.0, 1.3]
    "ocean.current.speed_mps" = [0.0, 0.1, 0.3]
    scenario = ["scenarios/leak.toml"]       # replaces base
    seed = [0, 1, 2]                         # replicate index: run seed = derive(campaign seed, index)

Every value is validated before anything runs (ConfigError naming the file and the factor). Cases are
numbered in grid order (the last factor varies fastest), so the same file always gives the same cases.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from firmware_py.core.mission import CONTROLLER_KINDS
from sim.variation import from_overrides
from userinput.errors import ConfigError
from userinput.keys import unknown_key
from userinput.toml_file import read_toml

ROOT = Path(__file__).resolve().parents[2]
_TOP_KEYS = {"name", "description", "base", "seed", "bus", "sampling", "factors"}
PLAIN_FACTORS = ("seed", "controller", "scenario")
MAX_CASES = 100_000


def run_seed(campaign_seed: int, replicate: int) -> int:
    """The run seed of replicate ``replicate``: a SeedSequence hash, so neighbouring seeds are unrelated."""
    state = np.random.SeedSequence([campaign_seed, replicate]).generate_state(1)
    return int(state[0]) % (2**31)


def _resolve(path: str, here: Path, source: str, field: str) -> str:
    for base in (ROOT, here):
        p = (base / path).resolve()
        if p.is_file():
            try:
                return str(p.relative_to(ROOT))
            except ValueError:
                return str(p)
    raise ConfigError(source, field, f"no such file: {path!r}")


@dataclass(frozen=True)
class Case:
    """One run of a campaign: its id, factor values, the file it flies and its run seed."""

    case: str
    factors: dict[str, Any]
    path: str
    seed: int
    controller: str | None
    overrides: dict[str, Any]

    def command(self, out_dir: str, bus: str | None) -> str:
        """The ``duv run`` command line that reproduces this case."""
        parts = ["duv", "run", self.path, "--seed", str(self.seed)]
        if self.controller:
            parts += ["--controller", self.controller]
        if bus:
            parts += ["--bus", bus]
        for k, v in self.overrides.items():
            parts += ["--set", f"{k}={json.dumps(v)}"]
        parts += ["--out", out_dir]
        return " ".join(parts)


@dataclass(frozen=True)
class Campaign:
    """A validated campaign and its expanded cases."""

    name: str
    source: str
    description: str
    base: str
    seed: int
    bus: str | None
    factors: dict[str, list[Any]]
    cases: tuple[Case, ...]

    def digest(self) -> str:
        """A hash of what the cases are (to refuse resuming into a directory of another campaign)."""
        doc = [[c.case, c.path, c.seed, c.controller, sorted(c.overrides.items())] for c in self.cases]
        return hashlib.sha256(json.dumps([self.bus, doc], default=str).encode()).hexdigest()[:16]


def _factor_values(key: str, values: Any, source: str, here: Path) -> list[Any]:
    field = f"factors.{key}"
    if not isinstance(values, list) or not values:
        raise ConfigError(source, field, "must be a non-empty list of values")
    if key == "seed":
        for v in values:
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < 2**31:
                raise ConfigError(
                    source, field, f"replicates must be integers in [0, 2^31) (got {v!r})"[:200]
                )
        return list(values)
    if key == "controller":
        for v in values:
            if v not in CONTROLLER_KINDS:
                allowed = ", ".join(CONTROLLER_KINDS)
                raise ConfigError(source, field, f"must be one of {allowed} (got {v!r})"[:200])
        return list(values)
    if key == "scenario":
        for v in values:
            if not isinstance(v, str):
                raise ConfigError(source, field, f"must be file paths (got {v!r})"[:200])
        return [_resolve(v, here, source, field) for v in values]
    if not key.startswith(("plant.", "ocean.")):
        allowed = f"{', '.join(PLAIN_FACTORS)}, plant.<table>.<key> or ocean.<table>.<key>"
        raise ConfigError(source, field, f"unknown factor; allowed: {allowed}")
    for v in values:
        from_overrides({key: v}, f"{source} [factors]")  # each value validated like a plant/ocean file
    return list(values)


def load_campaign(path: str | Path) -> Campaign:
    """Read, validate and expand a campaign file."""
    source = str(path)
    raw = read_toml(path)
    here = Path(path).resolve().parent
    for key in raw:
        if key not in _TOP_KEYS:
            raise unknown_key(source, str(key), str(key), _TOP_KEYS)
    name = raw.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(source, "name", "required: a non-empty string")
    base = raw.get("base")
    if not isinstance(base, str):
        raise ConfigError(source, "base", "required: the path of a mission or scenario file")
    base = _resolve(base, here, source, "base")
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
        raise ConfigError(source, "seed", f"must be an integer in [0, 2^31) (got {seed!r})"[:200])
    bus = raw.get("bus")
    if bus is not None and bus not in ("virtual", "lockstep"):
        raise ConfigError(
            source, "bus", f"must be virtual or lockstep: cases run in process (got {bus!r})"[:200]
        )
    factors_raw = raw.get("factors", {})
    if not isinstance(factors_raw, dict):
        raise ConfigError(source, "factors", "must be a table of lists")
    factors = {str(k): _factor_values(str(k), v, source, here) for k, v in factors_raw.items()}
    sampling = raw.get("sampling", {})
    if not isinstance(sampling, dict):
        raise ConfigError(source, "sampling", "must be a table (kind, cases)")
    for key in sampling:
        if key not in ("kind", "cases"):
            raise unknown_key(source, f"sampling.{key}", str(key), ("kind", "cases"))
    kind = sampling.get("kind", "grid")
    if kind not in ("grid", "random"):
        raise ConfigError(source, "sampling.kind", f"must be grid or random (got {kind!r})"[:200])
    names = list(factors)
    grid_size = int(np.prod([len(v) for v in factors.values()])) if factors else 1
    if kind == "grid":
        if grid_size > MAX_CASES:
            raise ConfigError(source, "factors", f"the grid has {grid_size} cases; at most {MAX_CASES}")
        combos = [dict(zip(names, vals, strict=True)) for vals in itertools.product(*factors.values())]
    else:
        n = sampling.get("cases")
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_CASES:
            raise ConfigError(source, "sampling.cases", f"random sampling needs cases in [1, {MAX_CASES}]")
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5A5A]))
        combos = [{k: v[int(rng.integers(len(v)))] for k, v in factors.items()} for _ in range(n)]
    cases = []
    for i, combo in enumerate(combos):
        overrides = {k: v for k, v in combo.items() if k.startswith(("plant.", "ocean."))}
        cases.append(
            Case(
                case=f"c{i:05d}",
                factors=combo,
                path=str(combo.get("scenario", base)),
                seed=run_seed(seed, int(combo.get("seed", 0))),
                controller=combo.get("controller"),
                overrides=overrides,
            )
        )
    return Campaign(
        name=name,
        source=source,
        description=str(raw.get("description", "")),
        base=base,
        seed=seed,
        bus=bus,
        factors=factors,
        cases=tuple(cases),
    )

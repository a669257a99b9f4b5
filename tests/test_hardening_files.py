"""The readers under Hypothesis: any bytes give a result or one bounded ConfigError line, no traceback."""

from __future__ import annotations

import math
import random
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import last_progress, read_records
from firmware_py.core.params import ParamStore
from hil.scenario import load_scenario
from protocol.enums import DuvMode
from tools.fuzz.files_fuzz import FilesTarget
from userinput.errors import MAX_PART_CHARS, ConfigError

ROOT = Path(__file__).resolve().parents[1]
_TARGET = FilesTarget()
_MISSION = (ROOT / "missions" / "hil_short_argo.toml").read_bytes()
_SCENARIO = (ROOT / "scenarios" / "leak.toml").read_bytes()
_SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _load(tmp: Path, data: bytes, loader: object) -> None:
    path = tmp / "f.toml"
    path.write_bytes(data)
    try:
        loader(path)  # type: ignore[operator]
    except ConfigError as exc:
        text = str(exc)
        assert "\n" not in text and len(text) <= len(str(path)) + 2 * MAX_PART_CHARS + 40


@_SETTINGS
@given(st.randoms(use_true_random=False), st.binary(max_size=64))
def test_mutated_missions_scenarios_and_parameter_files_never_raise_anything_else(
    rnd: random.Random, noise: bytes
) -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        _load(tmp, _TARGET._mutate(rnd, _MISSION), load_mission)
        _load(tmp, _TARGET._mutate(rnd, _SCENARIO), load_scenario)
        _load(tmp, noise, lambda p: ParamStore().load_toml(p))
        _load(tmp, b"[params]\nEST_KD = " + noise.hex().encode() + b"\n", lambda p: ParamStore().load_toml(p))


@_SETTINGS
@given(st.binary(max_size=2000), st.randoms(use_true_random=False))
def test_the_onboard_log_reader_never_raises_and_resumes_only_from_plausible_points(
    noise: bytes, rnd: random.Random
) -> None:
    data = _TARGET._random_log(rnd) + noise
    records, skipped = read_records(data)
    assert skipped >= 0 and all(r.offset < len(data) for r in records)
    p = last_progress(records)
    if p is not None:
        assert all(math.isfinite(t) and t >= 0.0 for t in (p.t_s, p.mission_elapsed_s, p.leg_elapsed_s))
        assert 0 <= p.mode < len(DuvMode)

"""``duv fuzz``: short campaigns are clean and deterministic; each oracle catches a constructed failure."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

from tools.cli import main
from tools.fuzz import FuzzReport, run_campaign
from tools.fuzz.can_fuzz import CanTarget
from tools.fuzz.files_fuzz import FilesTarget, _non_finite
from tools.fuzz.mavlink_fuzz import MavlinkTarget


@pytest.mark.parametrize(
    ("make", "cases"),
    [(CanTarget, 3000), (lambda: MavlinkTarget(False), 300), (lambda: MavlinkTarget(True), 300)],
)
def test_short_campaigns_are_clean(make: object, cases: int) -> None:
    report = run_campaign(make(), cases, seed=7)  # type: ignore[operator]
    assert report.cases == cases and report.clean, report.findings
    assert report.counters  # the code under test refused things, by reason


def test_files_campaign_is_clean_and_refuses_most_mutants() -> None:
    report = run_campaign(FilesTarget(), 300, seed=7)
    assert report.clean, report.findings
    refused = sum(v for k, v in report.counters.items() if k.endswith("_refused"))
    assert refused > 100


def test_the_same_seed_gives_the_same_campaign() -> None:
    a = run_campaign(MavlinkTarget(False), 200, seed=11).counters
    b = run_campaign(MavlinkTarget(False), 200, seed=11).counters
    c = run_campaign(MavlinkTarget(False), 200, seed=12).counters
    assert a == b and a != c


# --- the oracles catch constructed failures --------------------------------------------------------------


class _Crashy:
    name = "crashy"

    def case(self, rng: random.Random) -> str:
        if rng.random() < 0.1:
            raise OverflowError("int too large to convert to float")
        return "accepted NaN" if rng.random() < 0.1 else ""

    def counters(self) -> dict[str, int]:
        return {}


def test_the_runner_counts_crashes_and_invalid_inputs_with_their_case() -> None:
    report: FuzzReport = run_campaign(_Crashy(), 500, seed=3)
    assert report.crashes > 20 and report.invalid_accepted > 20 and not report.clean
    crash = next(f for f in report.findings if f.kind == "crash")
    assert "OverflowError" in crash.detail and "test_fuzz_campaigns.py" in crash.detail


def test_the_mavlink_oracle_sees_a_silenced_heartbeat_and_a_bad_parameter() -> None:
    t = MavlinkTarget(False)
    assert t._check(b"", True, t.ep.counters.rx_ok) == ""
    t.ep.streams._period_s[0] = 1000.0  # HEARTBEAT at 0.001 Hz: what SET_MESSAGE_INTERVAL used to allow
    assert "heartbeat" in t._check(b"", True, t.ep.counters.rx_ok)
    t.ep.streams._period_s[0] = 1.0
    t.fw.params._values["EST_KD"] = float("nan")
    assert "EST_KD" in t._check(b"", True, t.ep.counters.rx_ok)


def test_the_signed_oracle_sees_a_forged_frame_accepted() -> None:
    t = MavlinkTarget(True)
    assert "forged" in t._check(b"\x00", False, t.ep.counters.rx_ok - 1)


def test_the_can_oracle_sees_a_clock_leap_and_a_depth_trip() -> None:
    t = CanTarget()
    for _ in range(3):
        t._genuine_step()
    assert t._check(t.node.t_s, 0x20, b"") == ""
    t.node.t_s = t.t_genuine + 50 * 86_400.0
    assert "clock" in t._check(0.0, 0x20, b"")
    t.node.t_s = t.t_genuine
    t.safety.trip_reason = "depth limit"
    assert "depth" in t._check(t.node.t_s, 0x200, b"")


def test_the_files_oracle_sees_a_nan_accepted(tmp_path: Path) -> None:
    assert _non_finite({"legs": [{"depth_m": float("nan")}]}) == "legs.0.depth_m = nan"
    assert _non_finite({"legs": [{"depth_m": 1.0}]}) == ""


def test_duv_fuzz_prints_a_summary_and_exits_0_when_clean(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fuzz", "can", "--cases", "500", "--seed", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["cases"] == 500 and out["crashes"] == out["hangs"] == out["invalid_accepted"] == 0
    assert out["cases_per_s"] > 0 and out["counters"]["firmware_ok"] > 0


def test_duv_fuzz_bad_arguments_are_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fuzz", "files", "--cases", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--cases" in err

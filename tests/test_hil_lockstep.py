"""The lockstep harness: determinism, a lost SYNC fails fast, replay, run outputs and bad input."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import pytest

from firmware_py.core.mission import load_mission
from hil.faults import FaultSpec, schedule
from hil.harness import Harness, LockstepError, RunConfig
from hil.replay import replay
from tools.cli import main

ROOT = Path(__file__).resolve().parents[1]
SHORT = str(ROOT / "missions" / "hil_short_argo.toml")


def _run(seed: int, duration_s: float, faults: tuple[FaultSpec, ...] = ()) -> tuple[Harness, str]:
    log = io.StringIO()
    h = Harness(
        RunConfig(
            mission=load_mission(SHORT),
            seed=seed,
            can_log=log,
            max_duration_s=duration_s,
            actions=schedule(faults, seed),
        )
    )
    try:
        h.run()
    finally:
        h.close()
    return h, log.getvalue()


def test_two_runs_with_one_seed_are_identical() -> None:
    a, log_a = _run(7, 300.0)
    b, log_b = _run(7, 300.0)
    assert log_a == log_b and len(log_a.splitlines()) > 30_000
    assert (a.trace.as_dict()["depth_m"] == b.trace.as_dict()["depth_m"]).all()
    assert a.events == b.events and a.modes == b.modes


def test_a_different_seed_changes_the_run() -> None:
    _, log_a = _run(7, 120.0)
    _, log_c = _run(8, 120.0)
    assert log_a != log_c


def test_the_vehicle_is_driven_over_the_bus() -> None:
    h, log = _run(3, 300.0)
    assert h.trace.col("depth_m").max() > 40.0  # the firmware's ballast commands took it down
    assert h.plant_node.commands_applied > 2000
    assert h.plant_node.rx.counts[0] > 8000  # accepted frames at the plant
    assert " 100#" in log and " 020#" in log  # BUOYANCY_CMD and SYNC on the bus


def test_lost_sync_fails_with_a_clear_message_at_once() -> None:
    with pytest.raises(LockstepError, match="no STEP_DONE from the firmware for step 500"):
        _run(1, 200.0, (FaultSpec(kind="drop_sync", t_s=50.0, endpoint="plant"),))


def test_replay_of_an_unchanged_firmware_is_identical_and_a_change_is_caught(tmp_path: Path) -> None:
    _, log = _run(5, 200.0)
    path = tmp_path / "can.log"
    path.write_text(log)
    same = replay(path, SHORT)
    assert same.identical and same.matched > 5000
    changed = tmp_path / "faster.toml"
    changed.write_text(Path(SHORT).read_text().replace("descent_speed_mps = 0.3", "descent_speed_mps = 0.35"))
    diff = replay(path, str(changed))
    assert not diff.identical and diff.first_mismatch


def test_duv_run_writes_every_output_and_replays(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    code = main(["run", "scenarios/sync_lost.toml", "--out", str(out), "--quiet"])
    assert code == 0  # the scenario expects the lockstep failure
    for name in ("summary.json", "telemetry.rrd", "can.log", "report.png"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    for key in ("sim_time_s", "wall_time_s", "result", "checks", "modes", "max_depth_m", "final_depth_m"):
        assert key in summary
    for key in ("ctd_samples", "events", "faults_injected"):
        assert key in summary
    assert summary["checks"]["lockstep"]["ok"] and summary["faults_injected"][0]["fault"].startswith(
        "drop_sync"
    )
    assert main(["replay", str(out / "can.log")]) == 0
    assert "identical" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "missions/nope.toml"], "missions/nope.toml: field '-': cannot read"),
        (["run", "missions/hil_short_argo.toml", "--bus", "udp_multicast"], "--bus: field 'udp_multicast'"),
        (["run", "missions/hil_short_argo.toml", "--bus", "socketcan"], "socketcan needs a channel"),
        (
            ["run", "missions/network_trial_short.toml", "--bus", "socketcan:vcan0"],
            "a fleet runs on in-process buses",
        ),
        (["run", "missions/network_trial_short.toml", "--realtime"], "a fleet runs in lockstep"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(
    argv: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.socketcan
@pytest.mark.skipif(
    not os.environ.get("DUV_SOCKETCAN"), reason="no vcan here: set DUV_SOCKETCAN=vcan0 (CI runs it in a VM)"
)
def test_multiprocess_run_over_socketcan(tmp_path: Path) -> None:
    """Plant here, firmware and safety as their own processes, over a real SocketCAN interface."""
    out = tmp_path / "vcan"
    channel = os.environ["DUV_SOCKETCAN"]
    code = main(
        [
            "run",
            "scenarios/kill_firmware_early.toml",
            "--bus",
            f"socketcan:{channel}",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["bus"] == f"socketcan:{channel}" and summary["max_depth_m"] > 5.0
    assert code == 0, summary["checks"]


def test_realtime_mode_paces_to_the_wall_clock_and_counts_late_steps() -> None:
    """With an injected wall clock: every step waits for its instant; a stall shows as jitter and overruns."""
    now = [100.0]
    slept: list[float] = []

    def clock() -> float:
        return now[0]

    def sleep(dt: float) -> None:
        slept.append(dt)
        now[0] += dt

    def stall(h: Harness) -> None:
        now[0] += 0.35  # the machine hangs for 0.35 s: three and a half periods

    h = Harness(
        RunConfig(
            mission=load_mission(SHORT),
            realtime=True,
            wall_clock=clock,
            sleep=sleep,
            max_duration_s=20.0,
            actions=[(10.0, "stall", stall)],
        )
    )
    try:
        h.run()
    finally:
        h.close()
    assert h.plant.t_s == pytest.approx(20.0)
    # Paced: the run takes the simulated time in wall time; after the stall the late steps run back to back.
    assert now[0] == pytest.approx(100.0 + 19.9, abs=0.05)
    assert len(slept) > 150
    assert h.rt_overruns >= 2 and h.rt_max_jitter_s == pytest.approx(0.35, abs=0.11)

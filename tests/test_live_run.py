"""The live link of ``duv run`` (``--mavlink``) and its pacing (``--speed``), in simulated time.

GIVEN the lockstep harness, WHEN the vehicle's endpoint streams to a UDP port nobody answers from, THEN the
CAN log is the CAN log without it, frame for frame (lockstep results stay deterministic). WHEN paced at
``speed`` x on an injected wall clock, THEN the run takes sim_time / speed of wall time and a stall shows as
jitter.
"""

from __future__ import annotations

import io
import socket

import numpy as np
import pytest

from firmware_py.core.mission import load_mission
from hil.harness import Harness, RunConfig
from tools.cli import main
from tools.run_mission import LiveLink, window_speeds

SHORT = "missions/hil_short_argo.toml"


def _can_log(live: bool) -> tuple[str, int]:
    log = io.StringIO()
    h = Harness(RunConfig(mission=load_mission(SHORT), seed=5, can_log=log, max_duration_s=120.0))
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))  # a ground station that listens and never answers
    hook = None
    if live:
        assert h.fw is not None
        hook = LiveLink(h.fw, f"udpout:127.0.0.1:{sink.getsockname()[1]}")
        hook.attach(h)
    try:
        h.run()
    finally:
        h.close()
        sent = hook.stats()["tx_datagrams"] if hook is not None else 0
        if hook is not None:
            hook.close()
        sink.close()
    return log.getvalue(), int(sent)


def test_a_live_link_nobody_talks_to_changes_nothing() -> None:
    plain, _ = _can_log(live=False)
    streamed, sent = _can_log(live=True)
    assert sent > 1000  # it did stream (120 s: heartbeats, attitude at 4 Hz, ...)
    assert streamed == plain


def test_speed_paces_at_n_times_real_time() -> None:
    now = [0.0]

    def sleep(dt: float) -> None:
        now[0] += dt

    def stall(_h: Harness) -> None:
        now[0] += 0.05  # ten periods at 20x

    h = Harness(
        RunConfig(
            mission=load_mission(SHORT),
            realtime=True,
            speed=20.0,
            wall_clock=lambda: now[0],
            sleep=sleep,
            max_duration_s=60.0,
            actions=[(30.0, "stall", stall)],
        )
    )
    try:
        h.run()
    finally:
        h.close()
    assert h.plant.t_s == pytest.approx(60.0)
    assert now[0] == pytest.approx(59.9 / 20.0, abs=0.006)  # 3 s of wall time for 60 s simulated
    assert h.rt_max_jitter_s == pytest.approx(0.05, abs=0.006)
    assert h.rt_overruns >= 5 and len(h.rt_late_s) == 600


def test_window_speeds_see_a_stall_the_average_hides() -> None:
    period = 0.1 / 20.0
    late = np.zeros(2000)
    late[1000:1100] = np.linspace(0.0, 0.5, 100)  # a 0.5 s stall, then caught up by step 1100
    speeds = window_speeds(late, period, 200)
    assert np.median(speeds) == pytest.approx(20.0)
    # and the window that starts at the stall's end catches up back to back: 20 s simulated in 0.5 s
    assert speeds.max() == pytest.approx(40.0, rel=0.02)
    # the window that ends in the stall took 1 + 0.5 s of wall time for 20 s simulated: 13.3x
    assert speeds.min() == pytest.approx(20.0 / 1.5, rel=0.02)
    assert len(window_speeds(late, period, 5000)) == 0


@pytest.mark.parametrize("value", ["0", "-3", "nan", "5000"])
def test_bad_speed_is_one_line_exit_2(value: str, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", SHORT, "--speed", value, "--out", "/nonexistent/never"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "--speed" in err and "(0, 1000]" in err


def test_bad_mavlink_endpoint_is_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", SHORT, "--mavlink", "tcp:127.0.0.1:5760", "--out", "/nonexistent/never"])
    assert code == 2 and "udpout:HOST:PORT" in capsys.readouterr().err

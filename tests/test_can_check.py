"""``duv can check``: the real plant node, firmware and safety node on python-can's in-process bus in
simulated time, heard by a listener on the same channel; a node removed, CRCs corrupted, the run's can.log
read back, and the rates cross-checked against cantools reading protocol/duv.dbc
(a tool nobody here wrote)."""

from __future__ import annotations

import io
import itertools
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import can
import cantools
import pytest

from firmware_py.core.mission import parse_mission
from hil.harness import Harness, RunConfig
from hil.slcan_device import SlcanDevice, open_pty
from protocol.can import BY_ID, CODECS, DBC_PATH
from tools import can_check
from tools.cli import can_cmd
from tools.cli import main as duv_main

#: A vehicle floating at the surface (the bench): every node, GPS included, keeps sending.
SURFACE = {
    "name": "bench_surface",
    "limits": {"max_depth_m": 50.0, "max_duration_s": 600.0},
    "leg": [{"kind": "surface", "interval_s": 60.0}],
}
WINDOW_S = 10.0
RUN_S = 12.0


def _fake_clock(step_s: float = 0.001) -> Callable[[], float]:
    """A clock that advances a little each time it is read: the listener's wall time, without sleeping."""
    ticks = itertools.count()
    return lambda: next(ticks) * step_s


def _run(tx_filter: Callable[[int, bytes], bytes | None] | None = None) -> tuple[can_check.CheckResult, str]:
    """RUN_S of the in-process HIL on ``virtual``; returns the listener's check and the run's can.log."""
    log = io.StringIO()
    cfg = RunConfig(mission=parse_mission(SURFACE, "test"), bus="virtual", can_log=log, max_duration_s=RUN_S)
    h = Harness(cfg)
    listener = can.Bus(interface="virtual", channel=f"duv-{id(h)}", preserve_timestamps=True)
    try:
        if tx_filter is not None:
            h.ep_plant.tx_filter = tx_filter
        h.run()
        frames = can_check.frames_from_bus(listener, WINDOW_S, clock=_fake_clock())
        result = can_check.analyse(frames, WINDOW_S, can_check.needed_nodes(), source="virtual")
    finally:
        listener.shutdown()
        h.close()
    return result, log.getvalue()


def _table(result: can_check.CheckResult) -> list[str]:
    out = io.StringIO()
    can_check.format_result(result, out)
    return out.getvalue().splitlines()[2:]  # without the source and listen-only lines


@pytest.fixture(scope="module")
def healthy() -> tuple[can_check.CheckResult, str]:
    return _run()


def test_every_needed_node_of_a_live_bench_is_present_and_healthy(
    healthy: tuple[can_check.CheckResult, str],
) -> None:
    result, _ = healthy
    assert result.exit_code == 0, _table(result)
    needed = {n.name for n in result.nodes if n.needed}
    assert needed == {"PLANT_CLOCK", "DEPTH", "AHRS", "CTD", "GPS", "SAFETY", "POWER", "BUOYANCY", "MASS"}
    rows = {r.name: r for r in result.frames}
    assert rows["DEPTH"].accepted == 100 and rows["DEPTH"].rate_hz == pytest.approx(10.0)
    assert rows["CTD"].accepted == 5  # the firmware's 0.5 Hz sampling, as the DBC declares
    assert result.error_frames == 0 and not result.unknown_ids
    assert 0.0 < result.load_share < 0.3


def test_a_node_taken_off_the_bus_is_named_and_fails_the_check() -> None:
    ctd = {c.frame_id for c in CODECS.values() if "CTD" in c.senders}
    result, _ = _run(lambda i, d: None if i in ctd else d)
    assert result.exit_code == 1
    assert [n.name for n in result.failed] == ["CTD"]
    text = "\n".join(_table(result))
    assert "CTD          needed MISSING" in text and "FAIL: CTD missing" in text


def test_corrupted_crcs_are_counted_as_rejects_and_make_the_node_unhealthy() -> None:
    depth = CODECS["DEPTH"].frame_id
    sent = itertools.count()

    def corrupt(frame_id: int, data: bytes) -> bytes:
        if frame_id == depth and next(sent) % 5 == 0:  # every 5th DEPTH frame, its CRC byte flipped
            return data[:-1] + bytes([data[-1] ^ 0x5A])
        return data

    result, _ = _run(corrupt)
    row = next(r for r in result.frames if r.name == "DEPTH")
    assert row.rejects == {"BAD_CRC": 20}  # 100 DEPTH frames in 10 s, one in five corrupted
    # each corrupted frame leaves a counter gap the next good one reveals, but the first (frame 0) comes
    # before any accepted frame: nothing to measure the gap from
    assert row.lost == 19
    assert [n.name for n in result.failed] == ["DEPTH"]
    assert "20 of 110 frames rejected" in result.failed[0].problems[0]  # DEPTH + NODE_HB_DEPTH


def test_the_runs_can_log_gives_the_same_table(healthy: tuple[can_check.CheckResult, str]) -> None:
    result, log = healthy
    from_log = can_check.analyse(
        can_check.frames_from_log(log.splitlines(), "can.log"), WINDOW_S, can_check.needed_nodes()
    )
    assert _table(from_log) == _table(result)


def test_rates_agree_with_cantools_reading_the_dbc(healthy: tuple[can_check.CheckResult, str]) -> None:
    result, log = healthy
    db = cantools.database.load_file(str(DBC_PATH))
    assert isinstance(db, cantools.database.can.Database)
    counts: dict[str, int] = {}
    t0 = None
    for line in log.splitlines():
        stamp, _, frame = line.split()
        t = float(stamp[1:-1])
        t0 = t if t0 is None else t0
        if t - t0 >= WINDOW_S:
            break
        ident, _, payload = frame.partition("#")
        msg = db.get_message_by_frame_id(int(ident, 16))
        msg.decode(bytes.fromhex(payload))  # raises on a frame cantools cannot read
        counts[msg.name] = counts.get(msg.name, 0) + 1
    for row in result.frames:
        msg = db.get_message_by_name(row.name)
        if msg.cycle_time:
            assert row.dbc_hz == pytest.approx(1000.0 / msg.cycle_time), row.name
        assert row.rate_hz == pytest.approx(counts.get(row.name, 0) / WINDOW_S), row.name


def test_the_rule_fails_a_slow_frame_and_a_stale_one() -> None:
    depth = CODECS["DEPTH"]

    def frames(period_s: float, until_s: float) -> Iterator[can_check.Frame]:
        for k in range(round(until_s / period_s)):
            data = depth.encode({"PRESSURE": 1.0, "SEQ": (k + 1) // 16}, counter=(k + 1) % 16)
            yield (k * period_s, depth.frame_id, data, False)

    slow = can_check.analyse(frames(0.25, 10.0), 10.0, ["DEPTH"])  # 4 Hz of a 10 Hz frame: 40 %
    assert "DEPTH 4.00 Hz < 50 % of 10 Hz" in slow.failed[0].problems
    ok = can_check.analyse(frames(0.2, 10.0), 10.0, ["DEPTH"])  # 5 Hz: 50 %, and never 0.3 s silent
    assert not [n for n in ok.failed if n.name == "DEPTH"]
    stale = can_check.analyse(frames(0.1, 5.0), 10.0, ["DEPTH"])  # silent for the second half
    assert any("DEPTH stale" in p for p in stale.failed[0].problems)


def test_error_frames_fail_the_check_whatever_the_nodes_do() -> None:
    frames = [(0.0, 0x20000004, bytes(8), True)]
    result = can_check.analyse(frames, 1.0, [])
    assert result.error_frames == 1 and result.exit_code == 1


def test_bad_input_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert duv_main(["can", "check", "--log", str(tmp_path / "none.log")]) == 2
    assert duv_main(["can", "check", "--log", "-", "--seconds", "0"]) == 2
    assert duv_main(["can", "check", "--log", "-", "--need", "CTD,NOPE"]) == 2
    err = capsys.readouterr().err
    assert "none.log" in err and "--seconds" in err and "NOPE" in err


@pytest.fixture()
def slcan() -> Iterator[tuple[SlcanDevice, str, can.BusABC]]:
    master, path = open_pty()
    far = can.Bus(interface="virtual", channel=f"check-far-{os.getpid()}-{time.monotonic_ns()}")
    peer = can.Bus(interface="virtual", channel=far.channel_info.split()[-1])
    dev = SlcanDevice(master, far).start()
    try:
        yield dev, path, peer
    finally:
        dev.stop()
        far.shutdown()
        peer.shutdown()


def test_an_slcan_adapter_is_opened_listen_only_and_nothing_is_sent(
    slcan: tuple[SlcanDevice, str, can.BusABC], tmp_path: Path
) -> None:
    dev, path, peer = slcan
    ini = tmp_path / "can.ini.test"
    ini.write_text("[default]\nsleep_after_open = 0\n")
    bus, _, bitrate, source, mode = can_cmd._open_listen_only(f"slcan:{path}@500000", str(ini))
    try:
        assert dev.opened.wait(5.0)
        depth = CODECS["DEPTH"]
        for k in range(3):
            data = depth.encode({"PRESSURE": 2.0}, counter=k + 1)
            peer.send(can.Message(arbitration_id=depth.frame_id, data=data, is_extended_id=False))
        got = list(can_check.frames_from_bus(bus, 0.5, clock=_fake_clock(0.1)))
    finally:
        bus.shutdown()
    assert "L" in dev.commands and "O" not in dev.commands  # Lawicel listen-only open
    assert dev.to_bus == 0  # not one frame went from the tool onto the bus
    assert bitrate == 500_000 and source == "--bus" and mode.startswith("on (Lawicel 'L'")
    assert [BY_ID[f[1]].name for f in got] == ["DEPTH"] * len(got) and got

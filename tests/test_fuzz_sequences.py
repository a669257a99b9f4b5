"""``duv fuzz sequence|paths``: short seeded campaigns are clean; each oracle fails when its defect is back.

Each "oracle fails" test puts one failure of issue 27 back (by monkeypatching the fixed behaviour to the old
one, or by driving the exact sequence of the attack against a stand-in with the old behaviour) and checks
that the oracle reports it: the fuzzers can find every class, not only pass.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

import duv_native
from tools.cli import main
from tools.fuzz import run_campaign
from tools.fuzz import sequence_fuzz as sf
from tools.fuzz.paths_fuzz import PathsTarget, snapshot
from tools.fuzz.sequence_fuzz import CanMachine, MavlinkMachine, OracleFailure, run_sequence_campaign

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]


def _ran_with_the_sources(request: pytest.FixtureRequest) -> bool:
    """Run this test again on the Python sources when the native build is loaded; True if it was.

    The "oracle fails" tests put an old behaviour back by monkeypatching methods of the endpoint, the safety
    node and their parts; the compiled (mypyc) classes have read-only attributes, so under the native build
    the test runs in a child process with ``DUV_NATIVE=0`` (the same code: the builds give the same bits).
    """
    if not duv_native.STATUS.active:
        return False
    env = {**os.environ, "DUV_NATIVE": "0"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", request.node.nodeid]
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    return True


def _mav(transport: str = "memory", signed: bool = True, mission: str = "short", log_hours: float = 0.0):
    m = MavlinkMachine()
    m.boot(transport=transport, signed=signed, mission=mission, log_hours=log_hours)
    return m


# --- short campaigns: clean on the fixed code, deterministic -----------------------------------------------


@pytest.mark.parametrize(("machine", "cases"), [("mavlink", 6), ("can", 6)])
def test_short_sequence_campaigns_are_clean(machine: str, cases: int) -> None:
    report = run_sequence_campaign(machine, cases, seed=3, shrink=False)
    assert report.cases == cases and report.clean, report.findings
    assert report.counters["examples"] >= cases


def test_the_same_seed_gives_the_same_sequence_campaign() -> None:
    a = run_sequence_campaign("can", 3, seed=5, shrink=False).counters
    b = run_sequence_campaign("can", 3, seed=5, shrink=False).counters
    assert a == b


def test_short_path_campaign_is_clean() -> None:
    target = PathsTarget(("run", "replay", "mission check"))
    try:
        report = run_campaign(target, 12, seed=4)
    finally:
        target.close()
    assert report.clean, report.findings
    assert any(k.endswith("exit2") for k in report.counters)


def test_duv_fuzz_sequence_prints_the_report(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fuzz", "sequence", "--machine", "can", "--cases", "2", "--seed", "1", "--no-shrink"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("sequence-can: 2 cases (seed 1)") and "0 invalid accepted" in out


# --- each oracle fails when its defect is present ---------------------------------------------------------


def test_the_watchdog_oracle_sees_a_heartbeat_loop_that_keeps_the_safety_node_quiet(
    monkeypatch: pytest.MonkeyPatch,
    request: pytest.FixtureRequest,
) -> None:
    """Round 2's safety node: any accepted FW_HEARTBEAT counts as the firmware alive (no freshness value)."""
    if _ran_with_the_sources(request):
        return
    m = CanMachine()
    m.steps(100)
    original = m.safety.handle

    def old_handle(frame_id: int, data: bytes | bytearray) -> None:
        original(frame_id, data)
        if frame_id == sf._FW_HB_ID:  # the replay loop's counter is consecutive: it was accepted
            m.safety.t_last_fw_s = m.safety.t_s

    monkeypatch.setattr(m.safety, "handle", old_handle)
    with pytest.raises(OracleFailure) as exc:
        m.kill_and_replay_heartbeats(16, 60)
    assert exc.value.key == "watchdog"


def test_the_watchdog_oracle_passes_when_the_node_trips() -> None:
    m = CanMachine()
    m.steps(100)
    m.kill_firmware()  # nothing replayed: the node trips after its timeout
    m.steps(400)
    assert m.safety.trip_reason == "firmware silent"


@pytest.mark.parametrize(
    ("attack", "key"), [("submerged", "current-submerged-fix"), ("surfacing", "current-spoofed-fix")]
)
def test_the_current_oracle_sees_a_gps_attack_taken(
    monkeypatch: pytest.MonkeyPatch, attack: str, key: str
) -> None:
    """The old estimator: the clamp at 1.5 m/s per component, no plausibility gate on the fix."""
    m = CanMachine()
    m.steps(50)
    est = m.fw.estimator

    def old_current(n: float, e: float) -> None:
        est.current.north_mps, est.current.east_mps = n, e

    with pytest.raises(OracleFailure) as exc:
        m.dive(6, attack, 0.05)
        old_current(1.5, 0.0)  # what the fix made of the estimate before issue 27
        m.steps(1)
    assert exc.value.key == key


def test_the_replay_oracle_sees_a_command_accepted_after_a_restart(
    monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> None:
    """The executable as shipped: no signing store, so every restart forgets the stream timestamps."""
    if _ran_with_the_sources(request):
        return
    original = MavlinkMachine._start_vehicle

    def without_store(self: MavlinkMachine, hello: bool = True) -> None:
        original(self, hello)
        self.ep._store = None
        self.ep._mav.signing.stream_timestamps.clear()

    monkeypatch.setattr(MavlinkMachine, "_start_vehicle", without_store)
    m = _mav(signed=True)
    try:
        m.ground_command("heartbeat_interval")
        with pytest.raises(OracleFailure) as exc:
            m.replay_command_after_restart(0)
        assert exc.value.key == "replay"
    finally:
        m.teardown()


def test_the_replay_oracle_passes_with_the_executables_store() -> None:
    m = _mav(signed=True)
    try:
        m.ground_command("heartbeat_interval")
        m.replay_command_after_restart(0)  # no OracleFailure: refused after the restart
        m.replay_loop(1)
    finally:
        m.teardown()


@pytest.mark.parametrize("transport", ["memory", "udp"])
def test_the_peer_oracle_sees_an_own_sysid_echo_move_the_reply_address(
    monkeypatch: pytest.MonkeyPatch,
    transport: str,
    request: pytest.FixtureRequest,
) -> None:
    """The old receiver: a frame bearing our own system id counted as accepted (and confirmed its sender)."""
    if _ran_with_the_sources(request):
        return
    m = _mav(transport=transport, signed=True)
    try:
        ep = m.ep
        confirm = m.ground_link.link.confirm_sender
        original_feed = ep.receiver.feed

        def old_feed(data: bytes):  # type: ignore[no-untyped-def]
            out = original_feed(data)
            if not out and data[:1] == b"\xfd" and len(data) > 5 and data[5] == ep.system_id:
                confirm()  # the echo was accepted and its sender confirmed, as before the fix
            return out

        class OldReceiver:
            def __init__(self, inner: object) -> None:
                self.inner = inner

            def begin(self) -> None:
                self.inner.begin()  # type: ignore[attr-defined]

            def feed(self, data: bytes):  # type: ignore[no-untyped-def]
                return old_feed(data)

        monkeypatch.setattr(ep, "receiver", OldReceiver(ep.receiver))
        with pytest.raises(OracleFailure) as exc:
            m.echo_own(0)
        assert exc.value.key == "peer"
    finally:
        m.teardown()


def test_the_bounded_oracle_sees_a_request_that_rereads_the_log(
    monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> None:
    """The old LOG_REQUEST_LIST: a fresh snapshot (the whole log read and parsed) per request."""
    if _ran_with_the_sources(request):
        return
    m = _mav(signed=False, log_hours=1.0)
    try:
        logs = m.ep.logs
        source = logs.source if getattr(logs, "source", None) is not None else (lambda: m.log.read())

        def old_request_list() -> None:
            m.log_bytes_read += len(source())

        monkeypatch.setattr(logs, "request_list", old_request_list)
        with pytest.raises(OracleFailure) as exc:
            m.log_request_list_burst(4)
        assert exc.value.key == "bounded"
    finally:
        m.teardown()


def test_the_params_oracle_sees_a_period_acknowledged_and_not_applied(
    monkeypatch: pytest.MonkeyPatch,
    request: pytest.FixtureRequest,
) -> None:
    """The old parameter service: SCH_CTL_PER_S echoed as set, the rate group unchanged, no reboot text."""
    if _ran_with_the_sources(request):
        return
    m = _mav(signed=False)
    try:
        store = m.fw.params
        defs = {"SCH_CTL_PER_S": store.defs["SCH_CTL_PER_S"]}
        monkeypatch.setattr(store, "defs", defs)
        monkeypatch.setattr(m.ep, "statustext", lambda *_a: None)  # no reboot-required text
        period = m.fw.ctl_group.period_us
        monkeypatch.setattr(sf, "in_force", lambda fw, name: period / 1e6)
        values = m.fw.params._values

        def old_set(t_s: float, msg: object) -> None:
            values["SCH_CTL_PER_S"] = 0.05
            m.ep.parameters._param_value(0)

        monkeypatch.setattr(m.ep.parameters, "set", old_set)
        monkeypatch.setattr(m.ep.parameters, "_defs", (defs["SCH_CTL_PER_S"],))
        with pytest.raises(OracleFailure) as exc:
            m.param_set_all(0.5)
        assert exc.value.key == "params"
    finally:
        m.teardown()


def test_the_raises_oracle_sees_mission_current_overflow(
    monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> None:
    if _ran_with_the_sources(request):
        return
    m = _mav(signed=False)
    try:

        def old_pack(_t: float) -> None:
            import struct

            struct.pack("<H", 65536)  # MISSION_CURRENT's total for 65,536 legs, unclamped

        monkeypatch.setattr(m.ep, "service", old_pack)
        with pytest.raises(OracleFailure) as exc:
            m.tick(1)
        assert exc.value.key == "raises"
    finally:
        m.teardown()


def test_a_campaign_reports_each_oracle_once_and_goes_on(monkeypatch: pytest.MonkeyPatch) -> None:
    """A finding disables its oracle: the next round goes on and can find the others."""

    def invariants(self: CanMachine) -> None:
        self.check("current", False, lambda: "constructed")

    monkeypatch.setattr(CanMachine, "_invariants", invariants)
    report = run_sequence_campaign("can", 4, seed=1, shrink=False)
    assert report.invalid_accepted == 1 and report.findings[0].detail.startswith("current (seed 1)")
    assert not report.clean


# --- the path fuzz's oracle -------------------------------------------------------------------------------


def test_the_path_oracle_sees_a_removed_sentinel_and_a_wrong_exit(tmp_path: Path) -> None:
    target = PathsTarget(("run",))
    try:
        cmd = target.commands[0]
        (tmp_path / "existing").mkdir()
        (tmp_path / "existing" / "SENTINEL.txt").write_text("x")
        before = snapshot(tmp_path)
        (tmp_path / "existing" / "SENTINEL.txt").unlink()
        after = snapshot(tmp_path)
        found = target._check(cmd, "dir_with_sentinel", "../existing", before, after, 0, "", "", 1.0)
        assert "SENTINEL.txt" in found and "removed" in found
        ok = target._check(cmd, "dir_with_sentinel", "../existing", before, before, 2, "error: x\n", "", 0.5)
        assert ok == ""
        wrong = target._check(
            cmd, "file", "../f", before, before, 1, "Traceback (most recent call last):\n", "", 9.0
        )
        assert "traceback" in wrong
        leftover = dict(before, **{".existing.abc123": ("dir", "")})
        assert "hidden directory" in target._check(cmd, "fresh", "../o", before, leftover, 0, "", "", 1.0)
    finally:
        target.close()


def test_the_path_fuzz_finds_a_destructive_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """The old staged_dir: any existing --out removed, whatever it held."""
    import shutil

    import tools.cli.run_cmd as run_cmd

    def destructive(argv: list[str]) -> int:
        out = Path(argv[argv.index("--out") + 1])
        try:
            if out.is_dir():
                shutil.rmtree(out)
            out.mkdir(parents=True)
        except OSError:
            return 2
        return 0

    target = PathsTarget(("run",))
    monkeypatch.setattr(target, "_run", lambda argv, cwd: _in(cwd, destructive, argv))
    try:
        found = [target.case(random.Random(s)) for s in range(30)]
    finally:
        target.close()
    assert any("was removed" in f for f in found)
    assert run_cmd is not None


def _in(cwd: Path, fn, argv):  # type: ignore[no-untyped-def]
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return fn(argv), "", "", 0.1
    finally:
        os.chdir(old)

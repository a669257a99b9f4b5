"""The bench proof (tools/bench/bench_proof.py) and the executable's start-up order on a bad bus.

GIVEN the flight executable alone on the emulated slcan adapter (its default: waits for the operator), WHEN
it runs 20 s of real time and a ground station asks it to arm, THEN the bus carries its actuator commands
with ENABLE = 0 only and no drop-weight command, its HEARTBEATs say disarmed, the arm is DENIED with a
"PreArm: ..." STATUSTEXT per silent node (each actuator node named on its own). The counter the proof relies
on counts an ENABLE = 1 or RELEASE = 1 frame when there is one (the proof can fail).

GIVEN a bus that cannot be opened and a log directory, WHEN the executable starts, THEN it stops with the
one-line bus error and nothing is written: no onboard log, no BOOT record.
"""

from __future__ import annotations

import os
from pathlib import Path

import can
import cantools
import pytest

from firmware_py.can_bus import parse_spec
from firmware_py.main_loop import FswConfig, run
from protocol.can import CODECS
from tools.bench.bench_proof import DBC_PATH, BusCounts, run_alone
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "argo_shallow.toml")


def test_a_bad_bus_leaves_no_onboard_log_behind(tmp_path: Path) -> None:
    log_dir = tmp_path / "log"
    bus = parse_spec("slcan:/dev/nonexistent-duv@500000")
    cfg = FswConfig(mission=MISSION, bus=bus, log_dir=str(log_dir))
    with pytest.raises(ConfigError, match=r"--bus slcan:/dev/nonexistent-duv@500000: cannot open"):
        run(cfg)
    assert not (log_dir / "onboard.log").exists()
    assert not log_dir.exists() or not os.listdir(log_dir)


def _frame(name: str, **values: float) -> can.Message:
    codec = CODECS[name]
    vals = codec.new_values()
    for k, v in values.items():
        vals[codec.signal_names.index(k)] = v
    buf = codec.new_buffer()
    codec.encode_into(vals, buf, 1)
    return can.Message(arbitration_id=codec.frame_id, data=bytes(buf), is_extended_id=False)


def test_the_counter_sees_an_enable_and_a_release() -> None:
    db = cantools.database.load_file(str(DBC_PATH))
    c = BusCounts()
    for name in ("BUOYANCY_CMD", "SHIFTER_CMD", "ROTATOR_CMD"):
        c.take(db, _frame(name, ENABLE=0.0))
    assert sum(c.enable_frames.values()) == 0
    c.take(db, _frame("SHIFTER_CMD", ENABLE=1.0))
    c.take(db, _frame("DROP_WEIGHT_CMD", RELEASE=1.0))
    assert c.enable_frames["SHIFTER_CMD"] == 1
    assert c.drop_weight_cmds["DROP_WEIGHT_CMD"] == 1 and c.release_frames == 1
    assert c.frames == 5 and c.by_name["BUOYANCY_CMD"] == 1


@pytest.mark.slow  # 20 s of real time with the executable as its own process
def test_the_executable_alone_on_slcan_stays_disarmed_and_names_its_prearm_failures(tmp_path: Path) -> None:
    s = run_alone(MISSION, 20.0, 8.0, tmp_path)
    assert s["actuator_enable_frames"] == 0 and s["drop_weight_cmds"] == 0, s["bus"]
    by_name = s["bus"]["by_name"]
    # the commands do go out (disabled) at 10 Hz: the counter saw them
    assert min(by_name.get(n, 0) for n in ("BUOYANCY_CMD", "SHIFTER_CMD", "ROTATOR_CMD")) >= 150
    link = s["link"]
    assert link["heartbeats"] >= 15 and link["armed_heartbeats"] == 0
    assert link["arm_requests"] >= 2 and link["arm_answers"] == {"DENIED": link["arm_requests"]}
    for name in ("CTD", "AHRS", "buoyancy engine", "mass shifter and rotator", "pressure sensor"):
        assert f"PreArm: {name} silent" in link["prearm_texts"], link["prearm_texts"]
    # the executable's exit and its stderr's last lines (a traceback's) in the message: a CI run once saw
    # exit 1 here, a SIGTERM landing inside slcan's tcdrain (the stop signals are blocked since: StopFlag)
    why = (s["firmware_exit"], s["wall_s"], s["firmware_stderr_tail"])
    assert s["adapter"]["errors"] == 0 and s["firmware_exit"] == 0 and s["ok"], why

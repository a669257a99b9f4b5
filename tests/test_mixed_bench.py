"""Mixed bench: real and simulated nodes on one bus (``duv hil plant --real/--simulate``, ``duv hil node``).

GIVEN a plant told which of its nodes are real, THEN it sends none of their frames (one sender per frame id,
the DBC's senders as cantools reads them), and a real actuator's status frame drives the simulated hull (the
buoyancy engine's oil volume sets the ballast; its DROP_WEIGHT_STATUS the release). GIVEN the stand-in
buoyancy node (hil/standin_node.py: its own, slower dynamics) on the in-process bus (lockstep and virtual) or
as its own process on the emulated slcan adapter, WHEN missions/argo_shallow.toml flies, THEN it flies to the
end on the stand-in's feedback: the hull's ballast is the stand-in's, moving no faster than the stand-in's
pump, which the simulated engine outruns.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import can
import cantools
import numpy as np
import pytest

from firmware_py.core.mission import load_mission
from hil.harness import Harness, RunConfig
from hil.slcan_device import SlcanDevice, open_pty
from hil.standin_node import STATUS_S, InProcessStandin, StandinBuoyancyNode
from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.tx import TxFrame
from sim.can_node import PLANT_NODES, PlantCanNode, real_nodes
from sim.parameters import load_params
from sim.plant import Plant, UniformWater
from sim.sensors import SensorSuite
from userinput.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
MISSION = str(ROOT / "missions" / "argo_shallow.toml")
DBC = ROOT / "protocol" / "duv.dbc"
ALL_FRESH = (1 << 16) - 1
#: The stand-in's pump and bleed at this fraction of the simulated engine's (the slowest engine issue 30's
#: robustness envelope names, rate x0.5): its pump (2.56 g/s) is slower than the firmware's shallow pump
#: rate ACT_MB_PUMP0 (4.5 g/s), which the simulated engine reaches, so the two are told apart.
SCALE = 0.5


def _ids(*names: str) -> set[int]:
    return {CODECS[n].frame_id for n in names}


def _plant_node(real: frozenset[str]) -> tuple[PlantCanNode, list[int]]:
    sent: list[int] = []
    plant = Plant(load_params("consistent"), UniformWater(), SensorSuite(seed=1), seed=1)
    return PlantCanNode(plant, SensorSuite(seed=1), lambda i, d: sent.append(i), real=real), sent


def test_plant_nodes_are_the_dbc_senders_of_every_frame_the_plant_sends() -> None:
    db = cantools.database.load_file(str(DBC))  # cantools' reading of the DBC, not ours
    assert isinstance(db, cantools.database.can.Database)
    for node, frames in PLANT_NODES.items():
        for name in frames:
            senders = db.get_message_by_name(name).senders
            assert senders == (["SAFETY"] if name == "LEAK" else [node]), (name, senders)
    plant_node, _ = _plant_node(frozenset())
    mixable = {f for frames in PLANT_NODES.values() for f in frames}
    assert set(plant_node.tx) - mixable == {"SYNC", "NODE_HB_PLANT_CLOCK"}  # the clock stays the plant's


def test_simulate_and_real_name_the_same_split_and_bad_names_say_why() -> None:
    assert real_nodes(None, "Buoyancy") == {"BUOYANCY"}
    assert real_nodes("depth,ahrs,ctd,gps,power,leak,mass", None) == {"BUOYANCY"}
    assert real_nodes(None, None) == frozenset()
    with pytest.raises(ConfigError, match="part of node MASS"):
        real_nodes(None, "shifter")
    with pytest.raises(ConfigError, match="part of node BUOYANCY"):
        real_nodes("drop_weight", None)
    with pytest.raises(ConfigError, match="must be a plant node: buoyancy, mass"):
        real_nodes(None, "thruster")
    with pytest.raises(ConfigError, match="not both"):
        real_nodes("depth", "buoyancy")


def test_the_plant_sends_none_of_a_real_nodes_frames() -> None:
    theirs = _ids("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS", "NODE_HB_BUOYANCY", "DEPTH", "NODE_HB_DEPTH")
    for real, expect_theirs in ((frozenset(), True), (frozenset({"BUOYANCY", "DEPTH"}), False)):
        node, sent = _plant_node(real)
        for k in range(30):
            node.publish(k, ALL_FRESH)
            node.plant.step()
        assert bool(theirs & set(sent)) is expect_theirs, real
        assert _ids("MASS_STATUS", "AHRS_EULER", "CTD", "SYNC", "NODE_HB_MASS") <= set(sent)


def test_a_real_engines_oil_volume_sets_the_ballast_and_its_release_status_drops_the_weight() -> None:
    node, _ = _plant_node(frozenset({"BUOYANCY"}))
    plant = node.plant
    frames: list[tuple[int, bytes]] = []
    status = TxFrame("BUOYANCY_STATUS", lambda i, d: frames.append((i, bytes(d))))
    status.values[F.BUOYANCY_STATUS.OIL_VOLUME] = 0.25  # litres
    status.emit()
    cmd = TxFrame("BUOYANCY_CMD", lambda i, d: frames.append((i, bytes(d))))
    cmd.values[F.BUOYANCY_CMD.TARGET_M_B] = 1.4
    cmd.values[F.BUOYANCY_CMD.ENABLE] = 1.0
    cmd.emit()
    release = TxFrame("DROP_WEIGHT_CMD", lambda i, d: frames.append((i, bytes(d))))
    release.values[:3] = [1.0, 1.0, float(DROP_WEIGHT_ARM_KEY)]
    release.emit()
    for frame_id, data in frames:
        node.handle(frame_id, data)
    vp = plant.params
    expected = vp.mass.m_b_max - vp.hull.rho_oil_conversion * 0.25e-3
    for _ in range(50):  # 5 s with a target far away: the simulated engine no longer moves it
        plant.step()
    assert plant.buoyancy.m_b_kg == pytest.approx(expected, abs=1e-9)
    assert not plant.truth.drop_weight_released  # the release is the real node's: its status tells
    dw = TxFrame("DROP_WEIGHT_STATUS", lambda i, d: frames.append((i, bytes(d))))
    dw.values[F.DROP_WEIGHT_STATUS.STATE] = 2.0
    dw.values[F.DROP_WEIGHT_STATUS.SOURCE] = 1.0
    dw.emit()
    node.handle(*frames[-1])
    plant.step()
    assert plant.truth.drop_weight_released and node.drop_weight_source == 1


def test_the_standin_speaks_only_its_own_frames_each_one_accepted() -> None:
    sent: list[tuple[int, bytes]] = []
    sn = StandinBuoyancyNode(lambda i, d: sent.append((i, bytes(d))))
    for k in range(101):  # 10 s at 0.1 s
        sn.advance(k * 0.1)
    assert {i for i, _ in sent} == _ids("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS", "NODE_HB_BUOYANCY")
    rx = CanReceiver(("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS", "NODE_HB_BUOYANCY"))
    for n, (i, d) in enumerate(sent):
        assert rx.feed(i, d, n * 0.01) == 0  # counter, SEQ and CRC as the DBC wants (status OK)
    assert sum(i == CODECS["BUOYANCY_STATUS"].frame_id for i, _ in sent) == 101  # 10 Hz
    assert sum(i == CODECS["NODE_HB_BUOYANCY"].frame_id for i, _ in sent) == 11  # 1 Hz


def _fly_in_process(bus: str, real: frozenset[str], scale: float = SCALE) -> tuple[Harness, list[float]]:
    h = Harness(RunConfig(mission=load_mission(MISSION), bus=bus, real_nodes=real))
    gaps: list[float] = []
    standin: InProcessStandin | None = None
    if real:

        def gap(hh: Harness) -> None:
            assert standin is not None
            gaps.append(abs(hh.plant.buoyancy.m_b_kg - standin.node.engine.m_b_kg))

        # before the stand-in's own hook: the plant's ballast against what the stand-in last reported
        h.cfg.step_hooks.append(gap)
        standin = InProcessStandin(h, rate_scale=scale)
        standin.node.engine.m_b_kg = -1.0  # the real engine starts elsewhere than the plant's -0.5 kg
    try:
        h.run()
    finally:
        h.close()
        if standin is not None:
            standin.close()
    return h, gaps[1:]


@pytest.mark.parametrize("bus", ["lockstep", "virtual"])
def test_argo_shallow_flies_to_the_end_on_a_standin_engines_feedback_in_process(bus: str) -> None:
    h, gaps = _fly_in_process(bus, frozenset({"BUOYANCY"}))
    assert h.end_reason == "mission done, at the surface"
    assert [m["mode"] for m in h.modes][:4] == ["SURFACE", "ARGO_DESCENT", "ARGO_ASCENT", "SURFACE"]
    depth = np.asarray(h.trace.col("depth_m"))
    assert 20.0 <= depth.max() <= 60.0  # the mission's own max_depth check
    assert max(gaps) <= 1.1e-4  # the hull's ballast is the stand-in's (0.1 mL on the wire)
    mb = np.asarray(h.trace.col("m_b_kg"))
    # at 1 s: the stand-in's ballast (-1.0), not the plant's -0.5; armed at the boot's decision (0.9 s),
    # the descent's bleed has begun to move it by a few grams (the step-by-step match is `gaps` above)
    assert mb[1] == pytest.approx(-1.0, abs=5e-3)
    dt = np.diff(np.asarray(h.trace.col("t_s")))
    # over full trace periods only: the run's last sample can be a fraction of a second after the one
    # before, where one 0.1 mL step of the wire value reads as a rate far above any pump's
    rate = (np.diff(mb) / dt)[dt >= 0.5]
    vp = load_params("consistent")
    pump = SCALE * vp.buoyancy_engine.pump_rate_surface * vp.hull.rho_oil_conversion
    assert rate[1:].min() >= -pump - 1e-4  # after the first status: never lighter faster than its pump
    ref, _ = _fly_in_process(bus, frozenset())
    ref_rate = np.diff(np.asarray(ref.trace.col("m_b_kg"))) / np.diff(np.asarray(ref.trace.col("t_s")))
    assert ref_rate.min() < -pump - 1e-4  # ...which the simulated engine does: the two are told apart
    assert h.plant_node.feedback_applied > 4000


def test_a_quarter_speed_engine_still_keeps_the_profile_within_its_max_depth_check() -> None:
    # the vertical law bounds its ballast target by the rate it observes (issue 30): before, an engine 4x
    # slower than the ACT_MB_* rates say was over-bled on the descent and the 30 m profile sank to ~103 m
    h, _ = _fly_in_process("lockstep", frozenset({"BUOYANCY"}), scale=0.25)
    depth = np.asarray(h.trace.col("depth_m"))
    assert h.end_reason == "mission done, at the surface"
    assert depth.max() <= 60.0  # the mission's own max_depth check


def _ini(path: Path, tty: str) -> str:
    path.write_text(
        f"[default]\ninterface = slcan\nchannel = {tty}\nbitrate = 500000\nsleep_after_open = 0\n"
    )
    return str(path)


def _arm_flags() -> list[str]:
    """``--arm-at-start auto`` when the flight executable has it (it boots disarmed on the bench)."""
    out = subprocess.run(
        [sys.executable, "-m", "firmware_py", "--help"], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout
    return ["--arm-at-start", "auto"] if "--arm-at-start" in out else []


@pytest.mark.slow
def test_argo_shallow_flies_over_slcan_with_the_standin_engine_as_its_own_process(tmp_path: Path) -> None:
    channel = f"mixed-slcan-{os.getpid()}"
    devices, far_buses, ttys = [], [], []
    for _ in range(3):  # firmware, safety, stand-in: each on its own adapter, as on a bench
        master, tty = open_pty()
        far = can.Bus(interface="virtual", channel=channel)
        devices.append(SlcanDevice(master, far).start())
        far_buses.append(far)
        ttys.append(tty)
    env = dict(os.environ, HOME=str(tmp_path))
    duv = [sys.executable, "-m", "tools", "hil"]
    fw = subprocess.Popen(
        [
            *(sys.executable, "-m", "firmware_py", "--mission", MISSION, "--clock", "sync", *_arm_flags()),
            *("--bus-config", _ini(tmp_path / "fw.ini", ttys[0]), "--log-dir", str(tmp_path / "log")),
        ],
        cwd=ROOT,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    safety = subprocess.Popen(
        [*duv, "safety", "--bus-config", _ini(tmp_path / "s.ini", ttys[1]), "--max-depth", "400"],
        cwd=ROOT,
        env=env,
        stderr=subprocess.DEVNULL,
    )
    node = subprocess.Popen(
        [
            *(*duv, "node", "buoyancy", "--clock", "sync", "--rate-scale", str(SCALE)),
            *("--bus-config", _ini(tmp_path / "n.ini", ttys[2])),
        ],
        cwd=ROOT,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    # the plant sees the bus as the adapters' far side; it sends no buoyancy-node frame itself
    sent: list[int] = []
    h = Harness(
        RunConfig(
            mission=load_mission(MISSION),
            topology="plant",
            bus=f"virtual:{channel}",
            real_nodes=frozenset({"BUOYANCY"}),
            sync_timeout_s=30.0,
        )
    )

    def record(frame_id: int, data: bytes) -> bytes:
        sent.append(frame_id)
        return data

    h.ep_plant.tx_filter = record
    try:
        h.run()
    finally:
        h.close()
        fw.send_signal(signal.SIGTERM)
        safety.terminate()
        node.terminate()
        _, fw_err = fw.communicate(timeout=30)
        _, node_err = node.communicate(timeout=30)
        safety.wait(timeout=30)
        for dev in devices:
            dev.stop()
        for bus in far_buses:
            bus.shutdown()
    assert h.end_reason == "mission done, at the surface", (h.end_reason, h.modes, fw_err[-1500:])
    assert {"ARGO_DESCENT", "ARGO_ASCENT"} <= {m["mode"] for m in h.modes}
    assert not set(sent) & _ids("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS", "NODE_HB_BUOYANCY")
    assert h.plant_node.feedback_applied > 3000  # the stand-in's status frames reached the plant
    assert all(d.errors == 0 for d in devices)
    assert node.returncode == 0 and "[node buoyancy] stopped by signal 15:" in node_err, node_err[-1500:]
    # the hull ends where the stand-in's engine ended: the plant holds the last status it applied, at least
    # one status period (0.1 s) old, and the engine may still be pumping as the mission ends (at the surface
    # the law lightens): up to its pump rate x 0.1 s apart, plus the wire's 0.1 mL. (A fixed 2e-4 kg, below
    # one period of pumping at this rate scale, failed 1 run in 11 when the last status came a step late.)
    final = float(re.search(r"m_b (-?[0-9.]+) kg", node_err).group(1))  # type: ignore[union-attr]
    vp = load_params("consistent")
    pump_kgps = SCALE * vp.buoyancy_engine.pump_rate_surface * vp.hull.rho_oil_conversion
    assert h.plant.buoyancy.m_b_kg == pytest.approx(final, abs=pump_kgps * STATUS_S + 1e-4)
    # across processes a status arrives some steps late, by a lag that varies with the load (30 s windows
    # still read up to 2x the pump on a loaded machine): over the whole lightening, from the heaviest
    # ballast to the lightest after it, the hull got lighter no faster than the stand-in's pump (the
    # simulated engine's 1.5 g/s would not pass); the lag only moves the two ends
    mb = np.asarray(h.trace.col("m_b_kg"))
    t = np.asarray(h.trace.col("t_s"))
    i0 = int(np.argmax(mb))
    i1 = i0 + int(np.argmin(mb[i0:]))
    assert t[i1] - t[i0] > 60.0, (t[i0], t[i1])  # a real lightening phase, not two samples
    mean_rate = (mb[i1] - mb[i0]) / (t[i1] - t[i0])
    assert mean_rate >= -SCALE * vp.buoyancy_engine.pump_rate_surface * vp.hull.rho_oil_conversion - 1.5e-4

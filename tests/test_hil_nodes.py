"""The CAN nodes alone: the safety watchdog, the firmware's gamma mapping, the drop-weight arming key."""

from __future__ import annotations

import math

from firmware_py.can_node import gamma_from_wire
from firmware_py.safety import STATE_MONITORING, STATE_TRIPPED, SafetyNode
from protocol.can import CODECS
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.status import MISSING, REPEATED
from sim.can_node import PlantCanNode
from sim.parameters import load_params
from sim.plant import Plant, UniformWater
from sim.sensors import SensorSuite


def _frame(name: str, counter: int = 0, **signals: float) -> tuple[int, bytes]:
    codec = CODECS[name]
    return codec.frame_id, codec.encode(signals, counter)


def test_safety_node_releases_the_drop_weight_when_the_firmware_falls_silent() -> None:
    sent: list[tuple[int, bytes]] = []
    node = SafetyNode(lambda i, d: sent.append((i, bytes(d))), timeout_s=30.0)
    rx = CanReceiver(("SAFETY_DROP_WEIGHT_CMD", "SAFETY_HEARTBEAT", "STEP_DONE"))
    for step in range(600):  # 60 s at 10 Hz; the firmware's heartbeat stops at 10 s
        t = step * 0.1
        if t < 10.0:
            # a live firmware's heartbeat: its freshness value SEQ * 16 + COUNTER goes up by one each time
            node.handle(*_frame("FW_HEARTBEAT", step % 16, MODE=2, SEQ=step // 16))
        node.handle(*_frame("SYNC", step % 16, STEP=step, SIM_TIME=t))  # SYNC is protected: counter
        # A heartbeat is stamped with the last SYNC's time (the node's clock): the trip comes within one step
        # of 30 s after the last heartbeat (9.9 s), never earlier.
        if t < 39.75:
            assert node.state == STATE_MONITORING, t
        if t >= 40.0:
            assert node.state == STATE_TRIPPED, t
    assert node.state == STATE_TRIPPED and node.trip_reason == "firmware silent"
    releases = [d for i, d in sent if i == CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id]
    assert len(releases) >= 150  # repeated every step until the release is confirmed
    status, vals = CODECS["SAFETY_DROP_WEIGHT_CMD"].decode(releases[0])
    assert status == 0
    assert vals["RELEASE"] == 1 and int(vals["ARM_KEY"]) == DROP_WEIGHT_ARM_KEY
    for frame_id, data in sent:  # each frame has its own rolling counter: nothing lost, nothing repeated
        rx.feed(frame_id, data, 0.0)
    assert rx.counts[MISSING] == 0 and rx.counts[REPEATED] == 0
    done = [d for i, d in sent if i == CODECS["STEP_DONE"].frame_id]
    assert len(done) == 600 and CODECS["STEP_DONE"].decode(done[-1])[1]["STEP"] == 599


def test_gamma_from_the_wire_keeps_glide_and_vertical_angles_away_from_the_seam() -> None:
    assert gamma_from_wire(0.0) == 0.0
    assert math.isclose(gamma_from_wire(2 * math.pi - 0.1), -0.1, abs_tol=1e-12)
    assert math.isclose(gamma_from_wire(math.pi), math.pi)
    assert -math.pi / 2 <= gamma_from_wire(3 * math.pi / 2 + 0.01) < 3 * math.pi / 2


def test_the_drop_weight_needs_the_arming_key() -> None:
    sensors = SensorSuite(seed=1)
    plant = Plant(load_params("consistent"), UniformWater(), sensors)
    node = PlantCanNode(plant, sensors, lambda i, d: None)
    node.handle(*_frame("DROP_WEIGHT_CMD", 1, RELEASE=1, SOURCE=1, ARM_KEY=12345))
    assert not plant.truth.drop_weight_released and node.drop_weight_source == 0
    node.handle(*_frame("SAFETY_DROP_WEIGHT_CMD", 1, RELEASE=1, SOURCE=2, ARM_KEY=DROP_WEIGHT_ARM_KEY))
    plant.step()
    assert plant.truth.drop_weight_released and node.drop_weight_source == 2

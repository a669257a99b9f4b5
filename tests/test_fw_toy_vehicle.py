"""The toy vehicle of :mod:`tests.helpers.toy_vehicle` moves the way the firmware's setpoint asks."""

from __future__ import annotations

import math

from tests.helpers.toy_vehicle import ToyVehicle


def test_toy_vehicle_sinks_when_asked_to_descend(toy_vehicle: ToyVehicle) -> None:
    toy = toy_vehicle
    fw = toy.fw
    fw.setpoint.theta_d = -math.pi / 2
    fw.setpoint.u_d = 0.4
    toy.pitch = -math.pi / 2
    for _ in range(100):
        toy.step(1.0)
    assert toy.depth_m > 20.0

"""The simulated DUV plant: 6-DOF dynamics, ocean, actuators and sensors.

The physics core imports nothing of ours; only the plant's CAN node imports :mod:`protocol`.
"""

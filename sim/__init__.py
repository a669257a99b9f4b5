"""The simulated DUV plant: 6-DOF dynamics, ocean, actuators and sensors.

The physics core imports nothing of ours; only the plant's CAN node imports :mod:`protocol`.
"""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)

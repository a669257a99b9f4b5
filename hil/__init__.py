"""The hardware-in-the-loop harness: firmware and plant nodes over a python-can bus, faults, scenarios."""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)

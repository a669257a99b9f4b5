"""The hardware-in-the-loop harness: firmware and plant nodes over a python-can bus, faults, scenarios."""

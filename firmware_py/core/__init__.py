"""The pure flight core: wiring and tick (:mod:`.flight`), sequencer, modes, events, estimator, current
estimate, failsafes, pre-arm, parameters, mission, sensor inputs, scheduler, onboard log, navigation.

It imports :mod:`protocol`, :mod:`firmware_py.control` and numpy only; never the shell around it (the CAN
node and bus, the UDP link, the MAVLink services, the main loop, the GC discipline). An import-linter contract
in pyproject.toml holds that. The shell reaches the core through :mod:`.interface` (docs/architecture.md).
"""

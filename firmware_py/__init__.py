"""The vehicle software: scheduler, modes, missions, estimator, controllers, failsafes, onboard log.

Imports :mod:`protocol` (and numpy) only; never :mod:`sim`, :mod:`hil` or :mod:`tools`.
"""

"""The vehicle software: scheduler, modes, missions, estimator, controllers, failsafes, onboard log.

Imports :mod:`protocol` (and numpy) only; never :mod:`sim`, :mod:`hil` or :mod:`tools`.
"""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)

"""Helpers shared by several test modules (not tests themselves): import them as ``tests.helpers.<module>``.

- :mod:`tests.helpers.toy_vehicle`: a kinematic stand-in vehicle and controller for the firmware's closed
  loop.
- :mod:`tests.helpers.mavlink_bench`: the flight software, plausible sensors and a pymavlink ground side over
  a memory link, on simulated time (the MAVLink endpoint and ground-station tests).
- :mod:`tests.helpers.onboard_log`: a synthetic onboard log as the firmware writes it (log download tests).
- :mod:`tests.helpers.mavproxy`: MAVProxy as a test's ground station (started on a free port, waited on
  with deadlines, always stopped; its console and tlog) and the vehicle executable ``duv run`` beside it.
- :mod:`tests.helpers.allocation`: the memory blocks a per-tick call leaves behind (allocation-free checks).
- :mod:`tests.helpers.argo_descent`: the Argo law flying a 1-D descent against the full plant from true
  navigation (the vertical-law tests).

``tests/conftest.py`` turns pytest's assertion rewriting on for these modules and wraps the common set-ups as
fixtures.
"""

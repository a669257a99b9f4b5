"""Fixtures shared by the test modules; the helpers behind them live in :mod:`tests.helpers`.

Test modules never import from other test modules: what two of them need is a helper in
``tests/helpers/`` (plain functions and classes, imported as ``from tests.helpers.toy_vehicle import
standin_flight_software``) or a fixture here.

Markers (declared in pyproject.toml): ``slow`` marks the long end-to-end runs (whole missions and fault
scenarios, fleet, campaign and fields runs, the MAVProxy interop; more than about 20 s each), so
``pytest -m "not slow"`` (``make test-quick``) is the quick loop and ``make test`` runs everything.
``socketcan`` marks the tests that need a real vcan0 (``make test-vcan``).
"""

from __future__ import annotations

import pytest

# The helpers assert on their own set-up (a parameter accepted, the core in SURFACE): show the values when
# such an assert fails. This must run before the helpers are first imported, hence at the top of the conftest.
pytest.register_assert_rewrite("tests.helpers")

from tests.helpers.toy_vehicle import ToyVehicle, standin_flight_software  # noqa: E402  (after the rewrite hook, on purpose)


@pytest.fixture
def toy_vehicle() -> ToyVehicle:
    """A toy vehicle around a mission-less flight software with stand-in controllers (surface, t = 0)."""
    return ToyVehicle(standin_flight_software(None))

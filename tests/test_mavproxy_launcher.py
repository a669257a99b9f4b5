"""The launcher the MAVProxy tests share (tests/helpers/mavproxy.py) cleans up and notices a dead MAVProxy.

GIVEN MAVProxy started by ``start_mavproxy``, WHEN the test body fails inside the ``with``, THEN MAVProxy has
been stopped by the time the failure reaches the test (no daemon left listening on the port), and its
console and tlog paths are in the test's folder. GIVEN a MAVProxy that exits at once (an option it does not
know), WHEN a loop runs ``gcs.rounds(LIMIT)``, THEN the loop ends long before the limit and
``assert_running`` fails with "MAVProxy exited early" and the console's text.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import pytest

from tests.helpers.mavproxy import start_mavproxy

pytestmark = pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None, reason="MAVProxy not installed")


class _BodyError(Exception):
    pass


def test_mavproxy_is_stopped_when_the_body_fails(tmp_path: Path) -> None:
    with pytest.raises(_BodyError), start_mavproxy(tmp_path, "") as gcs:
        assert gcs.proc.poll() is None  # running inside the with
        assert gcs.console.parent == tmp_path and gcs.tlog.parent == tmp_path
        assert gcs.url == f"udpout:127.0.0.1:{gcs.port}"
        raise _BodyError
    assert gcs.proc.returncode is not None  # stopped (and reaped) on the way out


def test_a_mavproxy_that_exits_ends_the_rounds_and_fails_assert_running(tmp_path: Path) -> None:
    limit_s = 60.0
    t0 = time.monotonic()
    with start_mavproxy(tmp_path, "", "--no-such-option") as gcs:
        n = sum(1 for _ in gcs.rounds(limit_s))
        assert time.monotonic() - t0 < limit_s / 2, n  # ended by the exit, not by the limit
        with pytest.raises(AssertionError, match=r"(?s)MAVProxy exited early: .*no-such-option"):
            gcs.assert_running()

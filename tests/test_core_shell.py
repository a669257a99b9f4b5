"""The core/shell split (issue 31 items 1 and 3): the declared interface, the sequencer's table, the drain.

* every member of :class:`firmware_py.core.interface.FlightCore` exists on a real FlightSoftware, and the
  shell modules (CAN node, MAVLink endpoint and services) are handed the core as a FlightCore, never import
  the FlightSoftware class;
* :data:`firmware_py.core.sequencer.UPDATE_TABLE` has one handler per (proposing mode, leg kind), none for
  the modes that propose nothing, and the Sequencer's vehicle defaults are the parameter schema's;
* the onboard-log drain (:func:`firmware_py.core.event_drain.drain_events`) takes exactly the events
  :meth:`EventRing.since` lists, across ring overflows (Hypothesis).
"""

from __future__ import annotations

import ast
import inspect
import io
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from firmware_py.core import interface
from firmware_py.core.event_drain import drain_events
from firmware_py.core.events import EventRing
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.onboard_log import OnboardLog, RecordType, read_records
from firmware_py.core.params import MisParams, ParamStore, default_of
from firmware_py.core.sequencer import (
    KIND_ARGO,
    KIND_GLIDE,
    KIND_NONE,
    KIND_SURFACE,
    UPDATE_TABLE,
    Sequencer,
    leg_kind,
)
from protocol.enums import DuvMode

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "missions" / "paper_dual_mode.toml"
SHELL = [
    "firmware_py/can_node.py",
    "firmware_py/mavlink/endpoint.py",
    "firmware_py/mavlink/mission_protocol.py",
    "firmware_py/mavlink/parameters.py",
    "firmware_py/mavlink/standard_modes.py",
    "firmware_py/mavlink/telemetry.py",
]


def _members(cls: type) -> set[str]:
    return {n for n, _ in inspect.getmembers(cls) if not n.startswith("_")} - {
        n for n, _ in inspect.getmembers(object)
    }


def test_a_flight_software_has_every_member_of_the_interface() -> None:
    fw = build_flight_software(load_mission(PAPER))
    declared = _members(interface.FlightCore)
    assert {"inputs", "targets", "telemetry", "events", "tick", "command_arm"} <= declared
    missing = sorted(n for n in declared if not hasattr(fw, n))
    assert missing == []


def test_the_shell_takes_the_core_through_the_interface() -> None:
    for rel in SHELL:
        tree = ast.parse((ROOT / rel).read_text(encoding="utf-8"))
        imported = {
            a.name
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom) and node.module == "firmware_py.core.flight"
            for a in node.names
        }
        assert "FlightSoftware" not in imported, rel
        src = (ROOT / rel).read_text(encoding="utf-8")
        assert "fw: FlightCore" in src, rel


def test_the_update_table_covers_every_proposing_mode_and_leg_kind() -> None:
    proposing = {
        DuvMode.SURFACE,
        DuvMode.ARGO_DESCENT,
        DuvMode.ARGO_PARK,
        DuvMode.ARGO_ASCENT,
        DuvMode.TO_GLIDE,
        DuvMode.GLIDE_DOWN,
        DuvMode.GLIDE_UP,
        DuvMode.TO_ARGO,
    }
    assert set(UPDATE_TABLE) == proposing
    for mode, row in UPDATE_TABLE.items():
        assert len(row) == 4, mode
        assert all(callable(h) for h in row), mode
    assert {KIND_NONE, KIND_ARGO, KIND_GLIDE, KIND_SURFACE} == {0, 1, 2, 3}
    legs = load_mission(PAPER).legs
    assert {leg_kind(leg) for leg in legs} <= {KIND_ARGO, KIND_GLIDE, KIND_SURFACE}
    assert leg_kind(None) == KIND_NONE


def test_the_sequencer_defaults_are_the_parameter_schema_ones() -> None:
    seq = Sequencer(None, ParamStore().section(MisParams))
    ref = Sequencer(None, ParamStore().section(MisParams))
    ref.configure_vehicle(default_of("ACT_MB_RATE"), default_of("EST_KD0"))
    assert (seq.brake_c, seq.swap_s_per_kg) == (ref.brake_c, ref.swap_s_per_kg)
    assert seq.swap_s_per_kg == 1.0 / default_of("ACT_MB_RATE")
    assert seq.navigator.k_d0 == default_of("EST_KD0")


@given(
    st.integers(1, 8),
    st.lists(st.integers(0, 12), min_size=1, max_size=12),
)
def test_the_drain_logs_what_since_lists(capacity: int, bursts: list[int]) -> None:
    ring = EventRing(capacity)
    buf = io.BytesIO()
    log = OnboardLog(buf, EventRing(1))  # a real log (the compiled drain takes no stand-in), read back
    cursor = 0
    n = 0
    logged = 0
    for burst in bursts:
        for _ in range(burst):
            ring.push(float(n), 1 + n % 5, 0.5 * n, -float(n))  # exact in the log's float32 fields
            n += 1
        expected = ring.since(cursor)
        cursor = drain_events(ring, log, cursor)
        records, skipped = read_records(buf.getvalue())
        rows = [tuple(r.fields) for r in records if r.type is RecordType.EVENT]
        assert skipped == 0
        assert [(float(t), int(i), float(a), float(b)) for t, i, a, b in rows[logged:]] == expected
        logged = len(rows)
        assert cursor == ring.total

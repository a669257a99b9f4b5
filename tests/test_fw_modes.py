"""The mode table: every (mode, event) pair is a transition or a rejection with a code and an event."""

from __future__ import annotations

import itertools

import pytest

from firmware_py.core.events import EventId, EventRing
from firmware_py.core.modes import TRANSITIONS, Action, ModeContext, ModeEvent, ModeMachine
from firmware_py.core.results import CommandResult
from firmware_py.events_text import event_text
from protocol.enums import DuvMode

CONTEXTS = {
    "all_false": ModeContext(),
    "all_true_surface": ModeContext(
        at_surface=True, sensors_ok=True, mission_loaded=True, mission_done=False, inhibit_start=False
    ),
    "all_true_depth": ModeContext(
        at_surface=False, sensors_ok=True, mission_loaded=True, mission_done=False, inhibit_start=False
    ),
}


def _machine(
    mode: DuvMode, ctx: ModeContext
) -> tuple[ModeMachine, EventRing, list[tuple[Action, DuvMode, DuvMode]]]:
    ring = EventRing(16)
    calls: list[tuple[Action, DuvMode, DuvMode]] = []
    mm = ModeMachine(ring, lambda a, s, d: calls.append((a, s, d)))
    mm.mode = mode
    mm.ctx = ctx
    return mm, ring, calls


@pytest.mark.parametrize("ctx_name", sorted(CONTEXTS))
def test_every_pair_is_a_transition_or_a_coded_rejection(ctx_name: str) -> None:
    ctx = CONTEXTS[ctx_name]
    for mode, event, target in itertools.product(DuvMode, ModeEvent, [-1, *DuvMode]):
        mm, ring, calls = _machine(mode, ctx)
        result = mm.dispatch(1.0, event, int(target))
        row = TRANSITIONS.get((mode, event))
        if result is CommandResult.ACCEPTED:
            assert row is not None
            assert row.guard(ctx)
            expected = row.next if row.next is not None else DuvMode(target)
            assert mm.mode is expected
            assert calls == [(row.action, mode, expected)]
        else:
            assert result in (CommandResult.DENIED, CommandResult.TEMPORARILY_REJECTED, CommandResult.FAILED)
            assert mm.mode is mode and calls == []
            evs = ring.since(0)
            assert len(evs) == 1 and evs[0][1] == EventId.REQUEST_REJECTED
            assert event.name in event_text(*evs[0][1:])
            if row is None:
                assert result is CommandResult.DENIED


def test_abort_wins_from_every_mode_whatever_the_context() -> None:
    for mode, ctx in itertools.product(DuvMode, CONTEXTS.values()):
        mm, _, calls = _machine(mode, ctx)
        assert mm.dispatch(0.0, ModeEvent.ABORT) is CommandResult.ACCEPTED
        assert mm.mode is DuvMode.ABORT
        assert calls[0][0] is (Action.NOTE if mode is DuvMode.ABORT else Action.DROP_WEIGHT)


def test_from_abort_only_safe_and_only_at_the_surface() -> None:
    for ctx_name, ctx in CONTEXTS.items():
        for event, target in itertools.product(ModeEvent, [-1, *DuvMode]):
            mm, _, _ = _machine(DuvMode.ABORT, ctx)
            mm.dispatch(0.0, event, int(target))
            assert mm.mode in (DuvMode.ABORT, DuvMode.SAFE)
            if mm.mode is DuvMode.SAFE:
                assert ctx.at_surface, (ctx_name, event)
    mm, _, _ = _machine(DuvMode.ABORT, CONTEXTS["all_true_depth"])
    assert mm.dispatch(0.0, ModeEvent.SURFACED) is CommandResult.TEMPORARILY_REJECTED
    mm.ctx = CONTEXTS["all_true_surface"]
    assert mm.dispatch(0.0, ModeEvent.SURFACED) is CommandResult.ACCEPTED
    assert mm.mode is DuvMode.SAFE


def test_faults_bring_every_submerged_mode_up() -> None:
    for mode in (
        DuvMode.ARGO_DESCENT,
        DuvMode.ARGO_PARK,
        DuvMode.TO_GLIDE,
        DuvMode.GLIDE_DOWN,
        DuvMode.GLIDE_UP,
    ):
        mm, _, _ = _machine(mode, ModeContext())
        assert mm.dispatch(0.0, ModeEvent.FAULT) is CommandResult.ACCEPTED
        assert mm.mode is DuvMode.ARGO_ASCENT


def test_bad_target_numbers_are_rejected_not_raised() -> None:
    mm, _, _ = _machine(DuvMode.SURFACE, CONTEXTS["all_true_surface"])
    assert mm.dispatch(0.0, ModeEvent.SET_MODE, 99) is CommandResult.FAILED
    assert mm.dispatch(0.0, ModeEvent.SET_MODE, -7) is CommandResult.FAILED
    assert mm.dispatch(0.0, ModeEvent.SET_MODE, int(DuvMode.GLIDE_UP)) is CommandResult.DENIED
    assert mm.mode is DuvMode.SURFACE
    assert mm.rejected == 3


def test_guard_failure_uses_the_rows_code() -> None:
    ctx = ModeContext(at_surface=True, sensors_ok=True, mission_loaded=True, inhibit_start=True)
    mm, _, _ = _machine(DuvMode.SURFACE, ctx)
    assert (
        mm.dispatch(0.0, ModeEvent.MISSION_START, int(DuvMode.ARGO_DESCENT))
        is CommandResult.TEMPORARILY_REJECTED
    )
    mm.ctx.inhibit_start = False
    assert mm.dispatch(0.0, ModeEvent.MISSION_START, int(DuvMode.ARGO_DESCENT)) is CommandResult.ACCEPTED


def test_a_refusal_repeated_every_tick_is_reported_once() -> None:
    mm, ring, _ = _machine(DuvMode.BOOT, ModeContext())
    for k in range(50):
        result = mm.dispatch(k * 0.1, ModeEvent.BOOT_DONE, int(DuvMode.SURFACE))
        assert result is CommandResult.TEMPORARILY_REJECTED
    assert ring.total == 1 and mm.rejected == 50


def test_result_codes_are_mav_result_numbers() -> None:
    assert [int(c) for c in CommandResult] == [0, 1, 2, 3, 4]


def test_docs_show_the_current_table() -> None:
    from pathlib import Path

    from firmware_py.core.modes import table_markdown

    doc = (Path(__file__).resolve().parent.parent / "docs" / "firmware.md").read_text()
    start = doc.index("<!-- BEGIN MODE TABLE (generated) -->\n") + len(
        "<!-- BEGIN MODE TABLE (generated) -->\n"
    )
    end = doc.index("<!-- END MODE TABLE -->")
    assert doc[start:end].strip() == table_markdown()

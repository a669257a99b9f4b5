"""The mode machine, as a table: (mode, event) -> Transition(guard, action, next mode).

Pure: no I/O, no clock. :meth:`ModeMachine.dispatch` looks the pair up; a missing pair or a failing guard is a
rejected request: it returns a :class:`~firmware_py.core.results.CommandResult` and pushes a REQUEST_REJECTED
event, never raises. An accepted transition calls the injected ``on_transition(action, from_mode, to_mode)``
(the flight software executes the action) and pushes MODE_CHANGED when the mode changes.

Some successors depend on the mission (the next leg's entry mode, where a descent ends): such a transition has
``next=None`` and an ``allowed`` set; the caller proposes ``target`` and the guard checks it is allowed.

Invariants (tested): ABORT is accepted from every mode; from ABORT the only way out is SAFE, at the surface.

Arming: every mode that moves an actuator or fires an irreversible action (:data:`ARMED_MODES`: the
submerged modes and ABORT, whose entry releases the drop weight) refuses entry while
:attr:`ModeContext.armed` is false, and so does MISSION_START whatever its target (a disarmed vehicle does
not start its mission clock): DENIED, with a REQUEST_REJECTED event. RESUME is exempt: a restart in the middle
of a dive resumes the mode its log says, and the flight software keeps the actuators disabled until it is
armed again (docs/firmware.md, "Arming"). The context defaults to armed, so the table on its own reads as
before; the flight software boots it disarmed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum

from firmware_py.core.events import EventId, EventRing
from firmware_py.core.results import CommandResult
from protocol.enums import DuvMode

M = DuvMode


class ModeEvent(IntEnum):
    """Inputs of the mode machine (from the sequencer, the failsafes or the operator). Never renumber."""

    BOOT_DONE = 0  # self-test passed
    MISSION_START = 1
    DEPTH_REACHED = 2
    PARK_DONE = 3
    SURFACED = 4
    LEG_DONE = 5
    TRANSITION_DONE = 6
    INFLECT = 7
    MISSION_DONE = 8
    ABORT = 9
    FAULT = 10  # a failsafe whose action is "to the surface"
    SET_MODE = 11  # operator request; target = the requested mode
    RESUME = 12  # restart from the onboard log; target = the logged mode


class Action(IntEnum):
    """What the flight software does on a transition (declared here, executed by the shell)."""

    NOTE = 0  # nothing beyond the mode change itself
    ENTER = 1  # enter the new mode: setpoints, bumpless controller hand-over
    BEGIN_MISSION = 2
    NEXT_LEG = 3
    INFLECT = 4
    SURFACE_ARRIVE = 5
    RECOVER = 6  # a fault: give up the mission and come up
    DROP_WEIGHT = 7
    FINISH = 8  # mission done
    OPERATOR = 9
    RESUME = 10


@dataclass
class ModeContext:
    """What the guards read; the flight software refreshes it before dispatching."""

    at_surface: bool = False
    sensors_ok: bool = False
    mission_loaded: bool = False
    mission_done: bool = False
    inhibit_start: bool = False  # a latched fault forbids starting the mission
    armed: bool = True  # the flight software boots it False (FlightSoftware.armed)


Guard = Callable[[ModeContext], bool]


def always(ctx: ModeContext) -> bool:
    """The guard of transitions that can never be refused (ABORT, FAULT)."""
    return True


def at_surface(ctx: ModeContext) -> bool:
    """Shallower than the surface threshold."""
    return ctx.at_surface


def below_surface(ctx: ModeContext) -> bool:
    """Deeper than the surface threshold (a submerged event must not fire at the surface)."""
    return not ctx.at_surface


def sensors_ok(ctx: ModeContext) -> bool:
    """Every sensor needed to start has reported."""
    return ctx.sensors_ok


def mission_ready(ctx: ModeContext) -> bool:
    """A mission is loaded, not finished and no latched fault forbids it."""
    return ctx.mission_loaded and not ctx.mission_done and not ctx.inhibit_start


@dataclass(frozen=True)
class Transition:
    """One row of the table. ``next=None``: the caller's target, which must be in ``allowed``."""

    guard: Guard
    action: Action
    next: DuvMode | None
    reject: CommandResult = CommandResult.TEMPORARILY_REJECTED
    allowed: frozenset[DuvMode] = frozenset()


SUBMERGED = (M.ARGO_DESCENT, M.ARGO_PARK, M.ARGO_ASCENT, M.TO_GLIDE, M.GLIDE_DOWN, M.GLIDE_UP, M.TO_ARGO)
#: Modes entered only while armed (they move actuators, or release the drop weight).
ARMED_MODES = frozenset(SUBMERGED) | {M.ABORT}
LEG_ENTRY = frozenset({M.ARGO_DESCENT, M.ARGO_ASCENT, M.TO_GLIDE, M.TO_ARGO, M.GLIDE_DOWN, M.GLIDE_UP})


def _t(
    guard: Guard,
    action: Action,
    nxt: DuvMode | None,
    reject: CommandResult = CommandResult.TEMPORARILY_REJECTED,
    allowed: frozenset[DuvMode] = frozenset(),
) -> Transition:
    return Transition(guard, action, nxt, reject, allowed)


def _build_table() -> dict[tuple[DuvMode, ModeEvent], Transition]:
    E = ModeEvent
    A = Action
    table: dict[tuple[DuvMode, ModeEvent], Transition] = {}
    # ABORT wins over everything: accepted from every mode, guard always true.
    for mode in DuvMode:
        table[(mode, E.ABORT)] = _t(always, A.NOTE if mode is M.ABORT else A.DROP_WEIGHT, M.ABORT)
    # A restart at depth without a resume point comes up; the shell proposes the target.
    table[(M.BOOT, E.BOOT_DONE)] = _t(
        sensors_ok, A.ENTER, None, allowed=frozenset({M.SURFACE, M.ARGO_ASCENT})
    )
    table[(M.BOOT, E.FAULT)] = _t(always, A.RECOVER, M.SAFE)
    table[(M.BOOT, E.RESUME)] = _t(
        always, A.RESUME, None, CommandResult.DENIED, LEG_ENTRY | {M.SURFACE, M.ARGO_PARK}
    )
    table[(M.SURFACE, E.MISSION_START)] = _t(
        mission_ready, A.BEGIN_MISSION, None, allowed=frozenset({M.ARGO_DESCENT, M.ARGO_ASCENT, M.SURFACE})
    )
    table[(M.SURFACE, E.LEG_DONE)] = _t(
        always, A.NEXT_LEG, None, allowed=frozenset({M.ARGO_DESCENT, M.ARGO_ASCENT, M.SURFACE})
    )
    # the mission's end: SAFE when it completed or a fault abandoned it, SURFACE (waiting for commands and a
    # new mission) when the operator called the vehicle up; the sequencer proposes which (docs/firmware.md)
    table[(M.SURFACE, E.MISSION_DONE)] = _t(
        always, A.FINISH, None, CommandResult.DENIED, frozenset({M.SAFE, M.SURFACE})
    )
    table[(M.SURFACE, E.FAULT)] = _t(always, A.RECOVER, M.SAFE)
    table[(M.SURFACE, E.SET_MODE)] = _t(always, A.OPERATOR, None, CommandResult.DENIED, frozenset({M.SAFE}))
    for mode in SUBMERGED:
        table[(mode, E.LEG_DONE)] = _t(always, A.NEXT_LEG, None, CommandResult.DENIED, LEG_ENTRY)
        table[(mode, E.FAULT)] = _t(always, A.RECOVER if mode is not M.ARGO_ASCENT else A.NOTE, M.ARGO_ASCENT)
        table[(mode, E.SET_MODE)] = _t(
            always, A.OPERATOR, None, CommandResult.DENIED, frozenset({M.ARGO_ASCENT})
        )
    table[(M.ARGO_DESCENT, E.DEPTH_REACHED)] = _t(
        below_surface,
        A.ENTER,
        None,
        CommandResult.DENIED,
        frozenset({M.ARGO_PARK, M.ARGO_ASCENT, M.TO_GLIDE}),
    )
    table[(M.ARGO_PARK, E.PARK_DONE)] = _t(
        always, A.ENTER, None, CommandResult.DENIED, frozenset({M.ARGO_DESCENT, M.ARGO_ASCENT})
    )
    table[(M.ARGO_ASCENT, E.SURFACED)] = _t(at_surface, A.SURFACE_ARRIVE, M.SURFACE)
    table[(M.TO_GLIDE, E.TRANSITION_DONE)] = _t(
        always, A.ENTER, None, CommandResult.DENIED, frozenset({M.GLIDE_DOWN, M.GLIDE_UP})
    )
    table[(M.TO_ARGO, E.TRANSITION_DONE)] = _t(
        always, A.ENTER, None, CommandResult.DENIED, frozenset({M.ARGO_DESCENT, M.ARGO_ASCENT})
    )
    table[(M.GLIDE_DOWN, E.INFLECT)] = _t(below_surface, A.INFLECT, M.GLIDE_UP)
    table[(M.GLIDE_UP, E.INFLECT)] = _t(below_surface, A.INFLECT, M.GLIDE_DOWN)
    # From ABORT only SAFE, and only at the surface.
    table[(M.ABORT, E.SURFACED)] = _t(at_surface, A.FINISH, M.SAFE)
    table[(M.ABORT, E.SET_MODE)] = _t(at_surface, A.OPERATOR, None, CommandResult.DENIED, frozenset({M.SAFE}))
    table[(M.ABORT, E.FAULT)] = _t(always, A.NOTE, M.ABORT)
    table[(M.SAFE, E.FAULT)] = _t(always, A.NOTE, M.SAFE)
    table[(M.SAFE, E.SET_MODE)] = _t(
        at_surface, A.OPERATOR, None, CommandResult.DENIED, frozenset({M.SURFACE})
    )
    return table


#: The transition table (read-only by convention; docs/firmware.md prints it).
TRANSITIONS: dict[tuple[DuvMode, ModeEvent], Transition] = _build_table()

_MODES = tuple(DuvMode)
_N_MODES = len(_MODES)
assert all(m.value == i for i, m in enumerate(_MODES))

OnTransition = Callable[[Action, DuvMode, DuvMode], None]


def _ignore(action: Action, src: DuvMode, dst: DuvMode) -> None:
    return None


class ModeMachine:
    """Holds the current mode; :meth:`dispatch` applies the table."""

    __slots__ = (
        "mode",
        "ctx",
        "events",
        "on_transition",
        "table",
        "accepted",
        "rejected",
        "last_result",
        "_last_reject",
    )

    def __init__(
        self,
        events: EventRing,
        on_transition: OnTransition = _ignore,
        table: dict[tuple[DuvMode, ModeEvent], Transition] | None = None,
    ) -> None:
        self.mode = DuvMode.BOOT
        self.ctx = ModeContext()
        self.events = events
        self.on_transition = on_transition
        self.table = TRANSITIONS if table is None else table
        self.accepted = 0
        self.rejected = 0
        self.last_result = CommandResult.ACCEPTED
        self._last_reject = -1

    def _reject(self, t_s: float, event: ModeEvent, code: CommandResult) -> CommandResult:
        self.rejected += 1
        self.last_result = code
        key = (self.mode * 100 + event) * 100 + code
        if key != self._last_reject:  # the same refusal repeated every tick is reported once
            self._last_reject = key
            self.events.push(t_s, EventId.REQUEST_REJECTED, float(self.mode), float(event * 100 + code))
        return code

    def dispatch(self, t_s: float, event: ModeEvent, target: int = -1) -> CommandResult:
        """Apply ``event`` (with the proposed ``target`` mode for dynamic rows); never raises."""
        row = self.table.get((self.mode, event))
        if row is None:
            return self._reject(t_s, event, CommandResult.DENIED)
        nxt = row.next
        if nxt is None:
            if not 0 <= target < _N_MODES:
                return self._reject(t_s, event, CommandResult.FAILED)
            nxt = _MODES[target]
            if nxt not in row.allowed:
                return self._reject(t_s, event, row.reject)
        if (
            not self.ctx.armed
            and event is not ModeEvent.RESUME
            and (nxt in ARMED_MODES or event is ModeEvent.MISSION_START)
        ):
            return self._reject(t_s, event, CommandResult.DENIED)
        if not row.guard(self.ctx):
            return self._reject(t_s, event, row.reject)
        src = self.mode
        self.mode = nxt
        self.accepted += 1
        self._last_reject = -1
        self.last_result = CommandResult.ACCEPTED
        if nxt is not src:
            self.events.push(t_s, EventId.MODE_CHANGED, float(src), float(nxt))
        self.on_transition(row.action, src, nxt)
        return CommandResult.ACCEPTED


def table_markdown() -> str:
    """The transition table as Markdown (docs/firmware.md embeds it; a test keeps the two in step)."""
    lines = ["| mode | event | guard | action | next | on guard failure |", "|---|---|---|---|---|---|"]
    for (mode, event), row in TRANSITIONS.items():
        nxt = (
            row.next.name
            if row.next is not None
            else "target in {" + ", ".join(sorted(m.name for m in row.allowed)) + "}"
        )
        cells = (mode.name, event.name, row.guard.__name__, row.action.name, nxt, row.reject.name)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)

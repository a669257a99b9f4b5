"""The MAVLink mission protocol on the vehicle: download, upload, clear, set current; mission and fence.

The ground side speaks the standard microservice (mavlink.io, "Mission Protocol"); the vehicle side is this:

* **Download**: MISSION_REQUEST_LIST -> MISSION_COUNT -> (MISSION_REQUEST_INT -> MISSION_ITEM_INT)* ->
  MISSION_ACK. Stateless on the vehicle: any request is answered, so the ground's own timeouts and retries
  carry the transfer over a lossy link. The plan served is the newest accepted one: the staged plan when one
  waits for the surfacing, else the one flying (DUV_MISSION_STATE says which flies).
* **Upload**: MISSION_COUNT from the ground -> the vehicle requests item 0, 1, ... with MISSION_REQUEST_INT,
  each re-requested after :data:`ITEM_TIMEOUT_S` up to :data:`ITEM_RETRIES` times (the spec's defaults are
  1.5 s and 5 retries; over the 30 % loss of the surface link 5 retries lose one transfer in ~50 on a
  20-item plan, so more) -> MISSION_ACK. Items land in preallocated arrays of :data:`MAX_ITEMS`; an item of
  the wrong seq is answered by re-requesting the expected one; a repeated last item gets the ACK again (the
  ground lost it). A MISSION_COUNT during an upload restarts it.
* **Validation and staging** (firmware_py/core/mission.py): the complete items are turned into the TOML
document
  they say and run through :func:`~firmware_py.core.mission.parse_mission`, the one validator ``duv mission
  check`` runs. A refused plan is MISSION_ACK with the MAV_MISSION_RESULT and a STATUSTEXT naming the rule;
  an accepted one goes to :meth:`FlightSoftware.stage_mission`: at once when disarmed, else at the next
  surfacing. A partial, timed-out or refused upload never touches what flies.
* **CLEAR_ALL** (and a MISSION_COUNT of 0): clears the plan when disarmed (DENIED while armed: upload a new
  plan instead); the fence is cleared at any time. **SET_CURRENT**: jump to the leg of an item, at the
  surface between legs of a running mission only (anywhere else a STATUSTEXT says why and MISSION_CURRENT
  stays). **MISSION_ITEM_REACHED**: the leg item's seq when its leg is done.
* **Fence** (MAV_MISSION_TYPE_FENCE): polygon inclusion/exclusion vertices and circle items are stored,
  checked for form (a polygon's vertex count, a positive radius), served back, and enforced by the flight
  core (:class:`~firmware_py.core.failsafes.Geofence`, the mission's ``[limits] fence_action``); RALLY is
  UNSUPPORTED.

MISSION_CURRENT keeps its contract (``seq`` = the leg index, ``total`` = the legs; docs/firmware_mavlink.md);
the pymavlink 2.4.50 common.xml has no ``mission_id`` field there, so DUV_MISSION_STATE carries the opaque
ids of the plan flying and the plan staged.

Nothing here runs in the control tick: :meth:`MissionProtocol.service` is called at the endpoint's rate and
allocates nothing unless a message is due (the endpoint's send path allocates its message objects).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.core.failsafes import FENCE_CIRCLE_IN, FENCE_CIRCLE_OUT, FENCE_POLY_IN, FENCE_POLY_OUT
from firmware_py.core.interface import FlightCore
from firmware_py.core.mission import (
    MAX_ITEMS,
    MissionItem,
    leg_item_seqs,
    mission_from_items,
    mission_id_of,
    mission_to_items,
    tidy_float32,
)
from protocol.enums import Severity
from userinput.errors import ConfigError

_mod = pm.mavlink_module()

#: Seconds before an unanswered item request is repeated, and how many repeats before the upload is dropped.
ITEM_TIMEOUT_S: Final[float] = 1.5
ITEM_RETRIES: Final[int] = 12
#: DUV_MISSION_STATE period [s] (also sent on every change and after every upload's ACK).
STATE_PERIOD_S: Final[float] = 5.0
#: The most fence items (vertices and circles).
MAX_FENCE_ITEMS: Final[int] = 64

TYPE_MISSION: Final[int] = int(_mod.MAV_MISSION_TYPE_MISSION)
TYPE_FENCE: Final[int] = int(_mod.MAV_MISSION_TYPE_FENCE)
TYPE_ALL: Final[int] = int(_mod.MAV_MISSION_TYPE_ALL)
R_ACCEPTED: Final[int] = int(_mod.MAV_MISSION_ACCEPTED)
R_ERROR: Final[int] = int(_mod.MAV_MISSION_ERROR)
R_UNSUPPORTED: Final[int] = int(_mod.MAV_MISSION_UNSUPPORTED)
R_NO_SPACE: Final[int] = int(_mod.MAV_MISSION_NO_SPACE)
R_INVALID: Final[int] = int(_mod.MAV_MISSION_INVALID)
R_INVALID_SEQUENCE: Final[int] = int(_mod.MAV_MISSION_INVALID_SEQUENCE)
R_DENIED: Final[int] = int(_mod.MAV_MISSION_DENIED)
R_CANCELLED: Final[int] = int(_mod.MAV_MISSION_OPERATION_CANCELLED)
R_UNSUPPORTED_FRAME: Final[int] = int(_mod.MAV_MISSION_UNSUPPORTED_FRAME)

_FENCE_POLY_IN: Final[int] = int(_mod.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION)
_FENCE_POLY_OUT: Final[int] = int(_mod.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
_FENCE_CIRCLE_IN: Final[int] = int(_mod.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION)
_FENCE_CIRCLE_OUT: Final[int] = int(_mod.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION)
_GLOBAL_FRAMES: Final[frozenset[int]] = pm.GLOBAL_FRAMES

#: Incoming message types this service handles (every one carries target_system/target_component).
MISSION_MESSAGE_TYPES: Final[frozenset[str]] = frozenset(
    {
        "MISSION_REQUEST_LIST",
        "MISSION_REQUEST_INT",
        "MISSION_REQUEST",
        "MISSION_COUNT",
        "MISSION_ITEM_INT",
        "MISSION_ITEM",
        "MISSION_ACK",
        "MISSION_CLEAR_ALL",
        "MISSION_SET_CURRENT",
    }
)
#: Of those, the ones that change the vehicle (their signing timestamps are saved at once).
MISSION_ACTING_TYPES: Final[frozenset[str]] = frozenset(
    {"MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_CLEAR_ALL", "MISSION_SET_CURRENT"}
)


def fence_problem(items: tuple[MissionItem, ...]) -> str:
    """'' when the fence items form polygons and circles, else why not (the spec's vertex-count rule)."""
    i = 0
    n = len(items)
    while i < n:
        it = items[i]
        c = it.command
        if it.frame not in _GLOBAL_FRAMES:
            return f"fence item {i}: needs a global frame"
        if c in (_FENCE_CIRCLE_IN, _FENCE_CIRCLE_OUT):
            if not it.param1 > 0.0:
                return f"fence item {i}: circle radius must be > 0"
            i += 1
        elif c in (_FENCE_POLY_IN, _FENCE_POLY_OUT):
            count = int(it.param1)
            if count < 3 or it.param1 != count or i + count > n:
                return f"fence item {i}: polygon needs >= 3 vertices (param1)"
            for j in range(i, i + count):
                if items[j].command != c or items[j].param1 != it.param1:
                    return f"fence item {j}: polygon vertex count differs"
            i += count
        else:
            return f"fence item {i}: command {c} is no fence item"
    return ""


_FENCE_KIND: Final[dict[int, int]] = {
    _FENCE_POLY_IN: FENCE_POLY_IN,
    _FENCE_POLY_OUT: FENCE_POLY_OUT,
    _FENCE_CIRCLE_IN: FENCE_CIRCLE_IN,
    _FENCE_CIRCLE_OUT: FENCE_CIRCLE_OUT,
}


def load_fence(fw: FlightCore, items: tuple[MissionItem, ...]) -> None:
    """Hand checked fence items (:func:`fence_problem` said '') to the flight core, which enforces them."""
    kinds = [_FENCE_KIND[it.command] for it in items]
    counts = [
        int(it.param1) if k in (FENCE_POLY_IN, FENCE_POLY_OUT) else 1
        for it, k in zip(items, kinds, strict=True)
    ]
    radii = [
        float(it.param1) if k in (FENCE_CIRCLE_IN, FENCE_CIRCLE_OUT) else 0.0
        for it, k in zip(items, kinds, strict=True)
    ]
    fw.set_fence(kinds, counts, radii, [it.x / 1e7 for it in items], [it.y / 1e7 for it in items])


class MissionProtocol:
    """The vehicle side of the mission microservice; see the module docstring.

    ``mav``: the endpoint's pymavlink codec (its ``send``). ``statustext``: the endpoint's STATUSTEXT sender
    (severity, text).
    """

    def __init__(
        self,
        fw: FlightCore,
        mav: Any,
        statustext: Callable[[int, str], None],
        t_boot_s: float = 0.0,
    ) -> None:
        self.fw = fw
        self._mav = mav
        self._text = statustext
        self.t_boot_s = t_boot_s
        running = () if fw.mission is None else mission_to_items(fw.mission)
        #: items of the plans the vehicle holds, by opaque id (the one flying, the one staged)
        self.plans: dict[int, tuple[MissionItem, ...]] = {fw.mission_id: running} if running else {}
        self.fence: tuple[MissionItem, ...] = ()
        self.fence_id = 0
        self.last_result = R_ACCEPTED
        self.uploads_accepted = 0
        self.uploads_refused = 0
        self.uploads_timed_out = 0
        self.item_requests = 0
        # the upload being received: preallocated, MAX_ITEMS long
        self._cmd = [0] * MAX_ITEMS
        self._frame = [0] * MAX_ITEMS
        self._p = [[0.0] * MAX_ITEMS for _ in range(4)]
        self._x = [0] * MAX_ITEMS
        self._y = [0] * MAX_ITEMS
        self._z = [0.0] * MAX_ITEMS
        self.up_active = False
        self._up_type = TYPE_MISSION
        self._up_count = 0
        self._up_next = 0
        self._up_t_s = 0.0
        self._up_tries = 0
        self._up_sys = 0
        self._up_comp = 0
        self._up_finished_count = -1  # the count of the last finished upload (a repeated last item re-ACKs)
        self._up_finished_type = TYPE_MISSION
        self._up_finished_result = R_ACCEPTED
        self._last_leg = fw.sequencer.leg_index
        self._last_mid = -1  # the ids last reported (-1: nothing yet)
        self._last_sid = -1
        self._last_fid = -1
        self._t_state_s = -math.inf

    # ------------------------------------------------------------------ per service call
    def service(self, t_s: float) -> None:
        """Repeat a timed-out item request, report reached legs and the mission state."""
        if self.up_active and t_s - self._up_t_s >= ITEM_TIMEOUT_S:
            if self._up_tries >= ITEM_RETRIES:
                self.up_active = False
                self.uploads_timed_out += 1
                self.last_result = R_CANCELLED
                self._ack(self._up_sys, self._up_comp, self._up_type, R_CANCELLED)
                self._text(int(Severity.WARNING), f"Mission upload timed out at item {self._up_next}")
            else:
                self._up_tries += 1
                self._request(t_s)
        fw = self.fw
        leg = fw.sequencer.leg_index
        if leg != self._last_leg:
            if leg > self._last_leg and self._last_leg >= 0:
                seqs = self._leg_seqs()
                if self._last_leg < len(seqs):
                    self._mav.send(self._mav.mission_item_reached_encode(seqs[self._last_leg]))
            self._last_leg = leg
            self.send_state(t_s)  # DUV_MISSION_STATE.leg_index changed: "on a change"
        mid = fw.mission_id
        if mid != self._last_mid or fw.staged_mission_id != self._last_sid or self.fence_id != self._last_fid:
            if mid != self._last_mid and self._last_mid >= 0:
                self._text(int(Severity.NOTICE), f"Mission {mid:08x} running")
                self._last_leg = fw.sequencer.leg_index
            self._last_mid = mid
            self._last_sid = fw.staged_mission_id
            self._last_fid = self.fence_id
            self._prune()
            self.send_state(t_s)
        elif t_s - self._t_state_s >= STATE_PERIOD_S:
            self.send_state(t_s)

    def _leg_seqs(self) -> tuple[int, ...]:
        return leg_item_seqs(self.plans.get(self.fw.mission_id, ()))

    def _prune(self) -> None:
        keep = (self.fw.mission_id, self.fw.staged_mission_id)
        for k in [k for k in self.plans if k not in keep]:
            del self.plans[k]

    def send_state(self, t_s: float) -> None:
        """DUV_MISSION_STATE now."""
        fw = self.fw
        self._t_state_s = t_s
        ms = (t_s - self.t_boot_s) * 1000.0
        self._mav.send(
            self._mav.duv_mission_state_encode(
                0 if not ms >= 0.0 else int(ms) % (1 << 32),
                fw.mission_id,
                fw.staged_mission_id,
                self.fence_id,
                min(65535, len(self.plans.get(fw.mission_id, ()))),
                min(65535, len(self.plans.get(fw.staged_mission_id, ()))) if fw.staged_mission_id else 0,
                self.last_result,
                fw.sequencer.leg_index % 65536,  # extension field (older readers stop before it)
            )
        )

    # ------------------------------------------------------------------ dispatch
    def handle(self, t_s: float, msg: Any) -> None:
        """One addressed mission message (the endpoint checked target_system/target_component)."""
        kind = msg.get_type()
        mtype = int(getattr(msg, "mission_type", TYPE_MISSION))
        sysid, compid = int(msg.get_srcSystem()), int(msg.get_srcComponent())
        if kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            self._item(t_s, msg, kind == "MISSION_ITEM_INT", mtype, sysid, compid)
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            self._send_item(int(msg.seq), mtype, kind == "MISSION_REQUEST_INT", sysid, compid)
        elif kind == "MISSION_REQUEST_LIST":
            if mtype not in (TYPE_MISSION, TYPE_FENCE):
                self._ack(sysid, compid, mtype, R_UNSUPPORTED)
                return
            items = self._served(mtype)
            self._mav.send(self._mav.mission_count_encode(sysid, compid, len(items), mtype))
        elif kind == "MISSION_COUNT":
            self._count(t_s, int(msg.count), mtype, sysid, compid)
        elif kind == "MISSION_CLEAR_ALL":
            self._clear(t_s, mtype, sysid, compid)
        elif kind == "MISSION_SET_CURRENT":
            ok, text = self.set_current(t_s, int(msg.seq))
            self._text(int(Severity.INFO if ok else Severity.WARNING), text)
        # MISSION_ACK from the ground ends a download: the vehicle keeps no download state

    def _served(self, mtype: int) -> tuple[MissionItem, ...]:
        if mtype == TYPE_FENCE:
            return self.fence
        fw = self.fw
        mid = fw.staged_mission_id if fw.staged_mission_id else fw.mission_id
        return self.plans.get(mid, ())

    def _send_item(self, seq: int, mtype: int, as_int: bool, sysid: int, compid: int) -> None:
        items = self._served(mtype)
        if not 0 <= seq < len(items):
            self._ack(sysid, compid, mtype, R_INVALID_SEQUENCE)
            return
        self._mav.send(pm.encode_mission_item(self._mav, sysid, compid, seq, items[seq], as_int, mtype))

    # ------------------------------------------------------------------ upload
    def _count(self, t_s: float, count: int, mtype: int, sysid: int, compid: int) -> None:
        if mtype not in (TYPE_MISSION, TYPE_FENCE):
            self._ack(sysid, compid, mtype, R_UNSUPPORTED)
            return
        if count == 0:
            self._clear(t_s, mtype, sysid, compid)
            return
        if count > (MAX_ITEMS if mtype == TYPE_MISSION else MAX_FENCE_ITEMS):
            self.last_result = R_NO_SPACE
            self._ack(sysid, compid, mtype, R_NO_SPACE)
            self._text(int(Severity.WARNING), f"Mission refused: {count} items, at most {MAX_ITEMS}")
            return
        self.up_active = True
        self._up_type = mtype
        self._up_count = count
        self._up_next = 0
        self._up_tries = 0
        self._up_sys = sysid
        self._up_comp = compid
        self._up_finished_count = -1
        self._request(t_s)

    def _request(self, t_s: float) -> None:
        self._up_t_s = t_s
        self.item_requests += 1
        self._mav.send(
            self._mav.mission_request_int_encode(self._up_sys, self._up_comp, self._up_next, self._up_type)
        )

    def _item(self, t_s: float, msg: Any, is_int: bool, mtype: int, sysid: int, compid: int) -> None:
        seq = int(msg.seq)
        if not self.up_active:
            # the ground lost our ACK and sends the last item again: the same answer
            if self._up_finished_count == seq + 1 and mtype == self._up_finished_type:
                self._ack(sysid, compid, mtype, self._up_finished_result)
            return
        if mtype != self._up_type or sysid != self._up_sys:
            return
        i = self._up_next
        if seq != i:
            self._request(t_s)  # out of order or a duplicate: ask again for the one expected
            return
        frame = int(msg.frame)
        self._cmd[i] = int(msg.command)
        self._frame[i] = frame
        p = self._p
        p[0][i] = tidy_float32(float(msg.param1))
        p[1][i] = tidy_float32(float(msg.param2))
        p[2][i] = tidy_float32(float(msg.param3))
        p[3][i] = tidy_float32(float(msg.param4))
        self._z[i] = tidy_float32(float(msg.z))
        if is_int:
            self._x[i] = int(msg.x)
            self._y[i] = int(msg.y)
        elif frame in _GLOBAL_FRAMES:
            self._x[i] = _deg_e7(float(msg.x))
            self._y[i] = _deg_e7(float(msg.y))
        else:
            self._x[i] = _int_or(float(msg.x))
            self._y[i] = _int_or(float(msg.y))
        self._up_next = i + 1
        self._up_tries = 0
        if self._up_next < self._up_count:
            self._request(t_s)
            return
        self.up_active = False
        result = self._finish(t_s)
        self.last_result = result
        self._up_finished_count = self._up_count
        self._up_finished_type = mtype
        self._up_finished_result = result
        self._ack(sysid, compid, mtype, result)
        self.send_state(t_s)

    def _collected(self) -> tuple[MissionItem, ...]:
        p = self._p
        return tuple(
            MissionItem(
                self._cmd[i],
                self._frame[i],
                p[0][i],
                p[1][i],
                p[2][i],
                p[3][i],
                self._x[i],
                self._y[i],
                self._z[i],
            )
            for i in range(self._up_count)
        )

    def _finish(self, t_s: float) -> int:
        items = self._collected()
        mid = mission_id_of(items)
        if self._up_type == TYPE_FENCE:
            why = fence_problem(items)
            if why:
                self.uploads_refused += 1
                self._text(int(Severity.WARNING), f"Fence refused: {why}")
                return R_INVALID
            self.fence = items
            self.fence_id = mid
            load_fence(self.fw, items)
            self.uploads_accepted += 1
            self._text(int(Severity.INFO), f"Fence {mid:08x} stored: {len(items)} items")
            return R_ACCEPTED
        try:
            mission = mission_from_items(items, "upload", name=f"upload {mid:08x}")
        except ConfigError as e:
            self.uploads_refused += 1
            self._text(int(Severity.WARNING), f"Mission refused: {e.field}: {e.allowed}")
            if e.field.endswith(".frame"):
                return R_UNSUPPORTED_FRAME
            if e.field.endswith(".command"):
                return R_UNSUPPORTED
            return R_INVALID
        self.uploads_accepted += 1
        fw = self.fw
        if mid == (fw.staged_mission_id or fw.mission_id):
            # the same plan again (a ground that lost our ACK starts over): already on board, nothing restarts
            self._text(int(Severity.INFO), f"Mission {mid:08x} accepted: already on board")
            return R_ACCEPTED
        self.plans[mid] = items
        now = fw.stage_mission(t_s, mission, mid)
        self._text(
            int(Severity.INFO),
            f"Mission {mid:08x} {'accepted: flying' if now else 'staged: flies at the surfacing'}",
        )
        return R_ACCEPTED

    # ------------------------------------------------------------------ clear, set current
    def _clear(self, t_s: float, mtype: int, sysid: int, compid: int) -> None:
        if mtype in (TYPE_FENCE, TYPE_ALL):
            self.fence = ()
            self.fence_id = 0
            load_fence(self.fw, ())
        if mtype in (TYPE_MISSION, TYPE_ALL):
            if self.fw.armed:
                self.last_result = R_DENIED
                self._ack(sysid, compid, mtype, R_DENIED)
                self._text(int(Severity.WARNING), "Mission clear refused while armed: upload a plan")
                return
            self.fw.stage_mission(t_s, None, 0)
        elif mtype != TYPE_FENCE:
            self._ack(sysid, compid, mtype, R_UNSUPPORTED)
            return
        self.last_result = R_ACCEPTED
        self._ack(sysid, compid, mtype, R_ACCEPTED)

    def set_current(self, t_s: float, seq: int) -> tuple[bool, str]:
        """MISSION_SET_CURRENT and MAV_CMD_DO_SET_MISSION_CURRENT: fly the leg of item ``seq`` next (the leg
        holding that item; at the surface between legs of a running mission only). (accepted, why)."""
        seqs = self._leg_seqs()
        leg = -1
        for k in range(len(seqs)):
            if seqs[k] <= seq:
                leg = k
        fw = self.fw
        if leg < 0 or seq >= len(self.plans.get(fw.mission_id, ())):
            return False, f"SET_CURRENT {seq}: no such item"
        if not fw.command_set_current_leg(t_s, leg):
            return False, f"SET_CURRENT {seq}: only at the surface between legs"
        self._last_leg = fw.sequencer.leg_index
        self.send_state(t_s)  # the leg index changed without a MISSION_ITEM_REACHED
        return True, f"SET_CURRENT {seq}: leg {leg} next"

    def _ack(self, sysid: int, compid: int, mtype: int, result: int) -> None:
        self._mav.send(self._mav.mission_ack_encode(sysid, compid, result, mtype))


def _deg_e7(v: float) -> int:
    if not math.isfinite(v):
        return 0
    return int(max(-(2**31), min(2**31 - 1, round(v * 1e7))))


def _int_or(v: float) -> int:
    if not math.isfinite(v):
        return 0
    return int(max(-(2**31), min(2**31 - 1, round(v))))


__all__ = [
    "ITEM_RETRIES",
    "ITEM_TIMEOUT_S",
    "MISSION_ACTING_TYPES",
    "MISSION_MESSAGE_TYPES",
    "MissionProtocol",
    "fence_problem",
    "load_fence",
    "tidy_float32",
]

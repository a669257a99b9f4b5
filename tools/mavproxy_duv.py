"""A MAVProxy module: the vehicle's own mode names (from AVAILABLE_MODES) and the DUV dialect's messages.

MAVProxy 1.8.75 names custom modes only through pymavlink's built-in tables, chosen by HEARTBEAT.type (our
vehicle sends MAV_TYPE_GENERIC, which has none), and never reads the standard-modes microservice. This module
fills both gaps without a table of its own:

* On a vehicle's HEARTBEAT it asks for AVAILABLE_MODES (``MAV_CMD_REQUEST_MESSAGE`` 435, param2 0 = all) until
  it has the whole set, then names that vehicle's modes from it: the prompt and the "Mode ..." announcement
  say SURFACE, ARGO_DESCENT ..., and ``mode ARGO_ASCENT`` (or plain ``ARGO_ASCENT``) sends DO_SET_MODE with
  the vehicle's number. A new AVAILABLE_MODES_MONITOR ``seq`` makes it ask again.
* It registers the DUV dialect's messages (58000-58099) with the dialect MAVProxy decodes with, so they show
  by name (``status DUV_MODE_DETAIL``) rather than as UNKNOWN_58000..58005.

Load it with the repository on PYTHONPATH::

    PYTHONPATH=/path/to/repo mavproxy.py --master=udpin:127.0.0.1:14550 --cmd="module load tools.mavproxy_duv"

``duvmodes`` lists the names learnt. Works for any vehicle that implements AVAILABLE_MODES.
"""

from __future__ import annotations

import time
from typing import Any

from MAVProxy.modules.lib import mp_module
from pymavlink import mavutil

from protocol.mavlink import DUV_MSG_ID_FIRST, DUV_MSG_ID_LAST, mavlink_module

#: Ask a vehicle for its modes at most this often [s of wall time] until the set is complete.
REQUEST_PERIOD_S = 2.0
_AVAILABLE_MODES = 435
_CUSTOM_MODE_ENABLED = 1


def register_duv_messages(dialect: Any) -> int:
    """Add the DUV dialect's messages to ``dialect`` (a pymavlink generated module); how many were new."""
    ours = mavlink_module().mavlink_map
    added = 0
    for msg_id, cls in ours.items():
        if DUV_MSG_ID_FIRST <= msg_id <= DUV_MSG_ID_LAST and msg_id not in dialect.mavlink_map:
            dialect.mavlink_map[msg_id] = cls
            added += 1
    return added


class _Vehicle:
    """What was learnt of one vehicle: its modes by number, as it named them."""

    __slots__ = ("names", "expected", "monitor_seq", "t_asked")

    def __init__(self) -> None:
        self.names: dict[int, str] = {}
        self.expected = -1
        self.monitor_seq = -1
        self.t_asked = 0.0

    @property
    def complete(self) -> bool:
        return self.expected > 0 and len(self.names) >= self.expected


class DuvModule(mp_module.MPModule):  # type: ignore[misc]  # MAVProxy ships no type hints
    """Mode names from the standard-modes microservice, and the DUV dialect's messages by name."""

    def __init__(self, mpstate: Any) -> None:
        super().__init__(mpstate, "duv", "DUV mode names and messages", public=True)
        self.vehicles: dict[int, _Vehicle] = {}
        self.registered = register_duv_messages(mavutil.mavlink)
        self._hooked: set[int] = set()
        self.add_command("duvmodes", self.cmd_duvmodes, "list the mode names learnt from AVAILABLE_MODES")
        self._hook_masters()

    # ------------------------------------------------------------------ wiring into pymavlink's link objects
    def _hook_masters(self) -> None:
        for master in self.mpstate.mav_master:
            if id(master) in self._hooked:
                continue
            self._hooked.add(id(master))
            master.message_hooks.append(self._message_hook)
            original = master.mode_mapping

            def mode_mapping(master: Any = master, original: Any = original) -> Any:
                v = self.vehicles.get(master.sysid)
                if v is None or not v.complete:
                    return original()
                return {name: num for num, name in v.names.items()}

            master.mode_mapping = mode_mapping

    def _message_hook(self, master: Any, m: Any) -> None:
        """Runs inside pymavlink's post_message, after it named the mode: name it from what we learnt."""
        if m.get_type() != "HEARTBEAT":
            return
        v = self.vehicles.get(m.get_srcSystem())
        if v is None or not v.complete:
            return
        if not m.base_mode & _CUSTOM_MODE_ENABLED:
            return
        name = v.names.get(int(m.custom_mode))
        if name is not None and m.get_srcSystem() in master.sysid_state:
            master.sysid_state[m.get_srcSystem()].flightmode = name

    # ------------------------------------------------------------------ MAVProxy callbacks
    def idle_task(self) -> None:
        self._hook_masters()  # links added after the module loaded

    def mavlink_packet(self, m: Any) -> None:
        kind = m.get_type()
        sysid = m.get_srcSystem()
        if kind == "HEARTBEAT":
            if m.type in (mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER):
                return
            if m.autopilot == mavutil.mavlink.MAV_AUTOPILOT_INVALID:
                return
            v = self.vehicles.setdefault(sysid, _Vehicle())
            now = time.monotonic()
            if not v.complete and now - v.t_asked >= REQUEST_PERIOD_S:
                v.t_asked = now
                self.master.mav.command_long_send(
                    sysid,
                    m.get_srcComponent(),
                    mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE,
                    0,
                    _AVAILABLE_MODES,
                    0,  # param2 0: every mode
                    0,
                    0,
                    0,
                    0,
                    0,
                )
        elif kind == "AVAILABLE_MODES":
            v = self.vehicles.setdefault(sysid, _Vehicle())
            was_complete = v.complete
            v.expected = int(m.number_modes)
            name = str(m.mode_name).rstrip("\0") or f"Mode({int(m.custom_mode)})"
            v.names[int(m.custom_mode)] = name
            if v.complete and not was_complete:
                self.say(f"vehicle {sysid}: {len(v.names)} modes: {', '.join(v.names.values())}")
        elif kind == "AVAILABLE_MODES_MONITOR":
            v = self.vehicles.setdefault(sysid, _Vehicle())
            if v.monitor_seq != int(m.seq):
                if v.monitor_seq >= 0:  # the set changed: learn it again
                    v.names.clear()
                    v.expected = -1
                    v.t_asked = 0.0
                v.monitor_seq = int(m.seq)

    def cmd_duvmodes(self, args: list[str]) -> None:
        """``duvmodes``: the modes learnt, per vehicle."""
        if not self.vehicles:
            print("no vehicle has sent AVAILABLE_MODES yet")
        for sysid, v in sorted(self.vehicles.items()):
            names = ", ".join(f"{n}={num}" for num, n in sorted(v.names.items()))
            print(f"vehicle {sysid} ({len(v.names)}/{max(v.expected, 0)}): {names}")


def init(mpstate: Any) -> DuvModule:
    """MAVProxy's module entry point."""
    return DuvModule(mpstate)

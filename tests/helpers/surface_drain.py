"""A dive's CTD backlog draining over the ``surface`` link, and the answers to a request sent meanwhile.

``python -m tests.helpers.surface_drain``: tests/test_gcs_acks_surface.py's rig (the paper mission's flight
software, armed and started, a ground on pymavlink's ``all`` dialect, 300 B/s, simulated time) dives 30
minutes with 0.5 Hz CTD samples queued and surfaces. Printed: when the ground hears the first HEARTBEAT
saying SURFACE; how long the CTD backlog takes to drain from the ascent and what share of the bytes sent
meanwhile was telemetry (nothing asked); then, each on a fresh rig, the seconds from a request sent on that
HEARTBEAT to its answer, with the direct replies first out (as they are) and back in the science FIFO (as
before tests/test_gcs_acks_surface.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import protocol.mavlink as pm
import tools.gcs.linkmodel as lm
from protocol.enums import DuvMode
from tests.helpers.onboard_log import onboard_log_bytes
from tests.test_gcs_acks_surface import CUSTOM, MAV_CMD_DO_SET_MODE, MAV_CMD_REQUEST_MESSAGE, _Rig

_mod = pm.mavlink_module()
CTD = pm.MSG_ID_DUV_CTD_SAMPLE


class _Tee:
    """The vehicle end's inner link, logging (time, frame) of what crossed."""

    def __init__(self, inner: Any, rig: _Rig, log: list[tuple[float, bytes]]) -> None:
        self.inner, self.rig, self.log = inner, rig, log

    def send(self, data: bytes) -> None:
        self.log.append((self.rig.t, bytes(data)))
        self.inner.send(data)

    def recv(self) -> bytes | None:
        return self.inner.recv()  # type: ignore[no-any-return]


def _rig(log: bytes | None = None) -> tuple[_Rig, list[tuple[float, bytes]]]:
    rig = _Rig(log=log)
    sent: list[tuple[float, bytes]] = []
    rig.down.inner = _Tee(rig.down.inner, rig, sent)
    rig.dive_and_surface()
    return rig, sent


def drain() -> str:
    """The backlog's drain, nothing asked (one line)."""
    rig, sent = _rig()
    t_hb = next(t for t, m in rig.of("HEARTBEAT") if int(m.custom_mode) == DuvMode.SURFACE) - rig.t_up
    n_ctd = rig.down.pending_of(CTD)
    while rig.down.pending_of(CTD) > 0 and rig.t < rig.t_up + 1800.0:
        rig.step()
    window = [(t, d) for t, d in sent if t > rig.t_up]
    last = max(i for i, (_, d) in enumerate(window) if lm.frame_msg_id(d) == CTD)
    window = window[: last + 1]
    total = sum(len(d) for _, d in window)
    tel = sum(len(d) for _, d in window if lm.frame_msg_id(d) in lm.TELEMETRY_MSG_IDS)
    ctd = sum(len(d) for _, d in window if lm.frame_msg_id(d) == CTD)
    return (
        f"first SURFACE HEARTBEAT {t_hb:.1f} s after the ascent ({n_ctd} CTD samples still queued); "
        f"the backlog drained {window[-1][0] - rig.t_up:.1f} s after the ascent: {total} B sent, "
        f"telemetry {tel} B ({tel / total:.0%}), CTD {ctd} B"
    )


def answer_s(kind: str, request: Callable[[Any], Any]) -> float:
    """Seconds from ``request(mav)`` sent on the SURFACE HEARTBEAT to the first ``kind`` (the whole list
    for ``PARAM_LIST``)."""
    rig, _ = _rig(onboard_log_bytes(300) if kind == "LOG_ENTRY" else None)
    t = rig.send(request(rig.mav))
    if kind == "PARAM_LIST":
        n = len(rig.fw.params.defs)
        while len({int(m.param_index) for _, m in rig.of("PARAM_VALUE", t)}) < n and rig.t < t + 900.0:
            rig.step()
        return rig.of("PARAM_VALUE", t)[-1][0] - t
    return rig.first(kind, t, t + 900.0)[0] - t


REQUESTS: dict[str, tuple[str, Callable[[Any], Any]]] = {
    "DO_SET_MODE SAFE -> COMMAND_ACK": (
        "COMMAND_ACK",
        lambda mav: mav.command_long_encode(
            1, 1, MAV_CMD_DO_SET_MODE, 0, CUSTOM, float(DuvMode.SAFE), 0, 0, 0, 0, 0
        ),
    ),
    "REQUEST_MESSAGE 148 -> AUTOPILOT_VERSION": (
        "AUTOPILOT_VERSION",
        lambda mav: mav.command_long_encode(1, 1, MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0),
    ),
    "PARAM_SET -> PARAM_VALUE": (
        "PARAM_VALUE",
        lambda mav: mav.param_set_encode(1, 1, b"FS_LINK_TO_S", 1200.0, 9),
    ),
    "PARAM_REQUEST_LIST -> all values": ("PARAM_LIST", lambda mav: mav.param_request_list_encode(1, 1)),
    "LOG_REQUEST_LIST -> LOG_ENTRY": ("LOG_ENTRY", lambda mav: mav.log_request_list_encode(1, 1, 0, 0xFFFF)),
}


def main() -> int:
    print(drain())
    saved = (lm.CONTROL_MSG_IDS, lm.IDEMPOTENT_MSG_IDS)
    fifo_idem = saved[1] - (
        lm.REPLY_MSG_IDS - {int(_mod.MAVLINK_MSG_ID_LOG_ENTRY), pm.MSG_ID_DUV_LOG_SUMMARY}
    )
    for label, fifo in (("replies first", False), ("replies in the science FIFO", True)):
        if fifo:  # as tests/helpers/ack_surface.py's replies_first=False
            lm.__dict__.update(CONTROL_MSG_IDS=saved[0] - lm.REPLY_MSG_IDS, IDEMPOTENT_MSG_IDS=fifo_idem)
        try:
            figures = [f"{name} {answer_s(*req):.1f} s" for name, req in REQUESTS.items()]
        finally:
            lm.__dict__.update(CONTROL_MSG_IDS=saved[0], IDEMPOTENT_MSG_IDS=saved[1])
        print(f"{label}: " + "; ".join(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

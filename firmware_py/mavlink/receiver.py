"""Datagrams in: each parsed on its own, within a per-call budget, every frame classified and counted.

Link discipline (what an attacker on the radio or a faulty modem must not be able to do):

* **Datagram boundaries**: a datagram carries whole frames. When one ends inside a frame the partial frame is
  dropped with it (``rx_truncated``) and the parser starts clean, so a 3-byte datagram that begins a frame
  cannot swallow the next datagrams' valid commands.
* **Budget**: one :meth:`MavlinkReceiver.begin` .. :meth:`MavlinkReceiver.feed` cycle (one service call)
parses at most
  :data:`RX_BUDGET_BYTES` bytes and :data:`RX_BUDGET_FRAMES` frames; datagrams past it, and any longer than
  :data:`RX_MAX_DATAGRAM_BYTES`, are dropped unparsed and counted: a flood costs a bounded time per call.
* **Unknown ids**: pymavlink returns a frame of an id the dialect lacks before any CRC or signature check (it
  cannot check them); such frames are dropped and counted (``rx_unknown_id``), never handled and never taken
  as link activity.
* **Our own system id**: a valid frame whose source is the vehicle's own system id is one of our own frames
  echoed back (no other node on the ground link speaks for this vehicle): it is refused and counted
  (``rx_own_sysid``), never handled and never taken as link activity. Signed, such an echo is authentic (we
  signed it) and on a stream the vehicle had never accepted, so without this check it passed every signature
  test, and in ``udp:`` listen mode moved the reply address to whoever echoed it.
* Anything the parser raises (it should not) is counted as bad data; wire input never raises.
"""

from __future__ import annotations

from typing import Any, Final

import protocol.mavlink as pm
from firmware_py.mavlink.counters import EndpointCounters

_mod = pm.mavlink_module()

#: Bytes parsed per service call at most (a radio modem carries ~1-10 kB/s; at 10 Hz this is 80 kB/s).
RX_BUDGET_BYTES: Final[int] = 8192
#: Frames parsed per service call at most.
RX_BUDGET_FRAMES: Final[int] = 64
#: Longest datagram parsed [bytes]: a few whole frames (one v2 frame is at most 280 bytes).
RX_MAX_DATAGRAM_BYTES: Final[int] = 2048
_UNKNOWN: Final[type] = _mod.MAVLink_unknown
_HEADER_EMPTY_EXPECTED: Final[int] = int(_mod.HEADER_LEN_V1) + 2


class MavlinkReceiver:
    """Parses datagrams with ``mav`` (a robust-parsing pymavlink codec) and counts into ``counters``.

    ``own_system_id``: frames from this source system are refused (``rx_own_sysid``); -1: none.
    """

    __slots__ = ("_mav", "counters", "_bytes_left", "_frames_left", "_seen_badsig", "_own")

    def __init__(self, mav: Any, counters: EndpointCounters, own_system_id: int = -1) -> None:
        self._mav = mav
        self.counters = counters
        self._own = own_system_id
        self._bytes_left = RX_BUDGET_BYTES
        self._frames_left = RX_BUDGET_FRAMES
        self._seen_badsig = 0

    def begin(self) -> None:
        """Start a new service call's budget."""
        self._bytes_left = RX_BUDGET_BYTES
        self._frames_left = RX_BUDGET_FRAMES

    def feed(self, data: bytes) -> list[Any]:
        """The accepted messages of one datagram (known id, CRC and, with a key, signature good)."""
        c = self.counters
        n = len(data)
        if n > RX_MAX_DATAGRAM_BYTES:
            c.rx_oversize += 1
            return []
        if n > self._bytes_left or self._frames_left <= 0:
            c.rx_over_budget += 1
            return []
        self._bytes_left -= n
        mav = self._mav
        sig = mav.signing
        out: list[Any] = []
        try:
            self._seen_badsig = sig.badsig_count
            msg: Any = mav.parse_char(data)
            while msg is not None:
                self._classify(msg, out)
                self._seen_badsig = sig.badsig_count
                self._frames_left -= 1
                if self._frames_left <= 0:
                    if mav.buf_len() > 0:
                        c.rx_over_budget += 1
                    break
                msg = mav.parse_char(b"")
            else:
                if mav.buf_len() > 0:  # the datagram ended inside a frame
                    c.rx_truncated += 1
        except Exception:
            c.rx_bad_other += 1
        self._reset_parser()
        return out

    def _classify(self, msg: Any, out: list[Any]) -> None:
        c = self.counters
        if msg.get_type() == "BAD_DATA":
            reason = str(msg.reason)
            if reason.startswith("invalid MAVLink CRC"):
                c.rx_bad_crc += 1
            elif reason == "Invalid signature":
                # pymavlink counts a signed-but-wrong frame in badsig_count; an unsigned one only in
                # reject_count: the difference tells them apart
                if self._mav.signing.badsig_count > self._seen_badsig:
                    c.rx_bad_signature += 1
                else:
                    c.rx_unsigned_rejected += 1
            else:
                c.rx_bad_other += 1
        elif isinstance(msg, _UNKNOWN):
            c.rx_unknown_id += 1
        elif msg.get_srcSystem() == self._own:
            c.rx_own_sysid += 1  # our own frame echoed back: never an order, never a peer
        else:
            c.rx_ok += 1
            out.append(msg)

    def _reset_parser(self) -> None:
        """Forget any partial frame: the next datagram starts clean."""
        mav = self._mav
        if mav.buf_len() > 0 or mav.buf_index:
            mav.buf = bytearray()
            mav.buf_index = 0
        mav.expected_length = _HEADER_EMPTY_EXPECTED
        mav.have_prefix_error = False

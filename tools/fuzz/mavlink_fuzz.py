"""MAVLink fuzz target: datagrams into the vehicle's real endpoint, on an unsigned or a signed link.

Per case one datagram reaches :meth:`~firmware_py.mavlink.endpoint.MavlinkEndpoint.service` (the flight
software core ticking at 10 Hz beside it): random bytes; a fresh, valid (and on a signed link validly
signed) message of an accepted kind with random field values (NaN, inf, huge, negative; random parameter
names, log offsets, message ids); such a frame with bytes flipped; a prefix of one; two glued together.

Oracle (accepted-but-invalid): HEARTBEAT below its floor or any stream outside its row of the stream table;
a parameter outside its schema range or not finite; an invalid mode; on a signed link any frame accepted
that is not byte for byte one the ground station signed (a forgery).
"""

from __future__ import annotations

import math
import random
from datetime import UTC, datetime
from typing import Any

import protocol.mavlink as pm
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import MavlinkEndpoint
from firmware_py.mavlink.streams import STREAMS
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from protocol.mavlink.signing import LinkId, SigningClock, configure_signing, refresh_timestamp
from tools.fuzz.paths import MISSION

_mod = pm.mavlink_module()
_T0_UNIX_S = datetime(2026, 3, 1, tzinfo=UTC).timestamp()
#: The signing key of the signed campaign (a test key; never a real vehicle's).
FUZZ_KEY = bytes(range(32))
_FLOATS = (math.nan, math.inf, -math.inf, 0.0, -0.0, 1.0, -1.0, 0.5, 3.4e38, -3.4e38, 1e-45, 2.0**31, 1e6)
_INTERESTING_IDS = [s.msg_id for s in STREAMS] + [pm.MSG_ID_DUV_CTD_SAMPLE, 74, 2**24 - 1]
RESET_EVERY = 5_000


def _f(rng: random.Random) -> float:
    r = rng.random()
    if r < 0.4:
        return rng.choice(_FLOATS)
    if r < 0.7:
        return float(rng.randrange(-3, 300))
    return rng.uniform(-1e9, 1e9)


class MavlinkTarget:
    """See the module docstring; ``signed`` selects the link."""

    def __init__(self, signed: bool) -> None:
        self.signed = signed
        self.name = "mavlink-signed" if signed else "mavlink-unsigned"
        self._mission = load_mission(MISSION)
        self._totals: dict[str, int] = {}
        self._reset()

    def _reset(self) -> None:
        if hasattr(self, "ep"):
            self._add_counts()
        self.fw: FlightSoftware = build_flight_software(self._mission, auto_start=False)
        self.vehicle, self.ground = memory_link_pair()
        self.t_s = 0.0
        key = FUZZ_KEY if self.signed else None
        self.ep = MavlinkEndpoint(self.fw, self.vehicle, key=key, clock_unix_s=self._unix)
        self.mav = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
        self._clock = SigningClock(self._unix)
        if key is not None:
            configure_signing(self.mav, key, LinkId.RADIO, self._clock)
        self.cases = 0
        self._names = [d.name.encode() for d in self.fw.params.defs.values()]

    def _unix(self) -> float:
        return _T0_UNIX_S + self.t_s

    def _message(self, rng: random.Random) -> Any:
        m = self.mav
        target = 1 if rng.random() < 0.9 else rng.randrange(256)
        kind = rng.randrange(8)
        if kind <= 2:
            cmd = rng.choice(sorted(pm.ACCEPTED_COMMANDS)) if rng.random() < 0.9 else rng.randrange(65536)
            p = [_f(rng) for _ in range(7)]
            if rng.random() < 0.5:
                p[0] = float(rng.choice(_INTERESTING_IDS))
            return m.command_long_encode(target, 1, cmd, 0, *p)
        if kind == 3:
            cmd = rng.choice(sorted(pm.ACCEPTED_COMMANDS))
            x, y = rng.randrange(-(2**31), 2**31), rng.randrange(-(2**31), 2**31)
            p1, p2, p3, p4 = _f(rng), _f(rng), _f(rng), _f(rng)
            return m.command_int_encode(target, 1, 0, cmd, 0, 0, p1, p2, p3, p4, x, y, _f(rng))
        if kind == 4:
            name = rng.choice(self._names) if rng.random() < 0.8 else rng.randbytes(rng.randrange(17))
            return m.param_set_encode(target, 1, name, _f(rng), rng.randrange(11))
        if kind == 5:
            name = rng.choice(self._names) if rng.random() < 0.5 else rng.randbytes(rng.randrange(17))
            return m.param_request_read_encode(target, 1, name, rng.randrange(-32768, 32768))
        if kind == 6:
            return m.log_request_data_encode(
                target, 1, rng.randrange(4), rng.randrange(2**32), rng.randrange(2**32)
            )
        return rng.choice(
            (
                m.heartbeat_encode(6, 8, 0, 0, 4),
                m.param_request_list_encode(target, 1),
                m.log_request_list_encode(target, 1, 0, 0xFFFF),
                m.log_request_end_encode(target, 1),
            )
        )

    def _pack(self, msg: Any) -> bytes:
        if self.signed:
            refresh_timestamp(self.mav, self._clock)
        data = bytes(msg.pack(self.mav))
        self.mav.seq = (self.mav.seq + 1) % 256
        return data

    def _datagram(self, rng: random.Random) -> tuple[bytes, bool]:
        """A datagram and whether it is exactly what the ground station packed (and signed)."""
        kind = rng.random()
        if kind < 0.15:
            return rng.randbytes(rng.randrange(300)), False
        frame = self._pack(self._message(rng))
        if kind < 0.55:
            return frame, True
        if kind < 0.85:
            data = bytearray(frame)
            for _ in range(rng.randrange(1, 6)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            return bytes(data), bytes(data) == frame
        if kind < 0.95:
            return frame[: rng.randrange(len(frame))], False
        return frame + self._pack(self._message(rng)), True

    def case(self, rng: random.Random) -> str:
        """One datagram then one service call; '' or what was wrongly accepted."""
        if self.cases >= RESET_EVERY:
            self._reset()
        self.cases += 1
        data, genuine = self._datagram(rng)
        self.ground.send(data)
        ok0 = self.ep.counters.rx_ok
        self.t_s += 0.1
        if self.cases % 1 == 0:
            self.fw.tick(self.t_s)
        self.ep.service(self.t_s)
        while self.ground.recv() is not None:  # the ground's inbox is not under test
            pass
        return self._check(data, genuine, ok0)

    def _check(self, data: bytes, genuine: bool, ok0: int) -> str:
        ep = self.ep
        if self.signed and not genuine and ep.counters.rx_ok > ok0:
            return f"forged frame accepted on a signed link: {data.hex()}"
        for spec in STREAMS:
            reason = spec.check(ep.stream_hz(spec.msg_id))
            if reason:
                return f"{reason} after {data.hex()}"
        params = self.fw.params
        for d in params.defs.values():
            v = params.get(d.name)
            if not (math.isfinite(v) and d.min <= v <= d.max):
                return f"{d.name} = {v!r} after {data.hex()}"
        if self.fw.mode not in DuvMode:
            return f"mode {self.fw.mode!r} after {data.hex()}"
        return ""

    def _add_counts(self) -> None:
        for key, n in self.ep.counters.as_dict().items():
            if n and not key.startswith("tx_"):
                self._totals[key] = self._totals.get(key, 0) + n

    def counters(self) -> dict[str, int]:
        """The endpoint's receive and command counters, summed over the campaign's vehicles."""
        self._add_counts()
        out = dict(self._totals)
        self._totals = {}
        self._reset()
        self._totals = {}
        return out

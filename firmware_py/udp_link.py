"""Datagram links for the MAVLink endpoint: the :class:`Link` protocol, UDP (stdlib sockets), in-memory pairs.

A link moves whole datagrams (one or more complete MAVLink frames each) and never blocks or raises on wire
trouble: ``recv()`` returns ``None`` when nothing is waiting, and send/receive errors are counted, not thrown
(a flight loop must not die because the ground station went away).

UDP convention (ArduPilot and PX4 SITL): the vehicle sends to ``127.0.0.1:14550``, where ground stations
(QGroundControl, MAVProxy, ``duv gcs``) listen by default, and *learns its peer from the first datagram that
arrives*: from then on it answers to that datagram's source address (so a ground station on an ephemeral port
or another host works without configuration). The peer is kept after that (the first sender wins); a ground
station that restarts on another port is found again only with ``learn_peer="latest"``.

A MAVLink endpoint calls :meth:`UdpLink.require_confirmation`: then a datagram's source becomes the peer only
when the endpoint calls :meth:`UdpLink.confirm_sender` after accepting a frame from it (a valid, and with a
key validly signed, message). Otherwise any datagram, even garbage or a forged command that is refused, would
redirect the vehicle's telemetry to whoever sent it.
"""

from __future__ import annotations

import socket
from collections import deque
from typing import Literal

# The link contract and its constants are the wire's (protocol/link.py: the ground station uses them too);
# re-exported here for the vehicle's modules.
from protocol.link import GCS_DEFAULT_HOST as GCS_DEFAULT_HOST
from protocol.link import GCS_DEFAULT_PORT as GCS_DEFAULT_PORT
from protocol.link import MAX_DATAGRAM_BYTES as MAX_DATAGRAM_BYTES
from protocol.link import Link as Link
from userinput.errors import ConfigError

PeerPolicy = Literal["first", "latest", "never"]


def parse_udp_endpoint(text: str, source: str = "udp endpoint") -> tuple[str, int]:
    """``"udp:HOST:PORT"`` or ``"HOST:PORT"`` -> ``(host, port)``; ConfigError naming ``source`` otherwise."""
    body = text[4:] if text.startswith("udp:") else text
    host, sep, port_text = body.rpartition(":")
    allowed = f"must be udp:HOST:PORT with PORT in [0, 65535] (got {text!r})"
    if not sep or not host or not port_text.isdigit():
        raise ConfigError(source, "endpoint", allowed)
    port = int(port_text)
    if port > 65535:
        raise ConfigError(source, "endpoint", allowed)
    return host, port


class UdpLink:
    """MAVLink over UDP on a stdlib socket (non-blocking).

    ``local`` is the address to bind (port 0: an ephemeral port, see :attr:`local_address`); ``remote`` the
    initial destination (``None``: nothing is sent until a peer is learnt). ``learn_peer``: ``"first"`` (the
    default) answers the source of the first datagram received and keeps it; ``"latest"`` follows every new
    source; ``"never"`` keeps ``remote``. Tests use 127.0.0.1 only.
    """

    def __init__(
        self,
        remote: tuple[str, int] | None = (GCS_DEFAULT_HOST, GCS_DEFAULT_PORT),
        local: tuple[str, int] = ("127.0.0.1", 0),
        *,
        learn_peer: PeerPolicy = "first",
    ) -> None:
        if learn_peer not in ("first", "latest", "never"):
            raise ConfigError("UdpLink", "learn_peer", "must be 'first', 'latest' or 'never'")
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.bind(local)
        except OSError as exc:
            self._sock.close()
            raise ConfigError(
                "UdpLink", "local", f"cannot bind {local[0]}:{local[1]} ({exc.strerror})"
            ) from None
        self._sock.setblocking(False)
        self.peer: tuple[str, int] | None = remote
        self.learn_peer: PeerPolicy = learn_peer
        self._learnt = False
        self._confirm = False
        self._last_source: tuple[str, int] | None = None
        self.tx_datagrams = 0
        self.rx_datagrams = 0
        self.tx_errors = 0  # no peer yet, or the OS refused (e.g. ICMP port unreachable)
        self.rx_errors = 0

    @property
    def local_address(self) -> tuple[str, int]:
        """The bound (host, port), with the ephemeral port resolved."""
        host, port = self._sock.getsockname()[:2]
        return str(host), int(port)

    def require_confirmation(self) -> None:
        """Learn the peer only from senders confirmed by :meth:`confirm_sender` (what an endpoint wants)."""
        self._confirm = True

    def confirm_sender(self) -> None:
        """The last datagram received was accepted: its source may become the peer (per ``learn_peer``)."""
        source = self._last_source
        if source is not None:
            self._learn(source)

    def _learn(self, source: tuple[str, int]) -> None:
        policy = self.learn_peer
        if policy == "latest" or (policy == "first" and not self._learnt):
            self.peer = source
            self._learnt = True

    def send(self, data: bytes) -> None:
        """Send one datagram to the current peer; counts an error (never raises) when that fails."""
        peer = self.peer
        if peer is None:
            self.tx_errors += 1
            return
        try:
            self._sock.sendto(data, peer)
        except OSError:
            self.tx_errors += 1
            return
        self.tx_datagrams += 1

    def recv(self) -> bytes | None:
        """The next datagram, or ``None``; learns the peer per :attr:`learn_peer` (or on confirmation)."""
        while True:
            try:
                data, addr = self._sock.recvfrom(MAX_DATAGRAM_BYTES)
            except BlockingIOError:
                return None
            except OSError:
                # Linux reports an earlier send's ICMP "port unreachable" here: count it, keep reading
                self.rx_errors += 1
                continue
            self.rx_datagrams += 1
            source = (str(addr[0]), int(addr[1]))
            self._last_source = source
            if not self._confirm:
                self._learn(source)
            return data

    def close(self) -> None:
        """Release the socket (idempotent)."""
        self._sock.close()

    def __enter__(self) -> UdpLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_udp_link(spec: str, source: str = "--connect") -> UdpLink:
    """``udp:HOST:PORT`` (listen there; answer whoever sent last) or ``udpout:HOST:PORT`` (send there).

    The command-line form of both ends: ``duv gcs --connect`` and ``duv hil firmware --mavlink``.
    """
    if spec.startswith("udpout:"):
        host, port = parse_udp_endpoint(spec[len("udpout:") :], source)
        return UdpLink(
            remote=(host, port), local=("0.0.0.0" if host != "127.0.0.1" else host, 0), learn_peer="never"
        )
    if not spec.startswith("udp:"):
        raise ConfigError(source, "endpoint", f"must be udp:HOST:PORT or udpout:HOST:PORT (got {spec!r})")
    host, port = parse_udp_endpoint(spec, source)
    return UdpLink(remote=None, local=(host, port), learn_peer="latest")


class MemoryLink:
    """One end of an in-memory link (see :func:`memory_link_pair`): datagrams queue until the other end reads.

    ``capacity`` bounds the receive queue like a lossy radio: when it is full the oldest datagram is dropped
    and counted in :attr:`dropped`.
    """

    def __init__(self, capacity: int = 4096) -> None:
        if capacity < 1:
            raise ValueError("capacity must be >= 1")
        self.inbox: deque[bytes] = deque()
        self.capacity = capacity
        self.peer: MemoryLink | None = None
        self.dropped = 0
        self.tx_datagrams = 0
        self.rx_datagrams = 0

    def send(self, data: bytes) -> None:
        """Put ``data`` into the other end's queue (dropped and counted when unconnected or full)."""
        peer = self.peer
        if peer is None:
            self.dropped += 1
            return
        if len(peer.inbox) >= peer.capacity:
            peer.inbox.popleft()
            peer.dropped += 1
        peer.inbox.append(bytes(data))
        self.tx_datagrams += 1

    def recv(self) -> bytes | None:
        """The oldest waiting datagram, or ``None``."""
        if not self.inbox:
            return None
        self.rx_datagrams += 1
        return self.inbox.popleft()

    def pending(self) -> int:
        """Datagrams waiting to be read at this end."""
        return len(self.inbox)


def memory_link_pair(capacity: int = 4096) -> tuple[MemoryLink, MemoryLink]:
    """Two connected in-memory ends (vehicle, ground): what one sends, the other receives."""
    a = MemoryLink(capacity)
    b = MemoryLink(capacity)
    a.peer = b
    b.peer = a
    return a, b

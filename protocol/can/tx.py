"""The sending side of a node: one preallocated frame per id, with its own rolling counter.

Every node (firmware, safety, the plant's) sends the same way: fill ``values`` in place, call :meth:`emit`.
Nothing is allocated per frame: the values list and the buffer are made once, here.
"""

from __future__ import annotations

from collections.abc import Callable

from protocol.can.codec import CODECS, COUNTER_MODULO, FrameCodec

#: How a node hands a finished frame to its bus: ``send(frame_id, data)``.
SendFn = Callable[[int, bytearray], None]


class TxFrame:
    """A frame a node sends: codec, physical values (signal order), buffer and rolling counter."""

    __slots__ = ("codec", "values", "buf", "counter", "_send")

    def __init__(self, name: str, send: SendFn) -> None:
        self.codec: FrameCodec = CODECS[name]
        self.values = self.codec.new_values()
        self.buf = self.codec.new_buffer()
        self.counter = 0
        self._send = send

    def emit(self) -> None:
        """Encode ``values`` (advancing the counter of a protected frame) and send the frame."""
        codec = self.codec
        if codec.has_crc:
            self.counter = (self.counter + 1) % COUNTER_MODULO
        codec.encode_into(self.values, self.buf, self.counter)
        self._send(codec.frame_id, self.buf)

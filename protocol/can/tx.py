"""The sending side of a node: one preallocated frame per id, with its own rolling counter.

Every node (firmware, safety, the plant's) sends the same way: fill ``values`` in place, call :meth:`emit`.
Nothing is allocated per frame: the values list and the buffer are made once, here. The freshness fields are
the sender's, never the caller's: ``emit`` advances COUNTER and, in a frame that has one, SEQ (the counter's
wrap count; protocol.can.codec), so every sender's frames carry a freshness value that only increases.
"""

from __future__ import annotations

from collections.abc import Callable

from protocol.can.codec import CODECS, COUNTER_MODULO, EncodeFn, FrameCodec

#: How a node hands a finished frame to its bus: ``send(frame_id, data)``.
SendFn = Callable[[int, bytearray], None]


class TxFrame:
    """A frame a node sends: codec, physical values (signal order), buffer and rolling counter."""

    __slots__ = (
        "codec",
        "values",
        "buf",
        "counter",
        "seq",
        "_send",
        "_encode",
        "_has_crc",
        "_frame_id",
        "_seq_index",
        "_seq_modulo",
    )

    def __init__(self, name: str, send: SendFn) -> None:
        self.codec: FrameCodec = CODECS[name]
        self.values = self.codec.new_values()
        self.buf = self.codec.new_buffer()
        self.counter = 0
        #: The counter's wrap count since this sender started (the frame's SEQ; 0 when it has none).
        self.seq = 0
        self._send = send
        # the codec's fields, read once: a codec is a plain Python object, so each read is a dict lookup
        self._encode: EncodeFn = self.codec.encode_into
        self._has_crc: bool = self.codec.has_crc
        self._frame_id: int = self.codec.frame_id
        self._seq_index: int = self.codec.seq_index
        self._seq_modulo: int = self.codec.freshness_modulo // COUNTER_MODULO

    def emit(self) -> None:
        """Encode ``values`` (advancing the counter, and SEQ, of a protected frame) and send the frame."""
        if self._has_crc:
            self.counter = (self.counter + 1) % COUNTER_MODULO
            if self._seq_index >= 0:
                if self.counter == 0:
                    self.seq = (self.seq + 1) % self._seq_modulo
                self.values[self._seq_index] = float(self.seq)
        self._encode(self.values, self.buf, self.counter)
        self._send(self._frame_id, self.buf)

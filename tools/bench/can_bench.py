"""CAN codec benchmark: the hot codecs against cantools, side by side on the same frames in one run.

Frames: the nominal (cyclic) frame set of protocol/duv.dbc, each with in-range values. Figures are medians of
the time per frame (one pass over the set, divided by its size). cantools is called as tools would call it
(``Message.encode(dict)``, ``Message.decode(bytes)``); it does not compute our COUNTER/CRC, ours does.
"""

from __future__ import annotations

from typing import Any

from tools.bench.timing import alloc_blocks, median_us


def _frames() -> list[tuple[Any, list[float], bytearray, bytes, Any, dict[str, float]]]:
    from protocol.can import CODECS, DATABASE

    out = []
    for codec in sorted(CODECS.values(), key=lambda c: c.frame_id):
        if codec.cycle_time_s is None:
            continue
        values = codec.new_values()
        for i, spec in enumerate(codec.signals):
            values[i] = spec.minimum + 0.37 * (spec.maximum - spec.minimum)
        buf = codec.new_buffer()
        codec.encode_into(values, buf, 5)
        message = DATABASE.get_message_by_frame_id(codec.frame_id)
        physical = message.decode(bytes(buf), decode_choices=False)
        out.append((codec, values, buf, bytes(buf), message, physical))
    return out


def run(quick: bool) -> dict[str, float]:
    frames = _frames()
    n = len(frames)
    repeats = 15 if quick else 101
    inner = 5 if quick else 40

    def our_encode() -> None:
        for codec, values, buf, _data, _m, _p in frames:
            codec.encode_into(values, buf, 5)

    def our_decode() -> None:
        for codec, values, _buf, data, _m, _p in frames:
            codec.decode_into(data, values)

    def ct_encode() -> None:
        for _c, _v, _b, _d, message, physical in frames:
            message.encode(physical)

    def ct_decode() -> None:
        for _c, _v, _b, data, message, _p in frames:
            message.decode(data)

    enc = median_us(our_encode, repeats, inner) / n
    dec = median_us(our_decode, repeats, inner) / n
    ct_enc = median_us(ct_encode, max(repeats // 4, 5), max(inner // 4, 1)) / n
    ct_dec = median_us(ct_decode, max(repeats // 4, 5), max(inner // 4, 1)) / n

    from protocol.can import CanReceiver

    rx = CanReceiver()
    feed = [(c.frame_id, d) for c, _v, _b, d, _m, _p in frames]
    t = [0.0]

    def receive() -> None:
        t[0] += 0.01
        for frame_id, data in feed:
            rx.feed(frame_id, data, t[0])

    rx_us = median_us(receive, repeats, inner) / n

    def round_trip() -> None:
        our_encode()
        our_decode()

    blocks = alloc_blocks(round_trip, warmup=100, count=2000 if quick else 10000)
    return {
        "can_frames_in_set": float(n),
        "can_encode_us": enc,
        "can_decode_us": dec,
        "can_encode_decode_us": enc + dec,
        "can_receiver_feed_us": rx_us,
        "cantools_encode_us": ct_enc,
        "cantools_decode_us": ct_dec,
        "can_speedup_ratio": (ct_enc + ct_dec) / (enc + dec),
        "can_alloc_blocks": float(blocks),
    }

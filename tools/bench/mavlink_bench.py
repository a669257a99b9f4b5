"""MAVLink codec timings: pack and parse one ATTITUDE and one DUV_CTD_SAMPLE, and signed packing.

Figures (median microseconds per message, CPython, pymavlink's pure-Python codec):
``mavlink_pack_us`` / ``mavlink_parse_us`` (ATTITUDE), ``mavlink_ctd_pack_us`` / ``mavlink_ctd_parse_us``
(DUV_CTD_SAMPLE), ``mavlink_pack_signed_us`` / ``mavlink_parse_signed_us`` (ATTITUDE, signed and verified).
Pack = build the message object and serialise it (what an endpoint does per telemetry message);
parse = hand the bytes to ``parse_char`` and get the message object back.
"""

from __future__ import annotations

from protocol.mavlink import (
    DUV_COMPONENT_ID,
    DUV_SYSTEM_ID_DEFAULT,
    GCS_COMPONENT_ID,
    GCS_SYSTEM_ID_DEFAULT,
    new_mavlink,
)
from protocol.mavlink.signing import LinkId, SigningClock, configure_signing
from tools.bench.timing import median_us

_KEY = bytes(range(32))
_EPOCH_2026_S = 1_767_225_600.0


def run(quick: bool) -> dict[str, float]:
    repeats, inner = (15, 50) if quick else (101, 400)
    tx = new_mavlink(DUV_SYSTEM_ID_DEFAULT, DUV_COMPONENT_ID)
    rx = new_mavlink(GCS_SYSTEM_ID_DEFAULT, GCS_COMPONENT_ID)

    def pack_attitude() -> bytes:
        return bytes(tx.attitude_encode(123_456, 0.01, -0.45, 1.2, 0.001, -0.002, 0.003).pack(tx))

    def pack_ctd() -> bytes:
        return bytes(
            tx.duv_ctd_sample_encode(
                123_456, 42, 4.2, 12.5, 301.0, 298.7, 181_234_567, 1_095_123_456, 1
            ).pack(tx)
        )

    att_bytes = pack_attitude()
    ctd_bytes = pack_ctd()
    results = {
        "mavlink_pack_us": median_us(pack_attitude, repeats, inner),
        "mavlink_parse_us": median_us(lambda: rx.parse_char(att_bytes), repeats, inner),
        "mavlink_ctd_pack_us": median_us(pack_ctd, repeats, inner),
        "mavlink_ctd_parse_us": median_us(lambda: rx.parse_char(ctd_bytes), repeats, inner),
    }

    # Signed: the receiver's replay check needs a fresh timestamp per message, so parse a prepared stream.
    clock_s = [_EPOCH_2026_S]
    stx = new_mavlink(DUV_SYSTEM_ID_DEFAULT, DUV_COMPONENT_ID)
    srx = new_mavlink(GCS_SYSTEM_ID_DEFAULT, GCS_COMPONENT_ID)
    configure_signing(stx, _KEY, LinkId.RADIO, SigningClock(lambda: clock_s[0]))
    configure_signing(srx, _KEY, LinkId.RADIO, SigningClock(lambda: clock_s[0]), sign_outgoing=False)

    def pack_signed() -> bytes:
        return bytes(stx.attitude_encode(123_456, 0.01, -0.45, 1.2, 0.001, -0.002, 0.003).pack(stx))

    results["mavlink_pack_signed_us"] = median_us(pack_signed, repeats, inner)
    stream = [pack_signed() for _ in range(repeats * inner)]
    it = iter(stream)
    results["mavlink_parse_signed_us"] = median_us(lambda: srx.parse_char(next(it)), repeats, inner)
    return results

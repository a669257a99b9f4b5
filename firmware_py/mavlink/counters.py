"""What the MAVLink endpoint received, rejected and sent: one counter per reason, reported in telemetry."""

from __future__ import annotations

from duv_native.slots import slot_names


class EndpointCounters:
    """What the endpoint received, rejected and sent (since construction)."""

    __slots__ = (
        "rx_ok",
        "rx_bad_crc",
        "rx_bad_signature",
        "rx_unsigned_rejected",
        "rx_bad_other",
        "rx_unknown_id",
        "rx_truncated",
        "rx_oversize",
        "rx_over_budget",
        "rx_not_for_us",
        "rx_own_sysid",
        "cmds_accepted",
        "cmds_denied",
        "cmds_invalid",
        "cmds_unsupported",
        "params_set",
        "params_rejected",
        "tx_messages",
        "tx_bytes",
        "events_missed",
        "events_suppressed",
        "log_chunks_sent",
        "signing_saves",
    )

    rx_ok: int  # valid messages of a known id (signature checked when a key is set)
    rx_bad_crc: int  # frame CRC wrong (corruption on the link)
    rx_bad_signature: int  # signed, but the signature, key or timestamp (replay, too far ahead) is wrong
    rx_unsigned_rejected: int  # unsigned while a key is set
    rx_bad_other: int  # garbage between frames, bad lengths, bad flags
    rx_unknown_id: int  # a message id the dialect does not define (no CRC or signature check possible)
    rx_truncated: int  # a datagram that ended inside a frame (the partial frame is dropped with it)
    rx_oversize: int  # datagrams longer than the receiver parses at all (dropped unparsed)
    rx_over_budget: int  # datagrams read past the per-call byte/frame budget (dropped unparsed)
    rx_not_for_us: int  # COMMAND_* / PARAM_* / LOG_* addressed to another system or component
    rx_own_sysid: int  # valid frames bearing the vehicle's own system id (an echo of ours): refused
    cmds_accepted: int
    cmds_denied: int  # answered with anything but ACCEPTED or UNSUPPORTED (invalid ones included)
    cmds_invalid: int  # refused by the validator: NaN, inf, non-integer or out-of-range parameter
    cmds_unsupported: int
    params_set: int
    params_rejected: int
    tx_messages: int
    tx_bytes: int
    events_missed: int  # core events overwritten in the ring before the endpoint could send them
    events_suppressed: int  # core events not sent as STATUSTEXT by the rate limit (still in the onboard log)
    log_chunks_sent: int  # LOG_DATA messages sent
    signing_saves: int  # writes of the persisted signing timestamps

    def __init__(self) -> None:
        for name in slot_names(EndpointCounters):
            setattr(self, name, 0)

    def as_dict(self) -> dict[str, int]:
        """Name -> count (for logs, summaries and tests)."""
        return {name: int(getattr(self, name)) for name in slot_names(EndpointCounters)}

    def bad_frames(self) -> int:
        """Every frame or datagram dropped as bad (what SYS_STATUS.errors_comm reports)."""
        return (
            self.rx_bad_crc
            + self.rx_bad_signature
            + self.rx_unsigned_rejected
            + self.rx_bad_other
            + self.rx_unknown_id
            + self.rx_truncated
            + self.rx_oversize
            + self.rx_over_budget
            + self.rx_own_sysid
        )

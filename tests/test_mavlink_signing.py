"""MAVLink 2 signing: key files, timestamps, and what a signed link accepts and rejects (in memory)."""

from __future__ import annotations

import os
import stat
from datetime import UTC, datetime
from pathlib import Path

import pytest

import protocol.mavlink as pm
from protocol.mavlink.signing import (
    KEY_LEN_BYTES,
    LinkId,
    SigningClock,
    configure_signing,
    disable_signing,
    format_key,
    generate_key,
    load_key,
    refresh_timestamp,
    signing_timestamp,
)
from userinput.errors import ConfigError

KEY = bytes(range(32))
OTHER_KEY = bytes(range(1, 33))
T0_UNIX_S = datetime(2026, 3, 1, tzinfo=UTC).timestamp()


class FakeClock:
    """An injected clock in Unix seconds, moved by hand."""

    def __init__(self, t_s: float = T0_UNIX_S) -> None:
        self.t_s = t_s

    def __call__(self) -> float:
        return self.t_s


# --- key files -----------------------------------------------------------------------------------------


def test_generate_then_load_roundtrips_with_mode_0600(tmp_path: Path) -> None:
    path = tmp_path / "duv.key"
    key = generate_key(path, urandom=lambda n: bytes([7]) * n)
    assert key == bytes([7]) * KEY_LEN_BYTES
    assert path.read_text() == "07" * 32 + "\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert load_key(path) == key


def test_generate_refuses_to_overwrite_without_force(tmp_path: Path) -> None:
    path = tmp_path / "duv.key"
    first = generate_key(path)
    with pytest.raises(ConfigError, match="exists"):
        generate_key(path)
    assert load_key(path) == first
    os.chmod(path, 0o644)
    second = generate_key(path, force=True)
    assert second != first and load_key(path) == second
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_load_accepts_raw_32_bytes_and_hex_without_newline(tmp_path: Path) -> None:
    raw = tmp_path / "raw.key"
    raw.write_bytes(KEY)
    assert load_key(raw) == KEY
    hexfile = tmp_path / "hex.key"
    hexfile.write_text(KEY.hex().upper())
    assert load_key(hexfile) == KEY
    assert format_key(KEY) == KEY.hex() + "\n"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "64 hex characters"),
        (b"ab" * 31 + b"\n", "64 hex characters"),  # 31 bytes of key
        (b"ab" * 33 + b"\n", "64 hex characters"),
        (b"zz" * 32 + b"\n", r"hex characters \[0-9a-fA-F\]"),
    ],
)
def test_load_rejects_bad_files_with_a_config_error(tmp_path: Path, content: bytes, message: str) -> None:
    path = tmp_path / "bad.key"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=message) as exc:
        load_key(path)
    assert exc.value.source == str(path) and exc.value.field == "key"


def test_load_missing_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not found"):
        load_key(tmp_path / "nope.key")


# --- timestamps ----------------------------------------------------------------------------------------


def test_signing_timestamp_counts_10us_since_2015() -> None:
    assert signing_timestamp(datetime(2015, 1, 1, tzinfo=UTC).timestamp()) == 0
    assert signing_timestamp(datetime(2015, 1, 1, 0, 0, 1, tzinfo=UTC).timestamp()) == 100_000
    with pytest.raises(ValueError):
        signing_timestamp(0.0)  # 1970 is before the epoch


def test_signing_clock_never_goes_back() -> None:
    clock = FakeClock()
    sc = SigningClock(clock)
    a = sc.now()
    clock.t_s += 2.0
    b = sc.now()
    clock.t_s -= 100.0  # the clock steps back (e.g. a GPS correction)
    c = sc.now()
    assert b == a + 200_000 and c == b


def test_refresh_timestamp_only_moves_forward() -> None:
    clock = FakeClock()
    mav = pm.new_mavlink(1, 1)
    configure_signing(mav, KEY, LinkId.RADIO, SigningClock(clock))
    start = mav.signing.timestamp
    assert start == signing_timestamp(T0_UNIX_S)
    mav.signing.timestamp = start + 10**9  # pymavlink may be ahead (it adds 1 per message, or sees peers)
    refresh_timestamp(mav, SigningClock(clock))
    assert mav.signing.timestamp == start + 10**9


# --- the link --------------------------------------------------------------------------------------------


def _pair(
    clock: FakeClock, rx_key: bytes = KEY, allow_unsigned_ids: tuple[int, ...] = ()
) -> tuple[pm.MAVLink, pm.MAVLink]:
    vehicle = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    gcs = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    configure_signing(gcs, KEY, LinkId.RADIO, SigningClock(clock))
    configure_signing(
        vehicle, rx_key, LinkId.RADIO, SigningClock(clock), allow_unsigned_ids=allow_unsigned_ids
    )
    return gcs, vehicle


def _command(gcs: pm.MAVLink) -> bytes:
    mod = pm.mavlink_module()
    return bytes(
        gcs.command_long_encode(1, 1, mod.MAV_CMD_DO_FLIGHTTERMINATION, 0, 1, 0, 0, 0, 0, 0, 0).pack(gcs)
    )


def _types(mav: pm.MAVLink, data: bytes) -> list[str]:
    return [m.get_type() for m in pm.parse_bytes(mav, data)]


def test_signed_messages_verify() -> None:
    clock = FakeClock()
    gcs, vehicle = _pair(clock)
    data = _command(gcs)
    assert data[2] & 0x01  # incompat_flags: signed
    assert _types(vehicle, data) == ["COMMAND_LONG"]
    assert vehicle.signing.goodsig_count == 1 and vehicle.signing.badsig_count == 0
    clock.t_s += 1.0
    refresh_timestamp(gcs, SigningClock(clock))
    assert _types(vehicle, _command(gcs)) == ["COMMAND_LONG"]
    assert vehicle.signing.goodsig_count == 2


# header (seq), payload, CRC, then the signature block: link id (-13), timestamp (-12..-7), signature (-6..-1)
@pytest.mark.parametrize("offset", [3, 10, 12, -14, -13, -10, -1])
def test_tampered_messages_are_rejected(offset: int) -> None:
    gcs, vehicle = _pair(FakeClock())
    data = bytearray(_command(gcs))
    data[offset] ^= 0x01
    assert _types(vehicle, bytes(data)) == ["BAD_DATA"]
    assert vehicle.signing.goodsig_count == 0


def test_payload_tamper_with_a_fixed_crc_still_fails_the_signature() -> None:
    # an attacker who recomputes the CRC still cannot forge the signature
    from pymavlink.generator.mavcrc import x25crc

    gcs, vehicle = _pair(FakeClock())
    data = bytearray(_command(gcs))
    data[12] ^= 0x01
    crc = x25crc(data[1 : 10 + data[1]])
    crc.accumulate(bytes([pm.mavlink_module().MAVLink_command_long_message.crc_extra]))
    end = 10 + data[1]
    data[end : end + 2] = crc.crc.to_bytes(2, "little")
    assert _types(vehicle, bytes(data)) == ["BAD_DATA"]
    assert vehicle.signing.badsig_count == 1 and vehicle.signing.reject_count == 1


def test_replayed_message_is_rejected() -> None:
    gcs, vehicle = _pair(FakeClock())
    data = _command(gcs)
    assert _types(vehicle, data) == ["COMMAND_LONG"]
    assert _types(vehicle, data) == ["BAD_DATA"]  # same link, same timestamp
    assert vehicle.signing.badsig_count == 1


def test_old_new_stream_is_rejected() -> None:
    # a stream first seen with a timestamp more than a minute behind the receiver's is a replay
    clock = FakeClock()
    gcs, vehicle = _pair(clock)
    old = _command(gcs)
    clock.t_s += 120.0
    refresh_timestamp(vehicle, SigningClock(clock))
    assert _types(vehicle, old) == ["BAD_DATA"]


def test_wrongly_keyed_message_is_rejected() -> None:
    gcs, vehicle = _pair(FakeClock(), rx_key=OTHER_KEY)
    assert _types(vehicle, _command(gcs)) == ["BAD_DATA"]
    assert vehicle.signing.badsig_count == 1


def test_unsigned_message_is_rejected_when_signing_is_required() -> None:
    gcs, vehicle = _pair(FakeClock())
    disable_signing(gcs)
    data = _command(gcs)
    assert not data[2] & 0x01
    assert _types(vehicle, data) == ["BAD_DATA"]
    assert vehicle.signing.reject_count == 1 and vehicle.signing.unsigned_count == 0


def test_allow_listed_unsigned_ids_pass_and_others_do_not() -> None:
    radio_status = 109
    gcs, vehicle = _pair(FakeClock(), allow_unsigned_ids=(radio_status,))
    disable_signing(gcs)
    rs = bytes(gcs.radio_status_encode(200, 190, 50, 10, 5, 0, 0).pack(gcs))
    assert _types(vehicle, rs) == ["RADIO_STATUS"]
    assert vehicle.signing.unsigned_count == 1
    assert _types(vehicle, _command(gcs)) == ["BAD_DATA"]


def test_signing_both_ways() -> None:
    clock = FakeClock()
    gcs, vehicle = _pair(clock)
    hb = bytes(vehicle.heartbeat_encode(12, 0, 1, 6, 4).pack(vehicle))
    assert hb[2] & 0x01 and _types(gcs, hb) == ["HEARTBEAT"]
    assert gcs.signing.goodsig_count == 1


def test_configure_rejects_bad_arguments() -> None:
    mav = pm.new_mavlink(1, 1)
    with pytest.raises(ValueError):
        configure_signing(mav, b"short", 0, SigningClock(FakeClock()))
    with pytest.raises(ValueError):
        configure_signing(mav, KEY, 256, SigningClock(FakeClock()))

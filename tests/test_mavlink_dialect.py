"""The DUV dialect: enums equal protocol.enums, its id block is free, messages round-trip."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import protocol.mavlink as pm
from protocol.enums import Actuator, DuvMode, Fault, Severity
from protocol.mavlink.codegen import DIALECT_XML, bundled_definitions_dir

_MSG_RE = re.compile(r'<message id="(\d+)" name="(\w+)"')
_ENUM_RE = re.compile(r'<enum name="(\w+)"')


@pytest.mark.parametrize(
    ("enum_name", "py_enum"),
    [("DUV_MODE", DuvMode), ("DUV_FAULT", Fault), ("DUV_ACTUATOR", Actuator)],
)
def test_dialect_enums_equal_protocol_enums(enum_name: str, py_enum: type) -> None:
    expected = {f"{enum_name}_{m.name}": int(m.value) for m in py_enum.__members__.values()}
    assert pm.enum_values(enum_name) == expected


def test_fault_enum_is_a_bitmask_and_severity_is_mav_severity() -> None:
    mod = pm.mavlink_module()
    assert mod.enums["DUV_FAULT"].bitmask is True
    assert pm.enum_values("MAV_SEVERITY") == {f"MAV_SEVERITY_{m.name}": int(m.value) for m in Severity}


def _bundled_dialects() -> list[Path]:
    return sorted(bundled_definitions_dir().glob("*.xml"))


def test_dialect_ids_sit_in_their_block_and_clash_with_no_bundled_dialect() -> None:
    ours = {int(i): name for i, name in _MSG_RE.findall(DIALECT_XML.read_text(encoding="utf-8"))}
    assert ours, "no messages parsed from duv.xml"
    assert all(pm.DUV_MSG_ID_FIRST <= i <= pm.DUV_MSG_ID_LAST for i in ours)
    # MAV_CMD is the standard enum our mission items extend (the user range): its values are checked instead
    our_enums = set(_ENUM_RE.findall(DIALECT_XML.read_text(encoding="utf-8"))) - {"MAV_CMD"}
    xml = DIALECT_XML.read_text(encoding="utf-8")
    our_cmds = set(re.findall(r'<entry value="(\d+)" name="MAV_CMD_DUV_', xml))
    assert our_cmds and all(31100 <= int(v) <= 31199 for v in our_cmds)
    assert len(_bundled_dialects()) > 10  # the scan below really looked at pymavlink's dialects
    for path in _bundled_dialects():
        text = path.read_text(encoding="utf-8")
        theirs = {int(i): name for i, name in _MSG_RE.findall(text)}
        assert not set(theirs) & set(ours), f"{path.name} uses ids {sorted(set(theirs) & set(ours))}"
        assert not set(theirs.values()) & set(ours.values()), path.name
        assert not set(_ENUM_RE.findall(text)) & our_enums, path.name
        assert not set(re.findall(r'<entry value="(\d+)" name="MAV_CMD_', text)) & our_cmds, path.name
        # the whole block is free, not just the ids used so far
        assert not [i for i in theirs if pm.DUV_MSG_ID_FIRST <= i <= pm.DUV_MSG_ID_LAST], path.name


def test_generated_module_knows_common_and_dialect_messages() -> None:
    mod = pm.mavlink_module()
    assert mod.WIRE_PROTOCOL_VERSION == "2.0"
    for msg_id in (0, 30, 33, 29, 1, 147, 253, 76, 77, 20, 23, 42, pm.MSG_ID_DUV_CTD_SAMPLE):
        assert msg_id in mod.mavlink_map
    assert pm.MSG_ID_DUV_LOG_SUMMARY == 58004
    assert pm.DUV_MAV_TYPE == 0  # MAV_TYPE_GENERIC: no ground-station mode table applies


def _roundtrip(data: bytes) -> object:
    rx = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    msgs = pm.parse_bytes(rx, data)
    assert len(msgs) == 1
    return msgs[0]


def test_heartbeat_carries_mode_as_custom_mode() -> None:
    tx = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    mod = pm.mavlink_module()
    data = bytes(
        tx.heartbeat_encode(
            pm.DUV_MAV_TYPE,
            pm.DUV_MAV_AUTOPILOT,
            mod.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            int(DuvMode.GLIDE_DOWN),
            mod.MAV_STATE_ACTIVE,
        ).pack(tx)
    )
    msg = _roundtrip(data)
    assert msg.get_type() == "HEARTBEAT"
    assert DuvMode(msg.custom_mode) is DuvMode.GLIDE_DOWN
    assert msg.get_srcSystem() == pm.DUV_SYSTEM_ID_DEFAULT and msg.type == 0  # MAV_TYPE_GENERIC


_f32 = st.floats(width=32, allow_nan=False, allow_infinity=False)
_u32 = st.integers(0, 2**32 - 1)


@given(
    t=_u32,
    seq=_u32,
    c=_f32,
    temp=_f32,
    p=_f32,
    d=_f32,
    lat=st.integers(-900_000_000, 900_000_000),
    lon=st.integers(-1_800_000_000, 1_800_000_000),
    est=st.integers(0, 1),
)
def test_ctd_sample_roundtrips(
    t: int, seq: int, c: float, temp: float, p: float, d: float, lat: int, lon: int, est: int
) -> None:
    tx = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    msg = _roundtrip(bytes(tx.duv_ctd_sample_encode(t, seq, c, temp, p, d, lat, lon, est).pack(tx)))
    assert msg.get_type() == "DUV_CTD_SAMPLE"
    assert (msg.time_boot_ms, msg.sample_seq, msg.lat, msg.lon, msg.position_estimated) == (
        t,
        seq,
        lat,
        lon,
        est,
    )
    assert (msg.conductivity, msg.temperature, msg.pressure, msg.depth) == (c, temp, p, d)


@given(faults=st.integers(0, (1 << 14) - 1), mode=st.sampled_from(list(DuvMode)), leg=st.integers(0, 65535))
def test_mode_detail_roundtrips_fault_bits_and_mode(faults: int, mode: DuvMode, leg: int) -> None:
    tx = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    data = bytes(
        tx.duv_mode_detail_encode(5, int(mode), leg, 3, -0.4, 1.5, 0.3, math.nan, faults, 12.5).pack(tx)
    )
    msg = _roundtrip(data)
    assert DuvMode(msg.mode) is mode and Fault(msg.faults) == Fault(faults) and msg.leg_index == leg
    assert math.isnan(msg.depth_target) and msg.time_in_mode == 12.5


def test_actuator_state_sched_stats_and_log_summary_roundtrip() -> None:
    tx = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    a = _roundtrip(
        bytes(
            tx.duv_actuator_state_encode(
                9, 0.25, 0.5, 0.01, 1e-4, 0.02, 0.03, 0.001, 1.5, 3.0, 0.1, 1 << Actuator.ROTATOR, 1
            ).pack(tx)
        )
    )
    assert a.get_type() == "DUV_ACTUATOR_STATE" and a.limit_flags == 4 and a.drop_weight_released == 1
    assert a.m_b == 0.25 and a.gamma_target == 3.0
    s = _roundtrip(bytes(tx.duv_sched_stats_encode(1, 100, 2, 350, 80, 100_000, 7).pack(tx)))
    assert (s.tick_count, s.overrun_count, s.max_jitter_us, s.bad_frame_count) == (100, 2, 350, 7)
    log = _roundtrip(bytes(tx.duv_log_summary_encode(3, 4096, 0xDEADBEEF, 88, 10, 97).pack(tx)))
    assert (log.id, log.size, log.crc32, log.last_sample_seq) == (3, 4096, 0xDEADBEEF, 97)


def test_garbage_and_corruption_never_raise_and_are_counted() -> None:
    tx = pm.new_mavlink(pm.DUV_SYSTEM_ID_DEFAULT, pm.DUV_COMPONENT_ID)
    good = bytearray(tx.attitude_encode(1, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0).pack(tx))
    bad = bytearray(good)
    bad[12] ^= 0xFF  # payload byte: CRC no longer matches
    rx = pm.new_mavlink(pm.GCS_SYSTEM_ID_DEFAULT, pm.GCS_COMPONENT_ID)
    msgs = pm.parse_bytes(rx, b"\x00\x11garbage" + bytes(bad) + bytes(good))
    types = [m.get_type() for m in msgs]
    assert types[-1] == "ATTITUDE" and "BAD_DATA" in types and "ATTITUDE" not in types[:-1]
    assert rx.total_receive_errors >= 2


def test_accepted_commands_are_standard_mav_cmds() -> None:
    mod = pm.mavlink_module()
    names = {mod.enums["MAV_CMD"][c].name for c in pm.ACCEPTED_COMMANDS}
    assert {"MAV_CMD_DO_SET_MODE", "MAV_CMD_MISSION_START", "MAV_CMD_DO_FLIGHTTERMINATION"} <= names


def test_new_mavlink_rejects_bad_ids() -> None:
    with pytest.raises(ValueError):
        pm.new_mavlink(0, 1)
    with pytest.raises(ValueError):
        pm.new_mavlink(1, 256)

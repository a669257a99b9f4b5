"""Wire limits are schema limits (issue 27, item 7).

A mission that ``duv mission check`` accepted killed the flight executable: with 65,536 legs MISSION_CURRENT's
uint16 fields overflowed (struct.error) in ``duv run`` and ``duv fsw --mavlink``. Now every mission or
parameter value that reaches a MAVLink field or a CAN signal is bounded by that field, the bound read from the
schema (firmware_py/wire_limits.py). These tests read the schema again on their own (pymavlink's struct
formats, the DBC through cantools) and walk it: every field of every message the firmware sends must either
be listed as carrying a configured value, with a limit that equals (or lies inside) the field's range, or be
named below as carrying none. Widening a field in the schema, a parameter's range or a mission limit beyond
its field, or adding a field without saying what it carries, fails here.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cantools
import pytest

import protocol.mavlink as pm
from firmware_py.core import mission as mission_mod
from firmware_py.core.mission import parse_mission
from firmware_py.core.params import MAX_NAME_LEN, ParamStore, all_defs
from firmware_py.core.results import CommandResult
from firmware_py.mavlink.streams import STREAMS
from tools.cli import main
from userinput.errors import ConfigError

DBC = cantools.database.load_file(str(Path(__file__).resolve().parents[1] / "protocol" / "duv.dbc"))
MOD = pm.mavlink_module()


def _wl() -> Any:
    """firmware_py.wire_limits, imported per test (so each test on a tree without it fails on its own)."""
    from firmware_py import wire_limits

    return wire_limits


# --- the schema, read independently of firmware_py/wire_limits.py ------------------------------------------

_STRUCT_RANGES = {
    "B": (0, 2**8 - 1),
    "b": (-(2**7), 2**7 - 1),
    "H": (0, 2**16 - 1),
    "h": (-(2**15), 2**15 - 1),
    "I": (0, 2**32 - 1),
    "i": (-(2**31), 2**31 - 1),
    "Q": (0, 2**64 - 1),
    "q": (-(2**63), 2**63 - 1),
    "f": (-3.4028234663852886e38, 3.4028234663852886e38),
}


def _mav_class(message: str) -> Any:
    return getattr(MOD, f"MAVLink_{message.lower()}_message")


def _mav_layout(message: str) -> dict[str, tuple[str, int]]:
    """field -> (struct code, array length) from the generated class's wire format."""
    cls = _mav_class(message)
    codes = [c for c in cls.native_format.decode()[1:]]  # '<HHBB' -> per ordered field
    return {
        name: (code, n)
        for name, code, n in zip(cls.ordered_fieldnames, codes, cls.array_lengths, strict=True)
    }


def _mav_range(message: str, field: str) -> tuple[float, float]:
    code, n = _mav_layout(message)[field]
    assert n == 0, f"{message}.{field} is an array"
    lo, hi = _STRUCT_RANGES[code]
    return float(lo), float(hi)


def _can_range(frame: str, signal: str) -> tuple[float, float]:
    sig = DBC.get_message_by_name(frame).get_signal_by_name(signal)
    return float(sig.minimum), float(sig.maximum)


def _range(ref: tuple[str, str, str]) -> tuple[float, float]:
    kind, message, field = ref
    return _mav_range(message, field) if kind == "mavlink" else _can_range(message, field)


# --- what the firmware sends, and which fields carry no configured value -----------------------------------

#: Every MAVLink message the firmware sends (the streams are checked to be among them).
SENT_MAVLINK = (
    "HEARTBEAT",
    "ATTITUDE",
    "GLOBAL_POSITION_INT",
    "SCALED_PRESSURE",
    "SYS_STATUS",
    "BATTERY_STATUS",
    "MISSION_CURRENT",
    "DUV_MODE_DETAIL",
    "DUV_ACTUATOR_STATE",
    "DUV_SCHED_STATS",
    "DUV_CURRENT_ESTIMATE",
    "DUV_CTD_SAMPLE",
    "PARAM_VALUE",
    "STATUSTEXT",
    "COMMAND_ACK",
    "LOG_ENTRY",
    "LOG_DATA",
    "DUV_LOG_SUMMARY",
)

#: Fields that carry sensor readings, state, counters, ids or text: no mission or parameter value. A field
#: missing here and from the configured table below fails the walk.
STATE_ONLY: dict[str, set[str]] = {
    "HEARTBEAT": {"type", "autopilot", "base_mode", "custom_mode", "system_status", "mavlink_version"},
    "ATTITUDE": {"time_boot_ms", "roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed"},
    "GLOBAL_POSITION_INT": {"time_boot_ms", "lat", "lon", "alt", "relative_alt", "vx", "vy", "vz", "hdg"},
    "SCALED_PRESSURE": {"time_boot_ms", "press_abs", "press_diff", "temperature", "temperature_press_diff"},
    "SYS_STATUS": {
        "onboard_control_sensors_present",
        "onboard_control_sensors_enabled",
        "onboard_control_sensors_health",
        "load",  # exec time / the control period: a ratio clamped to 0-1000
        "voltage_battery",
        "current_battery",
        "battery_remaining",
        "drop_rate_comm",
        "errors_comm",
        "errors_count1",
        "errors_count2",
        "errors_count3",
        "errors_count4",
        "onboard_control_sensors_present_extended",
        "onboard_control_sensors_enabled_extended",
        "onboard_control_sensors_health_extended",
    },
    "BATTERY_STATUS": {
        "id",
        "battery_function",
        "type",
        "temperature",
        "voltages",
        "current_battery",
        "current_consumed",
        "energy_consumed",
        "battery_remaining",
        "time_remaining",
        "charge_state",
        "voltages_ext",
        "mode",
        "fault_bitmask",
    },
    "MISSION_CURRENT": {"mission_state", "mission_mode"},
    # depth_target is a mission depth, but a float32 field holds any of them (checked below)
    "DUV_MODE_DETAIL": {
        "time_boot_ms",
        "mode",
        "theta_d",
        "psi_d",
        "u_d",
        "depth_target",
        "faults",
        "time_in_mode",
        "eta",  # float32 seconds and m/s: any arrival time or progress fits
        "progress",
    },
    "DUV_ACTUATOR_STATE": {
        "time_boot_ms",
        "m_b",
        "m_b_target",
        "m_b_rate_cmd",
        "oil_volume",
        "r_mrx",
        "r_mrx_target",
        "r_mrx_rate_cmd",
        "gamma",
        "gamma_target",
        "gamma_rate_cmd",
        "limit_flags",
        "drop_weight_released",
    },
    "DUV_SCHED_STATS": {
        "time_boot_ms",
        "tick_count",
        "overrun_count",
        "max_jitter_us",
        "max_exec_us",
        "bad_frame_count",
    },
    "DUV_CURRENT_ESTIMATE": {"time_boot_ms", "current_n", "current_e", "update_count"},
    "DUV_CTD_SAMPLE": {
        "time_boot_ms",
        "sample_seq",
        "conductivity",
        "temperature",
        "pressure",
        "depth",
        "lat",
        "lon",
        "position_estimated",
    },
    "PARAM_VALUE": {"param_type"},
    "STATUSTEXT": {"severity", "text", "id", "chunk_seq"},
    "COMMAND_ACK": {"command", "result", "progress", "result_param2", "target_system", "target_component"},
    "LOG_ENTRY": {"id", "num_logs", "last_log_num", "time_utc", "size"},
    "LOG_DATA": {"id", "ofs", "count", "data"},
    "DUV_LOG_SUMMARY": {"id", "size", "crc32", "sample_count", "first_sample_seq", "last_sample_seq"},
    # CAN frames the firmware sends
    "DROP_WEIGHT_CMD": {"RELEASE", "SOURCE", "ARM_KEY", "COUNTER", "CRC"},
    "FW_HEARTBEAT": {"MODE", "FAULTS", "SEQ", "COUNTER", "CRC"},
    "STEP_DONE": {"STEP", "TICKS", "NODE"},
    "BUOYANCY_CMD": {"ENABLE", "COUNTER", "CRC"},
    "SHIFTER_CMD": {"ENABLE", "COUNTER", "CRC"},
    # TARGET_GAMMA is sent modulo 2 pi (firmware_py/can_node.py): any angle fits; the span is checked below
    "ROTATOR_CMD": {"TARGET_GAMMA", "ENABLE", "COUNTER", "CRC"},
    "DIAG_FIRMWARE": {
        "NODE",
        "BAD_LENGTH",
        "BAD_CRC",
        "OUT_OF_RANGE",
        "UNKNOWN_ID",
        "STALE",
        "REPEATED",
        "MISSING",
    },
    "NODE_HB_FIRMWARE": {"NODE", "STATE", "UPTIME", "ERRORS"},
}


def _configured() -> dict[tuple[str, str, str], str]:
    """Wire field -> what configured value it carries, from the product's own tables."""
    wl = _wl()
    out: dict[tuple[str, str, str], str] = {}
    for ref in wl.LEG_INDEX_FIELDS:
        out[ref] = "mission: leg index / number of legs"
    for ref in wl.YO_COUNT_FIELDS:
        out[ref] = "mission: glide yo_count"
    out[wl.PARAM_VALUE_FIELD] = "every parameter"
    for ref in wl.PARAM_COUNT_FIELDS:
        out[ref] = "number of parameters"
    out[wl.PARAM_ID_FIELD] = "parameter names"
    for d in all_defs():
        for kind, message, field, _ in d.wire:
            out[(kind, message, field)] = f"parameter {d.name}"
    return out


def _sent_fields() -> list[tuple[str, str, str]]:
    refs = []
    for message in SENT_MAVLINK:
        refs += [("mavlink", message, f) for f in _mav_class(message).fieldnames]
    for frame in DBC.messages:
        if "FIRMWARE" in frame.senders:
            refs += [("can", frame.name, s.name) for s in frame.signals]
    return refs


def test_every_field_the_firmware_sends_is_classified() -> None:
    """A field added to a sent message or frame must say whether a configured value reaches it."""
    configured = _configured()
    stream_names = {_mav_name(s.msg_id) for s in STREAMS}
    assert stream_names <= set(SENT_MAVLINK), stream_names - set(SENT_MAVLINK)
    sent = _sent_fields()
    unclassified = [r for r in sent if r not in configured and r[2] not in STATE_ONLY.get(r[1], set())]
    assert unclassified == []
    both = [r for r in sent if r in configured and r[2] in STATE_ONLY.get(r[1], set())]
    assert both == []
    stale = [(m, f) for m, fs in STATE_ONLY.items() for f in fs if ("mavlink", m, f) not in sent]
    stale = [(m, f) for m, f in stale if ("can", m, f) not in sent]
    assert stale == [], "listed as state-only but not in the schema any more"
    assert all(r in sent for r in configured), [r for r in configured if r not in sent]


def _mav_name(msg_id: int) -> str:
    return str(MOD.mavlink_map[msg_id].msgname)


# --- each configured field: the validator's limit is the field's ------------------------------------------


def test_the_leg_limit_is_the_tightest_leg_index_field() -> None:
    wl = _wl()
    # MISSION_CURRENT.total = UINT16_MAX means "no mission" (common.xml): one value is reserved
    reserved = {("mavlink", "MISSION_CURRENT", "total"): 1}
    expected = min(_range(r)[1] - reserved.get(r, 0) for r in wl.LEG_INDEX_FIELDS)
    assert mission_mod.MAX_LEGS == expected == 255  # FW_HEARTBEAT.LEG, one byte, is the tightest today
    assert wl.max_legs()[0] == expected


def test_the_yo_count_limit_fits_its_field() -> None:
    wl = _wl()
    hi = min(_range(r)[1] for r in wl.YO_COUNT_FIELDS)
    assert hi >= mission_mod.MAX_YO_COUNT
    assert min(10000, hi) == mission_mod.MAX_YO_COUNT  # the vehicle's own bound is tighter today


def test_every_parameter_range_lies_inside_its_wire_fields() -> None:
    wl = _wl()
    flo, fhi = _range(wl.PARAM_VALUE_FIELD)
    for d in all_defs():
        assert flo <= d.min <= d.max <= fhi, d.name
        if d.type is int:  # sent as a float32 value: exact integers only up to 2^24
            assert d.min >= -(2**24) and d.max <= 2**24, d.name
        for kind, message, field, scale in d.wire:
            lo, hi = _range((kind, message, field))
            assert lo <= d.min * scale and d.max * scale <= hi, (d.name, message, field)


@pytest.mark.parametrize(
    ("name", "side", "frame", "signal"),
    [
        ("ACT_MB_MIN_KG", "min", "BUOYANCY_CMD", "TARGET_M_B"),
        ("ACT_MB_MAX_KG", "max", "BUOYANCY_CMD", "TARGET_M_B"),
        ("ACT_RMX_MIN_M", "min", "SHIFTER_CMD", "TARGET_R_MRX"),
        ("ACT_RMX_MAX_M", "max", "SHIFTER_CMD", "TARGET_R_MRX"),
    ],
)
def test_actuator_target_limits_are_the_dbc_signal_ranges(
    name: str, side: str, frame: str, signal: str
) -> None:
    """ACT_MB_MAX_KG = 5 was accepted while TARGET_M_B saturates at 2 kg on the bus."""
    lo, hi = _can_range(frame, signal)
    d = next(x for x in all_defs() if x.name == name)
    edge = lo if side == "min" else hi
    assert (d.min if side == "min" else d.max) == edge
    beyond = edge - 0.5 if side == "min" else edge + 0.5
    assert ParamStore().set(name, beyond) is CommandResult.DENIED
    assert ParamStore().set(name, edge) is CommandResult.ACCEPTED


def test_the_eccentric_mass_span_is_unambiguous_modulo_its_signal() -> None:
    lo, hi = _can_range("ROTATOR_CMD", "TARGET_GAMMA")
    defs = {d.name: d for d in all_defs()}
    span = defs["ACT_GAM_MAX_RAD"].max - defs["ACT_GAM_MIN_RAD"].min
    assert span < hi - lo


def test_parameter_names_and_count_fit_param_value() -> None:
    wl = _wl()
    _, n = _mav_layout("PARAM_VALUE")["param_id"]
    assert MAX_NAME_LEN == n == 16
    assert all(len(d.name) <= n for d in all_defs())
    assert len(all_defs()) <= min(_range(r)[1] for r in wl.PARAM_COUNT_FIELDS)


def test_mission_depths_fit_the_float_field_they_are_sent_in() -> None:
    lo, hi = _mav_range("DUV_MODE_DETAIL", "depth_target")
    assert lo <= 0.0 and hi >= mission_mod.MAX_DEPTH_M


# --- the attack: a mission beyond its wire fields is a one-line error, exit 2 ------------------------------


def _mission_text(n_legs: int, yo_count: int = 1) -> str:
    head = 'name = "many"\n[limits]\nmax_depth_m = 100.0\nmax_duration_s = 1e7\n'
    glide = (
        '[[leg]]\nkind = "glide"\npitch_down_deg = -20.0\npitch_up_deg = 20.0\nheading_deg = 0.0\n'
        f"top_m = 10.0\nbottom_m = 50.0\nyo_count = {yo_count}\nspeed_mps = 0.3\n"
    )
    return head + glide + '[[leg]]\nkind = "surface"\ninterval_s = 1.0\n' * (n_legs - 1)


def test_a_mission_of_65536_legs_is_refused_by_mission_check(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "many.toml"
    path.write_text(_mission_text(65536))
    assert main(["mission", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"duv: error: {path}: field 'leg': at most {mission_mod.MAX_LEGS} legs"), err
    assert _wl().describe(mission_mod.MAX_LEGS_FIELD) in err and "got 65536" in err


def test_the_largest_accepted_mission_fits_mission_current() -> None:
    data = {
        "name": "most",
        "limits": {"max_depth_m": 100.0, "max_duration_s": 1e7},
        "leg": [{"kind": "surface", "interval_s": 1.0}] * mission_mod.MAX_LEGS,
    }
    m = parse_mission(data, "most.toml")
    n = len(m.legs)
    mav = pm.new_mavlink(1, 1)
    for seq in (0, n - 1, n):  # the index reaches n when the mission is done
        mav.mission_current_encode(seq, n, 0).pack(mav)  # raised struct.error beyond 65535
        mav.duv_mode_detail_encode(0, 0, seq, 0, 0.0, 0.0, 0.0, 0.0, 0, 0.0).pack(mav)
    data["leg"] = data["leg"] + [{"kind": "surface", "interval_s": 1.0}]  # type: ignore[operator]
    with pytest.raises(ConfigError) as exc:
        parse_mission(data, "most.toml")
    assert exc.value.field == "leg" and f"[0, {mission_mod.MAX_LEGS}]" in exc.value.allowed


def test_a_yo_count_beyond_its_limit_is_refused_naming_the_field(tmp_path: Path) -> None:
    path = tmp_path / "yo.toml"
    path.write_text(_mission_text(1, yo_count=mission_mod.MAX_YO_COUNT + 1))
    with pytest.raises(ConfigError) as exc:
        mission_mod.load_mission(path)
    assert exc.value.field == "leg[0].yo_count" and f"[0, {mission_mod.MAX_YO_COUNT}]" in exc.value.allowed
    path.write_text(_mission_text(1, yo_count=mission_mod.MAX_YO_COUNT))
    assert mission_mod.load_mission(path).legs[0].yo_count == mission_mod.MAX_YO_COUNT  # type: ignore[union-attr]


def test_wire_limits_reads_the_same_ranges_as_the_independent_reading() -> None:
    wl = _wl()
    for ref in list(_configured()):
        if ref == wl.PARAM_ID_FIELD:
            assert wl.mavlink_array_length(ref[1], ref[2]) == _mav_layout(ref[1])[ref[2]][1]
            continue
        lo, hi = _range(ref)
        wlo, whi = wl.wire_range(ref)
        assert wlo == lo and whi == hi - wl.RESERVED_AT_MAX.get(ref, 0), ref
        assert math.isfinite(wlo) and math.isfinite(whi)

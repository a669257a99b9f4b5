"""The vehicle's MAVLink endpoint over an in-memory link: streams, rates, commands, parameters, liveness."""

from __future__ import annotations

import math
from typing import Any

import pytest

import protocol.mavlink as pm
from firmware_py.core.events import EventId
from firmware_py.core.mission import leg_item_seqs, mission_to_items
from firmware_py.mavlink.endpoint import STATUSTEXT_BURST, StreamRates
from protocol.enums import DuvMode
from tests.helpers.mavlink_bench import MOD, SURFACE_LAT_DEG, SURFACE_LON_DEG, Bench
from userinput.errors import ConfigError

ACK = "COMMAND_ACK"


def _surface_bench(**kwargs: object) -> Bench:
    bench = Bench(**kwargs)  # type: ignore[arg-type]
    bench.boot_to_surface()
    bench.ground.received.clear()
    return bench


def _acks(msgs: list[Any], cmd: int) -> list[int]:
    return [int(m.result) for m in msgs if m.get_type() == ACK and m.command == cmd]


# --- telemetry streams ---------------------------------------------------------------------------------


def test_heartbeat_attitude_and_position_arrive_at_the_default_rates() -> None:
    bench = _surface_bench()
    msgs = bench.run(10.0)
    hb = bench.ground.of("HEARTBEAT", msgs)
    att = bench.ground.of("ATTITUDE", msgs)
    gpi = bench.ground.of("GLOBAL_POSITION_INT", msgs)
    assert (len(hb), len(att), len(gpi)) == (10, 40, 10)  # 1 Hz, 4 Hz, 1 Hz over 10 s
    for m in hb:
        assert m.type == MOD.MAV_TYPE_GENERIC and m.autopilot == MOD.MAV_AUTOPILOT_GENERIC
        assert m.base_mode & MOD.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        assert m.custom_mode == DuvMode.SURFACE == bench.fw.mode
        assert m.system_status == MOD.MAV_STATE_STANDBY
    nav = bench.fw.nav
    assert att[-1].pitch == pytest.approx(math.pi / 2, abs=1e-6)
    assert (att[-1].roll, att[-1].yaw) == pytest.approx((nav.phi, nav.psi), abs=1e-6)
    assert att[-1].rollspeed == pytest.approx(0.01, abs=1e-6)
    assert gpi[-1].lat == round(SURFACE_LAT_DEG * 1e7) and gpi[-1].lon == round(SURFACE_LON_DEG * 1e7)
    assert gpi[-1].relative_alt == round(-nav.depth_m * 1000.0) and gpi[-1].relative_alt < 0
    # simulated time, no drift: each ATTITUDE goes out at the first 100 ms service on or after its 250 ms slot
    stamps = [m.time_boot_ms for m in att]
    assert stamps == [math.ceil((1000 + 250 * i) / 100) * 100 for i in range(40)]


def test_configured_rates_and_off_streams() -> None:
    bench = _surface_bench(rates=StreamRates(attitude_hz=2.0, global_position_int_hz=0.5, sys_status_hz=0.0))
    msgs = bench.run(10.0)
    counts = {k: len(bench.ground.of(k, msgs)) for k in ("ATTITUDE", "GLOBAL_POSITION_INT", "SYS_STATUS")}
    assert counts == {"ATTITUDE": 20, "GLOBAL_POSITION_INT": 5, "SYS_STATUS": 0}


def test_set_message_interval_changes_a_rate_and_can_turn_it_off() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAVLINK_MSG_ID_ATTITUDE, 100_000)  # 10 Hz
    msgs = bench.run(5.0)
    assert _acks(msgs, MOD.MAV_CMD_SET_MESSAGE_INTERVAL) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.endpoint.stream_hz(MOD.MAVLINK_MSG_ID_ATTITUDE) == pytest.approx(10.0)
    assert len(bench.ground.of("ATTITUDE", msgs)) == 50
    bench.ground.command(MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAVLINK_MSG_ID_ATTITUDE, -1)
    bench.step()
    msgs = bench.run(5.0)
    assert bench.ground.of("ATTITUDE", msgs) == []
    bench.ground.command(MOD.MAV_CMD_SET_MESSAGE_INTERVAL, MOD.MAVLINK_MSG_ID_ATTITUDE, 0)  # default
    msgs = bench.run(5.0)
    assert len(bench.ground.of("ATTITUDE", msgs)) == 20


@pytest.mark.parametrize(
    ("msg_id", "interval_us", "reason"),
    [
        (0, -1, "HEARTBEAT cannot be turned off"),
        (30, 1000, "max 50 Hz"),
        (74, 1_000_000, "no settable rate"),  # VFR_HUD: not a stream of ours
    ],
)
def test_set_message_interval_refusals_are_denied_with_a_reason(
    msg_id: int, interval_us: int, reason: str
) -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, interval_us)
    msgs = bench.run(0.2)
    assert _acks(msgs, MOD.MAV_CMD_SET_MESSAGE_INTERVAL) == [MOD.MAV_RESULT_DENIED]
    assert any(reason in m.text for m in bench.ground.of("STATUSTEXT", msgs))
    assert bench.endpoint.stream_hz(MOD.MAVLINK_MSG_ID_HEARTBEAT) == 1.0


def test_request_message_sends_it_once_after_the_ack() -> None:
    bench = _surface_bench(rates=StreamRates(battery_status_hz=0.0))
    bench.run(1.0)
    bench.ground.received.clear()
    bench.ground.command(MOD.MAV_CMD_REQUEST_MESSAGE, MOD.MAVLINK_MSG_ID_BATTERY_STATUS)
    msgs = bench.step()
    kinds = [m.get_type() for m in msgs]
    assert kinds.index(ACK) < kinds.index("BATTERY_STATUS") and kinds.count("BATTERY_STATUS") == 1
    assert bench.ground.of("BATTERY_STATUS", msgs)[0].voltages[0] == 28500
    bench.ground.command(MOD.MAV_CMD_REQUEST_MESSAGE, pm.MSG_ID_DUV_CTD_SAMPLE)  # none taken yet
    assert _acks(bench.step(), MOD.MAV_CMD_REQUEST_MESSAGE) == [MOD.MAV_RESULT_DENIED]


def test_each_new_ctd_sample_is_sent_once_with_a_sequence_number() -> None:
    bench = _surface_bench()
    si = bench.fw.inputs
    sent = []
    for k in range(10):
        if k % 2 == 0:  # a new sample every other tick; in between the same one stays in the inputs
            si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, si.t_ctd_s = 4.5 + k, 20.0, 0.3, bench.t_s
        sent.extend(bench.ground.of("DUV_CTD_SAMPLE", bench.step()))
    assert [m.sample_seq for m in sent] == [1, 2, 3, 4, 5]
    assert [m.conductivity for m in sent] == [4.5, 6.5, 8.5, 10.5, 12.5]
    assert sent[0].position_estimated == 0 and sent[0].lat == round(SURFACE_LAT_DEG * 1e7)


def test_events_become_statustext_with_their_severity() -> None:
    bench = Bench()
    msgs = bench.run(1.0)
    texts = [(m.severity, m.text) for m in bench.ground.of("STATUSTEXT", msgs)]
    assert (MOD.MAV_SEVERITY_INFO, "firmware booted") in texts
    assert (MOD.MAV_SEVERITY_INFO, "mode BOOT -> SURFACE") in texts


# --- commands -------------------------------------------------------------------------------------------


def test_set_mode_accepted_is_acked_and_shows_in_the_heartbeat() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, DuvMode.SAFE)
    msgs = bench.run(2.0)
    assert _acks(msgs, MOD.MAV_CMD_DO_SET_MODE) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.mode() is DuvMode.SAFE
    assert bench.ground.of("HEARTBEAT", msgs)[-1].custom_mode == DuvMode.SAFE
    assert any(m.text == "mode SURFACE -> SAFE" for m in bench.ground.of("STATUSTEXT", msgs))
    assert bench.endpoint.counters.cmds_accepted == 1


def test_set_mode_the_table_forbids_is_denied_with_a_reason_and_changes_nothing() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, MOD.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, DuvMode.GLIDE_DOWN)
    msgs = bench.run(1.0)
    assert _acks(msgs, MOD.MAV_CMD_DO_SET_MODE) == [MOD.MAV_RESULT_DENIED]
    assert bench.mode() is DuvMode.SURFACE
    reasons = [m.text for m in bench.ground.of("STATUSTEXT", msgs) if m.severity == MOD.MAV_SEVERITY_WARNING]
    assert "GLIDE_DOWN from SURFACE: DENIED" in reasons
    assert bench.endpoint.counters.cmds_denied == 1


@pytest.mark.parametrize(("flag", "mode"), [(0, DuvMode.SAFE), (1, 42), (1, 2.5)])
def test_malformed_set_mode_is_denied(flag: int, mode: float) -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, flag, mode)
    assert _acks(bench.run(0.2), MOD.MAV_CMD_DO_SET_MODE) == [MOD.MAV_RESULT_DENIED]
    assert bench.mode() is DuvMode.SURFACE


def test_mission_start_then_abort() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    msgs = bench.run(1.0)
    assert _acks(msgs, MOD.MAV_CMD_MISSION_START) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.mode() is DuvMode.ARGO_DESCENT
    mc = bench.ground.of("MISSION_CURRENT", msgs)
    # item numbers, as a ground station lists the plan: seq = leg 0's leg item (1), total = the items
    items = mission_to_items(bench.fw.mission)  # type: ignore[arg-type]
    assert mc and mc[-1].mission_state == MOD.MISSION_STATE_ACTIVE and mc[-1].total == len(items) > 4
    assert mc[-1].seq == leg_item_seqs(items)[0] == 1 and mc[-1].mission_mode == 1
    assert bench.ground.of("HEARTBEAT", msgs)[-1].system_status == MOD.MAV_STATE_ACTIVE
    bench.depth_m = 20.0  # submerged: an abort stays in ABORT until the surface
    # a second start while diving is refused by the mode table
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    assert _acks(bench.run(0.2), MOD.MAV_CMD_MISSION_START) == [MOD.MAV_RESULT_DENIED]
    # termination with param1 <= 0.5 is not an abort
    bench.ground.command(MOD.MAV_CMD_DO_FLIGHTTERMINATION, 0.0)
    assert _acks(bench.run(0.2), MOD.MAV_CMD_DO_FLIGHTTERMINATION) == [MOD.MAV_RESULT_DENIED]
    assert bench.mode() is DuvMode.ARGO_DESCENT
    bench.ground.command(MOD.MAV_CMD_DO_FLIGHTTERMINATION, 1.0)
    msgs = bench.run(1.5)
    assert _acks(msgs, MOD.MAV_CMD_DO_FLIGHTTERMINATION) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.mode() is DuvMode.ABORT and bench.fw.targets.release_drop_weight
    assert bench.ground.of("HEARTBEAT", msgs)[-1].system_status == MOD.MAV_STATE_EMERGENCY
    act = bench.ground.of("DUV_ACTUATOR_STATE", msgs)[-1]
    assert act.drop_weight_released == 1
    assert any(m.severity == MOD.MAV_SEVERITY_EMERGENCY for m in bench.ground.of("STATUSTEXT", msgs))


def test_mission_start_with_a_leg_range_is_denied() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 1, 2)
    msgs = bench.run(0.2)
    assert _acks(msgs, MOD.MAV_CMD_MISSION_START) == [MOD.MAV_RESULT_DENIED]
    assert bench.mode() is DuvMode.SURFACE


def test_unknown_command_is_unsupported() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, 18.0, 110.0, 0)
    msgs = bench.run(0.2)
    assert _acks(msgs, MOD.MAV_CMD_NAV_WAYPOINT) == [MOD.MAV_RESULT_UNSUPPORTED]
    assert bench.endpoint.counters.cmds_unsupported == 1 and bench.mode() is DuvMode.SURFACE


def test_commands_for_another_system_are_ignored_but_broadcast_is_handled() -> None:
    bench = _surface_bench()
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE, target=7)
    msgs = bench.run(0.2)
    assert _acks(msgs, MOD.MAV_CMD_DO_SET_MODE) == [] and bench.mode() is DuvMode.SURFACE
    assert bench.endpoint.counters.rx_not_for_us == 1
    bench.ground.command(MOD.MAV_CMD_DO_SET_MODE, 1, DuvMode.SAFE, target=0)
    assert _acks(bench.run(0.2), MOD.MAV_CMD_DO_SET_MODE) == [MOD.MAV_RESULT_ACCEPTED]
    assert bench.mode() is DuvMode.SAFE


def test_any_ground_message_refreshes_the_link_liveness_time() -> None:
    bench = _surface_bench()
    bench.run(3.0)
    before = bench.fw.inputs.t_ground_link_s
    assert math.isnan(before)  # feed_sensors does not set it: only the endpoint does
    ground = bench.ground
    ground.send(ground.mav.heartbeat_encode(MOD.MAV_TYPE_GCS, MOD.MAV_AUTOPILOT_INVALID, 0, 0, 0))
    bench.step()
    assert bench.fw.inputs.t_ground_link_s == bench.t_s
    assert bench.endpoint.counters.rx_ok == 1


def test_corrupted_frames_are_counted_not_handled() -> None:
    bench = _surface_bench()
    ground = bench.ground
    frame = bytearray(
        ground.pack(ground.mav.command_long_encode(1, 1, MOD.MAV_CMD_DO_SET_MODE, 0, 1, 10, *[0] * 5))
    )
    frame[14] ^= 0x40
    bench.ground_link.send(bytes(frame))
    bench.ground_link.send(b"\x00garbage")
    msgs = bench.run(0.2)
    c = bench.endpoint.counters
    assert (c.rx_bad_crc, c.rx_bad_other, c.rx_ok) == (1, 1, 0)
    assert _acks(msgs, MOD.MAV_CMD_DO_SET_MODE) == [] and bench.mode() is DuvMode.SURFACE
    assert math.isnan(bench.fw.inputs.t_ground_link_s)


# --- parameters -----------------------------------------------------------------------------------------


def _param_values(msgs: list[Any]) -> list[Any]:
    return [m for m in msgs if m.get_type() == "PARAM_VALUE"]


def test_param_list_streams_every_parameter_with_index_and_count() -> None:
    bench = _surface_bench()
    params = bench.fw.params
    ground = bench.ground
    ground.send(ground.mav.param_request_list_encode(1, 1))
    msgs = bench.run(1.0)
    pv = _param_values(msgs)
    n = len(params.defs)
    assert n > 20 and len(pv) == n
    assert sorted(m.param_index for m in pv) == list(range(n))
    for m in pv:
        name = m.param_id
        assert m.param_count == n and params.index[name] == m.param_index
        assert m.param_value == pytest.approx(params.get(name), rel=1e-6)
        want = MOD.MAV_PARAM_TYPE_INT32 if params.defs[name].type is int else MOD.MAV_PARAM_TYPE_REAL32
        assert m.param_type == want


def test_param_read_by_name_and_by_index() -> None:
    bench = _surface_bench()
    ground = bench.ground
    ground.send(ground.mav.param_request_read_encode(1, 1, b"FS_LINK_TO_S", -1))
    ground.send(ground.mav.param_request_read_encode(1, 1, b"", 0))
    ground.send(ground.mav.param_request_read_encode(1, 1, b"NO_SUCH_PARAM", -1))
    msgs = bench.step()
    pv = _param_values(msgs)
    assert [(m.param_id, m.param_value) for m in pv] == [
        ("FS_LINK_TO_S", 900.0),
        ("SCH_CTL_PER_S", pytest.approx(0.1)),
    ]
    assert any("unknown parameter NO_SUCH_PARAM" in m.text for m in bench.ground.of("STATUSTEXT", msgs))


def test_param_set_in_range_takes_effect_and_out_of_range_is_rejected() -> None:
    bench = _surface_bench()
    ground = bench.ground
    fw = bench.fw
    ground.send(ground.mav.param_set_encode(1, 1, b"FS_LINK_TO_S", 600.0, MOD.MAV_PARAM_TYPE_REAL32))
    pv = _param_values(bench.step())
    assert [(m.param_id, m.param_value) for m in pv] == [("FS_LINK_TO_S", 600.0)]
    assert fw.params.get("FS_LINK_TO_S") == 600.0 and fw.failsafes.fs.FS_LINK_TO_S == 600.0
    ground.send(ground.mav.param_set_encode(1, 1, b"FS_LINK_TO_S", 5.0, MOD.MAV_PARAM_TYPE_REAL32))  # min 10
    msgs = bench.step()
    pv = _param_values(msgs)
    assert [(m.param_id, m.param_value) for m in pv] == [("FS_LINK_TO_S", 600.0)]
    assert fw.params.get("FS_LINK_TO_S") == 600.0
    assert any("FS_LINK_TO_S=5 rejected" in m.text for m in bench.ground.of("STATUSTEXT", msgs))
    c = bench.endpoint.counters
    assert (c.params_set, c.params_rejected) == (1, 1)


def test_param_set_at_a_bound_survives_float32() -> None:
    # 0.171 (ACT_RMX_MAX_M's maximum) is 0.17100000381 as float32: it must not read as out of range
    bench = _surface_bench()
    ground = bench.ground
    ground.send(ground.mav.param_set_encode(1, 1, b"ACT_RMX_MAX_M", 0.1, MOD.MAV_PARAM_TYPE_REAL32))
    ground.send(ground.mav.param_set_encode(1, 1, b"ACT_RMX_MAX_M", 0.171, MOD.MAV_PARAM_TYPE_REAL32))
    bench.step()
    assert bench.fw.params.get("ACT_RMX_MAX_M") == 0.171
    assert bench.endpoint.counters.params_rejected == 0


# --- configuration --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [{"attitude_hz": -1.0}, {"attitude_hz": 51.0}, {"heartbeat_hz": 0.0}, {"sys_status_hz": math.nan}],
)
def test_stream_rates_are_validated(kwargs: dict[str, float]) -> None:
    with pytest.raises(ConfigError) as exc:
        StreamRates(**kwargs)
    assert exc.value.field == next(iter(kwargs))


def test_stream_rates_from_a_table_reject_unknown_keys() -> None:
    assert StreamRates.from_mapping({"attitude_hz": 2.0}, "m.toml").attitude_hz == 2.0
    with pytest.raises(ConfigError, match="unknown stream") as exc:
        StreamRates.from_mapping({"attitude": 2.0}, "m.toml")
    assert exc.value.source == "m.toml"
    with pytest.raises(ConfigError, match=r"\[0, 50\] Hz") as exc:
        StreamRates.from_mapping({"attitude_hz": 99}, "m.toml")
    assert exc.value.source == "m.toml" and exc.value.field == "attitude_hz"


def test_an_event_storm_is_rate_limited_and_summarised() -> None:
    bench = _surface_bench()
    bench.run(5.0)  # the boot messages' tokens are back
    for _ in range(100):  # e.g. a mode oscillation: far more events than the link should carry
        bench.fw.events.push(bench.t_s, EventId.LEG_DONE, 1.0, 0.0)
    first = bench.ground.of("STATUSTEXT", bench.step())
    assert len(first) == STATUSTEXT_BURST and all(m.text == "leg 1 done" for m in first)
    later = bench.ground.of("STATUSTEXT", bench.run(1.0))
    assert [m.text for m in later] == ["90 events not sent (rate limit)"]
    assert bench.endpoint.counters.events_suppressed == 90

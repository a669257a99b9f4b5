"""Parameters tell the truth (issue 27, item 6) and names from the link are echoed clean (item 9(d)).

PARAM_SET of SCH_CTL_PER_S, SCH_HK_PER_S and SCH_CTD_PER_S was acknowledged and echoed as the new value while
the rate groups kept their periods (LOG_FSYNC_S and LOG_CTD likewise never reached the onboard log). Now each
parameter is applied live (the component that uses it reads the new value at once) or declared
reboot-required (refused live with a STATUSTEXT saying so; PARAM_VALUE reports the value in force). The
property test sets every parameter to valid values through the PARAM_SET handler and reads each one back
through a probe of the component that uses it: the test fails for a parameter without a probe.
A PARAM_SET or PARAM_REQUEST_READ naming an unknown parameter used to echo its name, terminal escapes
included, in a STATUSTEXT.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_py.core.failsafes import _ROW
from firmware_py.core.flight import FlightSoftware, build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.core.params import ParamDef, all_defs
from firmware_py.mavlink.counters import EndpointCounters
from firmware_py.mavlink.parameters import ParameterService, float32_as_typed
from protocol.enums import Fault
from tests.helpers.mavlink_bench import MISSION, Bench

MOD_REAL32 = 9  # MAV_PARAM_TYPE_REAL32


# --- the probes: the value each parameter has where it is used ----------------------------------------------


def _est(name: str) -> Callable[[FlightSoftware], float]:
    return lambda fw: float(getattr(fw.estimator.prm, name))


def _fs(name: str) -> Callable[[FlightSoftware], float]:
    return lambda fw: float(getattr(fw.failsafes.fs, name))


def _mis(name: str) -> Callable[[FlightSoftware], float]:
    return lambda fw: float(getattr(fw.sequencer.prm, name))


def _act(name: str) -> Callable[[FlightSoftware], float]:
    # fw.act is what the flight software clamps the targets on the bus with; the failsafes' copy must agree
    def probe(fw: FlightSoftware) -> float:
        assert getattr(fw.failsafes.act, name) == getattr(fw.act, name)
        return float(getattr(fw.act, name))

    return probe


def _ctl_limit(field: str) -> Callable[[FlightSoftware], float]:
    # the controllers take these at build time (reboot-required): the vertical law's limits, and the glide
    # law's must agree
    def probe(fw: FlightSoftware) -> float:
        v = float(getattr(fw.vertical.limits, field))  # type: ignore[attr-defined]
        assert float(getattr(fw.glide.limits, field)) == v  # type: ignore[attr-defined]
        return v

    return probe


def _persist(fault: Fault) -> Callable[[FlightSoftware], float]:
    return lambda fw: float(fw.failsafes.persist[_ROW[fault]])


def _period(group: str) -> Callable[[FlightSoftware], float]:
    return lambda fw: getattr(fw, group).period_us / 1e6


def _fsync(fw: FlightSoftware) -> float:
    assert fw.log is not None
    return float(fw.log.fsync_interval_s)


def _log_ctd(fw: FlightSoftware) -> float:
    """LOG_CTD by its effect: does a new CTD sample become a log record?"""
    assert fw.log is not None
    before = fw.log.records
    si = fw.inputs
    si.t_ctd_s = (si.t_ctd_s if si.t_ctd_s == si.t_ctd_s else 0.0) + 1.0
    si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar = 4.0, 10.0, 1.0
    fw._ctd(si.t_ctd_s)
    return float(fw.log.records - before)


#: Parameter -> a function reading the value in force from the component that uses it.
PROBES: dict[str, Callable[[FlightSoftware], float]] = {
    "SCH_CTL_PER_S": _period("ctl_group"),
    "SCH_HK_PER_S": _period("hk_group"),
    "SCH_CTD_PER_S": _period("ctd_group"),
    "EST_LAT_DEG": _est("EST_LAT_DEG"),
    "EST_VZ_TAU_S": _est("EST_VZ_TAU_S"),
    "EST_KD0": _est("EST_KD0"),
    "EST_KD": _est("EST_KD"),
    "EST_KL": _est("EST_KL"),
    "EST_VERT_DEG": _est("EST_VERT_DEG"),
    "EST_SURF_M": _est("EST_SURF_M"),
    "EST_CTD_DX_M": _est("EST_CTD_DX_M"),
    "EST_CTD_DZ_M": _est("EST_CTD_DZ_M"),
    "FS_LEAK_S": _persist(Fault.LEAK),
    "FS_PERSIST_S": _persist(Fault.DEPTH_LIMIT),
    "FS_DEPTH_MAX_M": _fs("FS_DEPTH_MAX_M"),
    "FS_SENS_TO_S": _fs("FS_SENS_TO_S"),
    "FS_CTD_TO_S": _fs("FS_CTD_TO_S"),
    "FS_GPS_TO_S": _fs("FS_GPS_TO_S"),
    "FS_CAN_TO_S": _fs("FS_CAN_TO_S"),
    "FS_LINK_TO_S": _fs("FS_LINK_TO_S"),
    "FS_ACT_STALL_S": _fs("FS_ACT_STALL_S"),
    "FS_BATT_MIN_V": _fs("FS_BATT_MIN_V"),
    "FS_BATT_MIN_WH": _fs("FS_BATT_MIN_WH"),
    "FS_ARM_LOAD_W": lambda fw: float(fw.prearm.load_w),  # the pre-arm battery rule's mean load
    "FS_ROLL_MAX_DEG": _fs("FS_ROLL_MAX_DEG"),
    "MIS_GLIDE_ST_M": _mis("MIS_GLIDE_ST_M"),
    "MIS_SURF_M": _mis("MIS_SURF_M"),
    "MIS_TRANS_TOL": _mis("MIS_TRANS_TOL"),
    "MIS_TR_PITCH_DEG": _mis("MIS_TR_PITCH_DEG"),
    "MIS_TRANS_MAX_S": _mis("MIS_TRANS_MAX_S"),
    "MIS_DEPTH_TOL_M": _mis("MIS_DEPTH_TOL_M"),
    "ACT_MB_MIN_KG": _act("ACT_MB_MIN_KG"),
    "ACT_MB_MAX_KG": _act("ACT_MB_MAX_KG"),
    "ACT_MB_RATE": _act("ACT_MB_RATE"),
    "ACT_RMX_MIN_M": _act("ACT_RMX_MIN_M"),
    "ACT_RMX_MAX_M": _act("ACT_RMX_MAX_M"),
    "ACT_RMX_RATE": _act("ACT_RMX_RATE"),
    "ACT_GAM_MIN_RAD": _act("ACT_GAM_MIN_RAD"),
    "ACT_GAM_GLIDE": _act("ACT_GAM_GLIDE"),
    "ACT_GAM_MAX_RAD": _act("ACT_GAM_MAX_RAD"),
    "ACT_GAM_RATE": _act("ACT_GAM_RATE"),
    # the actuators' lags and the vertical law's heavier/lighter rates: in force in the controllers' limits
    "ACT_RMX_TAU_S": _ctl_limit("r_mrx_tau_s"),
    "ACT_GAM_TAU_S": _ctl_limit("gamma_tau_s"),
    "ACT_MB_TAU_S": _ctl_limit("m_b_tau_s"),
    "ACT_MB_BLEED": _ctl_limit("m_b_bleed_rate_max_kgps"),
    "ACT_MB_PUMP0": _ctl_limit("m_b_pump0_rate_kgps"),
    "LOG_FSYNC_S": _fsync,
    "LOG_CTD": _log_ctd,
}
_DEFS = {d.name: d for d in all_defs()}


class _Mav:
    """Records what the parameter service sends (PARAM_VALUE as (name, value))."""

    def __init__(self) -> None:
        self.sent: list[tuple[str, float]] = []

    def param_value_encode(self, name: bytes, value: float, *_: Any) -> tuple[str, float]:
        return name.decode(), value

    def send(self, msg: tuple[str, float]) -> None:
        self.sent.append(msg)


class _Set:
    """A PARAM_SET as pymavlink hands it over (only the fields the service reads)."""

    def __init__(self, name: str, value: float) -> None:
        self.param_id = name
        self.param_value = value
        self.param_index = -1


class _Rig:
    """The paper mission's flight software with an onboard log, behind the real PARAM_* service."""

    def __init__(self) -> None:
        self.fw = build_flight_software(
            load_mission(MISSION), log_file=io.BytesIO(), log_sync=lambda: None, auto_start=False
        )
        self.mav = _Mav()
        self.texts: list[str] = []
        self.service = ParameterService(
            self.fw, self.mav, EndpointCounters(), lambda severity, text: self.texts.append(text)
        )

    def set(self, name: str, value: float) -> tuple[float, list[str]]:
        """PARAM_SET; returns the echoed PARAM_VALUE and the STATUSTEXTs it caused."""
        self.mav.sent.clear()
        self.texts.clear()
        self.service.set(1.0, _Set(name, value))
        assert [n for n, _ in self.mav.sent] == [name]
        return self.mav.sent[0][1], list(self.texts)


def _valid_value(d: ParamDef) -> st.SearchStrategy[float]:
    if d.type is int:
        return st.integers(int(d.min), int(d.max)).map(float)
    # what the ground can send is a float32 (the service reads it back as typed): round, keep those in range
    return st.floats(d.min, d.max).map(float32_as_typed).filter(lambda v: d.min <= v <= d.max)


_PARAM_AND_VALUE = st.sampled_from(sorted(_DEFS)).flatmap(
    lambda n: st.tuples(st.just(n), _valid_value(_DEFS[n]))
)


def test_every_parameter_has_a_probe() -> None:
    """A parameter added without a way to see it in force fails here (and the property below skips none)."""
    assert sorted(PROBES) == sorted(_DEFS)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sets=st.lists(_PARAM_AND_VALUE, min_size=1, max_size=6))
def test_every_parameter_set_live_is_in_force_or_refused_as_reboot_required(
    sets: list[tuple[str, float]],
) -> None:
    rig = _Rig()
    fw = rig.fw
    for name, value in sets:
        d = _DEFS[name]
        before = PROBES[name](fw)
        stored = fw.params.get(name)
        echoed, texts = rig.set(name, value)
        if getattr(d, "reboot", False):  # (getattr: the tree before the fix has no flag)
            # refused, said so, and nothing claims the new value: the store, the echo, the component
            assert any(name in t and "reboot-required" in t for t in texts), texts
            assert fw.params.get(name) == stored == before
            assert PROBES[name](fw) == before
            assert echoed == stored
        else:
            assert texts == []
            expected = value
            if name == "LOG_CTD":  # read by its effect: 1 record per new sample when on, 0 when off
                expected = 1.0 if value else 0.0
            elif name.startswith("SCH_"):  # the scheduler keeps periods in whole microseconds
                expected = round(value * 1e6) / 1e6
            assert PROBES[name](fw) == expected, (name, value)
            assert fw.params.get(name) == value
            assert echoed == value


def test_a_reboot_required_parameter_set_over_mavlink_is_refused_and_says_so() -> None:
    """The issue's case: PARAM_SET SCH_CTL_PER_S=0.2 was echoed as 0.2 while the control group kept 0.1 s."""
    bench = Bench()
    bench.run(1.0)  # any mode: parameters are handled in all of them
    ground = bench.ground
    fw = bench.fw
    period_us = fw.ctl_group.period_us
    ground.send(ground.mav.param_set_encode(1, 1, b"SCH_CTL_PER_S", 0.2, MOD_REAL32))
    msgs = bench.step()
    values = [m for m in ground.of("PARAM_VALUE", msgs) if m.param_id == "SCH_CTL_PER_S"]
    assert [round(m.param_value, 6) for m in values] == [0.1]  # the value in force, not the one asked for
    texts = [m.text for m in ground.of("STATUSTEXT", msgs)]
    assert any("SCH_CTL_PER_S=0.2" in t and "reboot-required" in t for t in texts), texts
    assert fw.params.get("SCH_CTL_PER_S") == 0.1 and fw.ctl_group.period_us == period_us
    assert bench.endpoint.counters.params_rejected == 1


def test_rate_group_periods_follow_their_parameters() -> None:
    """SCH_HK_PER_S and SCH_CTD_PER_S set live change how often their groups run (counted over 20 s)."""
    bench = Bench()
    bench.run(1.0)  # any mode: parameters are handled in all of them
    ground = bench.ground
    fw = bench.fw
    ground.send(ground.mav.param_set_encode(1, 1, b"SCH_HK_PER_S", 0.5, MOD_REAL32))
    ground.send(ground.mav.param_set_encode(1, 1, b"SCH_CTD_PER_S", 1.0, MOD_REAL32))
    bench.step()
    hk0, ctd0, slips0 = fw.hk_group.runs, fw.ctd_group.runs, fw.hk_group.slips + fw.ctd_group.slips
    bench.run(20.0)
    assert fw.hk_group.runs - hk0 in (40, 41)  # 1 s before: 20
    assert fw.ctd_group.runs - ctd0 in (20, 21)  # 2 s before: 10
    assert fw.hk_group.slips + fw.ctd_group.slips == slips0  # the change itself is no slip


def test_log_parameters_reach_the_onboard_log_live() -> None:
    rig = _Rig()
    fw = rig.fw
    assert _log_ctd(fw) == 1.0
    rig.set("LOG_CTD", 0)
    assert _log_ctd(fw) == 0.0
    rig.set("LOG_FSYNC_S", 60.0)
    assert _fsync(fw) == 60.0


# --- 9(d): text from the link is sanitised before it is echoed ----------------------------------------------


def test_an_unknown_parameter_name_is_echoed_without_control_characters() -> None:
    bench = Bench()
    bench.run(1.0)  # any mode: parameters are handled in all of them
    ground = bench.ground
    evil = b"X\x01\x1b[2J\x7f\xff\x80\x1f"
    ground.send(ground.mav.param_set_encode(1, 1, evil, 1.0, MOD_REAL32))
    ground.send(ground.mav.param_request_read_encode(1, 1, evil, -1))
    msgs = bench.step()
    texts = [m.text for m in ground.of("STATUSTEXT", msgs) if "unknown parameter" in m.text]
    assert len(texts) == 2, texts
    for t in texts:
        assert all(" " <= c <= "~" for c in t), repr(t)
        assert t.startswith("unknown parameter X?")
    assert bench.endpoint.counters.params_rejected == 1


@given(st.text(max_size=40))
def test_printable_keeps_only_printable_ascii(text: str) -> None:
    from firmware_py.mavlink.parameters import printable

    out = printable(text)
    assert len(out) == min(len(text), 16)
    assert all(" " <= c <= "~" for c in out)
    assert all(o == c or o == "?" for o, c in zip(out, text, strict=False))


def test_the_parameter_table_lists_how_each_parameter_takes_effect() -> None:
    from firmware_py import params_doc

    text = params_doc.render()
    for d in all_defs():
        row = next(line for line in text.splitlines() if line.startswith(f"| `{d.name}` |"))
        reboot = getattr(d, "reboot", None)
        assert reboot is not None and ("| reboot |" in row) == reboot and ("| live |" in row) == (not reboot)

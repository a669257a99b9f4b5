"""Pre-arm checks: a fixed list, evaluated without allocating, each failure with a PX4-style short name.

:meth:`PreArm.evaluate` sets one bit per failed check in :attr:`PreArm.mask` and keeps the numbers the
texts quote in a preallocated array; :meth:`PreArm.failures` (host side, allocates) turns them into the
short names the ground link sends as ``"PreArm: " + name`` STATUSTEXTs, e.g. ``"CTD silent"``.

The checks, in order (docs/firmware.md, "Arming"):

- every node present and fresh: fails when a node's newest frame is older than its freshness timeout (never
  heard counts as silent): TIMEOUT_PERIODS (the bus discipline's 3) cycle times of its fastest DBC frame,
  at least :data:`MIN_FRESH_S`; nodes: pressure sensor, AHRS, CTD, leak detector, power monitor, and each
  actuator node by its own status frame (the buoyancy engine by BUOYANCY_STATUS, the mass node, shifter and
  rotator, by MASS_STATUS), so a mixed bench names which real node is silent;
- leak: the leak detector reports wet;
- pressure vs CTD depth: the two depths differ by more than :data:`DEPTH_AGREE_M` (the CTD's at the pressure
  sensor's height: EST_CTD_DX_M and EST_CTD_DZ_M, ``Estimator.ctd_below_m``);
- AHRS plausible: a quaternion component or Euler angle is not finite, the quaternion's norm is off 1 by more
  than :data:`QUAT_NORM_TOL`, or a body rate exceeds :data:`MAX_RATE_RPS`;
- battery: voltage below FS_BATT_MIN_V, or energy below the mission's need (below);
- mission valid: no mission, or a leg deeper than the vehicle's FS_DEPTH_MAX_M;
- signing store: a signing key is set and its store is missing or damaged;
- faults latched: a latched fault whose failsafe action is SURFACE or ABORT (the operator clears it first).

The battery rule: ``need = FS_BATT_MIN_WH + FS_ARM_LOAD_W x limits.max_duration_s / 3600`` [Wh]: the reserve
at which the BATTERY_LOW failsafe surfaces the vehicle, plus the mission's longest duration at a conservative
mean electrical load (the parameter FS_ARM_LOAD_W, live; default 5 W: the always-on electronics, ~2 W, plus
the buoyancy engine's pumping averaged over the Argo cycles, with margin).
"""

from __future__ import annotations

import math
from array import array

from firmware_py.core.estimator import depth_from_pressure_m
from firmware_py.core.failsafes import FAILSAFES, FailsafeAction
from firmware_py.core.inputs import SensorInputs
from firmware_py.core.mission import ArgoLeg, GlideLeg, Mission
from firmware_py.core.params import FsParams
from protocol.can import CODECS
from protocol.can.health import TIMEOUT_PERIODS
from protocol.enums import Fault

#: Pressure-sensor and CTD depths may differ by this much [m]: the two sensors sit up to ~2 m apart along a
#: hull that hangs vertically at the surface, and each is good to ~0.1 % of a 1000 dbar full scale (1 m);
#: a larger difference is a wrong sensor, a wrong offset or a blocked port, not geometry.
DEPTH_AGREE_M = 3.0
#: The wire carries the quaternion to ~1e-4; a norm off 1 by more than this is not an attitude.
QUAT_NORM_TOL = 0.05
#: Body rates beyond this at arming time [rad/s] (at the surface or on a bench) mean a broken gyro.
MAX_RATE_RPS = 1.0
#: A freshness timeout is never shorter than this [s]: the CAN node stamps arrivals at the 10 Hz tick, so a
#: 50 ms frame's 3-period timeout would flap with tick jitter.
MIN_FRESH_S = 0.5

# check bits (the order of CHECK_NAMES); never renumber: ARM_REFUSED logs the mask
PA_PRESSURE_SILENT = 0
PA_AHRS_SILENT = 1
PA_CTD_SILENT = 2
PA_LEAK_SILENT = 3
PA_POWER_SILENT = 4
# bit 5 was "actuators silent" (any actuator status frame); it became the buoyancy engine's own check, which
# reads true of every old mask that had it (all actuators silent means the buoyancy engine was too)
PA_BUOYANCY_SILENT = 5
PA_LEAK_WET = 6
PA_DEPTH_DISAGREE = 7
PA_AHRS_IMPLAUSIBLE = 8
PA_BATTERY_VOLTAGE = 9
PA_BATTERY_ENERGY = 10
PA_MISSION_INVALID = 11
PA_SIGNING_STORE = 12
PA_FAULT_LATCHED = 13
PA_MASS_SILENT = 14

#: Short names (no numbers) of the checks, by bit: the ARM_REFUSED event's text lists these.
CHECK_NAMES: tuple[str, ...] = (
    "pressure sensor silent",
    "AHRS silent",
    "CTD silent",
    "leak detector silent",
    "power monitor silent",
    "buoyancy engine silent",
    "leak detected",
    "pressure and CTD depth disagree",
    "AHRS implausible",
    "battery voltage low",
    "battery below the mission's need",
    "mission invalid",
    "signing store missing",
    "fault latched",
    "mass shifter and rotator silent",
)
N_CHECKS = len(CHECK_NAMES)

#: Fault bits that forbid arming (failsafe action SURFACE or ABORT).
BLOCKING_FAULT_BITS: int = sum(int(f) for f, a in FAILSAFES if a >= FailsafeAction.SURFACE)


def _fresh_timeout(*frames: str) -> float:
    cycles = [CODECS[f].cycle_time_s for f in frames]
    fastest = min(c for c in cycles if c is not None)
    return max(TIMEOUT_PERIODS * fastest, MIN_FRESH_S)


#: Freshness timeout of each node [s], from the DBC's cycle times (the bus discipline's 3 periods).
FRESH_PRESSURE_S = _fresh_timeout("DEPTH")
FRESH_AHRS_S = _fresh_timeout("AHRS_QUAT", "AHRS_EULER", "AHRS_RATES")
FRESH_CTD_S = _fresh_timeout("CTD")
FRESH_LEAK_S = _fresh_timeout("LEAK")
FRESH_POWER_S = _fresh_timeout("POWER")
FRESH_BUOYANCY_S = _fresh_timeout("BUOYANCY_STATUS")
FRESH_MASS_S = _fresh_timeout("MASS_STATUS")


def mission_problem(mission: Mission | None, fs: FsParams) -> str:
    """Why ``mission`` is not flyable with these parameters ("" when it is); host side, allocates."""
    if mission is None:
        return "no mission loaded"
    for i, leg in enumerate(mission.legs):
        deepest = (
            leg.target_depth_m
            if isinstance(leg, ArgoLeg)
            else (leg.bottom_m if isinstance(leg, GlideLeg) else 0.0)
        )
        if deepest > fs.FS_DEPTH_MAX_M:
            return f"leg[{i}] goes to {deepest:g} m, deeper than FS_DEPTH_MAX_M {fs.FS_DEPTH_MAX_M:g} m"
    return ""


def mission_need_wh(mission: Mission | None, fs: FsParams) -> float:
    """The energy a mission needs before it may arm [Wh] (the battery rule in the module docstring)."""
    duration_s = mission.limits.max_duration_s if mission is not None else 0.0
    return fs.FS_BATT_MIN_WH + fs.FS_ARM_LOAD_W * duration_s / 3600.0


def _silent(t_s: float, t_rx: float, timeout_s: float) -> bool:
    return t_rx != t_rx or t_s - t_rx > timeout_s


class PreArm:
    """The fixed list of pre-arm checks (module docstring); :meth:`evaluate` allocates nothing."""

    __slots__ = ("mask", "values", "mission_reason", "need_wh", "load_w", "batt_min_v", "fault_bits")

    def __init__(self, mission: Mission | None, fs: FsParams) -> None:
        #: Failed checks of the last evaluation (bit i: CHECK_NAMES[i]).
        self.mask = 0
        #: Per check, the number its text quotes (a difference, a charge, ...).
        self.values = array("d", [math.nan]) * N_CHECKS
        self.mission_reason = ""
        self.need_wh = 0.0
        #: FS_ARM_LOAD_W in force [W] (the battery rule's mean load).
        self.load_w = 0.0
        self.batt_min_v = 0.0
        self.fault_bits = 0
        self.configure(mission, fs)

    def configure(self, mission: Mission | None, fs: FsParams) -> None:
        """Recompute what depends on the mission and the parameters (start-up, parameter change)."""
        self.mission_reason = mission_problem(mission, fs)
        self.need_wh = mission_need_wh(mission, fs)
        self.load_w = fs.FS_ARM_LOAD_W
        self.batt_min_v = fs.FS_BATT_MIN_V

    def evaluate(
        self,
        t_s: float,
        si: SensorInputs,
        latched_faults: int,
        key_set: bool,
        store_ok: bool,
        lat_deg: float,
        ctd_below_m: float = 0.0,
    ) -> int:
        """Run every check at ``t_s``; returns (and keeps in :attr:`mask`) the failed checks' bits.

        ``ctd_below_m`` is how far the CTD's pressure port sits below the pressure sensor's now [m]
        (``Estimator.ctd_below_m``): the depths compared are both the pressure sensor's.
        """
        m = 0
        v = self.values
        if _silent(t_s, si.t_pressure_s, FRESH_PRESSURE_S):
            m |= 1 << PA_PRESSURE_SILENT
        if _silent(t_s, si.t_ahrs_s, FRESH_AHRS_S):
            m |= 1 << PA_AHRS_SILENT
        if _silent(t_s, si.t_ctd_s, FRESH_CTD_S):
            m |= 1 << PA_CTD_SILENT
        if _silent(t_s, si.t_leak_s, FRESH_LEAK_S):
            m |= 1 << PA_LEAK_SILENT
        if _silent(t_s, si.t_power_s, FRESH_POWER_S):
            m |= 1 << PA_POWER_SILENT
        if _silent(t_s, si.t_buoyancy_s, FRESH_BUOYANCY_S):
            m |= 1 << PA_BUOYANCY_SILENT
        if _silent(t_s, si.t_mass_s, FRESH_MASS_S):
            m |= 1 << PA_MASS_SILENT
        if si.leak > 0.5:
            m |= 1 << PA_LEAK_WET
        # sensor agreement and plausibility only on sensors that are there (silence is its own failure)
        if not m & (1 << PA_PRESSURE_SILENT | 1 << PA_CTD_SILENT):
            diff = abs(
                depth_from_pressure_m(si.pressure_dbar, lat_deg)
                - (depth_from_pressure_m(si.ctd_pres_dbar, lat_deg) - ctd_below_m)
            )
            v[PA_DEPTH_DISAGREE] = diff
            if not diff <= DEPTH_AGREE_M:  # NaN fails
                m |= 1 << PA_DEPTH_DISAGREE
        if not m & (1 << PA_AHRS_SILENT):
            norm = math.sqrt(si.q0 * si.q0 + si.q1 * si.q1 + si.q2 * si.q2 + si.q3 * si.q3)
            rate = max(abs(si.p_rps), abs(si.q_rps), abs(si.r_rps))
            v[PA_AHRS_IMPLAUSIBLE] = norm
            euler_ok = (
                (si.roll_rad != si.roll_rad or math.isfinite(si.roll_rad))
                and (si.pitch_rad != si.pitch_rad or math.isfinite(si.pitch_rad))
                and (si.heading_rad != si.heading_rad or math.isfinite(si.heading_rad))
            )
            if not (abs(norm - 1.0) <= QUAT_NORM_TOL and rate <= MAX_RATE_RPS and euler_ok):
                m |= 1 << PA_AHRS_IMPLAUSIBLE
        if not m & (1 << PA_POWER_SILENT):
            v[PA_BATTERY_VOLTAGE] = si.batt_v
            v[PA_BATTERY_ENERGY] = si.batt_wh
            if not si.batt_v >= self.batt_min_v:
                m |= 1 << PA_BATTERY_VOLTAGE
            if not si.batt_wh >= self.need_wh:
                m |= 1 << PA_BATTERY_ENERGY
        if self.mission_reason:
            m |= 1 << PA_MISSION_INVALID
        if key_set and not store_ok:
            m |= 1 << PA_SIGNING_STORE
        blocking = latched_faults & BLOCKING_FAULT_BITS
        self.fault_bits = blocking
        if blocking:
            m |= 1 << PA_FAULT_LATCHED
        self.mask = m
        return m

    def failures(self) -> tuple[str, ...]:
        """The last evaluation's failed checks as short names with their numbers (host side, allocates)."""
        return describe(
            self.mask, self.values, self.mission_reason, self.need_wh, self.batt_min_v, self.fault_bits
        )


def describe(
    mask: int, values: array[float], mission_reason: str, need_wh: float, batt_min_v: float, fault_bits: int
) -> tuple[str, ...]:
    """Short names of the checks in ``mask``, with the numbers they quote."""
    out: list[str] = []
    for i in range(N_CHECKS):
        if not mask & (1 << i):
            continue
        x = values[i]
        if i == PA_DEPTH_DISAGREE:
            out.append(f"pressure and CTD depth disagree by {x:.1f} m")
        elif i == PA_AHRS_IMPLAUSIBLE:
            out.append(f"AHRS implausible (quaternion norm {x:.3f}, rates or angles out of range)")
        elif i == PA_BATTERY_VOLTAGE:
            out.append(f"battery {x:.1f} V below FS_BATT_MIN_V {batt_min_v:.1f} V")
        elif i == PA_BATTERY_ENERGY:
            out.append(f"battery {x:.0f} Wh below the mission's need {need_wh:.0f} Wh")
        elif i == PA_MISSION_INVALID:
            out.append(f"mission invalid: {mission_reason}")
        elif i == PA_FAULT_LATCHED:
            names = ", ".join(f.name or "?" for f in Fault if f & fault_bits)
            out.append(f"fault latched: {names}")
        else:
            out.append(CHECK_NAMES[i])
    return tuple(out)


def mask_names(mask: int) -> str:
    """The short names (no numbers) of the checks in ``mask``, comma-separated (event text)."""
    return ", ".join(CHECK_NAMES[i] for i in range(N_CHECKS) if mask & (1 << i)) or "none"

"""``FlightSoftware``: the pure core of the vehicle software, wired in one place.

Each control tick (10 Hz): estimator -> failsafes -> sequencer proposal -> mode table -> setpoint ->
controller -> rate limits and integration into actuator TARGETS (what the CAN node sends). Housekeeping (1
Hz): progress record in the onboard log, events drained into the log, telemetry snapshot. CTD group (0.5 Hz):
new CTD samples into the log. ``tick(t_s)`` reads :attr:`inputs` and writes :attr:`targets`; no I/O besides
the injected log file, no allocation per tick after start-up (events are numbers from a fixed table, text is
formatted by consumers).

Controllers are injected (``firmware_py.control.make_controller`` in the real build): ``glide`` runs in
TO_GLIDE, GLIDE_DOWN and GLIDE_UP, ``vertical`` in the Argo modes and TO_ARGO. In BOOT the targets hold the
feedback; in SURFACE, SAFE and ABORT the targets slew at the rate limits to the vertical, most buoyant
configuration (gamma = pi, r_mrx = 0, m_b = ACT_MB_MIN_KG), and ABORT also releases the drop weight.

Arming (docs/firmware.md, "Arming"): the core boots DISARMED. While disarmed the targets hold the actuators'
feedback (the CAN node sends them with ENABLE = 0 and never sends a release), the mode table refuses every
mode that moves an actuator and MISSION_START, and the failsafes detect and report but their ABORT is
refused. :meth:`FlightSoftware.command_arm` runs the pre-arm checks (:mod:`firmware_py.core.prearm`);
``arm_at_start="auto"`` arms as soon as they pass after the boot's surface decision.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import IO

from duv_native.slots import slot_names
from firmware_py.control.command_filter import ActuatorLagMonitor
from firmware_py.control.interface import (
    AttitudeController,
    BoundsBallast,
    LearnsBuoyancyOffset,
    ReportsBuoyancyOffset,
)
from firmware_py.control.model import ActuatorLimits
from firmware_py.control.types import ActuatorRates, NavState, Setpoint
from firmware_py.core.actuation import actuate
from firmware_py.core.estimator import BootDepthVote, Estimator
from firmware_py.core.event_drain import drain_events
from firmware_py.core.events import EventId, EventRing
from firmware_py.core.failsafes import ABORT_FAULT_BITS, FailsafeAction, FailsafeInputs, Failsafes, Geofence
from firmware_py.core.inputs import ActuatorTargets, SensorInputs
from firmware_py.core.mission import LEG_KIND_CODE, Mission, mission_id_of, mission_to_items
from firmware_py.core.modes import ARMED_MODES, Action, ModeEvent, ModeMachine
from firmware_py.core.onboard_log import OnboardLog, Progress
from firmware_py.core.params import (
    ActParams,
    EstParams,
    FsParams,
    LogParams,
    MisParams,
    ParamStore,
    SchedParams,
)
from firmware_py.core.prearm import PreArm
from firmware_py.core.results import CommandResult
from firmware_py.core.scheduler import RateGroup, Scheduler
from firmware_py.core.sequencer import ARGO_MODES, GLIDE_MODES, Sequencer
from protocol.enums import DuvMode

M = DuvMode


class HousekeepingSnapshot:
    """Snapshot refreshed by the housekeeping group (MAVLink and CAN heartbeats read it)."""

    __slots__ = (
        "t_s",
        "mode",
        "leg_index",
        "yo_count",
        "mission_elapsed_s",
        "faults_active",
        "faults_latched",
        "depth_m",
        "speed_mps",
        "lat_deg",
        "lon_deg",
        "ctl_runs",
        "ctl_overruns",
        "ctl_slips",
        "ctl_max_exec_us",
        "ctl_max_jitter_us",
        "log_records",
        "log_errors",
        "events_total",
        "events_dropped",
        "current_n_mps",
        "current_e_mps",
        "nav_gps_rejected",
        "nav_current_refused",
        "nav_eta_s",
        "nav_progress_mps",
        "armed",
    )

    t_s: float
    mode: int
    leg_index: int
    yo_count: int
    mission_elapsed_s: float
    faults_active: int
    faults_latched: int
    depth_m: float
    speed_mps: float
    lat_deg: float
    lon_deg: float
    ctl_runs: int
    ctl_overruns: int
    ctl_slips: int
    ctl_max_exec_us: float
    ctl_max_jitter_us: int
    log_records: int
    log_errors: int
    events_total: int
    events_dropped: int
    current_n_mps: float  # depth-averaged current estimate (firmware_py/core/current_estimate.py)
    current_e_mps: float
    nav_gps_rejected: int  # GPS fixes refused (firmware_py/core/estimator.py, "GPS plausibility")
    nav_current_refused: int  # current estimates refused as implausibly fast
    nav_eta_s: float  # waypoint leg: time of arrival from now [s] (NaN: no waypoint, or unreachable)
    nav_progress_mps: float  # ... best speed made good toward it [m/s] (firmware_py/core/navigation.py)
    armed: bool  # FlightSoftware.armed (MAVLink HEARTBEAT's MAV_MODE_FLAG_SAFETY_ARMED)

    def __init__(self) -> None:
        for name in slot_names(HousekeepingSnapshot):
            if name != "armed":  # compiled, a bool slot rejects 0 (docs/architecture.md)
                setattr(self, name, 0)
        self.armed = False
        self.mission_elapsed_s = math.nan
        self.nav_eta_s = math.nan
        self.nav_progress_mps = math.nan
        self.lat_deg = math.nan
        self.lon_deg = math.nan


class FlightSoftware:
    """The firmware core; see the module docstring for the per-tick chain."""

    def __init__(
        self,
        mission: Mission | None,
        glide: AttitudeController,
        vertical: AttitudeController,
        params: ParamStore | None = None,
        log_file: IO[bytes] | None = None,
        log_sync: Callable[[], None] | None = None,
        auto_start: bool = True,
        event_capacity: int = 128,
        t_start_s: float = 0.0,
        perf_counter_ns: Callable[[], int] | None = None,
        arm_at_start: str | None = None,
    ) -> None:
        self.params = params if params is not None else ParamStore()
        self.mission = mission
        self.inputs = SensorInputs()
        self.targets = ActuatorTargets()
        self.rates = ActuatorRates()
        self.setpoint = Setpoint()
        self.telemetry = HousekeepingSnapshot()
        self.events = EventRing(event_capacity)
        self.glide = glide
        self.vertical = vertical
        self._ballast_bound: BoundsBallast | None = None  # the active law, when it can hold its ballast back
        self.auto_start = auto_start
        self._start_tried = False
        p = self.params
        self.sched_prm = p.section(SchedParams)
        self.act = p.section(ActParams)
        self.estimator = Estimator(p.section(EstParams))
        fs_prm = p.section(FsParams)
        # the CTD's pressure takes the depth over when PRESSURE_TIMEOUT's condition holds (same timeout)
        self.estimator.set_timeouts(fs_prm.FS_SENS_TO_S, fs_prm.FS_CTD_TO_S)
        self._depth_source_seen = self.estimator.depth_source  # DEPTH_SOURCE on each change
        # the boot decides "at the surface" from several samples and the CTD; fixes wait for that decision
        self.boot_vote = BootDepthVote()
        self._boot_depth_told = False  # BOOT_DEPTH once: a BOOT that cannot leave (disarmed) votes every tick
        self.estimator.gps_hold = True
        self._gps_rejected_seen = 0
        # GPS_REJECTED once per run of refusals: the reason last reported (0: none since the run ended) and
        # the fixes used so far. A run ends when a fix is used, the mode changes or the vehicle (dis)arms; a
        # disarmed BOOT that voted "submerged" refused its 1 Hz fixes with a WARNING every second, for ever
        self._gps_reject_told = 0
        self._gps_accepted_seen = 0
        self._gps_reacquired_seen = 0
        self._current_refused_seen = 0
        # in-flight lag check (issue 30): the leads assume ACT_*_TAU_S; a slower actuator warns once
        a = self.act
        # (a steady glide moves the masses at a few % of their rate limits: the fit needs ~5 rate_max^2 s)
        self.lag_rmx = ActuatorLagMonitor(
            a.ACT_RMX_TAU_S, a.ACT_RMX_RATE, 2e-5, 0.5, 600.0, 5.0 * a.ACT_RMX_RATE**2
        )
        self.lag_gam = ActuatorLagMonitor(
            a.ACT_GAM_TAU_S, a.ACT_GAM_RATE, 1e-3, 0.5, 600.0, 5.0 * a.ACT_GAM_RATE**2
        )
        self._lag_warned = 0  # bit 0: the moving mass reported, bit 1: the eccentric mass
        self.failsafes = Failsafes(p.section(FsParams), self.act, self.events, t_start_s)
        self.fs_ctx = FailsafeInputs()
        # the geofence (MAVLink FENCE items, loaded by set_fence): checked each control tick when it has zones
        self.geofence = Geofence()
        self.fence_breaches = 0
        if mission is not None:
            self.fs_ctx.max_depth_m = mission.limits.max_depth_m
            self.fs_ctx.max_duration_s = mission.limits.max_duration_s
        self.sequencer = Sequencer(mission, p.section(MisParams))
        self.sequencer.configure_vehicle(self.act.ACT_MB_RATE, p.section(EstParams).EST_KD0)
        self.modes = ModeMachine(self.events, self._on_transition)
        self.modes.ctx.mission_loaded = mission is not None
        # arming: boots disarmed; "auto" (the caller's, else the mission's [arming] at_start, else auto)
        # arms once the pre-arm checks pass, "operator" waits for command_arm
        policy = arm_at_start
        if policy is None:
            policy = mission.arm_at_start if mission is not None and mission.arm_at_start else "auto"
        if policy not in ARM_POLICIES:
            raise ValueError(f"arm_at_start must be one of {', '.join(ARM_POLICIES)} (got {policy!r})")
        self.arm_at_start = policy
        self._armed = False
        self.modes.ctx.armed = False
        self._auto_arm_pending = policy == "auto"
        self._arm_refused_mask = -1  # the failure set last reported by ARM_REFUSED (once per distinct set)
        self._key_set = False
        self._store_ok = True
        self.prearm = PreArm(mission, p.section(FsParams))
        self._now = t_start_s
        self._dt_s = self.sched_prm.SCH_CTL_PER_S
        self._active_ctl: AttitudeController | None = None
        self._fault_handled = 0  # latched bits whose SURFACE action has been dispatched
        self._abort_handled = (
            0  # latched ABORT-class bits whose ABORT has been dispatched (no re-abort per tick)
        )
        self._targets_init = False
        self._staged_pending = False
        self.log: OnboardLog | None = None
        self._log_cursor = 0
        self._last_ctd_t = math.nan
        log_prm = p.section(LogParams)
        self._log_ctd = bool(log_prm.LOG_CTD)
        if log_file is not None:
            if log_sync is None:
                self.log = OnboardLog(log_file, self.events, fsync_interval_s=log_prm.LOG_FSYNC_S)
            else:
                self.log = OnboardLog(
                    log_file, self.events, sync=log_sync, fsync_interval_s=log_prm.LOG_FSYNC_S
                )
            self.log.boot(t_start_s, 0)
        self.scheduler = Scheduler(perf_counter_ns)  # None: the wall clock (real time only)
        sp = self.sched_prm
        self.ctl_group = self.scheduler.add("control", sp.SCH_CTL_PER_S, self._control, t_start_s)
        self.hk_group = self.scheduler.add("housekeeping", sp.SCH_HK_PER_S, self._housekeeping, t_start_s)
        self.ctd_group = self.scheduler.add("ctd", sp.SCH_CTD_PER_S, self._ctd, t_start_s)
        self.events.push(t_start_s, EventId.BOOTED, 0.0, 0.0)
        # re-tasking (firmware_py/mavlink/mission_protocol.py): the mission flying, its opaque id, and an
        # accepted upload waiting for the next surfacing (docs/missions.md, "Mission protocol and re-tasking")
        self.mission_id = 0 if mission is None else mission_id_of(mission_to_items(mission))
        self.staged_mission: Mission | None = None
        self.staged_mission_id = 0
        self.missions_swapped = 0

    # ------------------------------------------------------------------ public API
    @property
    def mode(self) -> DuvMode:
        """The current mode."""
        return self.modes.mode

    @property
    def nav(self) -> NavState:
        """The estimator's navigation state."""
        return self.estimator.nav

    @property
    def armed(self) -> bool:
        """True while armed: actuators enabled, the drop weight and the mission allowed."""
        return self._armed

    def prearm_failures(self) -> tuple[str, ...]:
        """The pre-arm checks failing now, as short names ("CTD silent"; host side, allocates)."""
        self._evaluate_prearm(self._now)
        return self.prearm.failures()

    def set_link_security(self, key_set: bool, store_ok: bool) -> None:
        """The ground link's signing state: with a key set, arming needs its signing store (``store_ok``)."""
        self._key_set = key_set
        self._store_ok = store_ok

    def command_arm(self, t_s: float, force: bool = False) -> CommandResult:
        """Operator (MAV_CMD_COMPONENT_ARM_DISARM, param1 = 1): arm if every pre-arm check passes.

        DENIED, with an ARM_REFUSED event, when one fails; :meth:`prearm_failures` names them. ``force``
        (MAVLink's 21196 magic) arms despite failed checks, as PX4's force-arm does: the operator's deliberate
        choice on a bench; the ARMED event records which checks it bypassed. Already armed: ACCEPTED.
        """
        if self._armed:
            return CommandResult.ACCEPTED
        mask = self._evaluate_prearm(t_s)
        if mask and not force:
            self.events.push(t_s, EventId.ARM_REFUSED, float(mask), float(_popcount(mask)))
            self._arm_refused_mask = mask
            return CommandResult.DENIED
        self._arm(t_s, force and mask != 0, mask)
        return CommandResult.ACCEPTED

    def command_disarm(self, t_s: float, force: bool = False) -> CommandResult:
        """Operator (MAV_CMD_COMPONENT_ARM_DISARM, param1 = 0): disarm.

        Without ``force`` allowed in BOOT, SAFE and SURFACE with no mission running; refused (DENIED) while
        submerged, in ABORT or at the surface between the legs of a running mission. ``force`` (21196)
        always disarms, in any mode: the actuators stop at once (ENABLE = 0) wherever the vehicle is.
        Already disarmed: ACCEPTED. A disarm also cancels a pending automatic arm.
        """
        if not self._armed:
            self._auto_arm_pending = False
            return CommandResult.ACCEPTED
        mode = self.modes.mode
        seq = self.sequencer
        running = seq.started and not seq.done
        if not force and (mode in ARMED_MODES or (mode is M.SURFACE and running)):
            self.events.push(t_s, EventId.REQUEST_REJECTED, float(mode), float(_DISARM_REJECT))
            return CommandResult.DENIED
        self._armed = False
        self.modes.ctx.armed = False
        self.telemetry.armed = False
        self._auto_arm_pending = False
        self._gps_reject_told = 0  # a new run of GPS refusals: the next one is reported
        self.events.push(t_s, EventId.DISARMED, 1.0 if force else 0.0, float(mode))
        return CommandResult.ACCEPTED

    def _arm(self, t_s: float, forced: bool, mask: int) -> None:
        self._armed = True
        self.modes.ctx.armed = True
        self.telemetry.armed = True
        self._auto_arm_pending = False
        self._arm_refused_mask = -1
        self._gps_reject_told = 0  # a new run of GPS refusals: the next one is reported
        # a fault latched while disarmed was reported, not acted on; arming (checks passed, or forced)
        # takes the vehicle as it is now
        self._abort_handled = self.failsafes.latched & ABORT_FAULT_BITS
        self._fault_handled = self.failsafes.latched
        self.events.push(t_s, EventId.ARMED, 1.0 if forced else 0.0, float(mask if forced else 0))

    def _evaluate_prearm(self, t_s: float) -> int:
        fs = self.failsafes
        est = self.estimator
        lat = est.prm.EST_LAT_DEG
        return self.prearm.evaluate(
            t_s, self.inputs, fs.latched, self._key_set, self._store_ok, lat, est.ctd_below_m()
        )

    def _try_auto_arm(self, t_s: float) -> None:
        """``arm_at_start = "auto"``: arm when the checks pass; report each distinct failure set once."""
        mask = self._evaluate_prearm(t_s)
        if mask == 0:
            self._arm(t_s, False, 0)
        elif mask != self._arm_refused_mask:
            self._arm_refused_mask = mask
            self.events.push(t_s, EventId.ARM_REFUSED, float(mask), float(_popcount(mask)))

    def stage_mission(self, t_s: float, mission: Mission | None, mission_id: int) -> bool:
        """Hand over a validated mission (None: clear); True when it flies at once, False when staged.

        Disarmed it replaces the mission at once; armed it waits for the next surfacing (SURFACE or SAFE,
        checked every control tick) so that what flies changes only between legs at the surface, never
        half-way. A later upload replaces a staged one.
        """
        self.staged_mission = mission
        self.staged_mission_id = mission_id
        self._staged_pending = True
        if not self._armed:
            self._swap_staged(t_s)
            return True
        return False

    def _swap_staged(self, t_s: float) -> None:
        mission = self.staged_mission
        seq_old = self.sequencer
        was_running = seq_old.started and not seq_old.done
        self.mission = mission
        if mission is not None:
            self.fs_ctx.max_depth_m = mission.limits.max_depth_m
            self.fs_ctx.max_duration_s = mission.limits.max_duration_s
        p = self.params
        seq = Sequencer(mission, p.section(MisParams))
        seq.configure_vehicle(self.act.ACT_MB_RATE, p.section(EstParams).EST_KD0)
        seq.coast_k_bottom = seq_old.coast_k_bottom  # what the hull taught the old one still holds
        seq.coast_k_top = seq_old.coast_k_top
        seq.nav_cur_n = seq_old.nav_cur_n
        seq.nav_cur_e = seq_old.nav_cur_e
        self.sequencer = seq
        self.prearm.configure(mission, p.section(FsParams))
        self.modes.ctx.mission_loaded = mission is not None
        self.mission_id = self.staged_mission_id
        self.staged_mission = None
        self.staged_mission_id = 0
        self._staged_pending = False
        self.missions_swapped += 1
        seq.entered(t_s, self.modes.mode)
        if mission is not None and self._armed and self.modes.mode is M.SURFACE and was_running:
            self._start_tried = True
            self.command_start_mission(t_s)  # the new plan from its first leg, its clock from now
        elif mission is not None:
            self._start_tried = False  # armed later (or now in SURFACE): auto-start as at boot

    def command_set_current_leg(self, t_s: float, leg: int) -> bool:
        """MISSION_SET_CURRENT: fly leg ``leg`` next (at the surface between the legs of a running mission
        (elsewhere a jump would cut a leg half-way). True when accepted."""
        seq = self.sequencer
        if not (self.modes.mode is M.SURFACE and seq.started and not seq.done and 0 <= leg < seq.n_legs):
            return False
        self._refresh_ctx()
        if leg == 0:
            seq.flags = 0  # from the top: the plan's first leg and its clock restart
            return self.command_start_mission(t_s) is CommandResult.ACCEPTED
        seq.leg_index = leg - 1  # LEG_DONE's NEXT_LEG advances to ``leg``
        return (
            self.modes.dispatch(t_s, ModeEvent.LEG_DONE, seq.entry_mode(leg, M.SURFACE))
            is CommandResult.ACCEPTED
        )

    def tick(self, t_s: float) -> int:
        """Run every rate group due at ``t_s`` (lockstep time or a monotonic clock); returns how many ran."""
        return self.scheduler.run_due(t_s)

    def command_start_mission(self, t_s: float) -> CommandResult:
        """Operator (or auto-start): start the loaded mission from SURFACE."""
        self._refresh_ctx()
        return self.modes.dispatch(
            t_s, ModeEvent.MISSION_START, self.sequencer.entry_mode(0, self.modes.mode)
        )

    def command_set_mode(self, t_s: float, mode: int) -> CommandResult:
        """Operator mode request (MAVLink DO_SET_MODE); the table decides."""
        self._refresh_ctx()
        if mode == M.ABORT:
            return self.modes.dispatch(t_s, ModeEvent.ABORT)
        return self.modes.dispatch(t_s, ModeEvent.SET_MODE, mode)

    def command_abort(self, t_s: float) -> CommandResult:
        """Operator abort (always accepted)."""
        return self.modes.dispatch(t_s, ModeEvent.ABORT)

    def command_clear_faults(self, t_s: float, bits: int) -> CommandResult:
        """Operator: un-latch fault bits."""
        self.failsafes.clear(t_s, bits)
        self._fault_handled &= self.failsafes.latched
        self._abort_handled &= self.failsafes.latched
        return CommandResult.ACCEPTED

    def set_param(self, t_s: float, name: str, value: object) -> CommandResult:
        """Validated parameter set (MAVLink PARAM_SET), handed at once to the component that uses it.

        A reboot-required parameter (``ParamDef.reboot``) is refused with DENIED even when its value is valid:
        it is read at start-up only and nothing here stores it for the next boot, so accepting it would report
        a value that is not in force (the rate groups used to keep their periods while PARAM_VALUE echoed the
        new one). The store keeps the value in force; the caller says why (STATUSTEXT).
        """
        d = self.params.defs.get(name)
        if d is not None and d.reboot:
            checked = d.check(value)
            return CommandResult.DENIED if checked is CommandResult.ACCEPTED else checked
        result = self.params.set(name, value)
        if result is CommandResult.ACCEPTED:
            p = self.params
            self.act = p.section(ActParams)
            self.estimator.configure(p.section(EstParams))
            fs_prm = p.section(FsParams)
            self.estimator.set_timeouts(fs_prm.FS_SENS_TO_S, fs_prm.FS_CTD_TO_S)
            self.failsafes.configure(fs_prm, self.act)
            self.prearm.configure(self.mission, p.section(FsParams))
            self.sequencer.prm = p.section(MisParams)
            self.sequencer.configure_vehicle(self.act.ACT_MB_RATE, p.section(EstParams).EST_KD0)
            self.sched_prm = sp = p.section(SchedParams)
            _set_period(self.hk_group, sp.SCH_HK_PER_S, t_s)
            _set_period(self.ctd_group, sp.SCH_CTD_PER_S, t_s)
            log_prm = p.section(LogParams)
            self._log_ctd = bool(log_prm.LOG_CTD)
            if self.log is not None:
                self.log.fsync_interval_s = log_prm.LOG_FSYNC_S
            self.events.push(t_s, EventId.PARAM_SET, float(p.index[name]), float(p.get(name)))
        return result

    def resume(self, t_s: float, progress: Progress) -> CommandResult:
        """Restart from the onboard log's last progress record (leg, yo count, mission time, mode).

        Call it before the first tick (in BOOT); in any other mode the request is rejected.
        """
        if self.modes.mode is not M.BOOT:
            return self.modes.dispatch(t_s, ModeEvent.RESUME, progress.mode)
        self._now = t_s
        seq = self.sequencer
        seq.restore(
            t_s,
            progress.t_s,
            progress.mission_elapsed_s,
            progress.leg_index,
            progress.yo_count,
            progress.leg_elapsed_s,
            progress.flags,
        )
        result = self.modes.dispatch(t_s, ModeEvent.RESUME, progress.mode)
        if result is CommandResult.ACCEPTED:
            self._start_tried = True
            self.events.push(t_s, EventId.RESUMED, float(progress.leg_index), progress.mission_elapsed_s)
        return result

    # ------------------------------------------------------------------ transitions
    def _on_transition(self, action: Action, src: DuvMode, dst: DuvMode) -> None:
        t = self._now
        if dst is not src:
            self._gps_reject_told = 0  # a new run of GPS refusals: the next one is reported
        seq = self.sequencer
        if action is Action.BEGIN_MISSION:
            seq.begin_mission(t)
            self._leg_started(t)
        elif action is Action.NEXT_LEG:
            self.events.push(t, EventId.LEG_DONE, float(seq.leg_index), 0.0)
            seq.next_leg(t)
            if seq.leg_index < seq.n_legs:
                self._leg_started(t)
        elif action is Action.INFLECT:
            seq.inflect(t, dst)
            self.events.push(t, EventId.INFLECTION, float(seq.yo_count), self.estimator.nav.depth_m)
        elif action is Action.SURFACE_ARRIVE:
            seq.surfaced(t)
        elif action is Action.RECOVER:
            seq.recover(t)  # a fault: the mission is abandoned, it ends in SAFE
        elif action is Action.OPERATOR and dst is M.ARGO_ASCENT:
            seq.recall(
                t
            )  # the operator calling the vehicle up: abandoned, it ends in SURFACE (docs/firmware.md)
        elif action is Action.DROP_WEIGHT:
            seq.recover(t)
            self.targets.release_drop_weight = True
            self.events.push(t, EventId.DROP_WEIGHT, 0.0, 0.0)
        elif action is Action.FINISH and seq.started and not seq.done:
            seq.finish(t)
            self.events.push(t, EventId.MISSION_DONE, float(seq.leg_index), 0.0)
        seq.entered(t, dst)
        self._select_controller(dst)

    def _leg_started(self, t: float) -> None:
        seq = self.sequencer
        leg = seq.leg()
        if leg is not None:
            self.events.push(t, EventId.LEG_STARTED, float(seq.leg_index), float(LEG_KIND_CODE[leg.kind]))

    def _select_controller(self, mode: DuvMode) -> None:
        if mode in GLIDE_MODES:
            ctl: AttitudeController | None = self.glide
        elif mode in ARGO_MODES:
            ctl = self.vertical
        else:
            ctl = None
        if ctl is not None and ctl is not self._active_ctl:
            prev = self._active_ctl
            # Argo -> glide: the glide law starts from the buoyancy offset the Argo law has learnt (the
            # hull's, not the leg's), instead of learning it again through the first minutes of the glide
            if (
                prev is self.vertical
                and ctl is self.glide
                and isinstance(prev, ReportsBuoyancyOffset)
                and isinstance(ctl, LearnsBuoyancyOffset)
            ):
                ctl.adopt_buoyancy_offset(prev.buoyancy_offset_kg)
            ctl.reset(self.estimator.nav, self.rates)  # bumpless: start from the rates being applied
            self._ballast_bound = ctl if isinstance(ctl, BoundsBallast) else None
        elif ctl is None:
            self._ballast_bound = None
        self._active_ctl = ctl

    def _refresh_ctx(self) -> None:
        si = self.inputs
        ctx = self.modes.ctx
        ctx.at_surface = self.estimator.at_surface
        ctx.sensors_ok = si.t_pressure_s == si.t_pressure_s and si.t_ahrs_s == si.t_ahrs_s
        ctx.mission_done = self.sequencer.done
        ctx.inhibit_start = self.failsafes.action >= FailsafeAction.SURFACE
        ctx.armed = self._armed

    # ------------------------------------------------------------------ rate groups
    def _control(self, t_s: float) -> None:
        self._now = t_s
        cur = self.estimator.current
        n_updates = cur.updates
        nav = self.estimator.update(t_s, self.inputs)
        if cur.updates != n_updates:
            self.events.push(t_s, EventId.CURRENT_ESTIMATE, cur.north_mps, cur.east_mps)
        self._nav_events(t_s)
        self._refresh_ctx()
        modes = self.modes
        seq = self.sequencer
        # failsafes first: ABORT wins over everything, then "to the surface"
        fctx = self.fs_ctx
        mode = modes.mode
        fctx.glide_mode = mode is M.GLIDE_DOWN or mode is M.GLIDE_UP
        fctx.at_surface = self.estimator.at_surface
        fctx.mission_elapsed_s = seq.elapsed(t_s) if seq.started and not seq.done else math.nan
        bb = self._ballast_bound
        fctx.mb_held = bb is not None and bb.engine_bound  # the active law's (None while none flies)
        latched = self.failsafes.update(t_s, self.inputs, nav, self.targets, fctx)
        action = self.failsafes.action
        # Edge-triggered: a latched ABORT fault aborts once. Re-aborting every tick while the fault stays
        # latched made ABORT -> SAFE (at the surface) -> ABORT flap every tick for the rest of the run.
        new_abort = latched & ABORT_FAULT_BITS & ~self._abort_handled
        if new_abort:
            self._abort_handled |= new_abort
            if mode is not M.ABORT:
                modes.dispatch(t_s, ModeEvent.ABORT)
        elif action is FailsafeAction.SURFACE and latched & ~self._fault_handled:
            self._fault_handled = latched
            modes.dispatch(t_s, ModeEvent.FAULT)
        mode = modes.mode
        if self._staged_pending and (not self._armed or mode is M.SURFACE or mode is M.SAFE):
            self._swap_staged(t_s)  # at the surface between legs (or disarmed): never half-way
            mode = modes.mode
            seq = self.sequencer
        if self._auto_arm_pending and mode is not M.BOOT:
            self._try_auto_arm(t_s)  # resumed from the log, or a check failed at boot: arms once they pass
        if mode is M.BOOT:
            verdict = self._boot_vote(t_s)
            if modes.ctx.sensors_ok and verdict >= 0:
                if self._auto_arm_pending:  # after the boot's surface decision, never before
                    self._try_auto_arm(t_s)
                boot_to = M.SURFACE if verdict == 1 else M.ARGO_ASCENT
                if boot_to is M.ARGO_ASCENT and self._armed:  # no resume point: abandon the mission,
                    self.sequencer.recover(t_s)  # come up, stay SAFE (disarmed: refused, stays in BOOT)
                    self._start_tried = True
                modes.dispatch(t_s, ModeEvent.BOOT_DONE, boot_to)
        elif (
            mode is M.SURFACE
            and self.auto_start
            and self._armed
            and not self._start_tried
            and self.mission is not None
        ):
            self._start_tried = True
            self.command_start_mission(t_s)
        elif mode is M.ABORT:
            if self.estimator.at_surface:
                modes.dispatch(t_s, ModeEvent.SURFACED)
        else:
            seq.update(t_s, mode, nav)
            if seq.event >= 0:
                modes.dispatch(t_s, ModeEvent(seq.event), seq.target)
        mode = modes.mode
        if mode is not M.BOOT:
            est = self.estimator
            est.gps_hold = False  # left BOOT by any path (vote, resume, fault)
            est.surface_by_vote = False  # ... and the depth filter owns the surface flag again
        self._waypoint(nav)
        if self.geofence.n_zones:
            self._check_fence(t_s)
            mode = modes.mode
        seq.setpoint(t_s, mode, nav, self.setpoint)
        if mode is M.GLIDE_DOWN or mode is M.GLIDE_UP:
            self._check_lag(t_s, nav)  # before _actuate: the targets the actuators chased this tick
        self._actuate(mode, nav)

    def _check_lag(self, t_s: float, nav: NavState) -> None:
        """Feed the lag monitors; ACT_LAG_* once when a measured lag exceeds its ACT_*_TAU_S by the margin."""
        tg = self.targets
        dt = self._dt_s
        m = self.lag_rmx
        m.step(tg.r_mrx_m, nav.r_mrx_m, dt)
        if m.exceeded and not self._lag_warned & 1:
            self._lag_warned |= 1
            self.events.push(t_s, EventId.ACT_LAG_RMX, m.tau_s, self.act.ACT_RMX_TAU_S)
        m = self.lag_gam
        m.step(tg.gamma_rad, nav.gamma_rad, dt)
        if m.exceeded and not self._lag_warned & 2:
            self._lag_warned |= 2
            self.events.push(t_s, EventId.ACT_LAG_GAM, m.tau_s, self.act.ACT_GAM_TAU_S)

    def set_fence(
        self, kinds: list[int], counts: list[int], radii: list[float], lats: list[float], lons: list[float]
    ) -> None:
        """Replace the geofence (empty lists: none); see :meth:`firmware_py.core.failsafes.Geofence.load`."""
        self.geofence.load(kinds, counts, radii, lats, lons)

    def _check_fence(self, t_s: float) -> None:
        """The geofence failsafe: on leaving the allowed area an event (with how far outside), and with the
        mission's fence action "surface" the operator's ascent (the mission ends in SURFACE, waiting for
        orders; docs/firmware.md, "Geofence"). Once per excursion; back inside is an event too."""
        gf = self.geofence
        was = gf.breached
        est = self.estimator
        out = gf.check(est.lat_deg, est.lon_deg)
        if out == was:
            return
        if not out:
            self.events.push(t_s, EventId.GEOFENCE_INSIDE, float(gf.checks), 0.0)
            return
        self.fence_breaches += 1
        m = self.mission
        act = 0 if m is None else m.limits.fence_action_code
        self.events.push(t_s, EventId.GEOFENCE_BREACH, gf.outside_m, float(act))
        seq = self.sequencer
        if act != 0 or not self._armed or not seq.started or seq.done:
            return
        mode = self.modes.mode
        if mode is M.SURFACE or mode is M.ARGO_ASCENT:
            seq.recall(t_s)  # already up, or coming up: the mission ends at the surface, in SURFACE
        elif mode is not M.ABORT and mode is not M.SAFE:
            self.command_set_mode(t_s, int(M.ARGO_ASCENT))

    def _boot_vote(self, t_s: float) -> int:
        """BOOT: the surface vote (-1 undecided); when decided, the depth filter starts from its median."""
        est = self.estimator
        prm = est.prm
        vote = self.boot_vote
        verdict = vote.update(t_s, self.inputs, prm.EST_LAT_DEG, prm.EST_SURF_M + 0.5, est.ctd_below_m())
        if verdict >= 0 and self.modes.ctx.sensors_ok:
            est.settle_depth(vote.depth_m, verdict == 1)
            self.modes.ctx.at_surface = est.at_surface
            if not self._boot_depth_told:
                self._boot_depth_told = True
                self.events.push(t_s, EventId.BOOT_DEPTH, vote.depth_m, vote.ctd_depth_m)
        return verdict

    def _nav_events(self, t_s: float) -> None:
        """Events for a change of the depth's source (DEPTH_SOURCE: the CTD while the pressure sensor is
        stale, and back), refused GPS fixes (the first of each run, see below), re-acquisitions and refused
        current estimates.

        A run of GPS refusals is reported by its first refusal, and again when the reason changes; it ends
        when a fix is used, the mode changes or the vehicle arms or disarms, so the next refusal is reported
        as well. Each refusal is still counted (``Estimator.gps_rejected``, the telemetry's
        ``nav_gps_rejected``). A vehicle that believes itself submerged while its receiver has a fix (a boot
        vote of "submerged" at the surface, disarmed: it never leaves BOOT) refused a fix every second, and
        each refusal was a WARNING in the log and on STATUSTEXT."""
        est = self.estimator
        ev = self.events
        if est.depth_source != self._depth_source_seen:
            self._depth_source_seen = est.depth_source
            ev.push(t_s, EventId.DEPTH_SOURCE, float(est.depth_source), est.nav.depth_m)
        if est.gps_accepted != self._gps_accepted_seen:
            self._gps_accepted_seen = est.gps_accepted
            self._gps_reject_told = 0  # a fix was used: the run of refusals ended
        if est.gps_rejected != self._gps_rejected_seen:
            self._gps_rejected_seen = est.gps_rejected
            reason = est.gps_reject_reason
            if reason != self._gps_reject_told:
                self._gps_reject_told = reason
                ev.push(t_s, EventId.GPS_REJECTED, float(reason), est.gps_reject_jump_m)
        if est.gps_reacquired != self._gps_reacquired_seen:
            self._gps_reacquired_seen = est.gps_reacquired
            ev.push(t_s, EventId.GPS_REACQUIRED, float(est.gps_rejected), est.gps_reject_jump_m)
        cur = est.current
        if cur.refused != self._current_refused_seen:
            self._current_refused_seen = cur.refused
            ev.push(t_s, EventId.CURRENT_REFUSED, cur.refused_n_mps, cur.refused_e_mps)

    def _waypoint(self, nav: NavState) -> None:
        # the sequencer's navigation (firmware_py/core/navigation.py): crab, glide search, ETA, reachability
        est = self.estimator
        cur = est.current
        self.sequencer.navigate(
            self._now, est.lat_deg, est.lon_deg, cur.north_mps, cur.east_mps, est.horiz_speed_mps, self.events
        )

    def _actuate(self, mode: DuvMode, nav: NavState) -> None:
        # the actuator law (firmware_py/core/actuation.py) over the core's preallocated targets and rates
        self._targets_init = actuate(
            self.targets,
            self.rates,
            self.act,
            self._dt_s,
            self.inputs,
            nav,
            self.setpoint,
            self._active_ctl,
            mode,
            self._armed,
            self._targets_init,
        )

    def _housekeeping(self, t_s: float) -> None:
        seq = self.sequencer
        log = self.log
        ev = self.events
        if log is not None:
            self._log_cursor = drain_events(ev, log, self._log_cursor)
            if seq.started:
                log.progress(
                    t_s,
                    seq.elapsed(t_s),
                    seq.leg_index,
                    seq.yo_count,
                    int(self.modes.mode),
                    t_s - seq.leg_t0_s,
                    seq.flags,
                )
        tm = self.telemetry
        g = self.ctl_group
        est = self.estimator
        tm.t_s = t_s
        tm.mode = int(self.modes.mode)
        tm.leg_index = seq.leg_index
        tm.yo_count = seq.yo_count
        tm.mission_elapsed_s = seq.elapsed(t_s)
        tm.faults_active = self.failsafes.active
        tm.faults_latched = self.failsafes.latched
        tm.depth_m = est.nav.depth_m
        tm.speed_mps = est.speed_mps
        tm.lat_deg = est.lat_deg
        tm.lon_deg = est.lon_deg
        if g.overruns > tm.ctl_overruns:
            ev.push(t_s, EventId.SCHED_OVERRUN, 0.0, g.max_exec_us)
        tm.ctl_runs = g.runs
        tm.ctl_overruns = g.overruns
        tm.ctl_slips = g.slips
        tm.ctl_max_exec_us = g.max_exec_us
        tm.ctl_max_jitter_us = g.max_jitter_us
        if log is not None:
            tm.log_records = log.records
            tm.log_errors = log.errors
        tm.events_total = ev.total
        tm.events_dropped = ev.dropped
        tm.current_n_mps = est.current.north_mps
        tm.current_e_mps = est.current.east_mps
        tm.nav_gps_rejected = est.gps_rejected
        tm.nav_current_refused = est.current.refused
        nv = self.sequencer.navigator
        tm.nav_eta_s = nv.eta_s
        tm.nav_progress_mps = nv.progress_mps
        tm.armed = self._armed

    def _ctd(self, t_s: float) -> None:
        si = self.inputs
        t = si.t_ctd_s
        if self.log is None or not self._log_ctd or t != t or t == self._last_ctd_t:
            return
        self._last_ctd_t = t
        self.log.ctd(t, si.ctd_cond_s_m, si.ctd_temp_c, si.ctd_pres_dbar, self.estimator.nav.depth_m)


#: ``arm_at_start`` values: arm once the pre-arm checks pass, or wait for the operator's command_arm.
ARM_POLICIES: tuple[str, ...] = ("auto", "operator")
# REQUEST_REJECTED's a1 for a refused disarm: "event" 99 (no mode event; events.py names it), DENIED
_DISARM_REJECT = 99 * 100 + int(CommandResult.DENIED)


def _popcount(x: int) -> int:
    n = 0
    while x:
        x &= x - 1
        n += 1
    return n


def _set_period(group: RateGroup, period_s: float, t_s: float) -> None:
    """A new period for a running rate group, from its last run on: no burst of runs, no slips counted.

    The next tick is the last run plus the new period, or, when that is already past, the first tick of the
    new period's grid (anchored at the last run) after ``t_s``.
    """
    new_us = round(period_s * 1e6)
    old_us = group.period_us
    if new_us == old_us or new_us < 1:
        return
    last_us = group.next_due_us - old_us
    due = last_us + new_us
    t_us = round(t_s * 1e6)
    if due <= t_us:
        due = last_us + ((t_us - last_us) // new_us + 1) * new_us
    group.period_us = new_us
    group.next_due_us = due


def control_limits(act: ActParams) -> ActuatorLimits:
    """The controllers' actuator limits from the firmware's ACT_ parameters (one source of truth)."""
    return ActuatorLimits(
        r_mrx_min_m=act.ACT_RMX_MIN_M,
        r_mrx_max_m=act.ACT_RMX_MAX_M,
        r_mrx_rate_max_mps=act.ACT_RMX_RATE,
        gamma_min_rad=act.ACT_GAM_MIN_RAD,
        gamma_max_rad=act.ACT_GAM_MAX_RAD,
        gamma_rate_max_rad_s=act.ACT_GAM_RATE,
        m_b_min_kg=act.ACT_MB_MIN_KG,
        m_b_max_kg=act.ACT_MB_MAX_KG,
        m_b_rate_max_kgps=act.ACT_MB_RATE,
        r_mrx_tau_s=act.ACT_RMX_TAU_S,
        gamma_tau_s=act.ACT_GAM_TAU_S,
        m_b_tau_s=act.ACT_MB_TAU_S,
        m_b_bleed_rate_max_kgps=act.ACT_MB_BLEED,
        m_b_pump0_rate_kgps=act.ACT_MB_PUMP0,
    )


def build_flight_software(
    mission: Mission, params: ParamStore | None = None, log_file: IO[bytes] | None = None, **kwargs: object
) -> FlightSoftware:
    """A FlightSoftware with the mission's controller (``[controller] kind``) and the vertical law.

    The controllers get the default (consistent-set) model constants and gains, and the actuator limits
    of the parameter store's ACT_ section. In the glide modes the glide controller's gamma range is the
    glide envelope +-ACT_GAM_GLIDE (the flight software clamps to it anyway; the controller's anti-windup
    must know it).
    """
    from firmware_py.control import make_controller

    store = params if params is not None else ParamStore()
    act = store.section(ActParams)
    lim = control_limits(act)
    glide_lim = replace(lim, gamma_min_rad=-act.ACT_GAM_GLIDE, gamma_max_rad=act.ACT_GAM_GLIDE)
    glide = make_controller(mission.controller, limits=glide_lim)
    vertical = make_controller("vertical", limits=lim)
    return FlightSoftware(mission, glide, vertical, params=store, log_file=log_file, **kwargs)  # type: ignore[arg-type]

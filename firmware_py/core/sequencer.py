"""The mission sequencer: which leg runs, the setpoints each mode asks for, and the events that end a phase.

Pure: :meth:`Sequencer.update` looks at the navigation state and mission time and proposes at most one (mode
event, target mode) per tick; the flight software dispatches it through the mode table and, when accepted,
calls back the action (``begin_mission``, ``next_leg``, ``inflect``, ``surfaced``, ``recover``).

Leg entry: a glide leg entered from the surface first descends vertically (ARGO_DESCENT) and starts the
transition below MIS_GLIDE_ST_M (the sea-trial procedure: vertical at the surface, antenna up); entered from
an Argo mode it goes through TO_GLIDE; from a glide mode it continues gliding. An Argo or surface leg entered
from a glide goes through TO_ARGO. When the last leg ends submerged, the vehicle comes up (``recovering``) and
the mission finishes at the surface (SAFE); an operator's ascent (:meth:`Sequencer.recall`) finishes it in
SURFACE instead, waiting for commands and a new mission.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from firmware_py.control.types import NavState, Setpoint
from firmware_py.core.current_estimate import crab_heading
from firmware_py.core.events import EventId, EventRing, pack_late
from firmware_py.core.mission import ArgoLeg, GlideLeg, Mission, SurfaceLeg
from firmware_py.core.modes import ModeEvent
from firmware_py.core.navigation import Navigator, turn_share
from firmware_py.core.params import MisParams, default_of
from protocol.enums import DuvMode

M = DuvMode
AnyLeg = ArgoLeg | GlideLeg | SurfaceLeg | None
#: One (mode, leg kind) handler of :meth:`Sequencer.update`: (sequencer, t_s, mode, nav, leg).
Handler = Callable[["Sequencer", float, DuvMode, NavState, AnyLeg], None]
HALF_PI = 0.5 * math.pi
GLIDE_MODES = (M.TO_GLIDE, M.GLIDE_DOWN, M.GLIDE_UP)
ARGO_MODES = (M.ARGO_DESCENT, M.ARGO_PARK, M.ARGO_ASCENT, M.TO_ARGO)
RECOVERY_ASCENT_MPS = 0.3  # ascent speed asked for when coming up outside an Argo leg
BRAKE_MARGIN = 0.5  # fraction of the buoyancy engine's braking capability the depth-rate profile uses
PARK_HOLD_K_1_S = 0.01  # park depth hold: depth rate per metre of depth error [1/s]
PARK_HOLD_MAX_MPS = 0.05  # ... at most
BRAKE_MIN_MPS = 0.03  # the braking profile never asks for less (the goal is reached in finite time)
#: The inflection look-ahead's coast share (docs/control.md, "Band edges"): the share of the modelled
#: coast the hull really covers, its prior, learnt per turn, its bounds, how far past the turn's extreme the
#: hull must be before it is learnt, and the shortest lead worth learning from. The model itself carries the
#: glide's geometry (the pitch held through the turn, :meth:`Sequencer.inflection_lead_m`), so the prior is
#: the quasi-steady model as it stands, 1, for either turn (the shares the plant shows against it:
#: docs/control.md). Before, the model ignored the held pitch and the priors were the shallow yo's measured
#: 0.8 / 1.2 (its pitch ratio (sin 25 / sin 30)^(3/2) = 0.78 and its inverse 1.29), which steep turns missed.
COAST_K0_BOTTOM = 1.0
COAST_K0_TOP = 1.0
COAST_LEARN = 0.7
COAST_K_MIN = 0.3
COAST_K_MAX = 1.6
COAST_DONE_M = 3.0
COAST_MIN_LEAD_M = 5.0
LEAD_TAU_S = 60.0  # low-pass of the modelled lead [s]
#: How often a waypoint leg's glide search reruns [s] (and at once when the current estimate moves): the
#: bearing turns slowly, and the chosen glide is only adopted at an inflection anyway.
NAV_REPLAN_S = 30.0
#: A waypoint is reached within this distance [m]; the leg then station-keeps into the current until it
#: drifts out past twice the radius. Chasing the bearing inside it turned the hull about the point (the
#: bearing swings through pi as it passes), which cost 0.3-0.7 rad of heading-error rms on current_crossing.
NAV_ARRIVAL_M = 50.0
#: The waypoint heading setpoint turns at most this fast [rad/s] (a half turn in ~5 min): a step of the
#: bearing (the turn onto it, a flip to station keeping) becomes a ramp the heading loop can track, with its
#: rate as feed-forward, instead of a setpoint jump that is tracking error by construction.
NAV_TURN_RATE_RAD_S = 0.01

FLAG_STARTED = 1
FLAG_RECOVERING = 2
FLAG_GLIDE_PENDING = 4
FLAG_PARKED = 8
FLAG_LEG_FINISHED = 16
FLAG_DONE = 32
FLAG_OPERATOR = 64  # the operator called the vehicle up: the mission ends in SURFACE, not SAFE


class Sequencer:
    """Mission progress and per-mode setpoints; no allocation per update."""

    __slots__ = (
        "mission",
        "prm",
        "legs",
        "n_legs",
        "leg_index",
        "yo_count",
        "t0_s",
        "leg_t0_s",
        "phase_t0_s",
        "flags",
        "event",
        "target",
        "waypoint_psi",
        "brake_c",
        "swap_s_per_kg",
        "_k_d0",
        "coast_k_bottom",
        "coast_k_top",
        "_turn_dir",
        "_turn_d0",
        "_turn_lead",
        "_turn_ext",
        "_lead_f",
        "_lead_t",
        "navigator",
        "glide_pitch_rad",
        "glide_speed_mps",
        "nav_unreachable",
        "nav_late_leg",
        "nav_t_plan_s",
        "nav_cur_n",
        "nav_cur_e",
        "nav_leg",
        "nav_arrived",
        "nav_t_s",
        "waypoint_psi_rate",
    )

    def __init__(self, mission: Mission | None, prm: MisParams) -> None:
        self.prm = prm
        self.mission = mission
        self.legs = () if mission is None else mission.legs
        self.n_legs = len(self.legs)
        self.leg_index = 0
        self.yo_count = 0
        self.t0_s = math.nan
        self.leg_t0_s = math.nan
        self.phase_t0_s = math.nan
        self.flags = 0
        self.event = -1  # proposal of the last update: ModeEvent value or -1
        self.target = -1
        self.waypoint_psi = math.nan
        #: Braking constant C [m^2/s^3] of the buoyancy engine: the depth rate w it can stop from obeys
        #: w w' = -C (ballast rate over drag slope), so a stop from w takes w^3 / (3 C) metres.
        self.brake_c = 0.0
        #: Seconds per kg of ballast change (the pump's rate limit), for the inflection look-ahead.
        self.swap_s_per_kg = 0.0
        self._k_d0 = 0.0
        #: Share of the modelled swap depth the hull really covers after an inflection, bottom and top turns:
        #: what the quasi-steady model (the glide at the held pitch, :meth:`inflection_lead_m`) leaves out
        #: (the hull's inertia, the estimated drag's error, the pitch-over); learnt at each turn.
        self.coast_k_bottom = COAST_K0_BOTTOM
        self.coast_k_top = COAST_K0_TOP
        self._turn_dir = 0  # +1: a bottom turn under way, -1: a top turn, 0: none
        self._turn_d0 = 0.0  # depth at the inflection [m]
        self._turn_lead = 0.0  # the modelled (unscaled) lead there [m]
        self._turn_ext = 0.0  # deepest (bottom turn) or shallowest (top turn) depth since [m]
        #: The modelled lead, low-passed (LEAD_TAU_S): the pressure-derived depth rate and the estimated surge
        #: are noisy, and the first tick past "bottom - lead" is picked, so an unfiltered lead inflects on its
        #: noise peaks (~12 m early on a shallow yo).
        self._lead_f = 0.0
        self._lead_t = math.nan
        #: Waypoint legs: the glide of best progress through the estimated current
        # (firmware_py/core/navigation.py)
        self.navigator = Navigator()
        #: The glide adopted at the last glide entry or inflection (NaN: the leg's own pitch and speed).
        self.glide_pitch_rad = math.nan
        self.glide_speed_mps = math.nan
        self.nav_unreachable = False
        self.nav_late_leg = -1  # the leg NAV_LATE was raised on (once per leg)
        self.nav_t_plan_s = math.nan
        self.nav_cur_n = 0.0  # the current estimate (n, e) [m/s] the heading legs crab into
        self.nav_cur_e = 0.0
        self.nav_leg = -1  # the leg the last plan was for
        self.nav_arrived = False  # within NAV_ARRIVAL_M of the waypoint (until out past twice that)
        self.nav_t_s = math.nan  # the last navigate() call
        self.waypoint_psi_rate = 0.0  # the ramp's rate [rad/s] (feed-forward psi_d_dot)
        # the vehicle's defaults until the flight software configures it: the parameter schema's
        # (ACT_MB_RATE, EST_KD0), never written a second time here
        self.configure_vehicle(default_of("ACT_MB_RATE"), default_of("EST_KD0"))

    # ---------------------------------------------------------------- state and callbacks
    def elapsed(self, t_s: float) -> float:
        """Mission time [s] (NaN before the start)."""
        return t_s - self.t0_s

    def leg(self) -> ArgoLeg | GlideLeg | SurfaceLeg | None:
        """The current leg (None after the last)."""
        return self.legs[self.leg_index] if self.leg_index < self.n_legs else None

    def begin_mission(self, t_s: float) -> None:
        """MISSION_START accepted."""
        self.t0_s = t_s
        self.leg_index = 0
        self.yo_count = 0
        self.flags = FLAG_STARTED
        self._begin_leg(t_s)

    def _begin_leg(self, t_s: float) -> None:
        self.leg_t0_s = t_s
        self.phase_t0_s = t_s
        self.flags &= ~(FLAG_PARKED | FLAG_LEG_FINISHED | FLAG_GLIDE_PENDING)
        self.yo_count = 0
        self.glide_pitch_rad = math.nan
        self.glide_speed_mps = math.nan
        self.nav_unreachable = False
        self.nav_arrived = False
        self.nav_t_plan_s = math.nan
        self.navigator.eta_s = math.nan
        self.navigator.progress_mps = math.nan
        leg = self.leg()
        if isinstance(leg, GlideLeg):
            self.flags |= FLAG_GLIDE_PENDING  # cleared once gliding

    def next_leg(self, t_s: float) -> None:
        """LEG_DONE accepted: advance (or start recovering after the last leg)."""
        self.leg_index += 1
        if self.leg_index >= self.n_legs:
            self.flags |= FLAG_RECOVERING
            self.leg_index = self.n_legs
        self._begin_leg(t_s)

    def inflect(self, t_s: float, to_mode: DuvMode) -> None:
        """INFLECT accepted: a completed yo is counted at the top."""
        if to_mode is M.GLIDE_DOWN:
            self.yo_count += 1
        self.phase_t0_s = t_s
        self._adopt_glide()

    def entered(self, t_s: float, mode: DuvMode) -> None:
        """Any accepted transition into ``mode`` (phase timers, pending flags)."""
        self.phase_t0_s = t_s
        if mode is M.GLIDE_DOWN or mode is M.GLIDE_UP or mode is M.TO_GLIDE:
            self._adopt_glide()
        if mode is M.GLIDE_DOWN or mode is M.GLIDE_UP:
            self.flags &= ~FLAG_GLIDE_PENDING
        elif mode is M.ARGO_PARK:
            self.flags |= FLAG_PARKED

    def surfaced(self, t_s: float) -> None:
        """SURFACED accepted: the Argo (or recovery) ascent is over.

        A surface leg reached from below starts its interval now; any other leg is finished.
        """
        if isinstance(self.leg(), SurfaceLeg) and not self.flags & FLAG_RECOVERING:
            self.leg_t0_s = t_s
        else:
            self.flags |= FLAG_LEG_FINISHED

    def recover(self, t_s: float) -> None:
        """A fault: abandon the mission, finish at the surface (SAFE)."""
        self.flags = (self.flags | FLAG_RECOVERING) & ~FLAG_OPERATOR

    def recall(self, t_s: float) -> None:
        """The operator's ascent: abandon the mission, finish in SURFACE (waiting for orders), not SAFE."""
        self.flags |= FLAG_RECOVERING | FLAG_OPERATOR

    def finish(self, t_s: float) -> None:
        """MISSION_DONE accepted."""
        self.flags |= FLAG_DONE

    def restore(
        self,
        t_now_s: float,
        t_record_s: float,
        mission_elapsed_s: float,
        leg_index: int,
        yo_count: int,
        leg_elapsed_s: float,
        flags: int,
    ) -> None:
        """Resume from the onboard log's progress record written at ``t_record_s``.

        The mission clock is anchored at the record's time, so the time schedule (Eq. 63) runs on through
        the outage; this needs a clock that survives the restart (the plant's time in lockstep, an RTC on the
        vehicle). The current phase restarts its timers at ``t_now_s``.
        """
        self.t0_s = t_record_s - mission_elapsed_s
        self.leg_index = min(leg_index, self.n_legs)
        self.yo_count = yo_count
        self.leg_t0_s = t_record_s - leg_elapsed_s
        self.phase_t0_s = t_now_s
        self.flags = flags | FLAG_STARTED

    @property
    def started(self) -> bool:
        """True once MISSION_START was accepted."""
        return bool(self.flags & FLAG_STARTED)

    @property
    def done(self) -> bool:
        """True once the mission finished."""
        return bool(self.flags & FLAG_DONE)

    # ---------------------------------------------------------------- entry modes
    def entry_mode(self, leg_index: int, mode: DuvMode) -> DuvMode:
        """The first mode of leg ``leg_index`` when it starts in ``mode`` (past the last leg: come up)."""
        in_glide = mode in GLIDE_MODES
        if leg_index >= self.n_legs:
            if mode is M.SURFACE:
                return M.SURFACE
            return M.TO_ARGO if in_glide else M.ARGO_ASCENT
        leg = self.legs[leg_index]
        if isinstance(leg, SurfaceLeg):
            if mode is M.SURFACE:
                return M.SURFACE
            return M.TO_ARGO if in_glide else M.ARGO_ASCENT
        if isinstance(leg, ArgoLeg):
            if in_glide:
                return M.TO_ARGO
            return M.ARGO_DESCENT if leg.start == "descent" else M.ARGO_ASCENT
        if mode is M.SURFACE:
            return M.ARGO_DESCENT
        if in_glide:
            return M.GLIDE_DOWN if leg.start == "down" else M.GLIDE_UP
        return M.TO_GLIDE

    def configure_vehicle(self, ballast_rate_kgps: float, drag_k_d0: float) -> None:
        """The buoyancy engine's rate limit [kg/s] and the axial drag K_D0 [kg/m] (from ACT_ and EST_)."""
        self.brake_c = BRAKE_MARGIN * 9.81 * ballast_rate_kgps / (2.0 * drag_k_d0)
        self.swap_s_per_kg = 1.0 / ballast_rate_kgps
        self._k_d0 = drag_k_d0
        self.navigator.configure(drag_k_d0, ballast_rate_kgps)

    def brake_speed(self, distance_m: float) -> float:
        """Depth rate [m/s] from which the buoyancy engine still stops within ``distance_m``."""
        if distance_m <= 0.0:
            return BRAKE_MIN_MPS
        w = (3.0 * self.brake_c * distance_m) ** (1.0 / 3.0)
        return w if w > BRAKE_MIN_MPS else BRAKE_MIN_MPS

    def inflection_lead_m(self, nav: NavState, down: bool | None = None) -> float:
        """Depth the glide still covers while the ballast swaps sign at an inflection [m].

        The net buoyancy of the steady glide, ``m = K_D0 u^2 / (g |sin theta|)``, runs down at the engine's
        rated rate (both glide laws swap at ACT_MB_RATE, heavier and lighter alike) over ``T = m / rate``.
        Meanwhile both laws hold the pitch on the present side at the *next* glide's pitch magnitude
        (:meth:`held_pitch_sin`) until the hull is near neutral, and a quasi-steady glide at pitch ``theta_h``
        with net weight ``m`` sinks at ``w = sqrt(g m sin^3 theta_h / K_D0)``: the depth rate falls as the
        square root of the net buoyancy left, from ``|w| (sin theta_h / sin theta)^(3/2)``, so the distance
        is ``2/3 |w| (sin theta_h / sin theta)^(3/2) T``. The pitch-over after the hold (the mass shifter's
        travel at the pitch reference's rate) starts once the hull is nearly neutral and adds ~1 m of the
        quasi-steady model (docs/control.md). With ``down`` given (the glide's direction), 0 while the pitch
        is not yet on that side: just after an inflection the hull still has the old leg's pitch and no
        glide of the new leg to stop.
        """
        if down is not None and (nav.theta >= 0.0) == down:
            return 0.0
        s = abs(math.sin(nav.theta))
        if s < 0.1:
            return 0.0
        m_net = self._k_d0 * nav.u * nav.u / (9.81 * s)
        s_h = self.held_pitch_sin(nav.theta < 0.0 if down is None else down, s)
        r = s_h / s
        return 2.0 / 3.0 * abs(nav.depth_rate_mps) * r * math.sqrt(r) * m_net * self.swap_s_per_kg

    def held_pitch_sin(self, down: bool, s: float) -> float:
        """|sin| of the pitch the glide law holds through the next turn (``s``: the present glide's).

        The leg-change governor of both glide laws holds the pitch on the present side at the next glide's
        magnitude while the net buoyancy still has the old sign: the climb's pitch through a bottom turn,
        the dive's through a top turn. The navigator's glide (one magnitude both ways) and a climb that ends
        the leg (no dive follows on it) keep the present pitch.
        """
        leg = self.leg()
        if not isinstance(leg, GlideLeg) or self.glide_pitch_rad == self.glide_pitch_rad:
            return s
        if not down and leg.yo_count > 0 and self.yo_count + 1 >= leg.yo_count:
            return s
        s_h = abs(math.sin(math.radians(leg.pitch_up_deg if down else leg.pitch_down_deg)))
        return s_h if s_h >= 0.1 else s

    def _start_turn(self, direction: int, depth: float, raw_lead: float) -> None:
        """Remember an inflection (its depth and modelled lead) to learn the coast from the turn."""
        self._turn_dir = direction
        self._turn_d0 = depth
        self._turn_lead = raw_lead
        self._turn_ext = depth

    def _learn_coast(self, depth: float) -> None:
        """Per glide tick: follow the turn's extreme depth; once the hull is COAST_DONE_M past it, learn."""
        d = self._turn_dir
        if d == 0:
            return
        if (depth - self._turn_ext) * d > 0.0:
            self._turn_ext = depth
            return
        if (self._turn_ext - depth) * d < COAST_DONE_M:
            return
        self._turn_dir = 0
        if self._turn_lead < COAST_MIN_LEAD_M:
            return  # too short a lead to say anything (a capped or near-level inflection)
        k_new = (self._turn_ext - self._turn_d0) * d / self._turn_lead
        k_new = COAST_K_MIN if k_new < COAST_K_MIN else (COAST_K_MAX if k_new > COAST_K_MAX else k_new)
        if d > 0:
            self.coast_k_bottom += COAST_LEARN * (k_new - self.coast_k_bottom)
        else:
            self.coast_k_top += COAST_LEARN * (k_new - self.coast_k_top)

    # ---------------------------------------------------------------- navigation
    def navigate(
        self,
        t_s: float,
        lat_deg: float,
        lon_deg: float,
        cur_n_mps: float,
        cur_e_mps: float,
        horiz_speed_mps: float,
        events: EventRing,
    ) -> None:
        """Per tick, before :meth:`setpoint`: a waypoint leg's heading, glide search, ETA and reachability.

        The bearing to the waypoint is the course over ground wanted; the heading crabs into the estimated
        current to fly it. The glide search (:class:`~firmware_py.core.navigation.Navigator`) reruns every
        :data:`NAV_REPLAN_S` and when the estimate moves; when no glide makes progress the leg's
        ``on_unreachable`` policy applies and NAV_UNREACHABLE is logged (once per change; NAV_REACHABLE when
        a later estimate makes it reachable again); when it is reachable but not within the mission's time
        left, NAV_LATE (once per leg, :meth:`_lateness`).
        """
        moved = cur_n_mps != self.nav_cur_n or cur_e_mps != self.nav_cur_e
        self.nav_cur_n = cur_n_mps
        self.nav_cur_e = cur_e_mps
        leg = self.leg()
        if not isinstance(leg, GlideLeg) or not self.flags & FLAG_STARTED or self.flags & FLAG_RECOVERING:
            return
        h = leg.heading
        if not h.has_waypoint or lat_deg != lat_deg:
            return
        dlat = h.waypoint_lat_deg - lat_deg
        dlon = (h.waypoint_lon_deg - lon_deg) * math.cos(math.radians(lat_deg))
        course = math.atan2(dlon, dlat)
        distance = 111_320.0 * math.hypot(dlat, dlon)
        nv = self.navigator
        if self.nav_leg != self.leg_index:
            nv.start_leg(t_s, distance, h.waypoint_lat_deg, h.waypoint_lon_deg)
        if (
            self.nav_leg != self.leg_index
            or moved
            or not t_s - self.nav_t_plan_s < NAV_REPLAN_S  # NaN: never planned on this leg
        ):
            self.nav_leg = self.leg_index
            self.nav_t_plan_s = t_s
            hi = math.radians(min(-leg.pitch_down_deg, leg.pitch_up_deg))
            lo = math.radians(leg.pitch_min_deg) if leg.pitch_min_deg == leg.pitch_min_deg else hi
            v_hi = leg.max_speed_mps if leg.max_speed_mps == leg.max_speed_mps else leg.speed_mps
            nv.plan(
                course, distance, cur_n_mps, cur_e_mps, lo, hi, leg.speed_mps, v_hi, leg.bottom_m - leg.top_m
            )
            self._reachability(t_s, nv, cur_n_mps, cur_e_mps, leg, events)
            self._lateness(t_s, nv, events)
        else:
            nv.update_eta(distance)
        if distance < NAV_ARRIVAL_M:
            self.nav_arrived = True
            nv.leg_arrived = True
        elif distance > 2.0 * NAV_ARRIVAL_M:
            self.nav_arrived = False
        if self.nav_arrived:
            nv.eta_s = 0.0
        # the glide's steady horizontal speed, not the instantaneous one: through an inflection the hull all
        # but stops, and a crab recomputed from that speed swung the setpoint by up to 0.9 rad
        speed = horiz_speed_mps
        p = self.glide_pitch_rad
        if p == p:
            speed = self.glide_speed_mps * math.cos(p)
        elif nv.pitch_rad == nv.pitch_rad:
            speed = nv.speed_mps * math.cos(nv.pitch_rad)
        share = turn_share(horiz_speed_mps, speed)  # the turn the hull can follow now
        if self.nav_unreachable and leg.on_unreachable == "hold":
            # station keeping: head into the current, losing as little ground as physics allows (in still
            # water keep the heading: any is as good, and a turn costs tracking)
            if cur_n_mps * cur_n_mps + cur_e_mps * cur_e_mps > 1e-4:
                self._steer(t_s, math.atan2(-cur_e_mps, -cur_n_mps), share)
            elif self.waypoint_psi != self.waypoint_psi:
                self._steer(t_s, course, share)
            return
        if self.nav_arrived and self.waypoint_psi == self.waypoint_psi:
            # arrived: a deadband. The setpoint holds while the hull is inside the hysteresis circle (it
            # passes the point on its heading and turns back once out past twice the radius): chasing the
            # bearing turned it about the point, and flipping into the current turned it by up to pi at once
            self._steer(t_s, self.waypoint_psi, share)
            return
        self._steer(t_s, crab_heading(course, speed, cur_n_mps, cur_e_mps), share)

    def _steer(self, t_s: float, psi: float, share: float = 1.0) -> None:
        """Turn the waypoint heading toward ``psi`` at most at ``share`` x :data:`NAV_TURN_RATE_RAD_S`.

        The first heading is taken at once; ``share`` is what the hull can follow now
        (:func:`~firmware_py.core.navigation.turn_share`)."""
        prev = self.waypoint_psi
        dt = t_s - self.nav_t_s
        self.nav_t_s = t_s
        if prev != prev or not dt > 0.0:  # no heading yet (or no time passed): take it
            if prev != prev:
                self.waypoint_psi = psi
            self.waypoint_psi_rate = 0.0
            return
        err = math.remainder(psi - prev, 2.0 * math.pi)
        if abs(err) > 2.5 and err * self.waypoint_psi_rate < 0.0:
            # a turn of about pi: keep the way it was turning (the shorter way flips sign as the bearing
            # wanders about the opposite heading, and the ramp dithered there without turning)
            err -= math.copysign(2.0 * math.pi, err)
        step = NAV_TURN_RATE_RAD_S * share * dt
        if err > step:
            err = step
        elif err < -step:
            err = -step
        self.waypoint_psi = math.remainder(prev + err, 2.0 * math.pi)
        self.waypoint_psi_rate = err / dt

    def _reachability(
        self, t_s: float, nv: Navigator, cur_n: float, cur_e: float, leg: GlideLeg, events: EventRing
    ) -> None:
        if not nv.reachable and not self.nav_unreachable:
            self.nav_unreachable = True
            events.push(t_s, EventId.NAV_UNREACHABLE, nv.progress_mps, math.hypot(cur_n, cur_e))
            if leg.on_unreachable == "surface":
                self.recover(t_s)  # abandon the mission: come up, finish in SAFE, wait for orders
        elif nv.reachable and self.nav_unreachable:
            self.nav_unreachable = False
            events.push(t_s, EventId.NAV_REACHABLE, nv.progress_mps, nv.eta_s)

    def _lateness(self, t_s: float, nv: Navigator, events: EventRing) -> None:
        """NAV_LATE, once per leg: reachable, but the plan's time of arrival is past the mission's time limit.

        The arrival time is the plan's (distance over its progress: the polar's, or what the last leg to this
        waypoint made good when that was less); the time left is ``limits.max_duration_s`` less the mission
        time, the limit the MISSION_TIMEOUT failsafe brings the vehicle up at. Not within the arrival radius.
        A warning, nothing more: the leg flies on as it would have.
        """
        mission = self.mission
        if not nv.reachable or self.nav_late_leg == self.leg_index or mission is None:
            return
        if nv.distance_m < NAV_ARRIVAL_M:
            return  # there already: what is left is station keeping, not a late arrival
        left = mission.limits.max_duration_s - (t_s - self.t0_s)
        if nv.eta_s > left:  # NaN (no plan yet): not late
            self.nav_late_leg = self.leg_index
            events.push(t_s, EventId.NAV_LATE, pack_late(nv.distance_m, nv.progress_mps), left)

    def _adopt_glide(self) -> None:
        """At a glide entry or inflection: fly the navigator's glide if the leg lets it choose one."""
        leg = self.leg()
        if not isinstance(leg, GlideLeg):
            return
        if leg.pitch_min_deg != leg.pitch_min_deg and leg.max_speed_mps != leg.max_speed_mps:
            return
        nv = self.navigator
        hold = self.nav_unreachable and leg.on_unreachable == "hold"
        p = nv.hold_pitch_rad if hold else nv.pitch_rad
        if p == p:
            self.glide_pitch_rad = p
            self.glide_speed_mps = nv.hold_speed_mps if hold else nv.speed_mps

    def _propose(self, event: ModeEvent, target: DuvMode | int) -> None:
        self.event = int(event)
        self.target = int(target)

    # ---------------------------------------------------------------- per tick
    def update(self, t_s: float, mode: DuvMode, nav: NavState) -> None:
        """Propose at most one event (``self.event``/``self.target``; -1 = none).

        One handler per (mode, leg kind), looked up in :data:`UPDATE_TABLE`; a mode without a row (BOOT,
        ABORT, SAFE) proposes nothing. While coming up (``recovering``) the leg-driven modes act as if
        there were no leg. Before the handler, a submerged leg's time-scheduled end (Eq. 63) wins."""
        self.event = -1
        self.target = -1
        if not self.flags & (FLAG_STARTED | FLAG_RECOVERING) or self.flags & FLAG_DONE:
            return
        row = UPDATE_TABLE.get(mode)
        if row is None:
            return
        leg = self.leg()
        recovering = bool(self.flags & FLAG_RECOVERING)
        if (
            mode is not M.SURFACE
            and mode is not M.TO_ARGO
            and leg is not None
            and not recovering
            and self._until_reached(t_s, leg.until_t_s)
        ):
            self._propose(ModeEvent.LEG_DONE, self.entry_mode(self.leg_index + 1, mode))
            return
        kind = KIND_NONE if recovering and mode in LEG_DRIVEN_MODES else leg_kind(leg)
        row[kind](self, t_s, mode, nav, leg)

    # ------------------------------------------------ the handlers of UPDATE_TABLE, (mode, leg kind)
    def _surface_leg(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """SURFACE on a surface leg: its interval (or its ``until``) ends it."""
        if not self.flags & FLAG_LEG_FINISHED:
            assert isinstance(leg, SurfaceLeg)
            if not (t_s - self.leg_t0_s >= leg.interval_s or self._until_reached(t_s, leg.until_t_s)):
                return
        self._surface_done(t_s, mode, nav, leg)

    def _surface_done(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """SURFACE with the leg over (any other leg kind reaches the surface finished): next leg or done."""
        if self.flags & FLAG_RECOVERING or self.leg_index + 1 >= self.n_legs:
            self._propose(ModeEvent.MISSION_DONE, M.SURFACE if self.flags & FLAG_OPERATOR else M.SAFE)
        else:
            self._propose(ModeEvent.LEG_DONE, self.entry_mode(self.leg_index + 1, mode))

    def _ascent(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """ARGO_ASCENT (any leg, recovering or not): surfaced above MIS_SURF_M."""
        if nav.depth_m < self.prm.MIS_SURF_M:
            self._propose(ModeEvent.SURFACED, M.SURFACE)

    def _to_glide(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """TO_GLIDE: the eccentric mass under the axis and the pitch near the glide pitch (or timed out)."""
        prm = self.prm
        pitch_err = abs(nav.theta - self._glide_pitch(leg))
        done = abs(nav.gamma_rad) < prm.MIS_TRANS_TOL and pitch_err < math.radians(prm.MIS_TR_PITCH_DEG)
        if done or t_s - self.phase_t0_s > prm.MIS_TRANS_MAX_S:
            start_up = isinstance(leg, GlideLeg) and leg.start == "up"
            self._propose(ModeEvent.TRANSITION_DONE, M.GLIDE_UP if start_up else M.GLIDE_DOWN)

    def _to_argo(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """TO_ARGO: the eccentric mass over the axis (or timed out); down only on an Argo leg starting so."""
        prm = self.prm
        done = abs(nav.gamma_rad - math.pi) < prm.MIS_TRANS_TOL
        if done or t_s - self.phase_t0_s > prm.MIS_TRANS_MAX_S:
            recovering = bool(self.flags & FLAG_RECOVERING)
            descend = isinstance(leg, ArgoLeg) and leg.start == "descent" and not recovering
            self._propose(ModeEvent.TRANSITION_DONE, M.ARGO_DESCENT if descend else M.ARGO_ASCENT)

    def _no_leg(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """A leg-driven mode with no leg (or while recovering): come up, through TO_ARGO from a glide."""
        self._propose(ModeEvent.LEG_DONE, M.TO_ARGO if mode in GLIDE_MODES else M.ARGO_ASCENT)

    def _descent_glide(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """ARGO_DESCENT on a glide leg (from the surface): the transition starts below MIS_GLIDE_ST_M."""
        if nav.depth_m >= self.prm.MIS_GLIDE_ST_M:
            self._propose(ModeEvent.DEPTH_REACHED, M.TO_GLIDE)

    def _descent_argo(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """ARGO_DESCENT on an Argo leg: park, continue to the profile depth, or end the leg there."""
        assert isinstance(leg, ArgoLeg)
        tol = self.prm.MIS_DEPTH_TOL_M
        parked = bool(self.flags & FLAG_PARKED)
        goal = leg.target_depth_m if parked else leg.park_depth_m
        if nav.depth_m >= goal - tol:
            if not parked and leg.park_time_s > 0.0:
                self._propose(ModeEvent.DEPTH_REACHED, M.ARGO_PARK)
            elif parked or leg.target_depth_m <= leg.park_depth_m + tol:
                self._end_argo_leg(leg, mode)
            else:
                self.flags |= FLAG_PARKED  # no park: continue to the profile depth

    def _descent_surface(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """ARGO_DESCENT on a surface leg: the leg is at the surface, so go up."""
        self._propose(ModeEvent.LEG_DONE, M.ARGO_ASCENT)

    def _park_argo(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """ARGO_PARK on an Argo leg: after the park time, on to the profile depth or end the leg."""
        assert isinstance(leg, ArgoLeg)
        if t_s - self.phase_t0_s >= leg.park_time_s:
            deeper = leg.target_depth_m > leg.park_depth_m + self.prm.MIS_DEPTH_TOL_M
            if deeper:
                self._propose(ModeEvent.PARK_DONE, M.ARGO_DESCENT)
            else:
                self._end_argo_leg(leg, mode)

    def _nothing(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """No proposal (ARGO_PARK on a glide or surface leg)."""

    def _glide_glide(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """GLIDE_DOWN/GLIDE_UP on a glide leg: inflect at the band, early by the coast; last yo ends it."""
        assert isinstance(leg, GlideLeg)
        depth = nav.depth_m
        tol = self.prm.MIS_DEPTH_TOL_M
        self._learn_coast(depth)
        # inflect early by the depth the ballast swap still covers, so the turn happens at the band
        # (at most half the band: through level pitch, K_D0 u^2 / sin theta is no steady glide's ballast),
        # scaled by the learnt share of it the hull really coasts
        raw = min(self.inflection_lead_m(nav, mode is M.GLIDE_DOWN), 0.5 * (leg.bottom_m - leg.top_m))
        dt = t_s - self._lead_t
        self._lead_t = t_s
        if raw <= 0.0 or self._lead_f <= 0.0 or not dt < LEAD_TAU_S:
            self._lead_f = raw  # a new leg side (0 just after an inflection) or a gap: restart
        else:
            self._lead_f += dt / (LEAD_TAU_S + dt) * (raw - self._lead_f)
        raw = self._lead_f
        k = self.coast_k_bottom if mode is M.GLIDE_DOWN else self.coast_k_top
        lead = k * raw
        if mode is M.GLIDE_DOWN and depth >= leg.bottom_m - tol - lead:
            self._start_turn(1, depth, raw)
            self._propose(ModeEvent.INFLECT, M.GLIDE_UP)
        elif mode is M.GLIDE_UP and depth <= leg.top_m + tol + lead:
            self._start_turn(-1, depth, raw)
            if leg.yo_count > 0 and self.yo_count + 1 >= leg.yo_count:
                self._propose(ModeEvent.LEG_DONE, self.entry_mode(self.leg_index + 1, mode))
            else:
                self._propose(ModeEvent.INFLECT, M.GLIDE_DOWN)

    def _glide_other(self, t_s: float, mode: DuvMode, nav: NavState, leg: AnyLeg) -> None:
        """GLIDE_DOWN/GLIDE_UP on an Argo or surface leg: leave the glide by the leg's entry."""
        self._propose(ModeEvent.LEG_DONE, self.entry_mode(self.leg_index, mode))

    def _end_argo_leg(self, leg: ArgoLeg, mode: DuvMode) -> None:
        """At the profile depth: ascend, or (``end = "depth"``) hand over to the next leg down here."""
        if leg.end == "depth":
            self._propose(ModeEvent.LEG_DONE, self.entry_mode(self.leg_index + 1, mode))
        elif mode is M.ARGO_PARK:
            self._propose(ModeEvent.PARK_DONE, M.ARGO_ASCENT)
        else:
            self._propose(ModeEvent.DEPTH_REACHED, M.ARGO_ASCENT)

    def _glide_pitch(self, leg: ArgoLeg | GlideLeg | SurfaceLeg | None) -> float:
        """The first glide pitch [rad] of a glide leg (0 for other legs)."""
        if not isinstance(leg, GlideLeg):
            return 0.0
        p = self.glide_pitch_rad
        if p == p:
            return p if leg.start == "up" else -p
        return math.radians(leg.pitch_up_deg if leg.start == "up" else leg.pitch_down_deg)

    def _until_reached(self, t_s: float, until_t_s: float) -> bool:
        return until_t_s == until_t_s and t_s - self.t0_s >= until_t_s

    # ---------------------------------------------------------------- setpoints
    def setpoint(self, t_s: float, mode: DuvMode, nav: NavState, sp: Setpoint) -> None:
        """Fill ``sp`` for ``mode`` from the current leg."""
        leg = self.leg()
        sp.theta_d_dot = 0.0
        sp.psi_d_dot = 0.0
        sp.u_d_dot = 0.0
        recovering = bool(self.flags & FLAG_RECOVERING)
        if mode is M.GLIDE_DOWN or mode is M.GLIDE_UP or mode is M.TO_GLIDE:
            if isinstance(leg, GlideLeg):
                up = mode is M.GLIDE_UP or (mode is M.TO_GLIDE and leg.start == "up")
                p = self.glide_pitch_rad
                if p == p:  # the navigator's glide (adopted at the entry or the last inflection)
                    sp.theta_d = p if up else -p
                    sp.u_d = self.glide_speed_mps
                else:
                    sp.theta_d = math.radians(leg.pitch_up_deg if up else leg.pitch_down_deg)
                    sp.u_d = leg.speed_up_mps if up else leg.speed_mps
                h = leg.heading
                if h.has_waypoint:
                    if self.waypoint_psi == self.waypoint_psi:
                        sp.psi_d = self.waypoint_psi
                        sp.psi_d_dot = self.waypoint_psi_rate
                    else:
                        sp.psi_d = nav.psi
                else:
                    psi, rate = h.at(t_s - self.leg_t0_s)
                    if leg.course == "over_ground":
                        # a course-over-ground leg: crab into the estimated current like a waypoint leg
                        psi = crab_heading(psi, sp.u_d * math.cos(sp.theta_d), self.nav_cur_n, self.nav_cur_e)
                    sp.psi_d = psi
                    sp.psi_d_dot = rate
            else:
                sp.theta_d = nav.theta
                sp.psi_d = nav.psi
                sp.u_d = RECOVERY_ASCENT_MPS
            return
        sp.psi_d = math.radians(leg.heading_deg) if isinstance(leg, ArgoLeg) else nav.psi
        if mode is M.ARGO_DESCENT:
            sp.theta_d = -HALF_PI
            if isinstance(leg, ArgoLeg):
                # brake ahead of the park or profile depth: ask for no more than the engine can stop from
                goal = leg.target_depth_m if self.flags & FLAG_PARKED else leg.park_depth_m
                w = self.brake_speed(goal - nav.depth_m)
                sp.u_d = w if w < leg.descent_speed_mps else leg.descent_speed_mps
            elif isinstance(leg, GlideLeg):
                sp.u_d = leg.speed_mps
            else:
                sp.u_d = 0.0
        elif mode is M.ARGO_PARK:
            sp.theta_d = -HALF_PI
            sp.u_d = 0.0
            if isinstance(leg, ArgoLeg):  # hold the park depth (+ u_d descends)
                e = leg.park_depth_m - nav.depth_m
                w = PARK_HOLD_K_1_S * e
                sp.u_d = w if abs(w) < PARK_HOLD_MAX_MPS else math.copysign(PARK_HOLD_MAX_MPS, w)
        elif mode is M.ARGO_ASCENT:
            sp.theta_d = HALF_PI
            sp.u_d = (
                leg.ascent_speed_mps if isinstance(leg, ArgoLeg) and not recovering else RECOVERY_ASCENT_MPS
            )
        elif mode is M.TO_ARGO:
            descend = isinstance(leg, ArgoLeg) and leg.start == "descent" and not recovering
            sp.theta_d = -HALF_PI if descend else HALF_PI
            if isinstance(leg, ArgoLeg):
                sp.u_d = leg.descent_speed_mps if descend else leg.ascent_speed_mps
            else:
                sp.u_d = RECOVERY_ASCENT_MPS
        else:  # BOOT, SURFACE, SAFE, ABORT: vertical, antenna up, hold heading
            sp.theta_d = HALF_PI
            sp.u_d = 0.0


#: Leg kinds, the columns of :data:`UPDATE_TABLE`.
KIND_NONE = 0
KIND_ARGO = 1
KIND_GLIDE = 2
KIND_SURFACE = 3

#: The modes whose proposal follows the leg; while recovering they read the no-leg column.
LEG_DRIVEN_MODES = (M.ARGO_DESCENT, M.ARGO_PARK, M.GLIDE_DOWN, M.GLIDE_UP)


def leg_kind(leg: AnyLeg) -> int:
    """The column of ``leg`` in :data:`UPDATE_TABLE`."""
    if isinstance(leg, ArgoLeg):
        return KIND_ARGO
    if isinstance(leg, GlideLeg):
        return KIND_GLIDE
    if isinstance(leg, SurfaceLeg):
        return KIND_SURFACE
    return KIND_NONE


S = Sequencer
#: (mode, leg kind) -> handler: a row per mode that proposes, columns (no leg, Argo, glide, surface).
UPDATE_TABLE: dict[DuvMode, tuple[Handler, Handler, Handler, Handler]] = {
    M.SURFACE: (S._surface_done, S._surface_done, S._surface_done, S._surface_leg),
    M.ARGO_ASCENT: (S._ascent, S._ascent, S._ascent, S._ascent),
    M.TO_GLIDE: (S._to_glide, S._to_glide, S._to_glide, S._to_glide),
    M.TO_ARGO: (S._to_argo, S._to_argo, S._to_argo, S._to_argo),
    M.ARGO_DESCENT: (S._no_leg, S._descent_argo, S._descent_glide, S._descent_surface),
    M.ARGO_PARK: (S._no_leg, S._park_argo, S._nothing, S._nothing),
    M.GLIDE_DOWN: (S._no_leg, S._glide_other, S._glide_glide, S._glide_other),
    M.GLIDE_UP: (S._no_leg, S._glide_other, S._glide_glide, S._glide_other),
}

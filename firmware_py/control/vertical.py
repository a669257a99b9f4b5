"""Argo (vertical) mode: the hull hangs vertical with the eccentric mass above the axis (gamma = pi).

Law (docs/control.md):
* gamma_dot = k_gamma * wrap(pi - gamma)  (heading is not controlled);
* r_mrx_dot = k_mass * (r_park - r_mrx), r_park = nose-down position if theta_d < 0, else nose-up position;
* depth-rate target w_d = -u_d sin(theta_d) (+ = descending; theta_d = -pi/2 with u_d > 0 descends at u_d);
  ballast command m_cmd = sign(w_d) K_D0 w_d^2 / g  (vertical drag balance) + PI(w_d - depth_rate);
  m_b_dot = k_ballast * (m_cmd - m_b). More ballast always means faster descent, whichever way the hull hangs.
Anti-windup by conditional integration; bumpless by presetting the integrator in :meth:`reset`.

Adaptation (docs/control.md, "The first descent of an off-ballast hull"): while the hull is submerged and
moving, the integral is the observed buoyancy offset ``b = m_b - (M1 a + K_D0 w|w|) / g`` (the vehicle's own
depth rate, its rate and the engine's ballast feedback), and the ballast target the flight software
integrates from these rates may lead the feedback by no more than a healthy engine trails, so an engine
slower than its ACT_MB_* parameters is commanded at the rate it achieves.

Catch-up (docs/control.md, same section): in a descent that starts at the surface, the law follows a depth
schedule (the commanded depth rate integrated from the start) and, while the hull lags it by more than a
neutral hull does reaching the rate (:meth:`VerticalController.start_lag_m`), asks for up to CATCH_MAX_MPS
more than the commanded rate; it ends for good once that lag is closed or the commanded rate falls (the
sequencer's brake).
"""

from __future__ import annotations

import math

from .gains import VerticalGains
from .model import ActuatorLimits, ControlModel
from .pid_term import PidTerm
from .saturation import clamp, limit_rate, wrap_pi
from .types import ActuatorRates, NavState, Setpoint

#: The depth rate is "held" while its error is below this [m/s] and the pump is off its rate limit ...
SETTLED_ERR_MPS = 0.02
#: ... and the PI's integral is the hull's offset once it has been held this long [s].
SETTLED_S = 120.0
#: The heavier ballast rate is the valve's while the hull, this far ahead at its present acceleration [s], ...
PREDICT_S = 60.0
#: ... is short of half the target depth rate; the acceleration is low-passed with this time constant [s].
ACC_TAU_S = 3.0
VALVE_SHARE = 0.7
#: The depth at which the pump delivers its rated rate (ACT_MB_RATE: 4500 dbar) [m].
PUMP_RATED_DEPTH_M = 4400.0
#: The PI integrates (learns the offset) while the depth-rate error is below this [m/s] ...
INTEGRATE_ERR_MPS = 0.1
#: ... or while the error is not closing by at least this acceleration [m/s^2].
CLOSING_ACC_MPS2 = 0.001
#: The ballast target may lead the engine's feedback by the planned rate times (ACT_MB_TAU_S + this) [s]:
#: a healthy engine trails a ramp by rate x tau (plus the status frame's latency); beyond that it is slower
#: than the parameters say, and the law commands only what the feedback achieves.
GAP_MARGIN_S = 2.0
#: The offset observer b = m_b - (M1 a + K_D0 w|w|) / g is valid below this depth (off the surface) ...
OBS_MIN_DEPTH_M = 3.0
#: ... and moving at least this fast [m/s]; its estimate is low-passed with this time constant [s].
OBS_MIN_W_MPS = 0.05
OBS_TAU_S = 10.0
#: The achieved ballast rate (telemetry, tests) is the feedback's rate low-passed with this constant [s].
RATE_TAU_S = 10.0
#: First descent's catch-up: a descent reset this close to the surface [m] follows its depth schedule ...
CATCH_START_DEPTH_M = 3.0
#: ... at most this much faster than commanded [m/s] (the descent-rate checks' margin: argo_3500m's mean
#: 0.36-0.44 m/s at 0.4), the schedule's lag beyond the start lag closed over this time constant [s] ...
CATCH_MAX_MPS = 0.05
CATCH_TAU_S = 60.0
#: ... and it ends once the lag beyond the start lag is below this [m] with the hull off the surface or at
#: this share of the commanded rate (a floating hull is still deciding: it has not left yet).
CATCH_END_M = 0.5
CATCH_AT_RATE = 0.95


class VerticalController:
    """Depth-rate control by ballast only, with the hull held vertical."""

    def __init__(
        self, model: ControlModel, gains: VerticalGains, limits: ActuatorLimits | None = None
    ) -> None:
        self.model = model
        self.gains = gains
        self.limits = limits if limits is not None else ActuatorLimits()
        self.rate = PidTerm(gains.rate_kp_kg_s_per_m, gains.rate_ki_kg_per_m, 0.0)
        self._settled_s = 0.0
        self._w_prev = math.nan
        self._acc = 0.0
        #: The ballast target the flight software integrates from this law's rates (own copy) [kg] ...
        self._target = math.nan
        #: ... the feedback of the tick before [kg] and its low-passed rate [kg/s].
        self._mb_prev = math.nan
        self.achieved_rate_kgps = 0.0
        #: The observed buoyancy offset [kg] (NaN until the hull is submerged and moving).
        self.observed_offset_kg = math.nan
        #: True while the last step's rate was bounded by the feedback (the engine slower than planned).
        self.engine_bound = False
        #: The hull's lag behind the first descent's depth schedule [m] (the rate error integrated from the
        #: surface start), the highest commanded rate on it [m/s], and whether the catch-up still runs.
        self._sched_m = 0.0
        self._sched_w_max = 0.0
        self.catching_up = False
        #: The rate the last step added to the commanded one [m/s] (telemetry, tests).
        self.catch_up_mps = 0.0

    def drag_ballast_kg(self, depth_rate_mps: float) -> float:
        """Ballast whose weight balances the axial drag at this depth rate (+ heavy when descending)."""
        return self.model.K_D0 * depth_rate_mps * abs(depth_rate_mps) / self.model.g

    @property
    def buoyancy_offset_kg(self) -> float:
        """The learnt buoyancy offset b [kg] (net mass ~ m_b - b): the ballast beyond the drag balance.

        In a steady vertical run the depth-rate error is zero and ``m_b = K_D0 w |w| / g + b``, so the PI
        term's integral part is the offset; the flight software hands it to the glide law at a mode change.
        NaN until the depth rate has been held (error < SETTLED_ERR_MPS, pump off its rate limit) for
        SETTLED_S: while the hull still accelerates (a first descent from the surface) the integral is the
        bumpless preset, not the offset.
        """
        if self._settled_s < SETTLED_S:
            return math.nan
        return self.rate.ki * self.rate.integral

    def reset(self, nav: NavState, rates: ActuatorRates | None = None) -> None:
        """Bumpless: the ballast command starts at the present ballast."""
        self.rate.preset(nav.m_b_kg - self.drag_ballast_kg(nav.depth_rate_mps))
        self._settled_s = 0.0
        self._w_prev = math.nan
        self._acc = 0.0
        self._target = nav.m_b_kg
        self._mb_prev = nav.m_b_kg
        self.achieved_rate_kgps = 0.0
        self.engine_bound = False
        self.observed_offset_kg = math.nan
        self._sched_m = 0.0
        self._sched_w_max = 0.0
        self.catching_up = nav.depth_m < CATCH_START_DEPTH_M
        self.catch_up_mps = 0.0

    def start_lag_m(self, w_d: float) -> float:
        """The depth a hull neutral at the start loses to a schedule at ``w_d`` reaching it [m].

        Two parts, both of the vehicle's model and parameters: the ballast ramp (the valve takes the drag's
        ballast ``K_D0 w_d^2 / g`` on at ACT_MB_BLEED over ``T``; the quasi-steady rate grows as the square
        root of the ballast, so the hull covers 2/3 of ``w_d T`` and trails by ``w_d T / 3``: 4.0 m at
        0.4 m/s), and the inertia (along its axis ``M1 w' = g m - K_D0 w^2``; linearised about ``w_d`` the
        hull approaches it with the time constant ``M1 / (2 K_D0 w_d)``, so it trails by ``M1 / (2 K_D0)``:
        5.3 m whatever the rate). The catch-up leaves this lag alone: only a hull off its ballast lags more.
        """
        rate = self.limits.m_b_bleed_rate_max_kgps
        if rate < self.limits.m_b_rate_max_kgps:
            rate = self.limits.m_b_rate_max_kgps
        ramp = w_d * self.drag_ballast_kg(w_d) / rate / 3.0 if rate > 0.0 else 0.0
        return ramp + self.model.M1 / (2.0 * self.model.K_D0)

    def _catch_up(self, w_d: float, w: float, depth_m: float, dt_s: float) -> float:
        """The rate to add to the commanded ``w_d`` on the first descent's depth schedule [m/s].

        A light hull floats until the valve has taken its offset on (~30 s for 0.3 kg) and then trails the
        schedule by that time at the commanded rate; a law that tracks the commanded rate keeps the lag for
        good. The lag is the schedule's rate error integrated, ``int (w_d - w) dt`` (the depth rate the law
        tracks, so a depth offset or a stuck depth sensor cannot hold the catch-up on). While the lag beyond
        the start lag is open the law asks for up to CATCH_MAX_MPS more. It ends for good with that lag
        closed once the hull has left the surface (CATCH_START_DEPTH_M: a hull that leaves within its start
        lag is on its schedule, one that floated longer, off its ballast, catches up) or is at the commanded
        rate; and once the command is no descent or falls below its highest (the sequencer's brake ahead of
        a park or profile depth must get the rate it asks for).
        """
        if not self.catching_up:
            return 0.0
        if w_d <= 0.0 or w_d < self._sched_w_max - 1e-6:
            self.catching_up = False
            return 0.0
        if w_d > self._sched_w_max:
            self._sched_w_max = w_d
        self._sched_m += (w_d - w) * dt_s
        excess = self._sched_m - self.start_lag_m(w_d)
        if excess < CATCH_END_M and (depth_m >= CATCH_START_DEPTH_M or w >= CATCH_AT_RATE * w_d):
            self.catching_up = False
            return 0.0
        extra = excess / CATCH_TAU_S
        return 0.0 if extra < 0.0 else (CATCH_MAX_MPS if extra > CATCH_MAX_MPS else extra)

    def step(self, nav: NavState, sp: Setpoint, dt_s: float, out: ActuatorRates) -> None:
        """One control step: write saturated (r_mrx_dot, gamma_dot, m_b_dot) into ``out``."""
        g = self.gains
        lim = self.limits
        u2 = limit_rate(
            g.gamma_k_1_s * wrap_pi(math.pi - nav.gamma_rad),
            nav.gamma_rad,
            lim.gamma_min_rad,
            lim.gamma_max_rad,
            lim.gamma_rate_max_rad_s,
            dt_s,
        )
        park = g.r_mrx_nose_down_m if sp.theta_d < 0.0 else g.r_mrx_nose_up_m
        park = clamp(park, lim.r_mrx_min_m, lim.r_mrx_max_m)
        u1 = limit_rate(
            g.mass_pos_k_1_s * (park - nav.r_mrx_m),
            nav.r_mrx_m,
            lim.r_mrx_min_m,
            lim.r_mrx_max_m,
            lim.r_mrx_rate_max_mps,
            dt_s,
        )
        w_d = -sp.u_d * math.sin(sp.theta_d)
        extra = self._catch_up(w_d, nav.depth_rate_mps, nav.depth_m, dt_s)
        self.catch_up_mps = extra
        w_d += extra
        if self._w_prev == self._w_prev and dt_s > 0.0:  # the depth rate's rate, low-passed (ACC_TAU_S)
            a = (nav.depth_rate_mps - self._w_prev) / dt_s
            self._acc += dt_s / (ACC_TAU_S + dt_s) * (a - self._acc)
        self._w_prev = nav.depth_rate_mps
        w = nav.depth_rate_mps
        # The offset from the vehicle's own measurements: the net weight g (m_b - b) accelerates the hull
        # (surge mass M1: it moves along its axis) against the axial drag. Off the surface only (a floating
        # hull's weight is carried by the waterline, not by b) and moving (else a is the estimator's noise).
        observing = nav.depth_m > OBS_MIN_DEPTH_M and abs(w) > OBS_MIN_W_MPS
        if observing:
            mdl = self.model
            b_raw = nav.m_b_kg - (mdl.M1 * self._acc + mdl.K_D0 * w * abs(w)) / mdl.g
            b_obs = self.observed_offset_kg
            if b_obs != b_obs:
                self.observed_offset_kg = b_raw
            else:
                self.observed_offset_kg = b_obs + dt_s / (OBS_TAU_S + dt_s) * (b_raw - b_obs)
        known = self.observed_offset_kg == self.observed_offset_kg
        e = w_d - w
        pid = self.rate.output(e, 0.0)
        m_cmd = self.drag_ballast_kg(w_d) + pid
        m_sat = clamp(m_cmd, lim.m_b_min_kg, lim.m_b_max_kg)
        raw = g.ballast_k_1_s * (m_sat - nav.m_b_kg)
        # Heavier is the valve (sea pressure pushes the oil back in), lighter the pump: a light hull's first
        # descent is bounded by how fast ballast can be taken on, and at the pump's rate a 0.3 kg offset alone
        # costs 200 s (docs/control.md, "The first descent of an off-ballast hull").
        bleed = lim.m_b_bleed_rate_max_kgps
        pump = lim.m_b_rate_max_kgps
        p0 = lim.m_b_pump0_rate_kgps
        if p0 > pump:  # the pump is faster against a lower sea pressure (rated at PUMP_RATED_DEPTH_M)
            frac = nav.depth_m / PUMP_RATED_DEPTH_M
            frac = 0.0 if frac < 0.0 else (1.0 if frac > 1.0 else frac)
            pump = p0 + (pump - p0) * frac
        # The valve's rate only while the hull, extrapolated PREDICT_S ahead at its present acceleration, is
        # still short of half the target depth rate (a light hull sitting at the surface): once the ballast
        # already moves it, taking on more at the valve's rate than the pump can give back overshoots (a heavy
        # hull's first descent went 126 m deep at 300 s instead of 106 with the valve's rate until 0.2 m/s).
        w_pred = nav.depth_rate_mps + PREDICT_S * self._acc
        rated = lim.m_b_rate_max_kgps
        # Once the offset is known and the hull near its target, heavier as fast as the pump gives back
        # (below): the water's density rise in a descent needs ~2 g/s more ballast, above the rated 1.5 g/s.
        near = known and -INTEGRATE_ERR_MPS < e < INTEGRATE_ERR_MPS
        # ... and, once known, while the ballast is short of the observed steady need drag(w_d) + b: that is
        # the equilibrium, so taking on up to it at the valve's rate cannot overshoot (a light hull, moving
        # but not yet at speed, took its last 0.1 kg at the rated rate in 40 s before).
        need = self.drag_ballast_kg(w_d) + self.observed_offset_kg if known else -math.inf
        short = nav.m_b_kg < need and abs(w_d) >= INTEGRATE_ERR_MPS  # in transit, not a hold
        valve = w_d * w_pred < VALVE_SHARE * w_d * w_d
        up_max = bleed if bleed > rated and (valve or short) else rated
        if near and not (valve or short) and pump > up_max:
            # near the target as fast as the pump gives back (not the valve's rate: an asymmetric limit
            # cycles, 10 g/s heavier against 4.5 g/s lighter)
            up_max = pump if pump < bleed else bleed
        u3 = limit_rate(raw, nav.m_b_kg, lim.m_b_min_kg, lim.m_b_max_kg, up_max if raw > 0.0 else pump, dt_s)
        if short and not valve and u3 > rated and u3 * dt_s > need - nav.m_b_kg:
            u3 = (need - nav.m_b_kg) / dt_s  # the valve up to the need, no further
            u3 = rated if u3 < rated else u3
        # The engine's own rate, measured: the target (integrated from the rates this law sent) may lead the
        # feedback by what a healthy engine trails at the planned rate; an engine slower than ACT_MB_* says
        # would otherwise let the target run away (at a quarter of the rates the 30 m argo_shallow descent
        # bled on for 90 s after the ascent began and sank to 103 m). Bounding the lead commands the rate
        # the feedback achieves, so a reversal acts at once and the planned stop point holds.
        mb = nav.m_b_kg
        if self._target != self._target:
            self._target = mb
        if self._mb_prev == self._mb_prev and dt_s > 0.0:
            self.achieved_rate_kgps += (
                dt_s / (RATE_TAU_S + dt_s) * ((mb - self._mb_prev) / dt_s - self.achieved_rate_kgps)
            )
        self._mb_prev = mb
        lead = self._target - mb
        lag_s = lim.m_b_tau_s + GAP_MARGIN_S
        bound = False
        if dt_s > 0.0:
            if u3 > 0.0 and lead + u3 * dt_s > up_max * lag_s:
                u3 = (up_max * lag_s - lead) / dt_s
                u3 = 0.0 if u3 < 0.0 else u3
                bound = True
            elif u3 < 0.0 and lead + u3 * dt_s < -pump * lag_s:
                u3 = (-pump * lag_s - lead) / dt_s
                u3 = 0.0 if u3 > 0.0 else u3
                bound = True
        self.engine_bound = bound
        # Anti-windup: the ballast engine is slow (rate-limited), so freeze on rate saturation too.
        r_up = up_max * (1.0 - 1e-9)
        r_max = pump * (1.0 - 1e-9)
        # ... and not while a large error is closing on its own: while the hull still accelerates from rest
        # (a first descent) the error is the hull's inertia, not an offset, and integrating it wound up
        # ~0.45 kg in 25 s (a heavy hull then overshot to 0.54 m/s). Near the target, or with an error that
        # stands still (an offset the proportional term alone cannot hold), the integral learns the offset.
        closing = e * self._acc > CLOSING_ACC_MPS2 * abs(e)
        if observing and self.rate.ki != 0.0:
            # While the hull moves the integral is the observed offset: a heavy hull's preset was the floating
            # hull's ballast, ~0.3 kg too heavy (it overshot to 0.51 m/s), and the integral alone trails the
            # descent's ramp (the water's density rise, ~2 g/s) by ramp / ki (0.36 instead of 0.4 m/s). The
            # drag model's error cancels: at w = w_d the feed-forward and the observer use the same K_D0.
            self.rate.integral = self.observed_offset_kg / self.rate.ki
        elif (-INTEGRATE_ERR_MPS < e < INTEGRATE_ERR_MPS) or not closing:
            self.rate.integrate(
                e,
                dt_s,
                m_cmd >= lim.m_b_max_kg or u3 >= r_up or (bound and raw > 0.0),
                m_cmd <= lim.m_b_min_kg or u3 <= -r_max or (bound and raw < 0.0),
            )
        held = abs(e) < SETTLED_ERR_MPS and -r_max < u3 < r_up and not bound
        self._settled_s = self._settled_s + dt_s if held else 0.0
        if not (math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            u1 = u2 = u3 = 0.0
        out.r_mrx_dot = u1
        out.gamma_dot = u2
        out.m_b_dot = u3
        t = self._target + u3 * dt_s  # as flight.py integrates it (range-clamped)
        self._target = clamp(t, lim.m_b_min_kg, lim.m_b_max_kg)

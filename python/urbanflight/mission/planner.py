"""The mission's planner collaborator (docs/mission.md): the scenario's planning policy
around `urbanflight.plan` for the route (first plan, replans, A* reroutes of a blocked
leg), the derated limits after a rotor failure, and the emergency primitives the
supervisor commands when the route cannot be flown on (a braking stop for the safe
hold, a landing, a downwind flight to a clear landing).

Everything here plans only; the closed loop flies what the supervisor hands it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._core import GRAVITY, ControlAllocator, Error, OccupancyMap, find_route
from ..planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan
from .adapt import drag_coeff_per_m, drag_disturbance, plan_with_speed_fallback, start_margin_limits
from .scenario import Scenario

__all__ = [
    "BRAKE_SPEED_MPS",
    "LANDING_DESCENT_SPEED_MPS",
    "HoldAuthority",
    "MissionPlanner",
    "balanced_thrust_n",
    "disturbance_at_rest",
    "planning_disturbance",
    "start_state",
]

# Planned speed of a landing's descent (m/s, vertical part).
LANDING_DESCENT_SPEED_MPS = 1.5
# The speed cap of a braking stop: the straight leg sheds the start speed down to it and
# stops at the end of the braking line (a lower cap would only make the stop longer).
BRAKE_SPEED_MPS = 1.0
# Downwind landing search: candidate points every DOWNWIND_STEP_M along the downwind flight's
# ground track, up to DOWNWIND_RANGE_M after its deceleration.
DOWNWIND_STEP_M = 10.0
DOWNWIND_RANGE_M = 200.0
# Margin on the predicted drift of a landing (its clear path is this many times longer).
DRIFT_MARGIN = 1.5


def _blocked(exc: Exception) -> bool:
    """The planner refused a leg because the whole-trajectory clearance test found it
    blocked (docs/planner.md "Obstacle clearance"): its message starts with "clearance:"."""
    return "clearance: " in str(exc)


def start_state(position, velocity, yaw_rad, acceleration=None) -> StartState:
    """The planner's start state at a position, velocity and yaw (acceleration zero unless given)."""
    start = StartState()
    start.position_m = position
    start.velocity_mps = velocity
    start.yaw_rad = float(yaw_rad)
    if acceleration is not None:
        start.acceleration_mps2 = np.asarray(acceleration, dtype=float)
    return start


def planning_disturbance(
    est, t_s: float, use: bool, max_air_rate_radps: float = math.inf
) -> DisturbanceEstimate:
    """The latest estimate for the planner, held constant over the plan: the estimator's
    rates (gust-driven, several m/s^3) extrapolated linearly over a 30 s plan would make
    up drag that never comes; replanning every few seconds refreshes the value instead.
    The air angular velocity is capped at max_air_rate_radps: a transient (a rotor
    failure's torque step read as drag torque) can exceed the body-rate budget of eq. (11),
    which the planner rejects, and the air's rotation is not held for a whole plan anyway."""
    if not use:
        return DisturbanceEstimate(time_s=t_s)
    w = np.asarray(est.air_angular_velocity_radps, dtype=float)
    n = float(np.linalg.norm(w))
    if n > max_air_rate_radps:
        w = w * (max_air_rate_radps / n)
    return DisturbanceEstimate(
        time_s=t_s,
        drag_accel_mps2=np.asarray(est.drag_accel_mps2),
        wind_mps=np.asarray(est.wind_mps),
        air_angular_velocity_radps=w,
    )


def disturbance_at_rest(dist: DisturbanceEstimate, coeff_per_m, wind_mps) -> DisturbanceEstimate:
    """dist with its horizontal drag replaced by the drag model's at zero velocity (level
    attitude: -c/m o (-w) |w| per axis), the vertical drag (which holds a mass error) kept;
    no drag model (the drag held over the plan)."""
    s = np.asarray(dist.drag_accel_mps2, dtype=float).copy()
    w = np.asarray(wind_mps, dtype=float)
    s[:2] = np.asarray(coeff_per_m, dtype=float)[:2] * w[:2] * np.abs(w[:2])
    return DisturbanceEstimate(
        time_s=dist.time_s,
        drag_accel_mps2=s,
        wind_mps=np.asarray(dist.wind_mps),
        air_angular_velocity_radps=np.asarray(dist.air_angular_velocity_radps),
    )


def balanced_thrust_n(vehicle, failed) -> tuple:
    """(largest total thrust with zero torque, yaw controllable) with rotors `failed` out:
    ControlAllocator.max_balanced_thrust_n (C++)."""
    alloc = ControlAllocator(vehicle)
    for r in failed:
        alloc.set_rotor_failed(int(r))
    return alloc.max_balanced_thrust_n, alloc.yaw_controllable


@dataclass
class HoldAuthority:
    """Can the derated vehicle hold a point in the estimated wind (docs/mission.md
    "Derated vehicle in a strong wind")? Specific forces per nominal mass (m/s^2)."""

    thrust_available_mps2: (
        float  # derated thrust limit (thrust_fraction_after_failure of the balanced thrust)
    )
    tilt_available_rad: float  # the planning tilt limit
    thrust_needed_mps2: float  # |g e_z - s_rest|: holding the drag at rest and the weight
    tilt_needed_rad: float  # its tilt
    horizontal_available_mps2: (
        float  # the largest horizontal force the vehicle can add while carrying its weight
    )
    drag_at_rest_mps2: float  # |s_rest| horizontal: the wind's push on the vehicle at rest
    wind_mps: np.ndarray  # the estimated wind (ENU)
    drift_speed_mps: float  # steady drift speed downwind when it cannot hold (0 when it can)

    @property
    def can_hold(self) -> bool:
        return (
            self.thrust_needed_mps2 <= self.thrust_available_mps2
            and self.tilt_needed_rad <= self.tilt_available_rad
        )

    @property
    def can_carry_weight(self) -> bool:
        return self.horizontal_available_mps2 > 0.0


class MissionPlanner:
    """The scenario's planning policy (planning limits, wind adaptation, reroutes,
    derating, emergency primitives) over one vehicle and occupancy map.

    Thread safety: not safe to share across threads while planning (the mission that owns
    it calls it from one thread); its inputs are not modified.
    """

    def __init__(
        self, scenario: Scenario, vehicle, occupancy: OccupancyMap | None, base_limits: PlannerLimits
    ):
        self.s = scenario
        self.vehicle = vehicle
        self.occupancy = occupancy
        self.base_limits = base_limits
        self.last_error: Exception | None = None  # why the last brake() found no line
        # The drag-coefficient scale k = c_true / c the mission has estimated (its
        # supervisor sets it, mission/drag_scale.py): the drag model's coefficient is
        # max(planner.drag_coeff_margin, k) x nominal: the margin already covers a true
        # scale up to itself, a k beyond it raises the coefficient to k; a k inside the
        # margin changes nothing (the estimate scatters by about 25 %, and planning a heavier
        # drag than the margin made plans fail their body-rate checks, docs/mission.md).
        # 1: not estimated or not observable yet.
        self.drag_scale = 1.0
        # How the last plan() got its plan (docs/mission.md "When a plan is refused"): "" as
        # designed (or slower), "start_margin", "nominal_drag_coeff" (both with the drag
        # model), "drag_blind" (the last resort: the drag at rest held, no model).
        self.last_fallback = ""

    # ----- the route -----------------------------------------------------------------
    def disturbance(self, est, t_s: float) -> DisturbanceEstimate:
        """The estimate the planner holds over a plan made at loop time t_s."""
        return planning_disturbance(
            est, t_s, self.s.planner.use_disturbance, 0.5 * self.base_limits.max_body_rate_radps
        )

    def plan(self, waypoints, limits, start, dist, est, velocity_mps=None) -> Trajectory:
        """One plan with `limits`. With planner.adapt_to_wind the planner models the drag at
        its own planned air velocity (mission/adapt.py: the vehicle's coefficients times
        max(planner.drag_coeff_margin, k), k the estimated drag scale, the wind that
        explains the drag measured at velocity_mps,
        the vehicle's velocity when the estimate was taken; None: the start's). A refused
        plan degrades in this order, keeping the drag model as long as any plan exists with
        it (docs/mission.md "When a plan is refused"; last_fallback says which one planned):
        slower (plan_with_speed_fallback); when the start's own drag needs more tilt than
        the check bound, the planner's 2 % check margin on the tilt spent (start_margin);
        the nominal coefficient instead of the margin (nominal_drag_coeff); only then the
        drag at rest held without the model (drag_blind)."""
        p = self.s.planner
        occ = self.occupancy
        self.last_fallback = ""
        if not p.adapt_to_wind:
            return plan(waypoints, limits=limits, obstacles=occ, start=start, disturbance=dist)
        if not p.use_disturbance:
            dist = DisturbanceEstimate(time_s=dist.time_s)
        min_speed = min(p.min_speed_mps, limits.max_speed_mps)
        k = max(p.drag_coeff_margin, self.drag_scale) if p.use_disturbance else 1.0
        modelled = drag_disturbance(dist, self.vehicle, start, velocity_mps, k)

        def attempt(lim, disturbance):
            return plan_with_speed_fallback(waypoints, lim, occ, start, disturbance, min_speed_mps=min_speed)

        try:
            return attempt(limits, modelled)
        except Error as exc:
            if not p.use_disturbance or _blocked(exc):
                raise
            refusal = exc
        # The drag at the start state itself needs more tilt than the check bound (a gust's
        # drag estimate while flying into it): no speed helps, the start is where it is. The
        # planner checks the tilt 2 % inside max_tilt_rad; spend that margin (the plan's tilt
        # stays within max_tilt_rad, the tracking reserve of from_vehicle is kept). The next
        # replan, a second later (supervisor), restores the margin.
        lim = start_margin_limits(limits, refusal, self.vehicle.max_tilt_rad)
        if lim is not None:
            try:
                traj = attempt(lim, modelled)
                self.last_fallback = "start_margin"
                return traj
            except Error as exc:
                if _blocked(exc):
                    raise
                refusal = exc
        else:
            lim = limits
        if k > 1.0:
            # The nominal coefficient (k = 1): the model still holds the drag measured at the
            # start, it no longer over-predicts it on faster headwind legs.
            nominal = drag_disturbance(dist, self.vehicle, start, velocity_mps, 1.0)
            try:
                traj = attempt(lim, nominal)
                self.last_fallback = "nominal_drag_coeff"
                return traj
            except Error as exc:
                if _blocked(exc):
                    raise
        # Last resort (after a rotor failure the derated thrust cannot hold the modelled drag
        # at cruise): plan holding the drag the vehicle meets at rest in the estimated wind
        # (the nominal model at v = 0, the vertical drag as estimated), without the model.
        # Flagged: plans.json "fallback", summary["drag_blind_plans"].
        rest = disturbance_at_rest(dist, drag_coeff_per_m(self.vehicle), est.wind_mps)
        traj = attempt(limits, rest)
        self.last_fallback = "drag_blind"
        return traj

    def reroute(self, start, goal) -> np.ndarray:
        """A* waypoints from `start` to `goal` (the scenario's search parameters)."""
        r = self.s.route
        route = find_route(
            self.occupancy,
            np.asarray(start, dtype=float),
            np.asarray(goal, dtype=float),
            resolution_m=r.search_resolution_m,
            vertical_resolution_m=r.vertical_resolution_m,
            clearance_weight=r.clearance_weight,
            clearance_radius_m=r.clearance_radius_m,
        )
        return np.asarray(route.waypoints, dtype=float)

    # ----- rotor failures ------------------------------------------------------------
    def derated_limits(self, failed) -> PlannerLimits:
        """The planning limits with failed rotors: thrust at thrust_fraction_after_failure of
        the torque-balanced thrust, half the yaw rate and yaw acceleration."""
        m = self.s.mission
        t_bal, _ = balanced_thrust_n(self.vehicle, failed)
        base = self.base_limits
        lim = base.copy()
        lim.max_thrust_mps2 = min(
            base.max_thrust_mps2, m.thrust_fraction_after_failure * t_bal / self.vehicle.mass_kg
        )
        lim.max_yaw_rate_radps = 0.5 * base.max_yaw_rate_radps
        lim.max_yaw_accel_radps2 = 0.5 * base.max_yaw_accel_radps2
        return lim

    def limits_after_failure(self, failed, est):
        """(derated limits, None) or (base limits, why the route cannot be flown on)."""
        m = self.s.mission
        vehicle = self.vehicle
        t_bal, yaw_ok = balanced_thrust_n(vehicle, failed)
        # The weight the rotors carry, from the estimate: the vertical drag estimate absorbs a
        # mass error (hover: T/m + s_z = g).
        need = vehicle.mass_kg * max(GRAVITY - float(np.asarray(est.drag_accel_mps2)[2]), 0.5 * GRAVITY)
        ratio = t_bal / need
        if not yaw_ok:
            return self.base_limits, f"rotors {failed} failed: yaw is not controllable"
        if ratio < m.min_thrust_to_weight_after_failure:
            return self.base_limits, (
                f"rotors {failed} failed: torque-balanced thrust {t_bal:.0f} N is {ratio:.2f} x the "
                f"estimated weight (< {m.min_thrust_to_weight_after_failure:g})"
            )
        return self.derated_limits(failed), None

    def hold_authority(self, failed, est) -> HoldAuthority:
        """The derated vehicle's authority against the estimated wind at rest: holding needs
        f = g e_z - s_rest (s_rest: the drag at rest in the estimated wind, nominal
        coefficients, the vertical part as estimated), within the derated thrust limit and
        the planning tilt limit. When it cannot hold, its largest horizontal force while
        carrying the weight, H = min(sqrt(f_max^2 - f_z^2), f_z tan(tilt_max)), balances
        the drag at the air speed |w| sqrt(H / |s_rest|): it drifts downwind at
        |w| (1 - sqrt(H / |s_rest|))."""
        lim = self.derated_limits(failed)
        wind = np.asarray(est.wind_mps, dtype=float)
        dist = DisturbanceEstimate(
            drag_accel_mps2=np.asarray(est.drag_accel_mps2, dtype=float), wind_mps=wind
        )
        s = np.asarray(disturbance_at_rest(dist, drag_coeff_per_m(self.vehicle), wind).drag_accel_mps2)
        f = np.array([-s[0], -s[1], GRAVITY - s[2]])
        f_z = max(float(f[2]), 0.0)
        f_max = float(lim.max_thrust_mps2)
        tilt_max = float(lim.max_tilt_rad)
        h_avail = 0.0 if f_max <= f_z else min(math.sqrt(f_max * f_max - f_z * f_z), f_z * math.tan(tilt_max))
        s_xy = float(math.hypot(s[0], s[1]))
        w_xy = float(math.hypot(wind[0], wind[1]))
        drift = 0.0
        if s_xy > h_avail:
            drift = w_xy * (1.0 - math.sqrt(h_avail / s_xy)) if s_xy > 0.0 else 0.0
        return HoldAuthority(
            thrust_available_mps2=f_max,
            tilt_available_rad=tilt_max,
            thrust_needed_mps2=float(np.linalg.norm(f)),
            tilt_needed_rad=float(math.atan2(math.hypot(f[0], f[1]), f[2])),
            horizontal_available_mps2=float(h_avail),
            drag_at_rest_mps2=s_xy,
            wind_mps=wind,
            drift_speed_mps=float(drift),
        )

    # ----- emergency primitives ------------------------------------------------------
    @staticmethod
    def drifting_disturbance(dist: DisturbanceEstimate, authority: HoldAuthority) -> DisturbanceEstimate:
        """The disturbance an emergency plan holds when the vehicle cannot hold against the
        wind: the horizontal drag scaled down to 70 % of the horizontal authority (the drag
        it meets drifting at its steady drift speed, or flying with the wind), the vertical
        drag (a mass error) as estimated. Unchanged when the vehicle can hold."""
        s = np.asarray(dist.drag_accel_mps2, dtype=float).copy()
        s_xy = float(math.hypot(s[0], s[1]))
        cap = 0.7 * authority.horizontal_available_mps2
        if s_xy > cap:
            s[:2] *= cap / s_xy
        return DisturbanceEstimate(
            time_s=dist.time_s,
            drag_accel_mps2=s,
            wind_mps=np.asarray(dist.wind_mps),
            air_angular_velocity_radps=np.asarray(dist.air_angular_velocity_radps),
        )

    def _brake_lines(self, start: StartState, limits: PlannerLimits, hold_z_m: float | None):
        """(limits with the speed capped at BRAKE_SPEED_MPS, [end points of candidate braking
        lines, shortest first]) from the start state along its horizontal velocity (or its
        heading when at rest), from the braking distance at the planning tilt up."""
        p0 = np.asarray(start.position_m, dtype=float)
        v0 = np.asarray(start.velocity_mps, dtype=float)
        z_end = float(p0[2] if hold_z_m is None else hold_z_m)
        speed_xy = float(math.hypot(v0[0], v0[1]))
        if speed_xy > 0.1:
            h = np.array([v0[0], v0[1], 0.0]) / speed_xy
        else:
            # Nearly at rest horizontally: a short line along the heading.
            h = np.array([math.cos(start.yaw_rad), math.sin(start.yaw_rad), 0.0])
        lim = limits.copy()
        lim.max_speed_mps = min(lim.max_speed_mps, BRAKE_SPEED_MPS)
        a_brake = max(0.5 * GRAVITY * math.tan(lim.max_tilt_rad), 0.5)
        d_min = speed_xy * speed_xy / (2.0 * a_brake) + 1.0
        ends = []
        for k in (1.0, 1.3, 1.7, 2.2, 3.0, 4.0):
            p1 = p0 + max(2.0, k * d_min) * h
            p1[2] = z_end
            ends.append(p1)
        return lim, ends

    def brake(
        self,
        start: StartState,
        limits: PlannerLimits,
        dist: DisturbanceEstimate,
        hold_z_m: float | None = None,
    ) -> Trajectory | None:
        """A planned stop from the moving start state: a straight braking line along the
        horizontal velocity, flown by the planner's moving-start primitives (a straight leg
        when the start is on the line, else the lateral correction that joins it, or the
        planner's stop primitive) with the speed capped at BRAKE_SPEED_MPS, so the start
        speed is shed within the planner's limits and the vehicle stops at the line's end.
        The line starts at the vehicle and ends at altitude hold_z_m (default: the
        start's); its length is the shortest feasible one of a few, from the braking distance
        at the planning tilt. Checked clear of the occupancy. None when no line plans (the
        caller then holds in place; last_error says why)."""
        p0 = np.asarray(start.position_m, dtype=float)
        lim, ends = self._brake_lines(start, limits, hold_z_m)
        self.last_error = None
        for p1 in ends:
            try:
                return plan(
                    np.array([p0, p1]), limits=lim, obstacles=self.occupancy, start=start, disturbance=dist
                )
            except Error as exc:
                self.last_error = exc
                if _blocked(exc):
                    break  # a longer line along the same direction is blocked too
        return None

    def landing(
        self, start: StartState, limits: PlannerLimits, dist: DisturbanceEstimate, drift_mps: np.ndarray
    ) -> Trajectory:
        """A planned landing from the moving start state: the braking line of brake() (when
        moving), then a descent to the ground (z = 0) along the line the vehicle is expected
        to drift on (drift_mps, horizontal), the speed capped at BRAKE_SPEED_MPS on the
        braking line and at LANDING_DESCENT_SPEED_MPS vertically on the descent (the corner
        between them is a stop). Planned without the occupancy (it ends on the ground, which
        the map counts as occupied); the caller checks that the drift line is clear
        (landing_clear). When the held horizontal drag leaves no room for the plan's own
        accelerations it is planned holding the vertical drag only. Raises what plan()
        raises for the last candidate."""
        p0 = np.asarray(start.position_m, dtype=float)
        v0 = np.asarray(start.velocity_mps, dtype=float)
        drift = np.asarray(drift_mps, dtype=float) * np.array([1.0, 1.0, 0.0])
        t_down = max(p0[2], 0.0) / LANDING_DESCENT_SPEED_MPS
        lim_brake, ends = self._brake_lines(start, limits, None)
        lim = limits.copy()
        lim.max_speed_mps = min(
            lim.max_speed_mps,
            max(lim_brake.max_speed_mps, math.hypot(LANDING_DESCENT_SPEED_MPS, float(np.linalg.norm(drift)))),
        )
        routes = []
        if math.hypot(v0[0], v0[1]) > 0.1:
            for p1 in ends:
                p2 = p1 + drift * t_down
                p2[2] = 0.0
                routes.append(np.array([p0, p1, p2]))
        p2 = p0 + drift * t_down
        p2[2] = 0.0
        routes.append(np.array([p0, p2]))
        s_v = np.asarray(dist.drag_accel_mps2, dtype=float) * np.array([0.0, 0.0, 1.0])
        calm = DisturbanceEstimate(
            time_s=dist.time_s, drag_accel_mps2=s_v, wind_mps=np.asarray(dist.wind_mps)
        )
        last: Exception = Error("landing: no route")
        for d in (dist, calm):
            for wp in routes:
                try:
                    return plan(wp, limits=lim, start=start, disturbance=d)
                except Error as exc:
                    last = exc
        raise last

    def landing_clear(self, p0, drift_mps) -> bool:
        """The drift of a landing from p0 (DRIFT_MARGIN x the predicted drift distance,
        down to the ground clearance) does not cross the occupancy."""
        if self.occupancy is None:
            return True
        p0 = np.asarray(p0, dtype=float)
        drift = np.asarray(drift_mps, dtype=float) * np.array([1.0, 1.0, 0.0])
        t_down = max(p0[2], 0.0) / LANDING_DESCENT_SPEED_MPS
        z_low = self.s.occupancy.ground_clearance_m + 0.5
        p1 = p0 + DRIFT_MARGIN * drift * t_down
        p1[2] = max(min(p0[2], z_low), 0.0)
        return bool(self.occupancy.segment_free(p0, p1))

    def _path_clear(self, points) -> bool:
        """The polyline through `points` (sampled finely: at most 0.5 m apart) is clear of the
        planning map above its ground clearance (points below it are not checked: the map
        counts the ground band as occupied)."""
        if self.occupancy is None:
            return True
        z_low = self.s.occupancy.ground_clearance_m + 0.5
        pts = np.asarray(points, dtype=float)
        for a, b in zip(pts[:-1], pts[1:]):
            if min(a[2], b[2]) < z_low:
                continue
            if not self.occupancy.segment_free(a, b):
                return False
        return True

    def downwind_flight(
        self, start: StartState, limits: PlannerLimits, dist: DisturbanceEstimate, authority: HoldAuthority
    ):
        """A flight with the wind planned in the air (mission/downwind.py, docs/mission.md
        "Downwind flight: planned in the air") and the landing at its end: (downwind
        trajectory with its duration set to the landing point, the landing's disturbance,
        the landing point). The reference is checked against `limits` with the drag at its own
        air velocity; its ground path, sampled, is checked clear of the planning map; the
        landing point is the first one on the cruise's ground track (every DOWNWIND_STEP_M,
        up to DOWNWIND_RANGE_M after the deceleration) from which the landing (landing(),
        planned from the reference's state there, with the drag of the cruise air speed held
        and the drift downwind) plans and is clear. Raises InfeasibleError saying why not."""
        from .._core import InfeasibleError
        from .downwind import CHECK_DT_S, downwind_trajectory, drag_level

        v = self.vehicle
        cm = np.asarray(v.drag_coeff_n_per_mps2, dtype=float) / float(v.mass_kg)
        s_z = float(np.asarray(dist.drag_accel_mps2, dtype=float)[2])
        v0 = np.asarray(start.velocity_mps, dtype=float)
        traj = downwind_trajectory(
            start.position_m,
            v0,
            start.yaw_rad,
            authority.wind_mps,
            cm,
            s_z,
            authority.horizontal_available_mps2,
            limits,
        )
        t_cruise = max(traj.t_decel_s, traj.yaw_blend_s)  # decelerated and heading over the ground
        max_speed = max(float(limits.max_speed_mps), float(math.hypot(v0[0], v0[1])))
        why = traj.check(limits, t_cruise + 1.0, max_speed)
        if why is not None:
            raise InfeasibleError(why)
        v_c = traj.sigma_c_mps * traj.h + traj.wind_mps
        speed_c = float(np.linalg.norm(v_c))
        if speed_c < 0.5:
            msg = f"downwind: the cruise drifts at {speed_c:.2f} m/s (no downwind to fly)"
            raise InfeasibleError(msg)
        w = np.asarray(authority.wind_mps, dtype=float)
        w_xy = math.hypot(w[0], w[1])
        drift = authority.drift_speed_mps * (
            np.array([w[0], w[1], 0.0]) / w_xy if w_xy > 1e-9 else np.zeros(3)
        )
        t_checked = 0.0
        for k in range(1, int(DOWNWIND_RANGE_M / DOWNWIND_STEP_M) + 1):
            t_q = t_cruise + k * DOWNWIND_STEP_M / speed_c
            tt = np.arange(t_checked, t_q + 0.5 * CHECK_DT_S, min(CHECK_DT_S, 0.5 / speed_c))
            _, pos, vel, _, _, yaw, _, _ = traj.kinematics(np.append(tt, t_q))
            if not self._path_clear(pos):
                msg = (
                    f"downwind: the ground track is blocked within {t_q:.1f} s "
                    f"(near ({pos[-1][0]:.0f}, {pos[-1][1]:.0f}, {pos[-1][2]:.0f}) m)"
                )
                raise InfeasibleError(msg)
            t_checked = t_q
            q, yaw_q = pos[-1], float(yaw[-1])
            s_c = drag_level(cm, vel[-1] - traj.wind_mps, yaw_q)[0]
            s_c[2] = s_z
            d_land = DisturbanceEstimate(
                time_s=dist.time_s,
                drag_accel_mps2=s_c,
                wind_mps=np.asarray(dist.wind_mps),
                air_angular_velocity_radps=np.asarray(dist.air_angular_velocity_radps),
            )
            try:
                land = self.landing(start_state(q, vel[-1], yaw_q), limits, d_land, drift)
            except Error:
                continue
            t_l = np.linspace(0.0, land.duration, max(2, int(land.duration / 0.05)))
            if self._path_clear(land.sample(t_l).position) and self.landing_clear(q, drift):
                traj.duration = float(t_q)
                return traj, d_land, q
        msg = f"downwind: no clear landing within {DOWNWIND_RANGE_M:g} m of the ground track"
        raise InfeasibleError(msg)

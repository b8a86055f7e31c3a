"""The mission supervisor (docs/mission.md "Mission supervisor"): a state machine over
the closed loop and the mission planner, both injected.

    HOVER ──first plan──> TRACKING <──> REPLANNING
                             │  rotor failure        │ derated limits
                             v                       v
                          DERATED <──────────────> REPLANNING
                             │ cannot fly on (thrust, yaw, three failed replans)
                             v
          SAFE_HOLD (can hold against the wind)   LANDING / DOWNWIND -> LANDING (cannot)
                             │                       │
                             └─────────> ENDED <─────┘   (also: goal, settle timeout,
                                                         duration limit, ground impact)

The closed loop (``_core.mission.ClosedLoop``) flies at 1 kHz in C++; the supervisor
decides when it follows which reference. Every transition is checked against
``TRANSITIONS`` and recorded in ``transitions`` as (t_s, from, to, reason).
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._core import Error, InvalidInputError
from ..planning import DisturbanceEstimate, StartState, Trajectory
from .downwind import DownwindTrajectory
from .drag_scale import DragScaleEstimator
from .planner import MissionPlanner, _blocked, start_state

__all__ = [
    "LANDING_SPEED_MPS",
    "TRANSITIONS",
    "MissionState",
    "MissionSupervisor",
    "PlanRecord",
    "Transition",
]

# A touchdown no faster than this is a landing (within mission.goal_radius_m of the goal,
# or at the end of the supervisor's LANDING), any other a ground impact (docs/mission.md
# "Ground contact").
LANDING_SPEED_MPS = 1.0
# Passed-point kinds that mean the vehicle has reached (or is turning at) a corner.
_CORNER_KINDS = ("original", "turn_entry", "turn_exit")
# Step of the loop while settling at the goal and while landing (s).
_SETTLE_STEP_S = 0.25
# A LANDING ends this long after the planned touchdown when the vehicle has not touched down.
_LANDING_TIMEOUT_S = 10.0


class MissionState(enum.Enum):
    HOVER = "hover"  # the initial hover at the start (the estimator learns the wind)
    TRACKING = "tracking"  # following the route's plan, nominal limits
    REPLANNING = "replanning"  # making a new plan from the current state (transient)
    DERATED = "derated"  # following the route with rotor(s) failed, derated limits
    SAFE_HOLD = "safe_hold"  # braking along a planned stop, then hovering for hold_duration_s
    DOWNWIND = "downwind"  # flying with the wind to a clear landing (cannot hold against it)
    LANDING = "landing"  # a planned descent to the ground
    ENDED = "ended"


S = MissionState
TRANSITIONS = {
    S.HOVER: {S.TRACKING},
    S.TRACKING: {S.REPLANNING, S.DERATED, S.ENDED},
    S.REPLANNING: {S.TRACKING, S.DERATED, S.SAFE_HOLD, S.LANDING, S.DOWNWIND},
    S.DERATED: {S.DERATED, S.REPLANNING, S.SAFE_HOLD, S.LANDING, S.DOWNWIND, S.ENDED},
    S.SAFE_HOLD: {S.ENDED},
    S.DOWNWIND: {S.LANDING, S.ENDED},
    S.LANDING: {S.ENDED},
    S.ENDED: set(),
}
del S


@dataclass
class Transition:
    t_s: float
    source: MissionState
    target: MissionState
    reason: str


@dataclass
class PlanRecord:
    """One plan of the mission: made at loop time t0_s through the global waypoints
    ``waypoint_indices`` (the first one is the line the vehicle joins). kind: "route" (the
    first plan and the replans), "brake" (the safe hold's stop), "landing", "downwind"."""

    t0_s: float
    trajectory: Trajectory
    waypoint_indices: list
    disturbance: DisturbanceEstimate
    replan_time_us: float
    energy_to_go_wh: float = math.nan
    t_end_flown_s: float = math.nan  # when the next plan replaced it (or the mission ended)
    weight_error_ratio: float = 0.0  # the estimator's m_model / m_true - 1 when it was made
    failed_rotors: list = field(default_factory=list)  # rotors known failed when it was made
    kind: str = "route"
    # The drag-coefficient scale k = c_true / c when it was made (mission/drag_scale.py)
    # and the velocity the disturbance estimate was taken at (the power prediction re-derives
    # the wind with k there; None: not known).
    drag_scale: float = 1.0
    estimate_velocity_mps: np.ndarray | None = None
    # How the planner got it when the drag-aware plan was refused (MissionPlanner.last_fallback):
    # "", "start_margin", "nominal_drag_coeff" or "drag_blind" (docs/mission.md).
    fallback: str = ""


class _MissionProgress:
    """The tqdm bar of a mission in simulated seconds: its total is the planned end time
    (updated at each replan, at most the duration limit, raised to the time flown while
    settling), and it ends at 100 % with the time flown. Not thread-safe (one per run)."""

    def __init__(self, planned_end_s: float, limit_s: float, desc: str):
        from tqdm import tqdm

        self.limit_s = limit_s
        self.bar = tqdm(
            total=round(min(planned_end_s, limit_s), 1),
            unit="sim s",
            disable=None,
            leave=True,
            desc=desc,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]",
        )

    def advance(self, t_s: float) -> None:
        t = round(t_s, 1)
        self.bar.total = max(self.bar.total, t)
        if t > self.bar.n:
            self.bar.update(t - self.bar.n)

    def replanned(self, planned_end_s: float) -> None:
        self.bar.total = max(round(min(planned_end_s, self.limit_s), 1), self.bar.n)
        self.bar.refresh()

    def finish(self, t_s: float) -> None:
        self.bar.total = round(t_s, 1)
        self.bar.n = round(t_s, 1)
        self.bar.refresh()
        self.bar.close()


def _turn_in_progress(traj: Trajectory, t_local: float) -> float | None:
    """End time (local) of the turn segment containing t_local, or None on a straight leg."""
    for seg in traj.segments:
        if seg["t0"] <= t_local < seg["t1"]:
            return float(seg["t1"]) if seg["kind"] == "turn" else None
    return None


def _passed_local_index(traj: Trajectory, t_local: float) -> int:
    """Largest input index of a corner the vehicle has reached by t_local (0 at the start)."""
    j = 0
    for w in traj.waypoints:
        if w["time"] <= t_local and w["kind"] in _CORNER_KINDS and w["source_index"] > j:
            j = int(w["source_index"])
    return j


class MissionSupervisor:
    """Flies a route with a closed loop and a mission planner (both injected) through the
    states of MissionState. ``start()`` hovers and makes the first plan, ``step()`` runs
    one decision step, ``run()`` steps until ENDED and finishes the loop's log.

    scenario: the validated Scenario (its mission and planner sections are read);
    loop: a ``_core.mission.ClosedLoop`` (not yet reset); planner: a MissionPlanner;
    waypoints: (N, 3) the route (the last is the goal); faults: [(time_s, apply(loop))]
    events (Fault.events()); progress: show a tqdm bar.

    Thread safety: not safe to share across threads (one supervisor per mission, called
    from one thread; the loop it drives may be read from others between steps).
    """

    def __init__(
        self, scenario, loop, planner: MissionPlanner, waypoints, *, faults=(), progress: bool = False
    ):
        self.s = scenario
        self.m = scenario.mission
        self.loop = loop
        self.planner = planner
        self.waypoints = np.asarray(waypoints, dtype=float)
        if self.waypoints.ndim != 2 or self.waypoints.shape[0] < 2 or self.waypoints.shape[1] != 3:
            msg = f"waypoints: must be N x 3 with N >= 2, got shape {self.waypoints.shape}"
            raise InvalidInputError(msg)
        self.goal = self.waypoints[-1].copy()
        self.pending = sorted(faults, key=lambda e: e[0])
        self.progress = progress
        self.bar: _MissionProgress | None = None
        self.state: MissionState | None = None
        self.transitions: list = []
        self.plans: list = []  # PlanRecord, in time order
        self.failed: list = []  # (t_s, message): failed replans
        self.reroutes: list = []  # (t_s, message of the blocked plan): A* reroutes
        self.n_fault_events = 0
        self.known_failed: list = []  # rotors the allocator flags failed, as detected
        self.t_rotor_failure: float | None = None
        self.hold: tuple | None = None  # (t_s, reason) once the route is left
        self.response = ""  # "hold", "land" or "downwind" once the route is left
        self.hold_brake = ""  # "planned" (a braking stop) or "in place" (no stop planned)
        self.landed = False  # touched down softly at the end of a LANDING
        self.end_reason = ""
        self.authority = None  # the HoldAuthority the route was left with
        self.limits = planner.base_limits
        self.tries_after_failure = 0
        self.next_replan = math.inf
        self.t_s = 0.0
        self._t_end_s = math.inf  # end of the current hold / landing
        self._downwind = None  # (limits, the landing's disturbance, drift velocity) of a DOWNWIND
        self._tol = 0.51 * self.m.dt_s  # run_until stops at the nearest step
        # The drag-coefficient scale k, fitted with the wind at each plan (docs/power.md section 6).
        self.drag_scale = DragScaleEstimator(planner.vehicle.drag_coeff_n_per_mps2)

    def _update_drag_scale(self) -> None:
        """Refit k on the log so far and hand it to the planner (planner.estimate_drag_scale
        with use_disturbance; else k stays 1)."""
        p = self.s.planner
        if p.estimate_drag_scale and p.use_disturbance:
            self.drag_scale.update(self.loop, float(self.loop.time_s))
            self.planner.drag_scale = self.drag_scale.scale

    # ----- transitions ---------------------------------------------------------------
    def _enter(self, target: MissionState, reason: str = "") -> None:
        if self.state is not None and target not in TRANSITIONS[self.state]:
            msg = f"mission supervisor: no transition {self.state.value} -> {target.value}"
            raise RuntimeError(msg)
        self.transitions.append(Transition(float(self.loop.time_s), self.state, target, reason))
        self.state = target

    def _fly_to(self, t_end_s: float, stop_at_event: bool = False) -> None:
        """loop.run_until(t_end_s), stopping at each pending fault event on the way to apply
        it (the events are consumed in time order). stop_at_event: return right after the
        first event applied (before t_end_s), so that the supervisor reacts to it at once."""
        loop = self.loop
        pending = self.pending
        while pending and pending[0][0] <= t_end_s:
            t_ev, apply = pending.pop(0)
            if t_ev > loop.time_s:
                loop.run_until(t_ev)
            apply(loop)
            self.n_fault_events += 1
            if stop_at_event:
                self.t_s = loop.time_s
                return
        loop.run_until(t_end_s)
        self.t_s = loop.time_s

    def ground_impact(self) -> bool:
        """The vehicle has touched the ground other than by a landing: at the goal, or at the
        end of a LANDING, no faster than LANDING_SPEED_MPS."""
        st = self.loop.state
        if st["touchdowns"] == 0:
            return False
        if st["impact_speed_mps"] <= LANDING_SPEED_MPS:
            if self.state is MissionState.LANDING or self.landed:
                return False
            if np.linalg.norm(np.asarray(st["position"]) - self.goal) <= self.m.goal_radius_m:
                return False
        return True

    def _record(self, traj: Trajectory, t0_s: float, idx: list, dist, us: float, kind: str) -> None:
        if self.plans:
            self.plans[-1].t_end_flown_s = t0_s
        self.plans.append(
            PlanRecord(
                t0_s,
                traj,
                list(idx),
                dist,
                us,
                weight_error_ratio=float(self.loop.weight_error_ratio),
                failed_rotors=list(self.known_failed),
                kind=kind,
                drag_scale=float(self.planner.drag_scale),
                estimate_velocity_mps=np.asarray(self.loop.state["velocity"], dtype=float).copy(),
                fallback=getattr(self.planner, "last_fallback", "") if kind == "route" else "",
            )
        )
        if isinstance(traj, DownwindTrajectory):
            # Not a planner trajectory: the loop follows it tabulated (to a little beyond its end,
            # where the landing takes over).
            tab = traj.table(traj.duration + 1.0)
            self.loop.set_tabulated_reference(
                t0_s,
                tab["dt_s"],
                tab["position"],
                tab["velocity"],
                tab["acceleration"],
                tab["jerk"],
                tab["yaw"],
                tab["yaw_rate"],
            )
        else:
            self.loop.set_reference(traj._core, t0_s)

    # ----- HOVER and the first plan --------------------------------------------------
    def start(self) -> None:
        """Place the vehicle at the start, hover mission.initial_hover_s (HOVER), make the
        first plan (rerouted by A* when a leg is blocked) and follow it (TRACKING). Raises
        what the planner raises when no first plan exists."""
        m, loop, wp = self.m, self.loop, self.waypoints
        yaw0 = StartState.facing(wp[0], wp[1]).yaw_rad
        loop.reset(wp[0], np.zeros(3), yaw0)
        self._enter(MissionState.HOVER, "start")
        t_first = 0.0
        first_start = None
        dist0 = DisturbanceEstimate()
        if m.initial_hover_s > 0.0:
            # Hover first so that the first plan already knows the wind (drag) at the start.
            loop.hold(wp[0], yaw0)
            self._fly_to(m.initial_hover_s)
            t_first = loop.time_s
            st = loop.state
            if np.linalg.norm(np.asarray(st["position"]) - wp[0]) <= m.replan_from_reference_within_m:
                # Holding: start from the commanded hover (the start, at rest, yaw0) as an on-track
                # replan does; the controller absorbs the hover error. From the measured state the
                # drift in a strong wind makes the first plan begin with a lateral correction whose
                # yaw can swing by up to 180 deg (docs/mission.md "First plan from the commanded hover").
                first_start = start_state(wp[0], np.zeros(3), yaw0)
            else:
                first_start = start_state(st["position"], st["velocity"], st["euler"][2])
            dist0 = self.planner.disturbance(loop.estimate, t_first)
            self._update_drag_scale()
        t0_wall = time.perf_counter_ns()
        first_idx = list(range(len(wp)))
        try:
            traj = self.planner.plan(
                wp, self.limits, first_start, dist0, loop.estimate, loop.state["velocity"]
            )
        except Error as exc:
            if not _blocked(exc):
                raise
            # A leg through the inflated occupancy (explicit waypoints): A* from the start.
            self.reroutes.append((t_first, str(exc)))
            p0 = wp[0] if first_start is None else np.asarray(first_start.position_m, dtype=float)
            new_wp = self.planner.reroute(p0, self.goal)
            first_idx = list(range(len(wp), len(wp) + len(new_wp)))
            self.waypoints = wp = np.vstack([wp, new_wp])
            traj = self.planner.plan(
                wp[first_idx], self.limits, first_start, dist0, loop.estimate, loop.state["velocity"]
            )
        first_us = (time.perf_counter_ns() - t0_wall) / 1e3
        self.plans.append(
            PlanRecord(
                t_first,
                traj,
                first_idx,
                dist0,
                first_us,
                weight_error_ratio=float(loop.weight_error_ratio),
                drag_scale=float(self.planner.drag_scale),
                estimate_velocity_mps=np.asarray(loop.state["velocity"], dtype=float).copy(),
                fallback=getattr(self.planner, "last_fallback", ""),
            )
        )
        loop.set_reference(traj._core, t_first)
        self.t_s = t_first
        period = m.replan_period_s
        self.next_replan = t_first + period if period > 0 else math.inf
        if self.progress:
            # Total: the planned mission time (the plan in force ends at t0 + duration), updated at
            # each replan; completed at the end with the time flown.
            self.bar = _MissionProgress(
                t_first + traj.duration, m.duration_limit_s, f"mission ({self.s.controller.type})"
            )
        self._enter(MissionState.TRACKING, "first plan")

    # ----- the decision step ---------------------------------------------------------
    def step(self) -> MissionState:
        """One decision step of the current state; returns the state after it."""
        st = self.state
        if st in (MissionState.TRACKING, MissionState.DERATED):
            self._step_route()
        elif st is MissionState.SAFE_HOLD:
            self._step_hold()
        elif st in (MissionState.DOWNWIND, MissionState.LANDING):
            self._step_landing()
        elif st is MissionState.ENDED:
            pass
        else:
            msg = f"mission supervisor: step() in state {st} (call start() first)"
            raise RuntimeError(msg)
        return self.state

    def run(self) -> None:
        """start() when not started, then step() until ENDED; finishes the loop's log."""
        if self.state is None:
            self.start()
        while self.state is not MissionState.ENDED:
            self.step()

    def _end(self, reason: str) -> None:
        self.end_reason = reason
        self._enter(MissionState.ENDED, reason)
        self.loop.finish()
        if self.bar is not None:
            self.bar.finish(self.loop.time_s)
        self.plans[-1].t_end_flown_s = self.loop.time_s

    def _step_route(self) -> None:
        """TRACKING / DERATED: fly to the next decision time (replan period, end of the plan,
        a fault event), then react: settle and end at the goal, derate on a new rotor
        failure, replan."""
        m, loop, tol = self.m, self.loop, self._tol
        cur = self.plans[-1]
        t = self.t_s
        t_plan_end = cur.t0_s + cur.trajectory.duration
        if t >= t_plan_end - tol:
            # The last plan is over: settle at the goal.
            st = loop.state
            done = (
                np.linalg.norm(st["velocity"]) < m.settle_speed_mps
                and np.linalg.norm(st["position"] - self.goal) < m.goal_radius_m
            )
            if done:
                return self._end("goal")
            if t >= t_plan_end + m.settle_timeout_s - tol:
                return self._end("settle timeout")
            if t >= m.duration_limit_s - tol:
                return self._end("duration limit")
            t_next = min(t + _SETTLE_STEP_S, t_plan_end + m.settle_timeout_s, m.duration_limit_s)
        else:
            if t >= m.duration_limit_s - tol:
                return self._end("duration limit")
            t_next = min(self.next_replan, t_plan_end, m.duration_limit_s)
        self._fly_to(t_next, stop_at_event=True)
        t = self.t_s
        if self.bar is not None:
            self.bar.advance(t)
        if self.ground_impact():
            return self._end("ground impact")  # crashed: the mission ends at the impact
        now_failed = list(loop.failed_rotors)
        if now_failed != self.known_failed and any(r not in self.known_failed for r in now_failed):
            # A rotor failure detected (the allocator's flag): derate the limits and replan at once,
            # or leave the route when the remaining rotors cannot carry on (docs/mission.md).
            self.known_failed = now_failed
            if self.t_rotor_failure is None:
                self.t_rotor_failure = t
            self._enter(MissionState.DERATED, f"rotors {now_failed} failed")
            self.limits, reason = self.planner.limits_after_failure(self.known_failed, loop.estimate)
            if reason is not None:
                return self._leave_route(reason)
            self.next_replan = t
        if t >= self.next_replan - tol:
            self.next_replan += m.replan_period_s
            self._replan(cur, t)
        return None

    def _replan(self, cur: PlanRecord, t: float) -> None:
        """REPLANNING (when a replan is due and possible): a new plan from the reference state
        on track or the measured state off it, through the remaining waypoints."""
        m, loop = self.m, self.loop
        t_local = t - cur.t0_s
        turn = _turn_in_progress(cur.trajectory, t_local)
        if turn is not None:
            # Replanning inside a coordinated turn would restart it from a curving, banked
            # state; wait for the straight leg after it (the period resumes there).
            self.next_replan = cur.t0_s + turn + m.dt_s
            return None
        if cur.trajectory.duration - t_local <= m.min_replan_horizon_s:
            return None
        j = _passed_local_index(cur.trajectory, t_local)
        idx = cur.waypoint_indices[j:]
        if len(idx) < 2:
            return None
        flying = self.state
        self._enter(MissionState.REPLANNING, "period" if flying is MissionState.TRACKING else "derated")
        st = loop.state
        ref = cur.trajectory.sample(t_local)
        start = self._start_from(st, ref)
        dist = self.planner.disturbance(loop.estimate, t)
        self._update_drag_scale()
        w0 = time.perf_counter_ns()
        try:
            new = self.planner.plan(
                self.waypoints[idx], self.limits, start, dist, loop.estimate, st["velocity"]
            )
            ok = True
        except Error as exc:  # infeasible from this state: keep the previous plan
            ok = False
            err = exc
            if _blocked(exc):
                # The remaining route is blocked from here: A* from the current state.
                try:
                    new_wp = self.planner.reroute(start.position_m, self.goal)
                    idx = list(range(len(self.waypoints), len(self.waypoints) + len(new_wp)))
                    self.waypoints = np.vstack([self.waypoints, new_wp])
                    new = self.planner.plan(
                        self.waypoints[idx], self.limits, start, dist, loop.estimate, st["velocity"]
                    )
                    self.reroutes.append((t, str(exc)))
                    ok = True
                except Error as exc2:
                    err = exc2
        if not ok:
            self.failed.append((t, str(err)))
            if self.t_rotor_failure is not None and self._route_plans()[-1].t0_s < self.t_rotor_failure:
                # No plan within the derated limits yet: retry in 1 s (estimates settle after the
                # failure transient), leave the route after three tries.
                self.tries_after_failure += 1
                if self.tries_after_failure >= 3:
                    return self._leave_route(f"no feasible plan after the rotor failure: {err}")
                self.next_replan = t + 1.0
        us = (time.perf_counter_ns() - w0) / 1e3
        if ok:
            self._record(new, t, idx, dist, us, "route")
            if self.plans[-1].fallback == "start_margin":
                # Planned in the tilt check margin for the start's drag: replan again soon, with the
                # margin, once the start transient is flown.
                self.next_replan = min(self.next_replan, t + 1.0)
            if self.bar is not None:
                self.bar.replanned(t + new.duration)
        self._enter(
            MissionState.DERATED if self.known_failed else MissionState.TRACKING,
            "replanned" if ok else "replan failed: previous plan kept",
        )
        return None

    def _route_plans(self) -> list:
        return [p for p in self.plans if p.kind == "route"]

    def _start_from(self, st: dict, ref):
        """The planner's start: the reference state while the vehicle is within
        replan_from_reference_within_m of it (the new plan joins the old one C2 and the
        controller keeps absorbing the small error), the measured state otherwise (gust,
        fault); the reference's acceleration in both."""
        off = np.linalg.norm(np.asarray(st["position"]) - ref.position[0])
        if off <= self.m.replan_from_reference_within_m:
            return start_state(ref.position[0], ref.velocity[0], ref.euler[0][2], ref.acceleration[0])
        return start_state(st["position"], st["velocity"], st["euler"][2], ref.acceleration[0])

    # ----- leaving the route: safe hold, landing, downwind ---------------------------
    def _leave_route(self, reason: str) -> None:
        """The route cannot be flown on: a safe hold when the derated vehicle can hold against
        the estimated wind, else a landing here when its drift on the way down is clear,
        else a flight downwind to the nearest clear landing (docs/mission.md "Derated vehicle
        in a strong wind")."""
        t = self.t_s
        self.hold = (t, reason)
        loop = self.loop
        st = loop.state
        est = loop.estimate
        cur = self.plans[-1]
        ref = cur.trajectory.sample(min(t - cur.t0_s, cur.trajectory.duration))
        start = self._start_from(st, ref)
        dist = self.planner.disturbance(est, t)
        self._update_drag_scale()
        auth = self.authority = self.planner.hold_authority(self.known_failed, est)
        lim = self.planner.derated_limits(self.known_failed) if self.known_failed else self.limits
        if auth.can_hold:
            return self._safe_hold(start, lim, dist, float(ref.position[0][2]), reason)
        drift = auth.drift_speed_mps * _unit_xy(auth.wind_mps)
        dist_e = self.planner.drifting_disturbance(dist, auth)
        why = (
            f"{reason}; cannot hold against the wind: needs {auth.thrust_needed_mps2:.1f} m/s^2 at "
            f"{math.degrees(auth.tilt_needed_rad):.0f} deg, has {auth.thrust_available_mps2:.1f} m/s^2 at "
            f"{math.degrees(auth.tilt_available_rad):.0f} deg"
        )
        p_now = np.asarray(start.position_m, dtype=float)
        if not auth.can_carry_weight:
            return self._land(start, lim, dist_e, drift, why + "; landing (it cannot carry its weight)")
        if self.planner.landing_clear(p_now, drift):
            return self._land(start, lim, dist_e, drift, why + "; landing (the drift is clear)")
        try:
            traj, dist_land, q = self.planner.downwind_flight(start, lim, dist, auth)
        except Error as exc:
            return self._land(start, lim, dist_e, drift, why + f"; landing (no downwind flight: {exc})")
        self.response = "downwind"
        self._record(traj, t, [], dist_land, 0.0, "downwind")
        self._downwind = (lim, dist_land, drift)
        self._t_end_s = min(t + traj.duration, self.m.duration_limit_s)
        why += f"; flying downwind to ({q[0]:.0f}, {q[1]:.0f}) m"
        self.hold = (t, why)
        return self._enter(MissionState.DOWNWIND, why)

    def _safe_hold(self, start, lim, dist, ref_z: float, reason: str) -> None:
        """SAFE_HOLD: brake along a planned stop (MissionPlanner.brake) at the altitude of the
        reference (no height given away), then hover mission.hold_duration_s; when no stop
        plans, hover where the vehicle is."""
        t = self.t_s
        self.response = "hold"
        z_hold = max(float(start.position_m[2]), ref_z)
        traj = self.planner.brake(start, lim, dist, hold_z_m=z_hold)
        if traj is not None:
            self.hold_brake = "planned"
            self._record(traj, t, [], dist, 0.0, "brake")
            t_stop = t + traj.duration
        else:
            self.hold_brake = "in place"
            st = self.loop.state
            p_hold = np.asarray(st["position"], dtype=float).copy()
            p_hold[2] = max(p_hold[2], ref_z)
            self.loop.hold(p_hold, float(st["euler"][2]))
            t_stop = t
        self._t_end_s = min(t_stop + self.m.hold_duration_s, self.m.duration_limit_s)
        self._enter(MissionState.SAFE_HOLD, reason)

    def _land(self, start, lim, dist, drift, why: str) -> None:
        t = self.t_s
        self.response = "land"
        self.hold = (t, why)
        try:
            traj = self.planner.landing(start, lim, dist, drift)
        except Error as exc:
            # No descent plans (the vehicle cannot carry its weight): hold where it is with what
            # thrust it has until it reaches the ground or the duration limit.
            st = self.loop.state
            self.loop.hold(np.asarray(st["position"], dtype=float), float(st["euler"][2]))
            self._t_end_s = self.m.duration_limit_s
            return self._enter(MissionState.LANDING, why + f"; no descent planned ({exc})")
        self._record(traj, t, [], dist, 0.0, "landing")
        self._t_end_s = min(t + traj.duration + _LANDING_TIMEOUT_S, self.m.duration_limit_s)
        self._enter(MissionState.LANDING, why)
        return None

    def _step_hold(self) -> None:
        """SAFE_HOLD: fly to the end of the hold (fault events applied on the way), then end."""
        self._fly_to(self._t_end_s)
        if self.bar is not None:
            self.bar.advance(self.t_s)
        self._end("ground impact" if self.ground_impact() else "safe hold")

    def _step_landing(self) -> None:
        """DOWNWIND / LANDING: fly in short steps; DOWNWIND -> LANDING at the end of the
        downwind plan; LANDING ends at the touchdown (a landing when no faster than
        LANDING_SPEED_MPS, else a ground impact) or at its timeout."""
        tol = self._tol
        t_next = min(self.t_s + _SETTLE_STEP_S, self._t_end_s)
        self._fly_to(t_next)
        if self.bar is not None:
            self.bar.advance(self.t_s)
        st = self.loop.state
        if st["touchdowns"] > 0:
            if self.state is MissionState.LANDING and st["impact_speed_mps"] <= LANDING_SPEED_MPS:
                self.landed = True
                return self._end("landed")
            return self._end("ground impact")
        if self.t_s >= self.m.duration_limit_s - tol:
            return self._end("duration limit")
        if self.t_s >= self._t_end_s - tol:
            if self.state is MissionState.DOWNWIND:
                ref_traj = self.plans[-1].trajectory
                s_end = ref_traj.sample(ref_traj.duration)
                start = self._start_from(st, s_end)
                lim, dist, drift = self._downwind
                self._update_drag_scale()
                try:
                    traj = self.planner.landing(start, lim, dist, drift)
                except Error as exc:
                    return self._end(f"no descent planned downwind ({exc})")
                self._record(traj, self.t_s, [], dist, 0.0, "landing")
                self._t_end_s = min(self.t_s + traj.duration + _LANDING_TIMEOUT_S, self.m.duration_limit_s)
                return self._enter(MissionState.LANDING, "downwind point reached")
            return self._end("landing timeout")
        return None


def _unit_xy(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = math.hypot(v[0], v[1])
    return np.zeros(3) if n < 1e-9 else np.array([v[0] / n, v[1] / n, 0.0])

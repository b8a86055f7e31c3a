"""The urban mission loop (docs/mission.md):

    city -> occupancy -> A* waypoints -> plan (obstacle query = occupancy)
         -> closed loop at 1 kHz (vehicle, drag estimator, tracking controller, allocation)
         -> every replan_period_s: replan from the vehicle's state through the remaining
            waypoints with the latest disturbance estimate -> ... -> goal
    then: required power of the flown references, battery check, summary.

The closed loop runs in C++ (``_core.mission.ClosedLoop``) following the planner's C++
trajectory directly; Python only decides when to replan.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .. import _core, power, vehicles, wind
from .._core import Error, InvalidInputError, OccupancyMap, find_route
from ..planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan
from .adapt import DragModel, plan_adapted
from .scenario import Scenario, default_scenario

__all__ = ["MissionResult", "PlanRecord", "Fault", "run_mission", "build_city", "build_wind", "planner_limits"]

# Passed-point kinds that mean the vehicle has reached (or is turning at) a corner.
_CORNER_KINDS = ("original", "turn_entry", "turn_exit")
# A touchdown within mission.goal_radius_m of the goal no faster than this is a landing,
# not a ground impact (docs/mission.md "Ground contact").
LANDING_SPEED_MPS = 1.0


def _blocked(exc: Exception) -> bool:
    """The planner refused a leg because the whole-trajectory clearance test found it
    blocked (docs/planner.md "Obstacle clearance"): its message starts with "clearance:"."""
    return "clearance: " in str(exc)


def _reroute(s: Scenario, occ, start, goal) -> np.ndarray:
    """A* waypoints from `start` to `goal` (the scenario's search parameters)."""
    route = find_route(occ, np.asarray(start, dtype=float), np.asarray(goal, dtype=float),
                       resolution_m=s.route.search_resolution_m,
                       vertical_resolution_m=s.route.vertical_resolution_m,
                       clearance_weight=s.route.clearance_weight,
                       clearance_radius_m=s.route.clearance_radius_m)
    return np.asarray(route.waypoints, dtype=float)


def _ground_impact(state: dict, goal, goal_radius_m: float) -> bool:
    """The vehicle has touched the ground other than by a landing at the goal."""
    if state["touchdowns"] == 0:
        return False
    landed = (np.linalg.norm(np.asarray(state["position"]) - goal) <= goal_radius_m
              and state["impact_speed_mps"] <= LANDING_SPEED_MPS)
    return not landed


@dataclass
class PlanRecord:
    """One plan of the mission: made at loop time t0_s through the global waypoints
    ``waypoint_indices`` (the first one is the line the vehicle joins)."""

    t0_s: float
    trajectory: Trajectory
    waypoint_indices: list
    disturbance: DisturbanceEstimate
    replan_time_us: float
    energy_to_go_wh: float = math.nan
    t_end_flown_s: float = math.nan  # when the next plan replaced it (or the mission ended)
    weight_error_ratio: float = 0.0  # the estimator's m_model / m_true - 1 when it was made
    failed_rotors: list = field(default_factory=list)  # rotors known failed when it was made


@dataclass
class MissionResult:
    scenario: Scenario
    summary: dict
    log: dict                 # time series at mission.log_rate_hz (numpy arrays)
    waypoints: np.ndarray     # the A* (or given) waypoints, (N, 3)
    raw_path: Optional[np.ndarray]
    plans: list               # PlanRecord, in time order
    power: dict               # time, power_w, energy_wh (cumulative), drawn_power_w, drawn_energy_wh,
                              # voltage_v (pack, predicted), over the log time grid
    city: object
    occupancy: OccupancyMap
    failed_replans: list = field(default_factory=list)  # (t_s, message)
    reroutes: list = field(default_factory=list)  # (t_s, message of the blocked plan): A* reroutes


FAULT_KINDS = ("rotor_failure", "sensor", "estimator_dropout")


@dataclass
class Fault:
    """A fault injected at loop time ``time_s`` (docs/montecarlo.md):

    * ``rotor_failure``: rotor ``rotor`` fails (the allocator redistributes over the
      others) for ``duration_s`` (default: to the end);
    * ``sensor``: white noise (std per 1 kHz step) and a constant bias on the measured
      velocity and body rates, for ``duration_s``;
    * ``estimator_dropout``: the disturbance estimator stops updating (the controller
      and the planner keep its last estimate) for ``duration_s``.
    """

    time_s: float
    kind: str
    duration_s: float = math.inf
    rotor: int = 0
    velocity_noise_std_mps: float = 0.0
    gyro_noise_std_radps: float = 0.0
    velocity_bias_mps: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    gyro_bias_radps: list = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def events(self):
        """[(time_s, apply(loop))]: the start and, for a finite duration, the end."""
        if self.kind not in FAULT_KINDS:
            raise InvalidInputError(f"fault kind = {self.kind!r}: must be one of {', '.join(FAULT_KINDS)}")
        if not (math.isfinite(self.time_s) and self.time_s >= 0.0) or not self.duration_s > 0.0:
            raise InvalidInputError(f"fault {self.kind}: time_s must be finite >= 0 and duration_s > 0")
        if self.kind == "rotor_failure":
            on = lambda loop: loop.set_rotor_failed(int(self.rotor), True)  # noqa: E731
            off = lambda loop: loop.set_rotor_failed(int(self.rotor), False)  # noqa: E731
        elif self.kind == "sensor":
            on = lambda loop: loop.set_sensor_fault(self.velocity_noise_std_mps, self.gyro_noise_std_radps,  # noqa: E731
                                                    np.asarray(self.velocity_bias_mps, dtype=float),
                                                    np.asarray(self.gyro_bias_radps, dtype=float))
            off = lambda loop: loop.set_sensor_fault()  # noqa: E731
        else:
            on = lambda loop: loop.set_estimator_dropout(True)  # noqa: E731
            off = lambda loop: loop.set_estimator_dropout(False)  # noqa: E731
        ev = [(float(self.time_s), on)]
        if math.isfinite(self.duration_s):
            ev.append((float(self.time_s + self.duration_s), off))
        return ev


class _MissionProgress:
    """The tqdm bar of a mission in simulated seconds: its total is the planned end time
    (updated at each replan, at most the duration limit, raised to the time flown while
    settling), and it ends at 100 % with the time flown. Not thread-safe (one per run)."""

    def __init__(self, planned_end_s: float, limit_s: float, desc: str):
        from tqdm import tqdm

        self.limit_s = limit_s
        self.bar = tqdm(total=round(min(planned_end_s, limit_s), 1), unit="sim s", disable=None, leave=True, desc=desc,
                        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s "
                                   "[{elapsed}<{remaining}]")

    def advance(self, t_s: float) -> None:
        t = round(t_s, 1)
        if t > self.bar.total:
            self.bar.total = t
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


def _advance(loop, t_end_s: float, pending: list, stop_at_event: bool = False) -> int:
    """loop.run_until(t_end_s), stopping at each pending fault event on the way to
    apply it; returns how many were applied (pending is consumed in time order).
    stop_at_event: return right after the first event applied (before t_end_s), so
    that the mission reacts to it at once."""
    n = 0
    while pending and pending[0][0] <= t_end_s:
        t_ev, apply = pending.pop(0)
        if t_ev > loop.time_s:
            loop.run_until(t_ev)
        apply(loop)
        n += 1
        if stop_at_event:
            return n
    loop.run_until(t_end_s)
    return n


def build_vehicle(s: Scenario):
    if s.vehicle.preset == "s1000":
        return vehicles.s1000(s.vehicle.takeoff_mass_kg)
    return getattr(vehicles, s.vehicle.preset)()


def build_city(s: Scenario):
    """(City, origin_lla or None): the embedded city, or GeoJSON / OpenStreetMap
    (.osm, .osm.pbf) footprints placed around the scenario's one origin
    (city.origin_lla; default: the footprints' centre, docs/formats.md)."""
    if s.city.source == "default":
        return wind.default_city(), None
    import os

    from ..io import city_from_geojson, city_from_osm

    path = s.city.source if os.path.isabs(s.city.source) else os.path.join(s.base_dir, s.city.source)
    reader = city_from_osm if path.lower().endswith((".osm", ".osm.pbf", ".pbf")) else city_from_geojson
    city = reader(path, origin_lla=s.city.origin_lla, level_height_m=s.city.level_height_m,
                  default_height_m=s.city.default_height_m)
    return city, city.origin_lla


def route_from_file(s: Scenario):
    """The waypoints of route.waypoints_file (None without one) in the scenario's one ENU
    frame: a .plan is placed around city.origin_lla (default: its home, which then becomes
    the scenario's origin), a CSV is ENU already (docs/formats.md)."""
    if s.route.waypoints_file is None:
        return None
    import os

    from ..io import read_waypoints

    f = s.route.waypoints_file
    path = f if os.path.isabs(f) else os.path.join(s.base_dir, f)
    waypoints, origin = read_waypoints(path, s.city.origin_lla)
    if origin is not None and s.city.origin_lla is None:
        s.city.origin_lla = [float(x) for x in origin]
    return np.asarray(waypoints, dtype=float)


def build_wind(s: Scenario, city, default_city: bool):
    """The wind field of the scenario (None for still air): urban + Dryden gusts (mean
    from the urban field at the start, seeded) + constant."""
    fields = []
    start = np.asarray(s.route.start_m, dtype=float)
    mean = np.asarray(s.wind.constant_mps, dtype=float).copy()
    if s.wind.urban:
        urban = wind.Urban() if default_city else wind.Urban(city)
        fields.append(urban)
        mean = mean + np.asarray(urban.velocity(0.0, start), dtype=float)
    if np.any(np.asarray(s.wind.constant_mps) != 0.0):
        fields.append(wind.Constant(np.asarray(s.wind.constant_mps, dtype=float)))
    if s.wind.gusts and s.wind.gust_wind_speed_20ft_mps > 0.0:
        fields.append(wind.Dryden(altitude_m=max(float(start[2]), 1.0),
                                  wind_speed_20ft_mps=s.wind.gust_wind_speed_20ft_mps,
                                  mean_wind_mps=mean, seed=s.seed, dt_s=s.mission.dt_s))
    if not fields:
        return None
    return fields[0] if len(fields) == 1 else wind.Sum(*fields)


def planner_limits(s: Scenario, vehicle) -> PlannerLimits:
    """The vehicle's limits less PlannerLimits.from_vehicle's tracking margins (docs/planner.md,
    "Defaults that track"), each replaced by the scenario's when it sets one."""
    p = s.planner
    margins = {}
    if p.max_tilt_deg is not None:  # a cap: at most the vehicle's own tilt
        margins["tilt_reserve_rad"] = max(0.0, vehicle.max_tilt_rad - math.radians(p.max_tilt_deg))
    for name in ("max_speed_mps", "thrust_fraction", "rate_fraction"):
        if getattr(p, name) is not None:
            margins[name] = getattr(p, name)
    return PlannerLimits.from_vehicle(vehicle, **margins)


def _planning_disturbance(est, t_s: float, use: bool, max_air_rate_radps: float = math.inf) -> DisturbanceEstimate:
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
    return DisturbanceEstimate(time_s=t_s, drag_accel_mps2=np.asarray(est.drag_accel_mps2),
                               wind_mps=np.asarray(est.wind_mps), air_angular_velocity_radps=w)


def _start_state(position, velocity, yaw_rad) -> StartState:
    """The planner's start state at a position, velocity and yaw (acceleration zero)."""
    start = StartState()
    start.position_m = position
    start.velocity_mps = velocity
    start.yaw_rad = float(yaw_rad)
    return start


def _plan(s: Scenario, vehicle, waypoints, limits, occ, start, dist, est, velocity_mps=None):
    """One plan: with the scenario's limits, adapted to the estimated wind and drag when
    planner.adapt_to_wind (mission/adapt.py), the drag predicted with the coefficient
    margin planner.drag_coeff_margin around the measured drag at velocity_mps (the
    vehicle's measured velocity when the estimate was taken; None: at rest).
    Returns (Trajectory, AdaptedPlan or None)."""
    p = s.planner
    if not p.adapt_to_wind:
        return plan(waypoints, limits=limits, obstacles=occ, start=start, disturbance=dist), None
    wind_hat = np.asarray(est.wind_mps, dtype=float) if p.use_disturbance else np.zeros(3)
    drag = DragModel.from_vehicle(vehicle, wind_hat)
    if p.use_disturbance and p.drag_coeff_margin != 1.0:
        drag = drag.with_coeff_margin(p.drag_coeff_margin, np.zeros(3) if velocity_mps is None else velocity_mps)
    kw = dict(max_tilt_with_drag_rad=math.radians(p.max_tilt_with_drag_deg),
              min_tilt_rad=min(math.radians(p.min_tilt_deg), limits.max_tilt_rad),
              min_speed_mps=min(p.min_speed_mps, limits.max_speed_mps))
    try:
        res = plan_adapted(waypoints, limits, occ, start, dist, drag, **kw)
    except Error:
        if not p.use_disturbance:
            raise
        # The held drag is the drag at the vehicle's current (fast) air velocity; a plan that
        # slows down meets less (after a rotor failure the derated thrust cannot hold the drag
        # at cruise: "hover is infeasible"). Plan once more holding the drag the vehicle meets
        # at rest in the estimated wind (the model above, vertical part as estimated); the
        # tilt check keeps predicting the drag at the plan's own velocities.
        res = plan_adapted(waypoints, limits, occ, start, disturbance_at_rest(dist, drag), drag, **kw)
    return res.trajectory, res


def disturbance_at_rest(dist: DisturbanceEstimate, drag: DragModel) -> DisturbanceEstimate:
    """dist with its horizontal drag replaced by the drag model's at zero velocity (level
    attitude: -c/m o (-w) |w| per axis), the vertical drag (which holds a mass error) kept."""
    s = np.asarray(dist.drag_accel_mps2, dtype=float).copy()
    w = np.asarray(drag.wind_mps, dtype=float)
    s[:2] = drag.coeff_over_mass[:2] * w[:2] * np.abs(w[:2])
    return DisturbanceEstimate(time_s=dist.time_s, drag_accel_mps2=s, wind_mps=np.asarray(dist.wind_mps),
                               air_angular_velocity_radps=np.asarray(dist.air_angular_velocity_radps))


def _turn_in_progress(traj: Trajectory, t_local: float) -> Optional[float]:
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


def run_mission(scenario: Optional[Scenario] = None, *, seed: Optional[int] = None,
                controller: Optional[str] = None, progress: bool = False, faults: Optional[list] = None,
                truth_vehicle=None) -> MissionResult:
    """Fly a scenario (default: the embedded default mission) and return a MissionResult.

    seed / controller override the scenario's. faults: a list of Fault injected at their
    times. truth_vehicle: the simulated vehicle (VehicleParams, same rotor layout) when
    it differs from the scenario's, which the planner, estimator and controller keep
    (Monte Carlo dispersions). Raises InvalidInputError for a bad
    scenario or a goal inside a building, InfeasibleError when no route or no first plan
    exists. A failed replan keeps the previous trajectory and is counted.
    """
    import copy

    s = copy.deepcopy(scenario) if scenario is not None else default_scenario()
    if seed is not None:
        s.seed = int(seed)
    if controller is not None:
        s.controller.type = controller
    s.validate()
    m = s.mission
    vehicle = build_vehicle(s)
    city, origin = build_city(s)
    if origin is not None:
        s.city.origin_lla = [float(x) for x in origin]
    # The route and the planner keep inflation_m + tracking_margin_m from the buildings; the
    # clearance criterion (and summary["inflation_m"]) is inflation_m.
    occ = OccupancyMap(city, resolution_m=s.occupancy.resolution_m,
                       inflation_m=s.occupancy.inflation_m + s.occupancy.tracking_margin_m,
                       ground_clearance_m=s.occupancy.ground_clearance_m, ceiling_m=s.occupancy.ceiling_m,
                       map_margin_m=s.occupancy.map_margin_m)
    start = np.asarray(s.route.start_m, dtype=float)
    file_waypoints = route_from_file(s)
    if file_waypoints is not None or s.route.waypoints_m is not None:
        waypoints = file_waypoints if file_waypoints is not None else np.asarray(s.route.waypoints_m, dtype=float)
        raw_path = None
        start = waypoints[0]
    else:
        route = find_route(occ, start, s.route.goal_m, resolution_m=s.route.search_resolution_m,
                           vertical_resolution_m=s.route.vertical_resolution_m,
                           clearance_weight=s.route.clearance_weight,
                           clearance_radius_m=s.route.clearance_radius_m)
        waypoints = np.asarray(route.waypoints, dtype=float)
        raw_path = np.asarray(route.raw_path, dtype=float)
    goal = waypoints[-1]
    route_length_m = float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1)))
    reroutes: list = []  # (t_s, reason): A* reroutes around a blocked leg
    field_ = build_wind(s, city, s.city.source == "default")
    base_limits = planner_limits(s, vehicle)
    limits = base_limits

    log_every = max(1, int(round(1.0 / (m.log_rate_hz * m.dt_s))))
    capacity_s = m.duration_limit_s + 1.0
    loop = _core.mission.ClosedLoop(vehicle, field_, s.controller.type, s.controller.baseline_gain_scale,
                                    s.seed, m.dt_s, log_every, capacity_s, truth_vehicle)
    pending = sorted((ev for f in (faults or []) for ev in f.events()), key=lambda e: e[0])
    n_fault_events = 0
    h = waypoints[1] - waypoints[0]
    yaw0 = math.atan2(h[1], h[0]) if math.hypot(h[0], h[1]) > 1e-9 else 0.0
    loop.reset(waypoints[0], np.zeros(3), yaw0)

    t_first = 0.0
    start_state = None
    dist0 = DisturbanceEstimate()
    if m.initial_hover_s > 0.0:
        # Hover first so that the first plan already knows the wind (drag) at the start.
        loop.hold(waypoints[0], yaw0)
        n_fault_events += _advance(loop, m.initial_hover_s, pending)
        t_first = loop.time_s
        st = loop.state
        if np.linalg.norm(np.asarray(st["position"]) - waypoints[0]) <= m.replan_from_reference_within_m:
            # Holding: start from the commanded hover (the start, at rest, yaw0) as a replan on
            # track does, and let the controller absorb the hover error. From the measured
            # state, a few decimetres of drift in a strong wind made the first plan begin with a
            # lateral correction whose yaw swung by up to 180 deg, and the yaw transient at the
            # allocator's limit overshot the tilt past 45 deg (Monte Carlo runs 513, 930).
            start_state = _start_state(waypoints[0], np.zeros(3), yaw0)
        else:
            start_state = _start_state(st["position"], st["velocity"], st["euler"][2])
        dist0 = _planning_disturbance(loop.estimate, t_first, s.planner.use_disturbance,
                                      0.5 * base_limits.max_body_rate_radps)
    t0_wall = time.perf_counter_ns()
    first_idx = list(range(len(waypoints)))
    try:
        traj, _ = _plan(s, vehicle, waypoints, limits, occ, start_state, dist0, loop.estimate,
                        loop.state["velocity"])
    except Error as exc:
        if not _blocked(exc):
            raise
        # A leg through the inflated occupancy (explicit waypoints): A* from the start.
        reroutes.append((t_first, str(exc)))
        p0 = waypoints[0] if start_state is None else np.asarray(start_state.position_m, dtype=float)
        new_wp = _reroute(s, occ, p0, goal)
        first_idx = list(range(len(waypoints), len(waypoints) + len(new_wp)))
        waypoints = np.vstack([waypoints, new_wp])
        traj, _ = _plan(s, vehicle, waypoints[first_idx], limits, occ, start_state, dist0, loop.estimate,
                        loop.state["velocity"])
    first_us = (time.perf_counter_ns() - t0_wall) / 1e3
    plans = [PlanRecord(t_first, traj, first_idx, dist0, first_us,
                        weight_error_ratio=float(loop.weight_error_ratio))]
    loop.set_reference(traj._core, t_first)

    failed: list = []
    known_failed: list = []   # rotors the allocator flags failed, as detected
    t_rotor_failure = None
    hold = None               # (t_s, reason) once a safe hold is commanded
    tries_after_failure = 0
    period = m.replan_period_s
    next_replan = t_first + period if period > 0 else math.inf
    bar = None
    if progress:
        # Total: the planned mission time (the plan in force ends at t0 + duration), updated at
        # each replan; completed at the end with the time flown.
        bar = _MissionProgress(t_first + traj.duration, m.duration_limit_s, f"mission ({s.controller.type})")
    t = t_first
    settle_step = 0.25
    tol = 0.51 * m.dt_s  # run_until stops at the nearest step
    while True:
        cur = plans[-1]
        t_plan_end = cur.t0_s + cur.trajectory.duration
        if t >= t_plan_end - tol:
            # The last plan is over: settle at the goal.
            st = loop.state
            done = (np.linalg.norm(st["velocity"]) < m.settle_speed_mps
                    and np.linalg.norm(st["position"] - goal) < m.goal_radius_m)
            if done or t >= t_plan_end + m.settle_timeout_s - tol or t >= m.duration_limit_s - tol:
                break
            t_next = min(t + settle_step, t_plan_end + m.settle_timeout_s, m.duration_limit_s)
        else:
            if t >= m.duration_limit_s - tol:
                break
            t_next = min(next_replan, t_plan_end, m.duration_limit_s)
        n_fault_events += _advance(loop, t_next, pending, stop_at_event=True)
        t = loop.time_s
        if bar is not None:
            bar.advance(t)
        if _ground_impact(loop.state, goal, m.goal_radius_m):
            break  # crashed: the mission ends at the impact (summary ground_impact)
        now_failed = list(loop.failed_rotors)
        if now_failed != known_failed and any(r not in known_failed for r in now_failed):
            # A rotor failure detected (the allocator's flag): derate the limits and replan
            # at once, or hold when the remaining rotors cannot carry on (docs/mission.md).
            known_failed = now_failed
            if t_rotor_failure is None:
                t_rotor_failure = t
            limits, reason = _limits_after_failure(s, vehicle, base_limits, known_failed, loop.estimate)
            if reason is not None:
                hold = (t, reason)
                break
            next_replan = t
        if t >= next_replan - tol:
            next_replan += period
            t_local = t - cur.t0_s
            turn = _turn_in_progress(cur.trajectory, t_local)
            if turn is not None:
                # Replanning inside a coordinated turn would restart it from a curving,
                # banked state; wait for the straight leg after it (the period resumes there).
                next_replan = cur.t0_s + turn + m.dt_s
                continue
            if cur.trajectory.duration - t_local > m.min_replan_horizon_s:
                j = _passed_local_index(cur.trajectory, t_local)
                idx = cur.waypoint_indices[j:]
                if len(idx) >= 2:
                    st = loop.state
                    ref = cur.trajectory.sample(t_local)
                    off = np.linalg.norm(np.asarray(st["position"]) - ref.position[0])
                    if off <= m.replan_from_reference_within_m:
                        # On track: continue from the commanded state, so the new plan joins
                        # the old one C2 and the controller keeps absorbing the small error.
                        start_state = _start_state(ref.position[0], ref.velocity[0], ref.euler[0][2])
                    else:
                        # Off track (gust, fault): restart from where the vehicle really is.
                        start_state = _start_state(st["position"], st["velocity"], st["euler"][2])
                    start_state.acceleration_mps2 = np.asarray(ref.acceleration[0], dtype=float)
                    dist = _planning_disturbance(loop.estimate, t, s.planner.use_disturbance,
                                                0.5 * base_limits.max_body_rate_radps)
                    w0 = time.perf_counter_ns()
                    try:
                        new, _ = _plan(s, vehicle, waypoints[idx], limits, occ, start_state, dist,
                                       loop.estimate, st["velocity"])
                        ok = True
                    except Error as exc:  # infeasible from this state: keep the previous plan
                        ok = False
                        err = exc
                        if _blocked(exc):
                            # The remaining route is blocked from here: A* from the current state.
                            try:
                                new_wp = _reroute(s, occ, start_state.position_m, goal)
                                idx = list(range(len(waypoints), len(waypoints) + len(new_wp)))
                                waypoints = np.vstack([waypoints, new_wp])
                                new, _ = _plan(s, vehicle, waypoints[idx], limits, occ, start_state, dist,
                                               loop.estimate, st["velocity"])
                                reroutes.append((t, str(exc)))
                                ok = True
                            except Error as exc2:
                                err = exc2
                    if not ok:
                        failed.append((t, str(err)))
                        if t_rotor_failure is not None and plans[-1].t0_s < t_rotor_failure:
                            # No plan within the derated limits yet: retry in 1 s (estimates
                            # settle after the failure transient), hold after three tries.
                            tries_after_failure += 1
                            if tries_after_failure >= 3:
                                hold = (t, f"no feasible plan after the rotor failure: {err}")
                                break
                            next_replan = t + 1.0
                    us = (time.perf_counter_ns() - w0) / 1e3
                    if ok:
                        cur.t_end_flown_s = t
                        plans.append(PlanRecord(t, new, list(idx), dist, us,
                                                weight_error_ratio=float(loop.weight_error_ratio),
                                                failed_rotors=list(known_failed)))
                        loop.set_reference(new._core, t)
                        if bar is not None:
                            bar.replanned(t + new.duration)
    if hold is not None and not _ground_impact(loop.state, goal, m.goal_radius_m):
        # Safe hold: hover where the vehicle is, at the altitude of its reference (no height
        # given away), for hold_duration_s; the summary reports it.
        st = loop.state
        ref_z = float(plans[-1].trajectory.sample(min(t - plans[-1].t0_s, plans[-1].trajectory.duration))
                      .position[0][2])
        p_hold = np.asarray(st["position"], dtype=float).copy()
        p_hold[2] = max(p_hold[2], ref_z)
        loop.hold(p_hold, float(st["euler"][2]))
        n_fault_events += _advance(loop, min(loop.time_s + m.hold_duration_s, m.duration_limit_s), pending)
    loop.finish()
    if bar is not None:
        bar.finish(loop.time_s)
    plans[-1].t_end_flown_s = loop.time_s
    log = loop.log()
    metrics = loop.metrics

    result = _assemble(s, vehicle, city, occ, waypoints, raw_path, goal, plans, failed, log, metrics)
    sm = result.summary
    sm["route_length_m"] = route_length_m
    sm["reroutes"] = len(reroutes)
    sm["fault_events"] = n_fault_events
    sm.update(_failure_summary(log, t_rotor_failure, known_failed, hold))
    # Ground contact (docs/mission.md "Ground contact") and the flown clearance: success
    # needs the goal, no impact and the inflation kept along the flown path.
    st = loop.state
    impact = _ground_impact(st, goal, m.goal_radius_m)
    sm["ground_impact"] = bool(impact)
    sm["impact_speed_mps"] = float(st["impact_speed_mps"]) if st["touchdowns"] else 0.0
    sm["impact_time_s"] = float(st["first_touchdown_time_s"]) if st["touchdowns"] else None
    sm["min_altitude_m"] = float(np.min(log["position"][:, 2]))
    sm["clearance_ok"] = bool(sm["min_clearance_m"] >= sm["inflation_m"])
    sm["reached_goal"] = bool(sm["reached_goal"] and not impact and sm["clearance_ok"])
    if impact:
        sm["safe_hold"] = False
    result.reroutes = reroutes
    return result


def balanced_thrust_n(vehicle, failed) -> tuple:
    """(largest total thrust with zero torque, yaw controllable) of the allocator's
    collective direction (the first column of the pseudo-inverse of the allocation
    matrix with the failed rotors' columns removed, as ControlAllocator::rebuild)."""
    b = np.asarray(vehicle.allocation_matrix(), dtype=float).copy()
    failed = [int(r) for r in failed]
    b[:, failed] = 0.0
    sv = np.linalg.svd(b, compute_uv=False)
    yaw_ok = bool(sv[3] > 1e-9 * sv[0])
    if yaw_ok:
        u = (b.T @ np.linalg.inv(b @ b.T))[:, 0]
    else:
        b3 = b[:3]
        u = (b3.T @ np.linalg.inv(b3 @ b3.T))[:, 0]
    active = [j for j in range(b.shape[1]) if j not in failed and u[j] > 1e-12]
    if not active:
        return 0.0, yaw_ok
    return float(min(vehicle.rotor_thrust_max_n / u[j] for j in active)), yaw_ok


def _limits_after_failure(s: Scenario, vehicle, base: PlannerLimits, failed, est):
    """(derated limits, None) or (base, reason to hold) after rotor failures."""
    from .adapt import copy_limits

    m = s.mission
    t_bal, yaw_ok = balanced_thrust_n(vehicle, failed)
    # The weight the rotors carry, from the estimate: the vertical drag estimate absorbs a
    # mass error (hover: T/m + s_z = g).
    g = 9.80665
    need = vehicle.mass_kg * max(g - float(np.asarray(est.drag_accel_mps2)[2]), 0.5 * g)
    ratio = t_bal / need
    if not yaw_ok:
        return base, f"rotors {failed} failed: yaw is not controllable"
    if ratio < m.min_thrust_to_weight_after_failure:
        return base, (f"rotors {failed} failed: torque-balanced thrust {t_bal:.0f} N is {ratio:.2f} x the "
                      f"estimated weight (< {m.min_thrust_to_weight_after_failure:g})")
    lim = copy_limits(base)
    lim.max_thrust_mps2 = min(base.max_thrust_mps2, m.thrust_fraction_after_failure * t_bal / vehicle.mass_kg)
    lim.max_yaw_rate_radps = 0.5 * base.max_yaw_rate_radps
    lim.max_yaw_accel_radps2 = 0.5 * base.max_yaw_accel_radps2
    return lim, None


def _failure_summary(log, t_fail, failed, hold) -> dict:
    """Rotor-failure fields of the summary: when it was detected, which rotors, the
    largest altitude loss after it (reference z - z, >= 0) and the safe hold."""
    out = {"rotor_failure_time_s": t_fail, "failed_rotors": list(failed), "safe_hold": hold is not None,
           "hold_reason": hold[1] if hold is not None else "", "hold_time_s": hold[0] if hold is not None else None,
           "altitude_loss_after_failure_m": 0.0}
    if t_fail is not None:
        k = log["time"] >= t_fail - 1e-9
        if np.any(k):
            loss = log["reference_position"][k, 2] - log["position"][k, 2]
            out["altitude_loss_after_failure_m"] = float(max(0.0, np.max(loss)))
    return out


def disc_normal_enu(euler) -> np.ndarray:
    """Body z (the rotor disc normal) in ENU from ZYX Euler angles (N, 3) [roll, pitch, yaw]."""
    e = np.asarray(euler, dtype=float)
    cr, sr, cp, sp = np.cos(e[:, 0]), np.sin(e[:, 0]), np.cos(e[:, 1]), np.sin(e[:, 1])
    cy, sy = np.cos(e[:, 2]), np.sin(e[:, 2])
    return np.stack([cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp], axis=1)


def mission_power_model(s: Scenario) -> "power.PowerModel":
    """The power model of the mission's prediction: the S1000 calibration with the
    airframe's own drag at the estimated free stream (docs/power.md, section 6)."""
    return power.PowerModel.s1000()


def _prediction_vehicle(vehicle, rec: PlanRecord, use_estimate: bool):
    """The vehicle a plan's power is predicted for: the estimated true mass
    m / (1 + eps_hat) when the planner uses the estimate, and only the rotors not known
    failed (the mean rotor of eq. 26 over the working ones)."""
    import copy

    v = copy.deepcopy(vehicle)
    if use_estimate:
        v.mass_kg = vehicle.mass_kg / (1.0 + rec.weight_error_ratio)
    keep = [i for i in range(vehicle.rotor_count) if i not in rec.failed_rotors]
    if rec.failed_rotors and keep:
        v.set_rotors(np.asarray(vehicle.rotor_positions_m)[keep], np.asarray(vehicle.rotor_spin)[keep],
                     np.asarray(vehicle.rotor_radius_m)[keep])
    return v


def _assemble(s, vehicle, city, occ, waypoints, raw_path, goal, plans, failed, log, metrics) -> MissionResult:
    t_log = log["time"]
    model = mission_power_model(s)
    # Required power of the flown reference: each plan over the interval it was flown.
    p_w = np.zeros_like(t_log)
    for k, rec in enumerate(plans):
        v_pred = _prediction_vehicle(vehicle, rec, s.planner.use_disturbance)
        prof_full = power.required_power(rec.trajectory, v_pred, disturbance=rec.disturbance, model=model)
        rec.energy_to_go_wh = float(prof_full.energy_wh)
        lo = rec.t0_s if k > 0 else -math.inf  # the initial hover: the first plan at its start (at rest)
        hi = plans[k + 1].t0_s if k + 1 < len(plans) else math.inf
        mask = (t_log >= lo - 1e-9) & (t_log < hi - 1e-9)
        if np.any(mask):
            tl = np.clip(t_log[mask] - rec.t0_s, 0.0, rec.trajectory.duration)
            p_w[mask] = power.required_power(rec.trajectory, v_pred, disturbance=rec.disturbance, t=tl,
                                             model=model).power_w
    energy_wh = np.concatenate([[0.0], np.cumsum(0.5 * (p_w[1:] + p_w[:-1]) * np.diff(t_log))]) / 3600.0
    # What the simulated vehicle draws: the same per-rotor model on its logged rotor thrusts,
    # disc normal and true free stream (docs/power.md, section 6).
    drawn = power.drawn_power(t_log, log["rotor_thrust_n"], disc_normal_enu(log["euler"]),
                              log["velocity"] - log["wind_true"], vehicle, model=model)
    drawn_wh = np.concatenate([[0.0], np.cumsum(0.5 * (drawn.power_w[1:] + drawn.power_w[:-1])
                                                * np.diff(t_log))]) / 3600.0
    b = s.battery
    battery = power.Battery(cells=b.cells, capacity_mah=b.capacity_mah, cell_voltage_v=b.cell_voltage_v,
                            usable_fraction=b.usable_fraction, reserve_fraction=b.reserve_fraction)
    verdict = power.battery_check({"time": t_log, "power_w": p_w}, battery)
    voltage = power.discharge(t_log, p_w, battery).voltage_v

    pos = log["position"]
    clearance = np.array([city.distance_to_nearest_building(p) for p in pos]) if len(city) else \
        np.full(len(pos), np.inf)
    tilt = np.arccos(np.clip(np.cos(log["euler"][:, 0]) * np.cos(log["euler"][:, 1]), -1.0, 1.0))
    final_error = float(np.linalg.norm(pos[-1] - goal))
    replan_us = [r.replan_time_us for r in plans[1:]]
    summary = {
        "reached_goal": bool(final_error <= s.mission.goal_radius_m),
        "final_distance_to_goal_m": final_error,
        "mission_time_s": float(t_log[-1]),
        "rms_position_error_m": float(metrics["rms_position_error_m"]),
        "max_position_error_m": float(metrics["max_position_error_m"]),
        "max_tilt_deg": float(math.degrees(max(metrics["max_tilt_rad"], float(np.max(tilt))))),
        "min_clearance_m": float(np.min(clearance)),
        "inflation_m": float(s.occupancy.inflation_m),
        # The one geodetic origin of the ENU frame (None: the embedded city has none).
        "origin_lla": None if s.city.origin_lla is None else [float(x) for x in s.city.origin_lla],
        "energy_wh": float(energy_wh[-1]),
        "battery_available_wh": float(verdict.energy_available_wh),
        "battery_margin_wh": float(verdict.margin_wh),
        "energy_drawn_wh": float(drawn.energy_wh),
        "energy_error_fraction": float(energy_wh[-1] / drawn.energy_wh - 1.0) if drawn.energy_wh > 0 else 0.0,
        "battery_voltage_at_goal_v": float(verdict.voltage_at_goal_v),
        "battery_min_voltage_v": float(verdict.min_voltage_v),
        "battery_time_to_cutoff_s": float(verdict.time_to_cutoff_s),
        "battery_cutoff_margin_s": float(verdict.cutoff_margin_s),
        "replans": len(plans) - 1,
        "failed_replans": len(failed),
        "max_replan_time_us": float(max(replan_us)) if replan_us else 0.0,
        "first_plan_time_us": float(plans[0].replan_time_us),
        "max_wind_mps": float(np.max(np.linalg.norm(log["wind_true"], axis=1))),
        "max_vorticity_radps": float(np.max(np.linalg.norm(log["air_angular_velocity_true"], axis=1))),
        "saturated_fraction": float(metrics["saturated_fraction"]),
        "waypoints": int(len(waypoints)),
        "route_length_m": float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))),
        "controller": s.controller.type,
        "seed": int(s.seed),
    }
    return MissionResult(scenario=s, summary=summary, log=log, waypoints=waypoints, raw_path=raw_path,
                         plans=plans, power={"time": t_log, "power_w": p_w, "energy_wh": energy_wh,
                                             "drawn_power_w": drawn.power_w, "drawn_energy_wh": drawn_wh,
                                             "voltage_v": voltage},
                         city=city, occupancy=occ, failed_replans=failed)

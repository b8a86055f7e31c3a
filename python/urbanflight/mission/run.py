"""The urban mission (docs/mission.md):

    city -> occupancy -> A* waypoints -> plan (obstacle query = occupancy)
         -> closed loop at 1 kHz (vehicle, drag estimator, tracking controller, allocation)
         -> every replan_period_s: replan from the vehicle's state through the remaining
            waypoints with the latest disturbance estimate -> ... -> goal
    then: required power of the flown references, battery check, summary.

The closed loop runs in C++ (``_core.mission.ClosedLoop``) following the planner's C++
trajectory directly; the mission supervisor (mission/supervisor.py, a state machine over
the loop and the mission planner of mission/planner.py) decides what it follows.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .. import _core, power, rotation, vehicles, wind
from .._core import (
    GRAVITY,
    ControlAllocator,
    DisturbanceEstimate,
    InvalidInputError,
    OccupancyMap,
    find_route,
)
from ..io import city_from_geojson, city_from_osm, read_waypoints
from ..planning import PlannerLimits
from .adapt import margin_wind
from .gains import gain_summary
from .planner import MissionPlanner, balanced_thrust_n, disturbance_at_rest
from .scenario import Scenario, default_scenario
from .supervisor import LANDING_SPEED_MPS, MissionState, MissionSupervisor, PlanRecord

__all__ = [
    "LANDING_SPEED_MPS",
    "Fault",
    "MissionResult",
    "MissionSetup",
    "PlanRecord",
    "balanced_thrust_n",
    "build_city",
    "build_supervisor",
    "build_wind",
    "disturbance_at_rest",
    "mission_result",
    "planner_limits",
    "run_mission",
]


@dataclass
class MissionResult:
    scenario: Scenario
    summary: dict
    log: dict  # time series at mission.log_rate_hz (numpy arrays)
    waypoints: np.ndarray  # the A* (or given) waypoints, (N, 3)
    raw_path: np.ndarray | None
    plans: list  # PlanRecord, in time order
    power: dict  # time, power_w, energy_wh (cumulative), drawn_power_w, drawn_energy_wh,
    # voltage_v (pack, predicted), over the log time grid
    city: object
    occupancy: OccupancyMap
    failed_replans: list = field(default_factory=list)  # (t_s, message)
    reroutes: list = field(default_factory=list)  # (t_s, message of the blocked plan): A* reroutes
    transitions: list = field(default_factory=list)  # (t_s, from, to, reason): the supervisor's states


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
            msg = f"fault kind = {self.kind!r}: must be one of {', '.join(FAULT_KINDS)}"
            raise InvalidInputError(msg)
        if not (math.isfinite(self.time_s) and self.time_s >= 0.0) or not self.duration_s > 0.0:
            msg = f"fault {self.kind}: time_s must be finite >= 0 and duration_s > 0"
            raise InvalidInputError(msg)
        if self.kind == "rotor_failure":
            on = lambda loop: loop.set_rotor_failed(int(self.rotor), True)
            off = lambda loop: loop.set_rotor_failed(int(self.rotor), False)
        elif self.kind == "sensor":
            on = lambda loop: loop.set_sensor_fault(
                self.velocity_noise_std_mps,
                self.gyro_noise_std_radps,
                np.asarray(self.velocity_bias_mps, dtype=float),
                np.asarray(self.gyro_bias_radps, dtype=float),
            )
            off = lambda loop: loop.set_sensor_fault()
        else:
            on = lambda loop: loop.set_estimator_dropout(True)
            off = lambda loop: loop.set_estimator_dropout(False)
        ev = [(float(self.time_s), on)]
        if math.isfinite(self.duration_s):
            ev.append((float(self.time_s + self.duration_s), off))
        return ev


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

    path = s.city.source if os.path.isabs(s.city.source) else os.path.join(s.base_dir, s.city.source)
    reader = city_from_osm if path.lower().endswith((".osm", ".osm.pbf", ".pbf")) else city_from_geojson
    city = reader(
        path,
        origin_lla=s.city.origin_lla,
        level_height_m=s.city.level_height_m,
        default_height_m=s.city.default_height_m,
    )
    return city, city.origin_lla


def route_from_file(s: Scenario):
    """The waypoints of route.waypoints_file (None without one) in the scenario's one ENU
    frame: a .plan is placed around city.origin_lla (default: its home, which then becomes
    the scenario's origin), a CSV is ENU already (docs/formats.md)."""
    if s.route.waypoints_file is None:
        return None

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
        fields.append(
            wind.Dryden(
                altitude_m=max(float(start[2]), 1.0),
                wind_speed_20ft_mps=s.wind.gust_wind_speed_20ft_mps,
                mean_wind_mps=mean,
                seed=s.seed,
                dt_s=s.mission.dt_s,
            )
        )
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


def run_mission(
    scenario: Scenario | None = None,
    *,
    seed: int | None = None,
    controller: str | None = None,
    progress: bool = False,
    faults: list | None = None,
    truth_vehicle=None,
) -> MissionResult:
    """Fly a scenario (default: the embedded default mission) and return a MissionResult.

    seed / controller override the scenario's. faults: a list of Fault injected at their
    times. truth_vehicle: the simulated vehicle (VehicleParams, same rotor layout) when
    it differs from the scenario's, which the planner, estimator and controller keep
    (Monte Carlo dispersions). Raises InvalidInputError for a bad
    scenario or a goal inside a building, InfeasibleError when no route or no first plan
    exists. A failed replan keeps the previous trajectory and is counted.
    """

    s = copy.deepcopy(scenario) if scenario is not None else default_scenario()
    if seed is not None:
        s.seed = int(seed)
    if controller is not None:
        s.controller.type = controller
    s.validate()
    setup = build_supervisor(s, faults=faults, truth_vehicle=truth_vehicle, progress=progress)
    setup.supervisor.run()
    return mission_result(setup)


@dataclass
class MissionSetup:
    """What run_mission flies with: the supervisor (holding the closed loop and the mission
    planner) and what the result needs besides it."""

    supervisor: MissionSupervisor
    vehicle: object
    city: object
    occupancy: OccupancyMap
    raw_path: np.ndarray | None
    route_length_m: float


def build_supervisor(
    s: Scenario, *, city=None, faults: list | None = None, truth_vehicle=None, progress: bool = False
) -> MissionSetup:
    """The mission of a validated scenario, ready to fly: vehicle, city (default: the
    scenario's; a given City is used as it is, with the urban wind over it), occupancy,
    route (A* or the scenario's waypoints), wind, the closed loop and the mission planner,
    wired into a MissionSupervisor (not started)."""
    m = s.mission
    vehicle = build_vehicle(s)
    if city is None:
        city, origin = build_city(s)
        if origin is not None:
            s.city.origin_lla = [float(x) for x in origin]
        default_city = s.city.source == "default"
    else:
        default_city = False
    # The route and the planner keep inflation_m + tracking_margin_m from the buildings; the
    # clearance criterion (and summary["inflation_m"]) is inflation_m.
    occ = OccupancyMap(
        city,
        resolution_m=s.occupancy.resolution_m,
        inflation_m=s.occupancy.inflation_m + s.occupancy.tracking_margin_m,
        ground_clearance_m=s.occupancy.ground_clearance_m,
        ceiling_m=s.occupancy.ceiling_m,
        map_margin_m=s.occupancy.map_margin_m,
    )
    start = np.asarray(s.route.start_m, dtype=float)
    file_waypoints = route_from_file(s)
    if file_waypoints is not None or s.route.waypoints_m is not None:
        waypoints = (
            file_waypoints if file_waypoints is not None else np.asarray(s.route.waypoints_m, dtype=float)
        )
        raw_path = None
    else:
        route = find_route(
            occ,
            start,
            s.route.goal_m,
            resolution_m=s.route.search_resolution_m,
            vertical_resolution_m=s.route.vertical_resolution_m,
            clearance_weight=s.route.clearance_weight,
            clearance_radius_m=s.route.clearance_radius_m,
        )
        waypoints = np.asarray(route.waypoints, dtype=float)
        raw_path = np.asarray(route.raw_path, dtype=float)
    route_length_m = float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1)))
    field_ = build_wind(s, city, default_city)
    planner = MissionPlanner(s, vehicle, occ, planner_limits(s, vehicle))
    log_every = max(1, int(round(1.0 / (m.log_rate_hz * m.dt_s))))
    capacity_s = m.duration_limit_s + 1.0
    loop = _core.mission.ClosedLoop(
        vehicle,
        field_,
        s.controller.type,
        s.controller.baseline_gain_scale,
        s.seed,
        m.dt_s,
        log_every,
        capacity_s,
        truth_vehicle,
    )
    events = [ev for f in (faults or []) for ev in f.events()]
    sup = MissionSupervisor(s, loop, planner, waypoints, faults=events, progress=progress)
    return MissionSetup(sup, vehicle, city, occ, raw_path, route_length_m)


def mission_result(setup: MissionSetup) -> MissionResult:
    """The MissionResult (summary, log, power) of a mission whose supervisor has ENDED."""
    sup = setup.supervisor
    if sup.state is not MissionState.ENDED:
        state = "not started" if sup.state is None else sup.state.value
        msg = f"supervisor.state = {state}: the mission must have ended (run() it first)"
        raise InvalidInputError(msg)
    s, loop = sup.s, sup.loop
    log = loop.log()
    result = _assemble(
        s,
        setup.vehicle,
        setup.city,
        setup.occupancy,
        sup.waypoints,
        setup.raw_path,
        sup.goal,
        sup.plans,
        sup.failed,
        log,
        loop.metrics,
        hold_in_place=_hold_in_place(sup),
    )
    sm = result.summary
    sm["route_length_m"] = setup.route_length_m
    sm["reroutes"] = len(sup.reroutes)
    sm["fault_events"] = sup.n_fault_events
    sm.update(_failure_summary(log, sup.t_rotor_failure, sup.known_failed, sup.hold))
    sm.update(gain_summary(log))
    # The drag-coefficient scale k = c_true / c estimated with the wind (docs/power.md
    # section 6): the last one, its one-sigma (None while never observed: no number, so that
    # the campaign's finite-summary criterion holds), and whether any window determined it.
    ds = sup.drag_scale
    sm["drag_scale"] = float(ds.scale)
    std = float(ds.current.scale_std)
    sm["drag_scale_std"] = std if math.isfinite(std) else None
    sm["drag_scale_observable"] = bool(any(f.observable for f in ds.history))
    # Ground contact (docs/mission.md "Ground contact") and the flown clearance: success
    # needs the goal, no impact and the inflation kept along the flown path.
    st = loop.state
    impact = sup.ground_impact()
    sm["ground_impact"] = bool(impact)
    sm["impact_speed_mps"] = float(st["impact_speed_mps"]) if st["touchdowns"] else 0.0
    sm["impact_time_s"] = float(st["first_touchdown_time_s"]) if st["touchdowns"] else None
    sm["min_altitude_m"] = float(np.min(log["position"][:, 2]))
    sm["clearance_ok"] = bool(sm["min_clearance_m"] >= sm["inflation_m"])
    sm["reached_goal"] = bool(sm["reached_goal"] and not impact and sm["clearance_ok"])
    # How the route was left after a rotor failure (docs/mission.md "Mission supervisor").
    sm["safe_hold"] = bool(sup.response == "hold" and not impact)
    sm["failure_response"] = sup.response
    sm["hold_brake"] = sup.hold_brake
    sm["landed"] = bool(sup.landed and not impact)
    sm["end_reason"] = sup.end_reason
    result.reroutes = sup.reroutes
    result.transitions = [
        (tr.t_s, None if tr.source is None else tr.source.value, tr.target.value, tr.reason)
        for tr in sup.transitions
    ]
    return result


def _hold_in_place(sup):
    """(time, rotors known failed) of a hold in place that no plan followed (the supervisor
    held where it was: no braking line, or no descent planned), else None."""
    if sup.hold is None:
        return None
    t_h = float(sup.hold[0])
    if any(p.t0_s >= t_h - 1e-9 for p in sup.plans):
        return None
    return t_h, list(sup.known_failed)


def _failure_summary(log, t_fail, failed, hold) -> dict:
    """Rotor-failure fields of the summary: when it was detected, which rotors, the
    largest altitude loss after it (reference z - z, >= 0) and the safe hold."""
    out = {
        "rotor_failure_time_s": t_fail,
        "failed_rotors": list(failed),
        "safe_hold": hold is not None,
        "hold_reason": hold[1] if hold is not None else "",
        "hold_time_s": hold[0] if hold is not None else None,
        "altitude_loss_after_failure_m": 0.0,
    }
    if t_fail is not None:
        k = log["time"] >= t_fail - 1e-9
        if np.any(k):
            loss = log["reference_position"][k, 2] - log["position"][k, 2]
            out["altitude_loss_after_failure_m"] = float(max(0.0, np.max(loss)))
    return out


def disc_normal_enu(euler) -> np.ndarray:
    """Body z (the rotor disc normal) in ENU from ZYX Euler angles (N, 3) [roll, pitch, yaw]."""
    return np.asarray(rotation.rotation_from_euler(np.asarray(euler, dtype=float).reshape(-1, 3)))[:, :, 2]


def mission_power_model(s: Scenario) -> power.PowerModel:  # noqa: ARG001 - a builder of the scenario, like build_vehicle
    """The power model of the mission's prediction: the S1000 calibration with the
    airframe's own drag at the estimated free stream (docs/power.md, section 6)."""
    return power.PowerModel.s1000()


def _prediction_vehicle(vehicle, rec: PlanRecord, use_estimate: bool):
    """The vehicle a plan's power is predicted for: the estimated true mass
    m / (1 + eps_hat) when the planner uses the estimate (all its rotors; after a failure
    _plan_power splits the thrust over them as the allocator does), with the drag
    coefficients k c, k the estimated drag scale of the plan (docs/power.md section 6)."""
    v = copy.deepcopy(vehicle)
    if use_estimate:
        v.mass_kg = vehicle.mass_kg / (1.0 + rec.weight_error_ratio)
        k = float(getattr(rec, "drag_scale", 1.0))
        if k != 1.0:
            v.drag_coeff_n_per_mps2 = np.asarray(vehicle.drag_coeff_n_per_mps2, dtype=float) * k
    return v


def _prediction_record(rec: PlanRecord, use_estimate: bool) -> PlanRecord:
    """rec with the wind of its prediction: the estimator inverted the measured drag with
    the nominal coefficients (and the true-mass estimate) at the velocity v0 of the
    estimate; with the estimated scale
    k the wind that explains the same drag is v0 - (v0 - w_hat) / sqrt(k)
    (adapt.margin_wind). rec itself is unchanged (its disturbance is the planner's record)."""
    k = float(getattr(rec, "drag_scale", 1.0))
    v0 = getattr(rec, "estimate_velocity_mps", None)
    if not use_estimate or k == 1.0 or v0 is None or rec.disturbance is None:
        return rec
    src = rec.disturbance
    d = DisturbanceEstimate()
    for name in (
        "time_s",
        "drag_accel_mps2",
        "drag_accel_rate_mps3",
        "wind_rate_mps2",
        "air_angular_velocity_radps",
        "air_angular_velocity_rate_radps2",
        "drag_coeff_per_m",
        "drag_model_ref_mps2",
    ):
        setattr(d, name, getattr(src, name))
    d.wind_mps = margin_wind(np.asarray(src.wind_mps, dtype=float), v0, k)
    return dataclasses.replace(rec, disturbance=d)


def rotor_thrust_shares(vehicle, failed_rotors) -> np.ndarray:
    """Each rotor's fraction of the total thrust when the allocator (C++ ControlAllocator,
    docs/allocation.md) gives a torque-free collective with ``failed_rotors`` out (0 for
    those). The allocation is linear in the thrust, so the shares hold at any thrust below
    saturation; with no rotor failed they are 1 / n on a symmetric vehicle."""
    alloc = ControlAllocator(vehicle)
    for r in failed_rotors:
        alloc.set_rotor_failed(int(r))
    thrust = np.asarray(alloc.step(vehicle.mass_kg * GRAVITY, [0.0, 0.0, 0.0]).rotor_thrust_n, dtype=float)
    return thrust / thrust.sum()


def _plan_power(rec: PlanRecord, vehicle, t, model) -> np.ndarray:
    """The predicted electrical power [W] of plan ``rec`` at its times ``t``. Without a
    known failure the mean rotor of eq. (26) (power.required_power). After one the working
    rotors carry unequal thrusts (the allocator balances the torques), and the power is
    convex in the thrust (~T^1.5 per rotor), so the mean rotor under-counts it: each rotor's
    power is evaluated at its share of the plan's thrust, in the plan's free stream (axial
    and edgewise parts from the profile's airspeed and angle of attack), with the same
    per-rotor model as the drawn energy (docs/power.md, section 6)."""
    prof = power.required_power(rec.trajectory, vehicle, disturbance=rec.disturbance, t=t, model=model)
    if not rec.failed_rotors:
        return np.asarray(prof.power_w, dtype=float)
    shares = rotor_thrust_shares(vehicle, rec.failed_rotors)
    v_ax = prof.airspeed_mps * prof.sin_alpha
    v_perp = prof.airspeed_mps * np.sqrt(np.maximum(0.0, 1.0 - prof.sin_alpha**2))
    n = len(prof.time)
    axis = np.tile([0.0, 0.0, 1.0], (n, 1))  # the disc normal; the free stream in its frame
    stream = np.stack([v_perp, np.zeros(n), v_ax], axis=1)
    return np.asarray(
        power.drawn_power(
            prof.time, prof.thrust_n[:, None] * shares[None, :], axis, stream, vehicle, model=model
        ).power_w,
        dtype=float,
    )


class _AtRest:
    """A reference at rest (zero velocity and acceleration) for ``duration`` s: what the
    loop flies while the supervisor holds in place without a plan. Read-only: safe to share."""

    def __init__(self, duration: float):
        self.duration = float(duration)

    def sample(self, t):
        from types import SimpleNamespace

        n = np.size(t)
        return SimpleNamespace(velocity=np.zeros((n, 3)), acceleration=np.zeros((n, 3)))


def _hold_record(s, log, plans, hold_in_place) -> PlanRecord | None:
    """The prediction of a hold in place (the supervisor held where it was, with no plan:
    no braking line or no descent planned): at rest from the hold's time on, with the wind
    estimate of that time, the weight error of the last plan and the rotors known failed."""
    if hold_in_place is None or not plans:
        return None
    t_h, known_failed = hold_in_place
    t_log = log["time"]
    dist = DisturbanceEstimate()
    dist.time_s = float(t_h)
    v0 = None
    if s.planner.use_disturbance:
        k = min(int(np.searchsorted(t_log, t_h)), len(t_log) - 1)
        dist.wind_mps = np.asarray(log["wind_hat"][k], dtype=float)
        v0 = np.asarray(log["velocity"][k], dtype=float)
    return PlanRecord(
        t0_s=float(t_h),
        trajectory=_AtRest(max(0.0, float(t_log[-1]) - t_h)),
        waypoint_indices=[],
        disturbance=dist,
        replan_time_us=0.0,
        weight_error_ratio=plans[-1].weight_error_ratio,
        failed_rotors=list(known_failed),
        kind="hold",
        drag_scale=plans[-1].drag_scale,
        estimate_velocity_mps=v0,
    )


def _assemble(
    s, vehicle, city, occ, waypoints, raw_path, goal, plans, failed, log, metrics, hold_in_place=None
) -> MissionResult:
    t_log = log["time"]
    model = mission_power_model(s)
    # Required power of the flown reference: each plan over the interval it was flown, and a
    # hold in place without a plan at rest from its start.
    p_w = np.zeros_like(t_log)
    hold = _hold_record(s, log, plans, hold_in_place)
    flown_refs = [*plans, hold] if hold is not None else plans
    for k, plan_rec in enumerate(flown_refs):
        v_pred = _prediction_vehicle(vehicle, plan_rec, s.planner.use_disturbance)
        rec = _prediction_record(plan_rec, s.planner.use_disturbance)
        n_full = max(201, int(math.ceil(rec.trajectory.duration / power.DEFAULT_SAMPLE_PERIOD_S)) + 1)
        t_full = np.linspace(0.0, rec.trajectory.duration, n_full)
        p_full = _plan_power(rec, v_pred, t_full, model)
        plan_rec.energy_to_go_wh = float(np.sum(0.5 * (p_full[1:] + p_full[:-1]) * np.diff(t_full))) / 3600.0
        lo = rec.t0_s if k > 0 else -math.inf  # the initial hover: the first plan at its start (at rest)
        hi = flown_refs[k + 1].t0_s if k + 1 < len(flown_refs) else math.inf
        mask = (t_log >= lo - 1e-9) & (t_log < hi - 1e-9)
        if np.any(mask):
            tl = np.clip(t_log[mask] - rec.t0_s, 0.0, rec.trajectory.duration)
            p_w[mask] = _plan_power(rec, v_pred, tl, model)
    energy_wh = np.concatenate([[0.0], np.cumsum(0.5 * (p_w[1:] + p_w[:-1]) * np.diff(t_log))]) / 3600.0
    # What the simulated vehicle draws: the same per-rotor model on its logged rotor thrusts,
    # disc normal and true free stream (docs/power.md, section 6).
    drawn = power.drawn_power(
        t_log,
        log["rotor_thrust_n"],
        disc_normal_enu(log["euler"]),
        log["velocity"] - log["wind_true"],
        vehicle,
        model=model,
    )
    drawn_wh = (
        np.concatenate([[0.0], np.cumsum(0.5 * (drawn.power_w[1:] + drawn.power_w[:-1]) * np.diff(t_log))])
        / 3600.0
    )
    b = s.battery
    battery = power.Battery(
        cells=b.cells,
        capacity_mah=b.capacity_mah,
        cell_voltage_v=b.cell_voltage_v,
        usable_fraction=b.usable_fraction,
        reserve_fraction=b.reserve_fraction,
    )
    verdict = power.battery_check({"time": t_log, "power_w": p_w}, battery)
    voltage = power.discharge(t_log, p_w, battery).voltage_v

    pos = log["position"]
    clearance = (
        np.array([city.distance_to_nearest_building(p) for p in pos])
        if len(city)
        else np.full(len(pos), np.inf)
    )
    tilt = np.asarray(rotation.tilt_from_euler(np.asarray(log["euler"], dtype=float).reshape(-1, 3)))
    final_error = float(np.linalg.norm(pos[-1] - goal))
    route_plans = [r for r in plans if r.kind == "route"]  # not the brake / landing / downwind plans
    replan_us = [r.replan_time_us for r in route_plans[1:]]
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
        "replans": len(route_plans) - 1,
        "failed_replans": len(failed),
        # Plans made without the drag model (the last resort when no drag-aware plan exists).
        "drag_blind_plans": sum(r.fallback == "drag_blind" for r in route_plans),
        "max_replan_time_us": float(max(replan_us)) if replan_us else 0.0,
        "first_plan_time_us": float(plans[0].replan_time_us),
        "max_wind_mps": float(np.max(np.linalg.norm(log["wind_true"], axis=1))),
        "max_vorticity_radps": float(np.max(np.linalg.norm(log["air_angular_velocity_true"], axis=1))),
        "saturated_fraction": float(metrics["saturated_fraction"]),
        "waypoints": len(waypoints),
        "route_length_m": float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))),
        "controller": s.controller.type,
        "seed": int(s.seed),
    }
    return MissionResult(
        scenario=s,
        summary=summary,
        log=log,
        waypoints=waypoints,
        raw_path=raw_path,
        plans=plans,
        power={
            "time": t_log,
            "power_w": p_w,
            "energy_wh": energy_wh,
            "drawn_power_w": drawn.power_w,
            "drawn_energy_wh": drawn_wh,
            "voltage_v": voltage,
        },
        city=city,
        occupancy=occ,
        failed_replans=failed,
    )

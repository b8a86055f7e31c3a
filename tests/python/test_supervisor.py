"""The mission supervisor (mission/supervisor.py): every state and transition driven with
real collaborators (the C++ closed loop, the mission planner) in small scenarios: short
hovers and legs in a constant wind, a rotor failure, a wind beyond the derated authority.
The safe hold's brake is checked against the planner limits by numerical differentiation
of the flown reference, and the land / downwind decision against the closed-form authority."""

from __future__ import annotations

import math

import numpy as np
import pytest

import urbanflight as uf
from urbanflight import mission
from urbanflight.mission import Fault
from urbanflight.mission.downwind import downwind_trajectory
from urbanflight.mission.planner import LANDING_DESCENT_SPEED_MPS, MissionPlanner, balanced_thrust_n
from urbanflight.mission.run import build_supervisor, mission_result
from urbanflight.mission.supervisor import TRANSITIONS, MissionState

G = 9.80665
S = MissionState
# Two small buildings far away: the occupancy map (buildings + margin) then covers the test area.
CORNERS = [[-200.0, -200.0, 2.0, 2.0, 5.0], [200.0, 200.0, 2.0, 2.0, 5.0]]


def scenario(*, wind=(0.0, 0.0, 0.0), mass_kg=9.5, waypoints=None, duration_s=30.0, **mission_fields):
    s = mission.default_scenario()
    s.vehicle.takeoff_mass_kg = mass_kg
    s.wind.urban = False
    s.wind.gusts = False
    s.wind.constant_mps = list(wind)
    s.route.waypoints_m = waypoints or [[0.0, 0.0, 20.0], [60.0, 0.0, 20.0]]
    s.mission.duration_limit_s = duration_s
    s.mission.hold_duration_s = 2.0
    for k, v in mission_fields.items():
        setattr(s.mission, k, v)
    return s.validate()


def fly(s, *, buildings=(), faults=()):
    city = uf.wind.City(buildings=np.array(list(buildings) + CORNERS, dtype=float))
    setup = build_supervisor(s, city=city, faults=list(faults))
    setup.supervisor.run()
    return setup.supervisor, mission_result(setup)


def pairs(sup):
    return [(tr.source, tr.target) for tr in sup.transitions]


def rotor_failure(t_s=4.0, rotor=2):
    return [Fault(time_s=t_s, kind="rotor_failure", rotor=rotor)]


def test_every_recorded_transition_is_in_the_table_and_ended_is_final():
    assert TRANSITIONS[S.ENDED] == set()
    assert set(TRANSITIONS) == set(MissionState)
    sup, _ = fly(scenario(), faults=rotor_failure())
    for a, b in pairs(sup)[1:]:
        assert b in TRANSITIONS[a], (a, b)
    with pytest.raises(RuntimeError, match="no transition ended -> tracking"):
        sup._enter(S.TRACKING)


def test_hover_then_tracking_then_replanning_then_goal():
    s = scenario(replan_period_s=2.0)
    sup, r = fly(s)
    p = pairs(sup)
    assert p[0] == (None, S.HOVER)
    assert p[1] == (S.HOVER, S.TRACKING)
    # HOVER lasts initial_hover_s, at the start point (the controller holds it).
    t_track = sup.transitions[1].t_s
    assert t_track == pytest.approx(s.mission.initial_hover_s, abs=2e-3)
    hover = r.log["time"] < t_track
    assert np.max(np.linalg.norm(r.log["position"][hover] - s.route.waypoints_m[0], axis=1)) < 0.2
    # Replans come at least a period apart, each back to TRACKING.
    replans = [tr for tr in sup.transitions if tr.target is S.REPLANNING]
    assert len(replans) >= 2
    assert all(b.t_s - a.t_s >= s.mission.replan_period_s - 2e-3 for a, b in zip(replans, replans[1:]))
    assert (S.REPLANNING, S.TRACKING) in p
    assert p[-1] == (S.TRACKING, S.ENDED)
    assert sup.end_reason == "goal"
    pos = np.asarray(sup.loop.state["position"])
    assert np.linalg.norm(pos - s.route.waypoints_m[-1]) < s.mission.goal_radius_m
    assert r.summary["end_reason"] == "goal"
    assert r.summary["reached_goal"]


def test_duration_limit_and_settle_timeout_end_the_mission():
    sup, r = fly(scenario(duration_s=6.0))
    assert sup.end_reason == "duration limit"
    assert sup.state is S.ENDED
    assert r.log["time"][-1] == pytest.approx(6.0, abs=0.02)
    # A goal radius no flight meets: the settle timeout after the plan's end ends it.
    sup, _ = fly(scenario(goal_radius_m=1e-4, settle_timeout_s=0.5))
    assert sup.end_reason == "settle timeout"
    plan_end = sup.plans[-1].t0_s + sup.plans[-1].trajectory.duration
    assert sup.transitions[-1].t_s == pytest.approx(plan_end + 0.5, abs=0.01)


def test_rotor_failure_derates_and_replans_within_the_derated_thrust():
    s = scenario()
    sup, r = fly(s, faults=rotor_failure(4.0))
    p = pairs(sup)
    assert (S.TRACKING, S.DERATED) in p
    assert (S.DERATED, S.REPLANNING) in p
    assert (S.REPLANNING, S.DERATED) in p
    t_fail = next(tr.t_s for tr in sup.transitions if tr.target is S.DERATED)
    assert t_fail == pytest.approx(4.0, abs=2e-3)
    # The plan made after the failure keeps the derated thrust: 0.9 of the torque-balanced thrust
    # of seven rotors, by the plan's own samples (mass-normalised thrust).
    t_bal, yaw_ok = balanced_thrust_n(sup.planner.vehicle, [2])
    f_max = s.mission.thrust_fraction_after_failure * t_bal / sup.planner.vehicle.mass_kg
    assert yaw_ok
    assert f_max < sup.planner.base_limits.max_thrust_mps2
    after = [rec for rec in sup.plans if rec.t0_s >= t_fail]
    assert after
    assert after[0].failed_rotors == [2]
    smp = after[0].trajectory.sample(np.linspace(0.0, after[0].trajectory.duration, 2000))
    assert np.max(smp.thrust) <= f_max * (1.0 + 1e-6)
    assert sup.end_reason == "goal"
    assert r.summary["reached_goal"]
    assert r.summary["failed_rotors"] == [2]


def _numerical_derivatives(t, p):
    v = np.gradient(p, t, axis=0)
    a = np.gradient(v, t, axis=0)
    return v, a


def test_safe_hold_brakes_along_a_planned_stop_within_the_planner_limits():
    # Seven rotors give ~1.4x the weight; asking for 3x makes the supervisor leave the route at
    # once, at cruise, in a wind it can hold against: SAFE_HOLD with a planned brake. (At 7 s:
    # the drag-aware first plan is still accelerating at 5 s, and the speed of a brake from an
    # accelerating start rises by a0^2 / (2 j) first; tests/cpp/test_planning_accel_start.cpp.)
    s = scenario(wind=(0.0, 5.0, 0.0), min_thrust_to_weight_after_failure=3.0)
    sup, r = fly(s, faults=rotor_failure(7.0))
    assert pairs(sup)[-2:] == [(S.DERATED, S.SAFE_HOLD), (S.SAFE_HOLD, S.ENDED)]
    assert sup.end_reason == "safe hold"
    assert sup.hold_brake == "planned"
    sm = r.summary
    assert sm["safe_hold"]
    assert sm["failure_response"] == "hold"
    assert not sm["reached_goal"]
    brake = sup.plans[-1]
    assert brake.kind == "brake"
    assert brake.t0_s == pytest.approx(7.0, abs=2e-3)
    lim = sup.planner.derated_limits([2])
    # The flown reference (logged at 100 Hz) over the brake, differentiated numerically.
    t, ref = r.log["time"], r.log["reference_position"]
    k = (t >= brake.t0_s) & (t <= brake.t0_s + brake.trajectory.duration)
    v, a = _numerical_derivatives(t[k], ref[k])
    speed = np.linalg.norm(v, axis=1)
    v0 = float(np.linalg.norm(brake.trajectory.sample(0.0).velocity[0]))
    assert v0 > 5.0  # it really braked from cruise
    step = np.max(np.linalg.norm(np.diff(ref[k], axis=0), axis=1))
    assert step <= 1.05 * v0 * 0.01  # no position step: at most one sample of the start speed
    assert np.max(speed) <= v0 * 1.01
    assert speed[-1] < 0.05  # at rest at the end of the brake
    # Thrust and tilt the reference needs with the drag the plan held (ENU, z up).
    f = a[2:-2] + np.array([0.0, 0.0, G]) - np.asarray(brake.disturbance.drag_accel_mps2)
    tilt = np.arctan2(np.linalg.norm(f[:, :2], axis=1), f[:, 2])
    assert np.max(tilt) <= lim.max_tilt_rad + math.radians(0.5)
    assert np.max(np.linalg.norm(f, axis=1)) <= lim.max_thrust_mps2 * 1.01
    # Body rate of the planned attitude, from finite differences of its quaternion (w, x, y, z).
    tt = np.linspace(0.0, brake.trajectory.duration, 4001)
    q = brake.trajectory.sample(tt).quaternion
    dq = np.gradient(q, tt, axis=0)
    w, x, y, z = q.T
    # body rate = 2 conj(q) dq/dt (vector part, body frame), its norm bounded by eq. (11)
    wx = 2 * (w * dq[:, 1] - x * dq[:, 0] - y * dq[:, 3] + z * dq[:, 2])
    wy = 2 * (w * dq[:, 2] + x * dq[:, 3] - y * dq[:, 0] - z * dq[:, 1])
    wz = 2 * (w * dq[:, 3] - x * dq[:, 2] + y * dq[:, 1] - z * dq[:, 0])
    assert np.max(np.sqrt(wx * wx + wy * wy + wz * wz)[2:-2]) <= lim.max_body_rate_radps * 1.02
    yaw = np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    assert np.max(np.abs(np.gradient(yaw, tt))[2:-2]) <= lim.max_yaw_rate_radps * 1.02
    # Then the vehicle hovers hold_duration_s at the brake's end, at the reference's altitude.
    end = brake.trajectory.sample(brake.trajectory.duration).position[0]
    assert r.log["time"][-1] == pytest.approx(brake.t0_s + brake.trajectory.duration + 2.0, abs=0.02)
    assert end[2] == pytest.approx(20.0, abs=0.05)
    assert np.linalg.norm(r.log["position"][-1] - end) < 1.0
    assert sm["max_tilt_deg"] < 45.0
    assert sm["rms_position_error_m"] < 0.5


def _authority_closed_form(s, wind_mps):
    """Hold needs f = (c w^2 / m, g) against 0.9 x the torque-balanced thrust of seven rotors
    (per nominal mass) at the planning tilt limit: (can hold, needed, available)."""
    v = uf.vehicles.s1000(s.vehicle.takeoff_mass_kg)
    c = float(np.asarray(v.drag_coeff_n_per_mps2)[0])
    s_xy = c * wind_mps**2 / v.mass_kg
    need = math.hypot(G, s_xy)
    t_bal, _ = balanced_thrust_n(v, [2])
    have = s.mission.thrust_fraction_after_failure * t_bal / v.mass_kg
    tilt = math.atan2(s_xy, G)
    return need <= have and tilt <= mission.planner_limits(s, v).max_tilt_rad, need, have


@pytest.mark.parametrize(("wind_mps", "expect"), [(6.0, "hold"), (15.0, "land")])
def test_land_decision_follows_the_derated_authority_against_the_wind(wind_mps, expect):
    # An 11 kg S1000 loses a rotor in a northerly crosswind: 6 m/s it can hold (safe hold),
    # 15 m/s needs more than 0.9 x 133 N: it lands, the drift clear of buildings.
    s = scenario(
        wind=(0.0, wind_mps, 0.0), mass_kg=11.0, duration_s=60.0, min_thrust_to_weight_after_failure=3.0
    )
    can_hold, need, have = _authority_closed_form(s, wind_mps)
    assert can_hold == (expect == "hold"), (need, have)
    sup, r = fly(s, faults=rotor_failure(5.0))
    # The supervisor decided from the estimate at the failure: the same verdict, and its
    # needed thrust within 15 % of the closed form (the estimated wind is not the true one).
    assert sup.authority.can_hold == can_hold
    assert sup.authority.thrust_needed_mps2 == pytest.approx(need, rel=0.15)
    assert sup.response == expect
    if expect == "hold":
        assert (S.DERATED, S.SAFE_HOLD) in pairs(sup)
        return
    assert pairs(sup)[-2:] == [(S.DERATED, S.LANDING), (S.LANDING, S.ENDED)]
    sm = r.summary
    assert sup.end_reason == "landed"
    assert sm["landed"]
    assert not sm["ground_impact"]
    assert not sm["safe_hold"]
    assert sm["impact_speed_mps"] <= mission.run.LANDING_SPEED_MPS
    assert "cannot hold against the wind" in sm["hold_reason"]
    # The landing's descent keeps the planned vertical speed cap (numerical derivative of the
    # flown reference) and it touched down on the ground.
    landing = sup.plans[-1]
    t, ref = r.log["time"], r.log["reference_position"]
    k = t >= landing.t0_s
    v, _ = _numerical_derivatives(t[k], ref[k])
    assert np.min(v[:, 2]) >= -LANDING_DESCENT_SPEED_MPS * 1.02
    assert sup.loop.state["touchdowns"] >= 1
    assert r.log["position"][-1][2] < 0.05
    assert sm["min_clearance_m"] >= sm["inflation_m"]


BLOCK = [30.0, 40.0, 40.0, 15.0, 8.0]  # centre (30, 40), 80 m x 30 m, 8 m high: just downwind of the failure
# The downwind cases' wind: strong enough that the derated vehicle (11 kg, a rotor failed at 5 s)
# cannot hold against it and would drift into the block on a landing. (At 15 m/s the drag-aware
# first plan reaches the failure slower, the vehicle then only just fails to hold, and its
# landing drift of 0.09 m/s would not reach the block: these cases would land instead.)
DOWNWIND_WIND_MPS = 16.0
# The failure time of the downwind reference's check. The reference's start deceleration is
# A = (k sigma0^2 + 0.7 H) / 2 (mission/downwind.py), so it exceeds the authority H alone (the check
# is not vacuous) only when the drag at the air speed sigma0 of the failure, k sigma0^2, is above
# 1.3 H, i.e. the vehicle flies across the 16 m/s wind at more than about 4 m/s. The drag-aware
# first plan accelerates at only 1.0 m/s^2 (the thrust the crosswind drag at its planned air speed
# leaves, with the 1.5x coefficient margin), so at 5 s it is at 2.8 m/s (k sigma0^2 = 5.98 <
# 1.3 H = 6.21); at 8 s it is at 5.9 m/s (6.55 > 5.42).
DOWNWIND_REFERENCE_FAILURE_S = 8.0


def test_downwind_when_the_landing_drift_would_cross_a_building():
    # As the 15 m/s case above (at DOWNWIND_WIND_MPS), with a low building just downwind (north) of the failure
    # point: landing there would drift into it, so the vehicle flies with the wind over it at
    # altitude and lands clear of it (DOWNWIND -> LANDING).
    s = scenario(
        wind=(0.0, DOWNWIND_WIND_MPS, 0.0),
        mass_kg=11.0,
        duration_s=90.0,
        min_thrust_to_weight_after_failure=3.0,
    )
    sup, r = fly(s, buildings=[BLOCK], faults=rotor_failure(5.0))
    p = pairs(sup)
    assert (S.DERATED, S.DOWNWIND) in p, p
    assert (S.DOWNWIND, S.LANDING) in p, p
    assert p[-1] == (S.LANDING, S.ENDED), p
    assert sup.response == "downwind"
    assert "flying downwind" in sup.hold[1]
    down = next(rec for rec in sup.plans if rec.kind == "downwind")
    assert down.t0_s == pytest.approx(5.0, abs=2e-3)
    # Landing where it failed would have drifted into the block (why it flew downwind).
    p_fail = down.trajectory.sample(0.0).position[0]
    assert not sup.planner.landing_clear(p_fail, sup._downwind[2])
    # Independent of the map: no logged position inside the building grown by the inflation,
    # the vehicle passed over it, and it landed outside its footprint grown by the inflation.
    city = uf.wind.City(buildings=np.array([BLOCK], dtype=float))
    pos = r.log["position"]
    assert not any(city.contains(q, s.occupancy.inflation_m) for q in pos[::5])
    cx, cy, hx, hy, _ = BLOCK
    over = (np.abs(pos[:, 0] - cx) < hx) & (np.abs(pos[:, 1] - cy) < hy)
    assert np.any(over)
    assert np.min(pos[over, 2]) > BLOCK[4] + s.occupancy.inflation_m
    end = pos[-1]
    assert abs(end[0] - cx) > hx + s.occupancy.inflation_m or abs(end[1] - cy) > hy + s.occupancy.inflation_m
    sm = r.summary
    assert sup.end_reason == "landed"
    assert sm["landed"]
    assert not sm["ground_impact"]
    assert sm["failure_response"] == "downwind"
    assert sm["impact_speed_mps"] <= mission.run.LANDING_SPEED_MPS
    assert end[2] < 0.05


def test_downwind_reference_keeps_the_derated_limits_with_the_drag_at_its_air_velocity():
    # The flown reference of the downwind flight (logged at 100 Hz), differentiated numerically;
    # the drag from the vehicle's coefficients at the reference's air velocity in the TRUE wind
    # (not the estimate the supervisor used), per body axis at a level attitude, for every
    # heading (the S1000's x and y coefficients are equal: the drag depends on the heading through
    # the per-axis model only, 0..45 deg covers it): thrust and tilt within the derated limits
    # (2 % for the wind estimate's error), no position or velocity step at the switch, the
    # commanded yaw within the derated yaw rate.
    s = scenario(
        wind=(0.0, DOWNWIND_WIND_MPS, 0.0),
        mass_kg=11.0,
        duration_s=30.0,
        min_thrust_to_weight_after_failure=3.0,
    )
    sup, r = fly(s, buildings=[BLOCK], faults=rotor_failure(DOWNWIND_REFERENCE_FAILURE_S))
    down = next(rec for rec in sup.plans if rec.kind == "downwind")
    assert down.t0_s == pytest.approx(DOWNWIND_REFERENCE_FAILURE_S, abs=2e-3)
    lim = sup.planner.derated_limits([2])
    t, ref = r.log["time"], r.log["reference_position"]
    k = (t >= down.t0_s + 0.011) & (t <= down.t0_s + down.trajectory.duration)
    assert np.sum(k) > 300
    v, a = _numerical_derivatives(t[k], ref[k])
    v, a = v[2:-2], a[2:-2]
    veh = uf.vehicles.s1000(11.0)
    cm = np.asarray(veh.drag_coeff_n_per_mps2) / veh.mass_kg
    v_air = v - np.array([0.0, DOWNWIND_WIND_MPS, 0.0])
    worst_f, worst_tilt = 0.0, 0.0
    for yaw in np.radians(np.arange(0.0, 46.0, 5.0)):
        c, sn = math.cos(yaw), math.sin(yaw)
        vb = np.stack([c * v_air[:, 0] + sn * v_air[:, 1], -sn * v_air[:, 0] + c * v_air[:, 1]], axis=1)
        db = -cm[:2] * vb * np.abs(vb)
        drag = np.stack(
            [c * db[:, 0] - sn * db[:, 1], sn * db[:, 0] + c * db[:, 1], np.zeros(len(vb))], axis=1
        )
        f = a + np.array([0.0, 0.0, G]) - drag
        worst_f = max(worst_f, float(np.max(np.linalg.norm(f, axis=1))))
        worst_tilt = max(worst_tilt, float(np.max(np.arctan2(np.linalg.norm(f[:, :2], axis=1), f[:, 2]))))
    assert worst_f <= lim.max_thrust_mps2 * 1.02, (worst_f, lim.max_thrust_mps2)
    assert worst_tilt <= lim.max_tilt_rad + math.radians(0.5)
    # Without the drag the same reference would need more than the derated vehicle has at the start:
    # the drag at its air velocity is what makes it flyable (the check above is not vacuous).
    f_still = a[:20] + np.array([0.0, 0.0, G])
    assert np.max(np.linalg.norm(f_still[:, :2], axis=1)) > sup.authority.horizontal_available_mps2
    # Continuous at the switch: the reference's position step is one sample of the start speed.
    j = np.searchsorted(t, down.t0_s)
    steps = np.linalg.norm(np.diff(ref[j - 5 : j + 5], axis=0), axis=1)
    v0 = float(np.linalg.norm(down.trajectory.sample(0.0).velocity[0]))
    assert np.max(steps) <= 1.05 * v0 * 0.01
    # The air speed (against the wind the reference drifts with) only falls, and so the ground
    # speed stays within the larger of the start's and the cruise's: |sigma h + w|^2 is convex in
    # sigma, so over [sigma_c, sigma0] its largest value is at an end. (It is not within the start
    # speed alone: crossing a wind w at air speed sigma0, it falls while sigma > -h.w and rises
    # below; the cruise is slower over the ground only when sigma0 + sigma_c >= -2 h.w.)
    dw = down.trajectory
    air = np.linalg.norm(v - dw.wind_mps, axis=1)
    assert np.all(np.diff(air) <= 1e-3), np.max(np.diff(air))
    assert air[-1] == pytest.approx(dw.sigma_c_mps, rel=0.01)
    v_cruise = float(np.linalg.norm(dw.sigma_c_mps * dw.h + dw.wind_mps))
    assert np.max(np.linalg.norm(v, axis=1)) <= max(v0, v_cruise) * 1.02
    # The commanded yaw: within the derated yaw rate.
    kk = t >= down.t0_s
    yaw = np.unwrap(r.log["euler_command"][kk, 2])
    assert np.max(np.abs(np.gradient(yaw, t[kk]))[2:-2]) <= lim.max_yaw_rate_radps * 1.05


def test_three_failed_replans_after_a_failure_leave_the_route_for_a_landing():
    # 11 kg, 15 m/s crosswind: seven rotors still give 1.19x the weight (>= 1.15), so the
    # supervisor derates and replans, but no derated plan holds that drag ("hover is
    # infeasible"): after three tries (1 s apart) it leaves the route, and lands.
    s = scenario(wind=(0.0, 15.0, 0.0), mass_kg=11.0, duration_s=90.0)
    sup, r = fly(s, faults=rotor_failure(5.0))
    p = pairs(sup)
    assert p.count((S.DERATED, S.REPLANNING)) == 3
    assert p[-2:] == [
        (S.REPLANNING, S.LANDING),
        (S.LANDING, S.ENDED),
    ]
    tries = [tr.t_s for tr in sup.transitions if tr.target is S.REPLANNING]
    assert np.allclose(np.diff(tries), 1.0, atol=2e-3)
    assert r.summary["failed_replans"] == 3
    assert "no feasible plan after the rotor failure" in r.summary["hold_reason"]
    assert sup.end_reason == "landed"
    assert r.summary["landed"]
    assert not r.summary["ground_impact"]


def test_a_second_failure_derates_again():
    sup, r = fly(scenario(duration_s=60.0), faults=rotor_failure(4.0) + rotor_failure(7.0, rotor=5))
    assert (S.DERATED, S.DERATED) in pairs(sup)
    again = next(tr for tr in sup.transitions if tr.source is S.DERATED and tr.target is S.DERATED)
    assert again.t_s == pytest.approx(7.0, abs=2e-3)
    assert "[2, 5]" in again.reason
    one, two = sup.planner.derated_limits([2]), sup.planner.derated_limits([2, 5])
    assert two.max_thrust_mps2 < one.max_thrust_mps2
    last = sup.plans[-1]
    assert last.failed_rotors == [2, 5]
    assert last.t0_s >= 7.0 - 2e-3
    smp = last.trajectory.sample(np.linspace(0.0, last.trajectory.duration, 2000))
    assert np.max(smp.thrust) <= two.max_thrust_mps2 * (1.0 + 1e-6)
    assert sup.end_reason == "goal"
    assert r.summary["failed_rotors"] == [2, 5]


def test_a_vehicle_that_cannot_carry_its_weight_ends_in_a_ground_impact():
    # Two adjacent rotors out: 0.96x the weight. No descent plans; the supervisor holds with
    # what it has until the ground (LANDING -> ENDED at the impact, reported as one).
    sup, r = fly(scenario(duration_s=60.0), faults=rotor_failure(4.0) + rotor_failure(7.0, rotor=3))
    assert pairs(sup)[-2:] == [(S.DERATED, S.LANDING), (S.LANDING, S.ENDED)]
    assert not sup.authority.can_carry_weight
    assert "no descent planned" in sup.transitions[-2].reason
    sm = r.summary
    assert sup.end_reason == "ground impact"
    assert sm["ground_impact"]
    assert not sm["landed"]
    assert not sm["safe_hold"]
    assert sm["impact_speed_mps"] > mission.run.LANDING_SPEED_MPS
    assert r.log["time"][-1] <= sm["impact_time_s"] + 0.5  # it ends at the impact, not at the duration limit


def failing_at_5s_with_planner(s, planner_cls):
    """The supervisor of `s` over the CORNERS city with rotor 2 failing at 5 s, its mission planner
    replaced by a planner_cls built from the same scenario, vehicle, map and limits."""
    setup = build_supervisor(
        s, city=uf.wind.City(buildings=np.array(CORNERS, dtype=float)), faults=rotor_failure(5.0)
    )
    p = setup.supervisor.planner
    setup.supervisor.planner = planner_cls(s, p.vehicle, p.occupancy, p.base_limits)
    return setup


class RefusingPlanner(MissionPlanner):
    """The real mission planner, refusing every route plan once `refuse` is set."""

    refuse = False

    def plan(self, *args, **kwargs):
        if self.refuse:
            msg = "refused for the test"
            raise uf.InfeasibleError(msg)
        return super().plan(*args, **kwargs)


def test_three_refused_replans_in_a_wind_it_can_hold_end_in_a_safe_hold():
    s = scenario(wind=(0.0, 5.0, 0.0), duration_s=40.0)
    setup = failing_at_5s_with_planner(s, RefusingPlanner)
    sup = setup.supervisor
    sup.start()
    sup.planner.refuse = True
    while sup.state is not S.ENDED:
        sup.step()
    p = pairs(sup)
    assert p[-2:] == [(S.REPLANNING, S.SAFE_HOLD), (S.SAFE_HOLD, S.ENDED)]
    assert p.count((S.DERATED, S.REPLANNING)) == 3
    assert sup.hold_brake == "planned"
    assert sup.plans[-1].kind == "brake"
    r = mission_result(setup)
    assert r.summary["safe_hold"]
    assert "refused for the test" in r.summary["hold_reason"]


def test_downwind_ends_at_the_duration_limit_when_it_comes_first():
    s = scenario(
        wind=(0.0, DOWNWIND_WIND_MPS, 0.0),
        mass_kg=11.0,
        duration_s=8.0,
        min_thrust_to_weight_after_failure=3.0,
    )
    sup, r = fly(s, buildings=[BLOCK], faults=rotor_failure(5.0))
    assert pairs(sup)[-2:] == [(S.DERATED, S.DOWNWIND), (S.DOWNWIND, S.ENDED)]
    assert sup.end_reason == "duration limit"
    assert r.log["time"][-1] == pytest.approx(8.0, abs=0.02)


def test_downwind_from_failed_replans():
    # The natural path (three failed derated replans) with the building downwind: REPLANNING -> DOWNWIND.
    s = scenario(wind=(0.0, DOWNWIND_WIND_MPS, 0.0), mass_kg=11.0, duration_s=90.0)
    sup, r = fly(s, buildings=[BLOCK], faults=rotor_failure(5.0))
    p = pairs(sup)
    assert (S.REPLANNING, S.DOWNWIND) in p, p
    assert p[-1] == (S.LANDING, S.ENDED), p
    assert r.summary["failure_response"] == "downwind"
    assert r.summary["landed"]


class NoBrakePlanner(MissionPlanner):
    """The real mission planner with no braking line that plans (as when every line is blocked)."""

    def brake(self, *args, **kwargs):
        return None


def test_safe_hold_without_a_braking_line_holds_in_place_at_the_reference_altitude():
    s = scenario(wind=(0.0, 5.0, 0.0), min_thrust_to_weight_after_failure=3.0)
    setup = failing_at_5s_with_planner(s, NoBrakePlanner)
    sup = setup.supervisor
    sup.run()
    assert pairs(sup)[-2:] == [(S.DERATED, S.SAFE_HOLD), (S.SAFE_HOLD, S.ENDED)]
    assert sup.hold_brake == "in place"
    r = mission_result(setup)
    t, ref = r.log["time"], r.log["reference_position"]
    k = t >= sup.hold[0] + 0.011
    # The reference is one point from the hold on: where the vehicle was, at the altitude of
    # the route's reference (20 m), for hold_duration_s.
    assert np.ptp(ref[k], axis=0).max() < 1e-9
    assert ref[k][0][2] == pytest.approx(20.0, abs=0.05)
    assert t[-1] == pytest.approx(sup.hold[0] + s.mission.hold_duration_s, abs=0.02)
    assert r.summary["hold_brake"] == "in place"
    assert r.summary["safe_hold"]


def test_bad_use_is_refused_with_a_clear_error():
    s = scenario()
    city = uf.wind.City(buildings=np.array(CORNERS, dtype=float))
    setup = build_supervisor(s, city=city)
    sup = setup.supervisor
    with pytest.raises(RuntimeError, match="call start"):
        sup.step()
    with pytest.raises(uf.InvalidInputError, match=r"supervisor\.state = not started"):
        mission_result(setup)
    with pytest.raises(uf.InvalidInputError, match="waypoints: must be N x 3"):
        type(sup)(s, sup.loop, sup.planner, [[0.0, 0.0, 20.0]])


def test_tabulated_reference_and_downwind_check_refuse_bad_input_by_name():
    s = scenario()
    setup = build_supervisor(s, city=uf.wind.City(buildings=np.array(CORNERS, dtype=float)))
    loop = setup.supervisor.loop
    z3, z1 = np.zeros((4, 3)), np.zeros(4)
    with pytest.raises(uf.InvalidInputError, match=r"\(N, 3\)"):
        loop.set_tabulated_reference(0.0, 0.01, np.zeros((3, 3)), z3, z3, z3, z1, z1)
    with pytest.raises(uf.InvalidInputError, match="yaw_rate"):
        loop.set_tabulated_reference(0.0, 0.01, z3, z3, z3, z3, z1, np.zeros(3))
    with pytest.raises(uf.InvalidInputError, match="dt_s"):
        loop.set_tabulated_reference(0.0, -1.0, z3, z3, z3, z3, z1, z1)
    bad = z3.copy()
    bad[2, 1] = np.nan
    with pytest.raises(uf.InvalidInputError, match="not finite"):
        loop.set_tabulated_reference(0.0, 0.01, bad, z3, z3, z3, z1, z1)
    with pytest.raises(uf.InvalidInputError, match="t0_s"):
        loop.set_tabulated_reference(math.inf, 0.01, z3, z3, z3, z3, z1, z1)
    # The downwind reference's own check names the limit that fails: the 15 m/s case's start
    # (9 m/s east) with a 5 deg tilt limit cannot take the cruise drag.
    veh = uf.vehicles.s1000(11.0)
    cm = np.asarray(veh.drag_coeff_n_per_mps2) / veh.mass_kg
    lim = setup.supervisor.planner.derated_limits([2])
    traj = downwind_trajectory([0.0, 0.0, 20.0], [9.0, 0.0, 0.0], 0.0, [0.0, 15.0, 0.0], cm, 0.0, 4.4, lim)
    assert traj.check(lim, 10.0, 9.0) is None
    lim.max_tilt_rad = math.radians(5.0)
    assert traj.check(lim, 10.0, 9.0).startswith("max_tilt_rad: the downwind flight needs")

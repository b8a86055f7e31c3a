"""Whole-trajectory clearance and ground contact as the mission sees them
(docs/planner.md "Obstacle clearance", docs/mission.md "Ground contact"):

* a leg through the city is refused by the planner with the leg and the obstacle named,
  and the mission reroutes it with A* and flies it clear of the inflated buildings;
* three rotor failures over the city end on the ground (never below it) with
  ground_impact, the impact speed and time in the summary, and no success reported;
* the summary keys and the Monte Carlo criterion.
"""
import math

import numpy as np
import pytest

import urbanflight as uf
from urbanflight import mission
from urbanflight import montecarlo as mc
from urbanflight.mission import Fault

CROSS_CITY = [[-190.0, -125.0, 25.0], [190.0, 120.0, 35.0]]


@pytest.fixture(scope="module")
def rerouted():
    s = mission.default_scenario()
    s.route.waypoints_m = CROSS_CITY
    return mission.run_mission(s)


@pytest.fixture(scope="module")
def three_rotors():
    return mission.run_mission(None, faults=[Fault(time_s=10.0, kind="rotor_failure", rotor=k) for k in (0, 1, 2)])


def test_plan_refuses_a_leg_through_the_city_naming_leg_and_obstacle():
    s = mission.default_scenario()
    occ = uf.OccupancyMap(uf.wind.default_city(), resolution_m=s.occupancy.resolution_m,
                          inflation_m=s.occupancy.inflation_m)
    with pytest.raises(uf.InfeasibleError, match=r"clearance: leg waypoints\[0\] -> waypoints\[1\] .* blocked"):
        uf.plan(CROSS_CITY, obstacles=occ)
    # Without the map the same leg plans, and its samples do cross the inflated occupancy.
    traj = uf.plan(CROSS_CITY)
    pos = traj.sample(np.linspace(0.0, traj.duration, 4000)).position
    assert any(occ.occupied(p) for p in pos)


def test_blocked_route_is_rerouted_by_astar_and_flown_clear(rerouted):
    sm = rerouted.summary
    assert sm["reroutes"] >= 1 and "clearance: " in rerouted.reroutes[0][1]
    assert sm["reached_goal"] and sm["clearance_ok"] and not sm["ground_impact"], sm
    # Independent of the summary's distance: no logged position inside any building grown
    # by the inflation (City.contains with a margin).
    infl = sm["inflation_m"]
    pos = rerouted.log["position"]
    assert not any(rerouted.city.contains(p, infl) for p in pos[::5])
    # Every flown plan (A* route included) is clear at 1 cm of path by the map's points.
    occ = rerouted.occupancy
    for rec in rerouted.plans:
        tr = rec.trajectory
        v_max = 1.1 * float(np.max(np.linalg.norm(tr.sample(np.linspace(0.0, tr.duration, 2000)).velocity, axis=1)))
        t = np.linspace(0.0, tr.duration, max(2, int(math.ceil(v_max * tr.duration / 0.01))))
        p = tr.sample(t).position
        assert not any(occ.occupied(q) for q in p), rec.t0_s


def test_three_rotor_failures_end_on_the_ground_with_ground_impact(three_rotors):
    sm = three_rotors.summary
    z = three_rotors.log["position"][:, 2]
    assert np.min(z) >= -1e-9 and sm["min_altitude_m"] >= -1e-9
    assert sm["ground_impact"] and not sm["reached_goal"] and not sm["safe_hold"], sm
    assert sm["impact_speed_mps"] > 1.0
    # The impact time is when the logged altitude first reaches the ground, and the impact
    # speed the logged speed there (the log is at 100 Hz: within one interval of the
    # largest acceleration, gravity plus the remaining thrust, below 3 g).
    t = three_rotors.log["time"]
    k = int(np.argmax(z <= 1e-9))
    assert t[k - 1] <= sm["impact_time_s"] <= t[k] + 1e-9
    v = np.linalg.norm(three_rotors.log["velocity"][k - 1])
    dt = t[k] - t[k - 1]
    assert abs(sm["impact_speed_mps"] - v) <= 3.0 * 9.80665 * dt + 0.05, (sm["impact_speed_mps"], v)
    crit = mc.Criteria().evaluate(sm)
    assert crit["no_ground_impact"] is False


def test_default_mission_summary_has_the_ground_keys():
    s = mission.default_scenario()
    s.mission.duration_limit_s = 8.0
    sm = mission.run_mission(s).summary
    assert sm["ground_impact"] is False and sm["impact_speed_mps"] == 0.0 and sm["impact_time_s"] is None
    assert sm["min_altitude_m"] > 0.0 and sm["reroutes"] == 0
    assert mc.Criteria().evaluate(sm)["no_ground_impact"] is True
    assert "no_ground_impact" in mc.CRITERIA

"""Whole-trajectory clearance and ground contact as the mission sees them
(docs/planner.md "Obstacle clearance", docs/mission.md "Ground contact"):

* a leg through the city is refused by the planner with the leg and the obstacle named,
  and the mission reroutes it with A* and flies it clear of the inflated buildings;
* three rotor failures over the city end on the ground (never below it) with
  ground_impact, the impact speed and time in the summary, and no success reported;
* the summary keys and the Monte Carlo criterion.
"""

from __future__ import annotations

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
    return mission.run_mission(
        None, faults=[Fault(time_s=10.0, kind="rotor_failure", rotor=k) for k in (0, 1, 2)]
    )


def test_plan_refuses_a_leg_through_the_city_naming_leg_and_obstacle():
    s = mission.default_scenario()
    occ = uf.OccupancyMap(
        uf.environment.default_city(),
        resolution_m=s.occupancy.resolution_m,
        inflation_m=s.occupancy.inflation_m,
    )
    with pytest.raises(
        uf.InfeasibleError, match=r"clearance: leg waypoints\[0\] -> waypoints\[1\] .* blocked"
    ):
        uf.plan(CROSS_CITY, obstacles=occ)
    # Without the map the same leg plans, and its samples do cross the inflated occupancy.
    traj = uf.plan(CROSS_CITY)
    pos = traj.sample(np.linspace(0.0, traj.duration, 4000)).position
    assert any(occ.occupied(p) for p in pos)


def test_blocked_route_is_rerouted_by_astar_and_flown_clear(rerouted):
    sm = rerouted.summary
    assert sm["reroutes"] >= 1
    assert "clearance: " in rerouted.reroutes[0][1]
    assert sm["reached_goal"], sm
    assert sm["clearance_ok"], sm
    assert not sm["ground_impact"], sm
    # Independent of the summary's distance: no logged position inside any building grown
    # by the inflation (City.contains with a margin).
    infl = sm["inflation_m"]
    pos = rerouted.log["position"]
    assert not any(rerouted.city.contains(p, infl) for p in pos[::5])
    # Every flown plan (A* route included) is clear at 1 cm of path by the map's points.
    occ = rerouted.occupancy
    for rec in rerouted.plans:
        tr = rec.trajectory
        v_max = 1.1 * float(
            np.max(np.linalg.norm(tr.sample(np.linspace(0.0, tr.duration, 2000)).velocity, axis=1))
        )
        t = np.linspace(0.0, tr.duration, max(2, int(math.ceil(v_max * tr.duration / 0.01))))
        p = tr.sample(t).position
        assert not any(occ.occupied(q) for q in p), rec.t0_s


def test_three_rotor_failures_end_on_the_ground_with_ground_impact(three_rotors):
    sm = three_rotors.summary
    z = three_rotors.log["position"][:, 2]
    assert np.min(z) >= -1e-9
    assert sm["min_altitude_m"] >= -1e-9
    assert sm["ground_impact"], sm
    assert not sm["reached_goal"], sm
    assert not sm["safe_hold"], sm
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
    assert sm["ground_impact"] is False
    assert sm["impact_speed_mps"] == 0.0
    assert sm["impact_time_s"] is None
    assert sm["min_altitude_m"] > 0.0
    assert sm["reroutes"] == 0
    assert mc.Criteria().evaluate(sm)["no_ground_impact"] is True
    assert "no_ground_impact" in mc.CRITERIA


class _PythonMap:
    """An obstacle object written in Python over an OccupancyMap's height map: the four
    queries of the planner's protocol, box_free computed here from the cell heights (an
    implementation independent of the C++ box test)."""

    def __init__(self, occ, ground_clearance_m=3.0, ceiling_m=120.0):  # the map's defaults
        self.occ, self.floor_m, self.ceiling_m = occ, ground_clearance_m, ceiling_m
        self.heights = np.asarray(occ.heights_m)  # [ix, iy] inflated tops
        self.calls = {"segment_free": 0, "box_free": 0}

    def triangle_free(self, a, b, c):
        return self.occ.triangle_free(a, b, c)

    def point_free(self, p):
        return not self.occ.occupied(p)

    def segment_free(self, a, b):
        self.calls["segment_free"] += 1
        return self.occ.segment_free(a, b)

    def box_free(self, lo, hi):
        self.calls["box_free"] += 1
        occ, r = self.occ, self.occ.resolution_m
        if lo[2] < self.floor_m or hi[2] > self.ceiling_m:
            return False
        x0, y0 = occ.min_xy_m
        i0, i1 = int(math.floor((lo[0] - x0) / r)), int(math.floor((hi[0] - x0) / r))
        j0, j1 = int(math.floor((lo[1] - y0) / r)), int(math.floor((hi[1] - y0) / r))
        nx, ny = self.heights.shape
        if i0 < 0 or j0 < 0 or i1 >= nx or j1 >= ny:
            return False  # outside the map counts as blocked
        return bool(np.all(self.heights[i0 : i1 + 1, j0 : j1 + 1] < lo[2]))


def test_python_obstacle_object_with_swept_queries_gets_the_whole_trajectory_proof():
    s = mission.default_scenario()
    occ = uf.OccupancyMap(
        uf.environment.default_city(),
        resolution_m=s.occupancy.resolution_m,
        inflation_m=s.occupancy.inflation_m,
    )
    # Without segment_free/box_free only the corner triangles and points are checked, so the
    # cross-city leg (two free end points, no corner) is accepted; with them it is refused.
    tri_only = _PythonMap(occ)
    uf.plan(CROSS_CITY, obstacles=tri_only.triangle_free)
    swept = _PythonMap(occ)
    with pytest.raises(uf.InfeasibleError, match=r"clearance: leg waypoints\[0\] -> waypoints\[1\]"):
        uf.plan(CROSS_CITY, obstacles=swept)
    assert swept.calls["segment_free"] + swept.calls["box_free"] > 0
    # A free A* route is accepted by the Python object as by the map, with the same result.
    route = uf.find_route(occ, CROSS_CITY[0], CROSS_CITY[1]).waypoints
    by_map = uf.plan(route, obstacles=occ)
    by_python = uf.plan(route, obstacles=_PythonMap(occ))
    assert by_python.duration == pytest.approx(by_map.duration, rel=1e-12)


def test_python_obstacle_object_needs_both_swept_queries():
    class OnlySegment:
        def triangle_free(self, a, b, c):
            return True

        def segment_free(self, a, b):
            return True

    with pytest.raises(uf.InvalidInputError, match="segment_free and box_free go together"):
        uf.plan(CROSS_CITY, obstacles=OnlySegment())

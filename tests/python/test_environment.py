"""Occupancy map and A* from Python: conservative map, routes around buildings, clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import urbanflight as uf


@pytest.fixture(scope="module")
def city_map():
    city = uf.environment.default_city()
    return city, uf.OccupancyMap(city, inflation_m=3.0)


def test_route_across_the_default_city_keeps_clearance(city_map):
    city, occ = city_map
    r = uf.find_route(occ, [-200, -200, 20], [195, 190, 30])
    w = r.waypoints
    assert w.shape[1] == 3
    assert 2 <= len(w) <= 20
    assert np.allclose(w[0], [-200, -200, 20])
    assert np.allclose(w[-1], [195, 190, 30])
    for a, b in zip(w[:-1], w[1:]):
        assert occ.segment_free(a, b)
        seg = a + np.linspace(0, 1, 50)[:, None] * (b - a)
        assert min(city.distance_to_nearest_building(p) for p in seg) >= 3.0 - 1e-9
    assert r.pruned_length_m <= r.raw_length_m + 1e-9


def test_occupied_vectorised(city_map):
    _city, occ = city_map
    pts = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 500.0], [-200.0, -200.0, 20.0]])
    assert occ.occupied(pts).tolist() == [True, True, False]
    assert occ.occupied(pts[2]) is False


def test_goal_inside_a_building_raises_naming_goal(city_map):
    city, occ = city_map
    cx, cy, _hx, _hy, h = city.buildings[0]
    with pytest.raises(uf.InvalidInputError, match="goal"):
        uf.find_route(occ, [-200, -200, 20], [cx, cy, h / 2])


def test_enclosed_goal_raises_infeasible():
    walls = np.array(
        [
            [0, 20, 22, 2, 200],
            [0, -20, 22, 2, 200],
            [20, 0, 2, 22, 200],
            [-20, 0, 2, 22, 200],
            [-80, -80, 1, 1, 1],
            [80, 80, 1, 1, 1],
        ],
        dtype=float,
    )
    occ = uf.OccupancyMap(uf.City(walls))
    with pytest.raises(uf.InfeasibleError, match="unreachable"):
        uf.find_route(occ, [-60, -60, 20], [0, 0, 20])


def test_bad_map_parameters_raise():
    with pytest.raises(uf.InvalidInputError, match="resolution_m"):
        uf.OccupancyMap(uf.environment.default_city(), resolution_m=-1.0)

"""File formats: GeoJSON footprints to a City, CSV and QGroundControl .plan waypoints."""
import json
from pathlib import Path

import numpy as np
import pymap3d
import pytest

import urbanflight as uf
from urbanflight import io

DATA = Path(__file__).parent / "data"


def test_geojson_fixture_builds_the_expected_city_and_occupancy():
    origin = (47.3700, 8.5400, 0.0)
    city, used = io.city_from_geojson(DATA / "buildings.geojson", origin_lla=origin)
    assert used == origin
    b = city.buildings
    assert b.shape == (3, 5)  # the Point feature is not a building
    # Building 0: 0.0004 deg of longitude x 0.0002 deg of latitude from the origin corner.
    e1, n1, _ = pymap3d.geodetic2enu(47.3702, 8.5404, 0.0, *origin)
    assert b[0, 0] == pytest.approx(e1 / 2, abs=0.05)
    assert b[0, 1] == pytest.approx(n1 / 2, abs=0.05)
    assert b[0, 2] == pytest.approx(e1 / 2, abs=0.05)
    assert b[0, 4] == 24.0
    assert b[1, 4] == 15.0          # 5 levels x 3 m
    assert b[2, 4] == pytest.approx(30 * 0.3048)
    occ = uf.OccupancyMap(city, resolution_m=1.0, inflation_m=2.0, map_margin_m=10.0)
    assert occ.occupied([b[0, 0], b[0, 1], 10.0])
    assert occ.occupied([b[0, 0], b[0, 1], 25.0])       # roof + inflation
    assert not occ.occupied([b[0, 0], b[0, 1], 27.0])
    assert not occ.occupied([b[0, 0] + b[0, 2] + 3.5, b[0, 1], 10.0])


def test_geojson_bad_height_names_the_field(tmp_path):
    data = json.loads((DATA / "buildings.geojson").read_text())
    data["features"][1]["properties"] = {"height": "tall"}
    with pytest.raises(uf.InvalidInputError, match=r"features\[1\].properties.height"):
        io.city_from_geojson(data)
    with pytest.raises(uf.InvalidInputError, match="FeatureCollection"):
        io.city_from_geojson({"type": "Feature"})


def test_plan_round_trip(tmp_path):
    origin = (47.397742, 8.545594, 488.0)
    w = np.array([[0.0, 0.0, 10.0], [120.0, 35.0, 25.0], [-40.0, 210.0, 40.0], [5.0, -3.0, 15.0]])
    path = tmp_path / "route.plan"
    io.write_plan(path, w, origin)
    back, used = io.read_plan(path)
    assert np.allclose(used, origin)
    assert np.allclose(back, w, atol=1e-6)
    # It is a QGroundControl plan: JSON with simple NAV_WAYPOINT items.
    plan = json.loads(path.read_text())
    assert plan["fileType"] == "Plan"
    assert {it["command"] for it in plan["mission"]["items"]} == {16}


def test_plan_with_complex_item_is_rejected(tmp_path):
    origin = (47.0, 8.0, 400.0)
    path = tmp_path / "survey.plan"
    io.write_plan(path, [[0, 0, 10], [50, 0, 10]], origin)
    plan = json.loads(path.read_text())
    plan["mission"]["items"].append({"type": "ComplexItem", "complexItemType": "survey"})
    path.write_text(json.dumps(plan))
    with pytest.raises(uf.InvalidInputError, match=r"items\[2\].*survey"):
        io.read_plan(path)


def test_csv_round_trip_and_errors(tmp_path):
    w = np.array([[0, 0, 10], [10, 5, 12], [20, -5, 15]], dtype=float)
    p = tmp_path / "w.csv"
    io.write_csv_waypoints(p, w)
    assert np.array_equal(io.read_csv_waypoints(p), w)
    p.write_text("x,y,z\n0,0,1\n1,2,nan\n")
    with pytest.raises(uf.InvalidInputError, match="non-finite"):
        io.read_csv_waypoints(p)
    p.write_text("0,0,1\n")
    with pytest.raises(uf.InvalidInputError, match="at least 2"):
        io.read_csv_waypoints(p)

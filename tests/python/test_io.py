"""File formats: GeoJSON footprints to a City, CSV and QGroundControl .plan waypoints."""

from __future__ import annotations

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
    city = io.city_from_geojson(DATA / "buildings.geojson", origin_lla=origin)
    assert city.origin_lla == origin
    b = city.buildings
    assert b.shape == (3, 5)  # the Point feature is not a building
    # Building 0: 0.0004 deg of longitude x 0.0002 deg of latitude from the origin corner.
    e1, n1, _ = pymap3d.geodetic2enu(47.3702, 8.5404, 0.0, *origin)
    assert b[0, 0] == pytest.approx(e1 / 2, abs=0.05)
    assert b[0, 1] == pytest.approx(n1 / 2, abs=0.05)
    assert b[0, 2] == pytest.approx(e1 / 2, abs=0.05)
    assert b[0, 4] == 24.0
    assert b[1, 4] == 15.0  # 5 levels x 3 m
    assert b[2, 4] == pytest.approx(30 * 0.3048)
    occ = uf.OccupancyMap(city, resolution_m=1.0, inflation_m=2.0, map_margin_m=10.0)
    assert occ.occupied([b[0, 0], b[0, 1], 10.0])
    assert occ.occupied([b[0, 0], b[0, 1], 25.0])  # roof + inflation
    assert not occ.occupied([b[0, 0], b[0, 1], 27.0])
    assert not occ.occupied([b[0, 0] + b[0, 2] + 3.5, b[0, 1], 10.0])


def test_geojson_bad_height_names_the_field():
    data = json.loads((DATA / "buildings.geojson").read_text())
    data["features"][1]["properties"] = {"building": "yes", "height": "tall"}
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


# ---- fuzz findings (tests/fuzz/corpus/{waypoints,geojson}/, docs/fuzzing.md) -------------
# Each malformed document used to leak a bare AttributeError / TypeError / KeyError /
# IndexError / ValueError / OverflowError / UnicodeDecodeError / IsADirectoryError out of
# the parser; now each is an InvalidInputError naming the part that is wrong.


def _plan(tmp_path, doc, raw=None):
    path = tmp_path / "fuzz.plan"
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_text(json.dumps(doc))
    return path


def _good_plan():
    return {
        "fileType": "Plan",
        "mission": {
            "plannedHomePosition": [47.0, 8.0, 400.0],
            "items": [
                {"type": "SimpleItem", "command": 16, "params": [0, 0, 0, None, 47.0, 8.0, 10.0]},
                {"type": "SimpleItem", "command": 16, "params": [0, 0, 0, None, 47.001, 8.0, 10.0]},
            ],
        },
    }


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda d: 5, "fileType"),  # not an object
        (lambda d: d.update(mission=None) or d, "fileType"),
        (lambda d: d["mission"].update(plannedHomePosition=7) or d, "plannedHomePosition"),
        (lambda d: d["mission"].update(plannedHomePosition=[1, "x", 2]) or d, "plannedHomePosition[1]"),
        (lambda d: d["mission"].update(plannedHomePosition=[95.0, 8.0, 0.0]) or d, "plannedHomePosition[0]"),
        (lambda d: d["mission"].update(plannedHomePosition=[47, 2**1100, 0]) or d, "plannedHomePosition[1]"),
        (lambda d: d["mission"].update(items={"a": 1}) or d, "mission.items"),
        (lambda d: d["mission"]["items"].__setitem__(0, None) or d, "mission.items[0]"),
        (lambda d: d["mission"]["items"][0].update(command={"x": 1}) or d, "mission.items[0].command"),
        (lambda d: d["mission"]["items"].pop() and d, "mission.items: 1 waypoint"),
        (lambda d: d["mission"]["items"][0].update(params=3.5) or d, "mission.items[0].params"),
        (
            lambda d: d["mission"]["items"][1]["params"].__setitem__(5, {"x": 1}) or d,
            "mission.items[1].params[5]",
        ),
        (lambda d: d["mission"]["items"][1]["params"].__setitem__(5, "."), "mission.items[1].params[5]"),
        (lambda d: d["mission"]["items"][1]["params"].__setitem__(4, 1e300) or d, "mission.items[1].params"),
    ],
)
def test_malformed_plan_is_invalid_input_naming_the_part(tmp_path, mutate, field):
    doc = _good_plan()
    out = mutate(doc)
    doc = doc if out is None else out
    with pytest.raises(uf.InvalidInputError, match=field.replace("[", r"\[").replace("]", r"\]")):
        io.read_plan(_plan(tmp_path, doc))


def test_plan_not_utf8_and_bad_origin_are_invalid_input(tmp_path):
    with pytest.raises(uf.InvalidInputError, match="not valid JSON"):
        io.read_plan(_plan(tmp_path, None, raw=b"\xcd\xff{}"))
    with pytest.raises(uf.InvalidInputError, match="nested too deeply"):
        io.read_plan(_plan(tmp_path, None, raw=b"[" * 100000))
    path = _plan(tmp_path, _good_plan())
    _, used = io.read_plan(path, origin_lla=(47, 2**3, 22))  # ints are numbers: used as floats
    assert used == (47.0, 8.0, 22.0)
    assert all(isinstance(x, float) for x in used)
    for origin, field in [
        ((180.0, 2**63, 22), r"origin_lla\[0\]"),
        ((1e-320, -1e308, 12.5), r"origin_lla\[1\]"),
        ((47.0, 8.0, 2**1100), r"origin_lla\[2\]"),
        ((47.0, 8.0), "origin_lla"),
        ("abc", "origin_lla"),
    ]:
        with pytest.raises(uf.InvalidInputError, match=field):
            io.read_plan(path, origin_lla=origin)
    csv_path = tmp_path / "bad.csv"
    csv_path.write_bytes(b"0,0,1\n\xff\xfe,1,2\n")
    with pytest.raises(uf.InvalidInputError, match="not UTF-8"):
        io.read_csv_waypoints(csv_path)


def _good_geojson():
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"building": "yes", "height": 12},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[8.0, 47.0], [8.001, 47.0], [8.001, 47.001]]],
                },
            }
        ],
    }


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda d: [], "FeatureCollection"),
        (lambda d: d["features"].__setitem__(0, 3), r"features\[0\]"),
        (lambda d: d["features"][0].update(geometry=True), r"features\[0\].geometry"),
        (lambda d: d["features"][0].update(properties=[1]), r"features\[0\].properties"),
        (
            lambda d: d["features"][0]["geometry"].update(coordinates=None),
            r"features\[0\].geometry.coordinates",
        ),
        (
            lambda d: d["features"][0]["geometry"].update(coordinates=[]),
            r"features\[0\].geometry.coordinates",
        ),
        (
            lambda d: d["features"][0]["geometry"].update(coordinates={"0": 1}),
            r"features\[0\].geometry.coordinates",
        ),
        (
            lambda d: d["features"][0]["geometry"].update(type="MultiPolygon", coordinates=[[], 1]),
            r"features\[0\].geometry.coordinates",
        ),
        (
            lambda d: d["features"][0]["geometry"].update(coordinates=[[["a", 1], [2, 3], [4, 5]]]),
            r"features\[0\].geometry.coordinates",
        ),
        (
            lambda d: d["features"][0]["geometry"].update(coordinates=[[[1, 2], [3], [4, 5]]]),
            r"features\[0\].geometry.coordinates",
        ),
        (lambda d: d["features"][0]["properties"].update(height=2**1100), r"features\[0\].properties.height"),
        (lambda d: d["features"][0]["properties"].update(height=True), r"features\[0\].properties.height"),
        (
            lambda d: d["features"][0]["properties"].update(height={"v": 1}),
            r"features\[0\].properties.height",
        ),
    ],
)
def test_malformed_geojson_is_invalid_input_naming_the_part(mutate, field):
    doc = _good_geojson()
    out = mutate(doc)
    doc = doc if out is None else out
    for source in (doc, json.dumps(doc)):
        with pytest.raises(uf.InvalidInputError, match=field):
            io.city_from_geojson(source)


def test_geojson_arguments_and_directory_source_are_invalid_input(tmp_path):
    doc = _good_geojson()
    for kwargs, field in [
        ({"origin_lla": (-1e308, 22.0, 0.0)}, r"origin_lla\[0\]"),
        ({"origin_lla": (47.0, 8.0, 1e300)}, r"origin_lla\[2\]"),
        ({"level_height_m": float("nan")}, "level_height_m"),
        ({"default_height_m": -1.0}, "default_height_m"),
    ]:
        with pytest.raises(uf.InvalidInputError, match=field):
            io.city_from_geojson(doc, **kwargs)
    # A JSON text that happens to name a directory is parsed as text, not opened.
    with pytest.raises(uf.InvalidInputError, match="not valid JSON"):
        io.city_from_geojson(str(tmp_path))
    with pytest.raises(uf.InvalidInputError, match="not valid JSON"):
        io.city_from_geojson(b"\xff\xfe")
    city = io.city_from_geojson(doc)
    assert np.all(np.isfinite(city.buildings))
    assert city.buildings[0, 4] == 12.0

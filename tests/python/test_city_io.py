"""Real-world inputs (issue 12): polygon footprints (GeoJSON, OpenStreetMap), one
geodetic origin, QGroundControl .plan semantics, CSV headers. Oracles: shapely
(independent geometry), pymap3d / closed forms for the frames, the file text."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pymap3d
import pytest
from shapely.geometry import Polygon, box

import urbanflight as uf
from urbanflight import cli, io, mission

DATA = Path(__file__).parent / "data"
OSM = DATA / "test.osm.pbf"
ORIGIN = (47.3700, 8.5400, 400.0)


def _lonlat(en, origin=ORIGIN):
    """ENU (x, y) m -> GeoJSON [lon, lat] pairs around origin (ground at its altitude)."""
    en = np.asarray(en, dtype=float)
    lat, lon, _ = pymap3d.enu2geodetic(en[:, 0], en[:, 1], np.zeros(len(en)), *origin)
    return [[float(a), float(b)] for a, b in zip(lon, lat)]


def _feature(rings_en, props=None, kind="Polygon"):
    coords = [_lonlat(r) for r in rings_en]
    return {
        "type": "Feature",
        "properties": {"building": "yes", "height": 20} if props is None else props,
        "geometry": {"type": kind, "coordinates": coords if kind == "Polygon" else [coords]},
    }


def _collection(*features):
    return {"type": "FeatureCollection", "features": list(features)}


def _rot(pts, angle, centre=(0.0, 0.0)):
    c, s = math.cos(angle), math.sin(angle)
    p = np.asarray(pts, dtype=float) - centre
    return p @ np.array([[c, s], [-s, c]]) + centre


SHAPES = {
    "rotated": [_rot([[-15, -6], [15, -6], [15, 6], [-15, 6]], math.radians(30.0), (3.3, -2.1))],
    "L": [[[0.3, 0.2], [30.3, 0.2], [30.3, 8.2], [8.3, 8.2], [8.3, 26.2], [0.3, 26.2]]],
    "holed": [
        [[-20.1, -14.3], [20.1, -14.3], [20.1, 14.3], [-20.1, 14.3]],
        [[-10.1, -6.3], [10.1, -6.3], [10.1, 6.3], [-10.1, 6.3]],
    ],
}


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("inflation_m", [0.0, 3.0])
def test_footprint_rasterises_exactly_against_shapely(name, inflation_m):
    """A cell is blocked iff shapely says its square is within the inflation of the
    footprint; cells inside the footprint's box but outside the (inflated) polygon are free."""
    city = io.city_from_geojson(_collection(_feature(SHAPES[name])), origin_lla=ORIGIN)
    assert len(city) == 1
    assert city.footprints[0]["is_polygon"]
    fp = city.footprints[0]
    poly = Polygon(fp["outer"], fp["holes"])
    assert poly.is_valid
    assert poly.area == pytest.approx(Polygon(SHAPES[name][0], SHAPES[name][1:]).area, rel=1e-6)
    r = 1.0
    occ = uf.OccupancyMap(city, resolution_m=r, inflation_m=inflation_m, map_margin_m=8.0)
    h = occ.heights_m
    lo = occ.min_xy_m
    minx, miny, maxx, maxy = poly.bounds
    free_in_box = blocked_n = 0
    for i in range(h.shape[0]):
        for j in range(h.shape[1]):
            cell = box(lo[0] + i * r, lo[1] + j * r, lo[0] + (i + 1) * r, lo[1] + (j + 1) * r)
            d = cell.distance(poly)
            if d > 0.0 and abs(d - inflation_m) < 1e-7:
                continue  # a tie: either answer is within rounding
            want = d <= inflation_m
            assert (h[i, j] > 0) == want, (i, j, d)
            if want:
                assert h[i, j] == pytest.approx(20.0 + inflation_m)
                blocked_n += 1
            elif (
                minx < cell.bounds[0]
                and cell.bounds[2] < maxx
                and miny < cell.bounds[1]
                and cell.bounds[3] < maxy
            ):
                free_in_box += 1
    assert blocked_n > 0
    assert free_in_box > (10 if inflation_m else 50), free_in_box
    # The city's own queries agree with shapely at the centres of a few cells.
    for x, y in [(0.5, 0.5), (20.0, 20.0), (0.0, 0.0), (12.0, 3.0), (25.0, 4.0)]:
        inside = poly.covers(box(x, y, x, y))
        assert city.contains([x, y, 5.0]) == inside
        assert city.distance_to_nearest_building([x, y, 5.0]) == pytest.approx(
            poly.distance(box(x, y, x, y)), abs=1e-9
        )


def test_building_filter_units_levels_and_min_height():
    sq = [[[0, 0], [10, 0], [10, 10], [0, 10]]]
    shift = lambda dx: [[[x + dx, y] for x, y in sq[0]]]
    doc = _collection(
        _feature(shift(0), {"building": "yes", "height": "30 meters"}),
        _feature(shift(20), {"building:part": "yes", "height": "40 ft", "min_height": "12 m"}),
        _feature(shift(40), {"building": "apartments", "building:levels": "4"}),
        _feature(shift(60), {"leisure": "park"}),  # not a building
        _feature(shift(80), {"building": "no", "height": 99}),  # explicitly not
        _feature(shift(100), {"building": "yes", "height": "12'6\""}),
        _feature(shift(120), {"building": "yes", "building:levels": 3, "building:min_level": 1}),
    )
    city = io.city_from_geojson(doc, origin_lla=ORIGIN)
    fps = city.footprints
    assert len(fps) == 5
    assert [f["height_m"] for f in fps] == pytest.approx([30.0, 40 * 0.3048, 12.0, 12.5 * 0.3048, 9.0])
    assert [f["min_height_m"] for f in fps] == pytest.approx([0.0, 12.0, 0.0, 0.0, 3.0])
    # The building part from 12 m up: open below, solid above.
    assert not city.contains([25.0, 5.0, 6.0])
    assert city.contains([25.0, 5.0, 12.1])
    assert len(io.city_from_geojson(doc, origin_lla=ORIGIN, all_polygons=True)) == 7
    for bad, field in [
        ({"building": "yes", "height": "tall"}, r"features\[0\].properties.height"),
        ({"building": "yes", "building:levels": "3 m"}, "building:levels"),
        ({"building": "yes", "height": 10, "min_height": 10}, "min_height"),
    ]:
        with pytest.raises(uf.InvalidInputError, match=field):
            io.city_from_geojson(_collection(_feature(sq, bad)), origin_lla=ORIGIN)
    with pytest.raises(uf.InvalidInputError, match="no buildings"):
        io.city_from_geojson(_collection(_feature(sq, {"landuse": "grass"})), origin_lla=ORIGIN)


def test_multipolygon_parts_and_self_intersection_are_made_valid():
    bowtie = [[[0, 0], [10, 10], [10, 0], [0, 10]]]  # self-intersecting: two triangles
    city = io.city_from_geojson(_collection(_feature(bowtie)), origin_lla=ORIGIN)
    assert len(city) == 2
    assert sum(Polygon(f["outer"]).area for f in city.footprints) == pytest.approx(50.0, rel=1e-5)
    multi = {
        "type": "Feature",
        "properties": {"building": "yes"},
        "geometry": {
            "type": "MultiPolygon",
            "coordinates": [[_lonlat([[0, 0], [5, 0], [5, 5]])], [_lonlat([[20, 0], [25, 0], [25, 5]])]],
        },
    }
    assert len(io.city_from_geojson(_collection(multi), origin_lla=ORIGIN)) == 2


def test_osm_extract_reads_buildings_with_heights_within_range():
    city = io.city_from_osm(OSM)
    fps = city.footprints
    assert len(fps) == 2171  # docs/formats.md
    assert all(f["is_polygon"] for f in fps)
    assert all(Polygon(f["outer"], f["holes"]).is_valid for f in fps)
    heights = np.array([f["height_m"] for f in fps])
    # Untagged: the default 10 m; tagged with building:levels: a multiple of 3 m per level.
    assert np.all((heights == 10.0) | (np.mod(heights, 3.0) == 0.0))
    assert np.any(heights != 10.0)
    lo, hi, _ = city.bounds
    assert np.all(np.abs(lo) < io.MAX_RANGE_M)
    assert np.all(np.abs(hi) < io.MAX_RANGE_M)
    # The default origin is the centre of the buildings: the bounds are about symmetric.
    assert np.allclose(lo, -hi, atol=5.0)
    assert np.allclose(hi - lo, 2200.0, rtol=0.02)  # "about 2.2 km x 2.2 km"
    with pytest.raises(uf.InvalidInputError, match="from the origin"):
        io.city_from_osm(OSM, origin_lla=(60.60, 26.95, 0.0))  # 8 km north of the extract
    with pytest.raises(uf.InvalidInputError, match="not found"):
        io.city_from_osm(DATA / "missing.osm.pbf")


def test_default_mission_pipeline_flies_across_the_osm_extract():
    """A* + plan + a short closed loop over the real extract: the route is free in the
    occupancy map, the flown path keeps the inflation from every building."""

    s = mission.default_scenario()
    s.city.source = str(OSM)
    s.mission.duration_limit_s = 12.0
    s.validate()
    r = mission.run_mission(s)
    assert r.summary["origin_lla"] == pytest.approx(list(r.city.origin_lla))
    assert len(r.city) > 1000
    o = s.occupancy
    occ = uf.OccupancyMap(
        r.city,
        resolution_m=o.resolution_m,
        inflation_m=o.inflation_m,
        ground_clearance_m=o.ground_clearance_m,
        ceiling_m=o.ceiling_m,
        map_margin_m=o.map_margin_m,
    )
    w = np.asarray(r.waypoints)
    for a, b in zip(w[:-1], w[1:]):
        assert occ.segment_free(a, b)
    assert r.summary["min_clearance_m"] >= o.inflation_m
    assert r.summary["mission_time_s"] == pytest.approx(12.0, abs=0.1)


# ----------------------------------------------------------------- one origin


def test_far_waypoints_and_the_antipode_are_refused():
    with pytest.raises(uf.InvalidInputError, match=r"from the origin"):
        io.lla_to_enu(47.42, 8.54, 400.0, ORIGIN)  # 5.6 km north
    with pytest.raises(uf.InvalidInputError, match=r"from the origin"):
        io.lla_to_enu(-47.37, 8.54 - 180.0, 400.0, ORIGIN)  # the antipode
    # Within the bound, the full 3-D conversion: the up component is kept (curvature).
    e, n, u = io.lla_to_enu(47.39, 8.54, 400.0, ORIGIN)[0]
    d = math.hypot(e, n)
    assert d == pytest.approx(2224.0, rel=1e-3)
    assert u == pytest.approx(-d * d / (2 * 6.371e6), rel=0.01)
    # The bound is the 1 m flat-ground error: d^2 / 2R at MAX_RANGE_M.
    drop_m = io.MAX_RANGE_M**2 / (2 * 6.371e6)
    assert drop_m == pytest.approx(0.96, abs=0.005)
    assert io.MAX_RANGE_M**2 / (2 * 6.371e6) <= io.geodetic.MAX_FLAT_GROUND_ERROR_M == 1.0
    assert math.sqrt(2 * 6.371e6 * 1.0) == pytest.approx(3570.0, abs=1.0)
    assert u == pytest.approx(-0.39, abs=0.005)  # "2.2 km away has z = -0.39 m"


def _write(tmp_path, doc, name="m.plan"):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


HOME = [47.3977, 8.5456, 488.0]


def _item(cmd, lat=0.0, lon=0.0, alt=20.0, frame=3, params=None):
    return {
        "type": "SimpleItem",
        "autoContinue": True,
        "command": cmd,
        "doJumpId": 1,
        "frame": frame,
        "params": params if params is not None else [0, 0, 0, None, lat, lon, alt],
    }


def _plan_doc(items, **extra):
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "plannedHomePosition": HOME,
            "items": items,
            "version": 2,
            "hoverSpeed": 5,
            "cruiseSpeed": 15,
            "firmwareType": 12,
            "vehicleType": 2,
        },
    }
    doc.update(extra)
    return doc


def _enu(lat, lon, amsl):
    return np.array(pymap3d.geodetic2enu(lat, lon, amsl, *HOME))


def test_cli_plan_places_the_city_around_the_plans_home(tmp_path):
    """`plan X.plan --city C.geojson`: the city is in the waypoints' frame (home), not
    around its own centre; a building on the route is an obstacle there."""

    far = (HOME[0], HOME[1] + 0.004, HOME[2])  # building 300 m east of home
    feat = {
        "type": "Feature",
        "properties": {"building": "yes", "height": 15},
        "geometry": {"type": "Polygon", "coordinates": [_lonlat([[-5, -5], [5, -5], [5, 5], [-5, 5]], far)]},
    }
    gj = tmp_path / "c.geojson"
    gj.write_text(json.dumps(_collection(feat)))
    # The route passes 15-20 m west of the building (inside the occupancy map, which ends
    # map_margin_m = 30 m beyond the city): placed around the city's own centre instead,
    # the route would lie 285 m outside the map and be refused.
    lon_route = HOME[1] + 0.0038
    items = [_item(16, HOME[0] - 0.0002, lon_route, 25.0), _item(16, HOME[0] + 0.0002, lon_route, 25.0)]
    out = tmp_path / "out"
    assert (
        cli.main(["plan", str(_write(tmp_path, _plan_doc(items))), "--city", str(gj), "--out", str(out)]) == 0
    )
    # A waypoint on the building is a real conflict in that frame.
    bad = [items[0], _item(16, far[0], far[1], 10.0)]
    assert (
        cli.main(
            [
                "plan",
                str(_write(tmp_path, _plan_doc(bad), "bad.plan")),
                "--city",
                str(gj),
                "--out",
                str(tmp_path / "out2"),
            ]
        )
        == 2
    )
    city = io.city_from_geojson(gj, origin_lla=HOME)
    e_far = _enu(far[0], far[1], HOME[2])
    assert city.buildings[0, 0] == pytest.approx(e_far[0], abs=0.01)
    meta = json.loads((out / "trajectory.json").read_text())
    assert meta["origin_lla"] == pytest.approx(HOME)


# ------------------------------------------------------------------ .plan


def test_plan_frames_amsl_relative_and_terrain(tmp_path):
    lat, lon = HOME[0] + 0.001, HOME[1] + 0.001
    items = [_item(16, lat, lon, 20.0, frame=3), _item(16, lat, lon + 0.001, 508.0, frame=0)]
    m = io.read_plan(_write(tmp_path, _plan_doc(items)))
    np.testing.assert_allclose(m.waypoints_m[0], _enu(lat, lon, 508.0), atol=1e-6)
    np.testing.assert_allclose(
        m.waypoints_m[1], _enu(lat, lon + 0.001, 508.0), atol=1e-6
    )  # AMSL 508 = 20 m up
    assert m.waypoints_m[1, 2] == pytest.approx(20.0, abs=0.1)
    terrain = [_item(16, lat, lon, 20.0, frame=3), _item(16, lat, lon + 0.001, 30.0, frame=10)]
    p = _write(tmp_path, _plan_doc(terrain))
    with pytest.raises(uf.InvalidInputError, match=r"items\[1\].frame = 10.*terrain model"):
        io.read_plan(p)
    m = io.read_plan(p, terrain_amsl_m=lambda la, lo: 495.0)
    np.testing.assert_allclose(m.waypoints_m[1], _enu(lat, lon + 0.001, 525.0), atol=1e-6)
    with pytest.raises(uf.InvalidInputError, match=r"frame = 1 "):
        io.read_plan(_write(tmp_path, _plan_doc([_item(16, lat, lon, 20.0, frame=1)] * 2)))


def test_plan_takeoff_at_home_land_rtl_loiter_and_float_command(tmp_path):
    lat, lon = HOME[0] + 0.001, HOME[1]
    items = [
        _item(22.0, 0.0, 0.0, 15.0),  # ArduPilot: takeoff at home
        _item(16.0, lat, lon, 25.0),  # "command": 16.0 is 16
        _item(19, lat, lon + 0.001, 25.0, params=[7.5, 0, 0, None, lat, lon + 0.001, 25.0]),  # loiter 7.5 s
        _item(21, lat + 0.001, lon, 0.0),
    ]  # land there
    m = io.read_plan(_write(tmp_path, _plan_doc(items)))
    w = m.waypoints_m
    np.testing.assert_allclose(w[0], _enu(HOME[0], HOME[1], HOME[2] + 15.0), atol=1e-6)
    assert abs(w[0, 0]) < 1e-6
    assert abs(w[0, 1]) < 1e-6
    np.testing.assert_allclose(w[2], _enu(lat, lon + 0.001, HOME[2] + 25.0), atol=1e-6)
    assert m.holds == [(2, "MAV_CMD_NAV_LOITER_TIME", [7.5, 0, 0, None])]
    np.testing.assert_allclose(w[3], _enu(lat + 0.001, lon, HOME[2] + 25.0), atol=1e-6)  # above the pad
    np.testing.assert_allclose(w[4], _enu(lat + 0.001, lon, HOME[2]), atol=1e-6)  # on the ground
    assert m.lands
    assert len(w) == 5
    rtl = [
        _item(22, 0.0, 0.0, 15.0),
        _item(16, lat, lon, 25.0),
        _item(20, params=[0] * 7),
        _item(16, lat, lon + 0.002, 25.0),
    ]
    with pytest.warns(
        UserWarning, match=r"items\[3\] MAV_CMD_NAV_WAYPOINT \(after MAV_CMD_NAV_RETURN_TO_LAUNCH"
    ):
        m = io.read_plan(_write(tmp_path, _plan_doc(rtl)))
    np.testing.assert_allclose(m.waypoints_m[-2], _enu(HOME[0], HOME[1], HOME[2] + 25.0), atol=1e-6)
    np.testing.assert_allclose(m.waypoints_m[-1], _enu(HOME[0], HOME[1], HOME[2]), atol=1e-6)
    with pytest.raises(uf.InvalidInputError, match=r"items\[0\].command = 16.5"):
        io.read_plan(_write(tmp_path, _plan_doc([_item(16.5, lat, lon)] * 2)))


def test_plan_speed_changes_and_unflown_items_are_named(tmp_path):
    lat, lon = HOME[0] + 0.001, HOME[1]
    items = [
        _item(16, lat, lon, 20.0),
        _item(178, params=[1, 7.0, -1, 0, 0, 0, 0], frame=2),  # DO_CHANGE_SPEED 7 m/s
        _item(206, params=[25.0, 0, 1, 0, 0, 0, 0], frame=2),  # camera trigger distance
        _item(16, lat, lon + 0.001, 20.0),
    ]
    with pytest.warns(UserWarning, match=r"items\[2\] MAV_CMD_DO_SET_CAM_TRIGG_DIST"):
        m = io.read_plan(_write(tmp_path, _plan_doc(items)))
    assert m.leg_speeds_mps == [5.0, 7.0]  # hoverSpeed, then the change
    assert m.cruise_speed_mps == 7.0


def test_plan_geofence_and_rally_points(tmp_path):
    lat, lon = HOME[0] + 0.001, HOME[1]
    items = [_item(16, HOME[0], HOME[1], 20.0), _item(16, lat, lon, 20.0)]
    d = 0.003
    inclusion = {
        "inclusion": True,
        "version": 1,
        "polygon": [
            [HOME[0] - d, HOME[1] - d],
            [HOME[0] - d, HOME[1] + d],
            [HOME[0] + d, HOME[1] + d],
            [HOME[0] + d, HOME[1] - d],
        ],
    }
    rally = {"points": [[lat, lon + 0.001, 30.0]], "version": 2}
    doc = _plan_doc(items, geoFence={"polygons": [inclusion], "circles": [], "version": 2}, rallyPoints=rally)
    m = io.read_plan(_write(tmp_path, doc))
    assert len(m.geofence.inclusion_polygons) == 1
    np.testing.assert_allclose(m.rally_points_m[0], _enu(lat, lon + 0.001, HOME[2] + 30.0), atol=1e-6)
    # Leaving the inclusion zone: a waypoint beyond it.
    far = _plan_doc(
        [*items, _item(16, HOME[0] + 2 * d, HOME[1], 20.0)], geoFence={"polygons": [inclusion], "circles": []}
    )
    with pytest.raises(uf.InvalidInputError, match="leg 1 -> 2 leaves the geofence"):
        io.read_plan(_write(tmp_path, far))
    # An exclusion circle on the first leg (centre halfway, radius 10 m).
    circle = {
        "inclusion": False,
        "version": 1,
        "circle": {"center": [HOME[0] + 0.0005, HOME[1]], "radius": 10.0},
    }
    with pytest.raises(uf.InvalidInputError, match="enters geofence exclusion circle 0"):
        io.read_plan(_write(tmp_path, _plan_doc(items, geoFence={"polygons": [], "circles": [circle]})))
    # An exclusion polygon beside the leg but inside the turn's corner triangle.
    items3 = [*items, _item(16, lat, lon + 0.002, 20.0)]
    e = {
        "inclusion": False,
        "polygon": [
            [HOME[0] + 0.0007, HOME[1] + 0.0002],
            [HOME[0] + 0.0007, HOME[1] + 0.0004],
            [HOME[0] + 0.0009, HOME[1] + 0.0004],
            [HOME[0] + 0.0009, HOME[1] + 0.0002],
        ],
    }
    with pytest.raises(
        uf.InvalidInputError, match="the turn at waypoint 1 enters geofence exclusion polygon 0"
    ):
        io.read_plan(_write(tmp_path, _plan_doc(items3, geoFence={"polygons": [e], "circles": []})))


def test_write_plan_round_trips_unflown_items_and_sets_vehicle_type(tmp_path):
    lat, lon = HOME[0] + 0.001, HOME[1]
    cam = _item(206, params=[25.0, 0, 1, 0, 0, 0, 0], frame=2)
    cam["extraField"] = "kept"
    items = [
        _item(22, 0.0, 0.0, 15.0),
        _item(178, params=[1, 7.0, -1, 0, 0, 0, 0], frame=2),
        cam,
        _item(16, lat, lon, 25.0),
        _item(21, lat, lon, 0.0),
    ]
    fence = {"polygons": [], "circles": [], "version": 2}
    src = _write(tmp_path, _plan_doc(items, geoFence=fence))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = io.read_plan(src)
    for rotors, mav_type in [(4, 2), (6, 13), (8, 14)]:
        out = tmp_path / f"out{rotors}.plan"
        io.write_plan(out, m.waypoints_m, m.origin_lla, rotor_count=rotors, source=m)
        doc = json.loads(out.read_text())
        assert doc["mission"]["vehicleType"] == mav_type
        assert doc["mission"]["items"] == items  # every item back unchanged
        assert doc["geoFence"] == fence
    # New points (the planner's turn points) are inserted after the item before them.
    w = np.vstack([m.waypoints_m[:2], [[10.0, 20.0, 25.0]], m.waypoints_m[2:]])
    out = tmp_path / "ins.plan"
    io.write_plan(out, w, m.origin_lla, source=m, source_rows=[0, 1, -1, 2])
    back = json.loads(out.read_text())["mission"]["items"]
    assert back[:4] == items[:4]
    assert back[5:] == items[4:]
    assert back[4]["command"] == 16
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = io.read_plan(out)
    np.testing.assert_allclose(again.waypoints_m[2], [10.0, 20.0, 25.0], atol=1e-6)
    # Without a source: plain waypoints, and a bad origin or rotor count is refused.
    io.write_plan(tmp_path / "plain.plan", m.waypoints_m, m.origin_lla, rotor_count=8)
    np.testing.assert_allclose(io.read_plan(tmp_path / "plain.plan").waypoints_m, m.waypoints_m, atol=1e-6)
    for origin, field in [
        ((math.nan, math.nan, math.nan), r"origin_lla\[0\]"),
        ((91.0, 8.0, 0.0), r"origin_lla\[0\]"),
        ((47.0, 8.0, math.inf), r"origin_lla\[2\]"),
    ]:
        with pytest.raises(uf.InvalidInputError, match=field):
            io.write_plan(tmp_path / "bad.plan", m.waypoints_m, origin)
    with pytest.raises(uf.InvalidInputError, match="rotor_count"):
        io.write_plan(tmp_path / "bad.plan", m.waypoints_m, m.origin_lla, rotor_count=5)
    assert not (tmp_path / "bad.plan").exists()


def test_csv_header_only_when_not_numeric(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("x_m,y_m,z_m\n0,0,10\n5,0,10\n")
    assert io.read_csv_waypoints(p).shape == (2, 3)
    p.write_text("0,0,1O\n5,0,10\n8,0,10\n")  # a typo in the first row is not a header
    with pytest.raises(uf.InvalidInputError, match=r"row 1, column 3: '1O' is not a number"):
        io.read_csv_waypoints(p)
    p.write_text("0,0,10\n5,x,10\n")
    with pytest.raises(uf.InvalidInputError, match=r"row 2, column 2"):
        io.read_csv_waypoints(p)


def test_scenario_flies_a_plan_file_in_the_one_frame(tmp_path):
    """route.waypoints_file: a .plan over the embedded city; its home becomes the
    scenario's origin, stated in the summary, and the waypoints are its ENU."""

    enu = np.array([[-190.0, -125.0, 25.0], [-120.0, -120.0, 25.0], [-120.0, -80.0, 28.0]])
    lat, lon, alt = pymap3d.enu2geodetic(enu[:, 0], enu[:, 1], enu[:, 2], *HOME)
    items = [_item(16, float(a), float(b), float(c - HOME[2])) for a, b, c in zip(lat, lon, alt)]
    p = _write(tmp_path, _plan_doc(items))
    s = mission.default_scenario()
    s.route.waypoints_file = str(p)
    s.mission.duration_limit_s = 6.0
    s.validate()
    r = mission.run_mission(s)
    np.testing.assert_allclose(r.waypoints, enu, atol=1e-6)
    assert r.summary["origin_lla"] == pytest.approx(HOME)
    s.route.waypoints_m = enu.tolist()
    with pytest.raises(uf.InvalidInputError, match="not both"):
        s.validate()


def test_cli_plan_refuses_a_nan_origin_before_writing(tmp_path, capsys):

    p = tmp_path / "w.csv"
    p.write_text("0,0,10\n40,0,10\n")
    out = tmp_path / "out"
    assert cli.main(["plan", str(p), "--origin", "nan,nan,nan", "--out", str(out)]) == 2
    assert "--origin[0]" in capsys.readouterr().err
    assert not out.exists()


def _osm_xml(tmp_path):
    """A building way and a multipolygon relation with a courtyard (OSM XML)."""
    lat0, lon0 = 47.37, 8.54
    pts = {
        1: (0, 0),
        2: (20, 0),
        3: (20, 10),
        4: (0, 10),  # way 10: 20 x 10 m
        11: (40, 0),
        12: (80, 0),
        13: (80, 40),
        14: (40, 40),  # outer 40 x 40 m
        21: (50, 10),
        22: (70, 10),
        23: (70, 30),
        24: (50, 30),  # courtyard 20 x 20 m
        31: (0, 60),
        32: (10, 60),
        33: (10, 70),
    }  # a park: not a building
    ll = {k: pymap3d.enu2geodetic(x, y, 0.0, lat0, lon0, 0.0)[:2] for k, (x, y) in pts.items()}
    nodes = "".join(f'<node id="{k}" version="1" lat="{a:.7f}" lon="{b:.7f}"/>' for k, (a, b) in ll.items())
    nd = lambda ids: "".join(f'<nd ref="{i}"/>' for i in ids)
    body = (
        f'<way id="10" version="1">{nd([1, 2, 3, 4, 1])}<tag k="building" v="yes"/>'
        f'<tag k="height" v="30 meters"/></way>'
        f'<way id="20" version="1">{nd([11, 12, 13, 14, 11])}</way>'
        f'<way id="21" version="1">{nd([21, 22, 23, 24, 21])}</way>'
        f'<way id="30" version="1">{nd([31, 32, 33, 31])}<tag k="leisure" v="park"/></way>'
        '<relation id="40" version="1"><member type="way" ref="20" role="outer"/>'
        '<member type="way" ref="21" role="inner"/><tag k="type" v="multipolygon"/>'
        '<tag k="building" v="yes"/><tag k="building:levels" v="4"/></relation>'
    )
    p = tmp_path / "tiny.osm"
    p.write_text(
        f'<?xml version="1.0" encoding="UTF-8"?><osm version="0.6" generator="test">{nodes}{body}</osm>'
    )
    return p, (lat0, lon0, 0.0)


def test_osm_xml_way_and_multipolygon_with_courtyard(tmp_path):
    path, origin = _osm_xml(tmp_path)
    city = io.city_from_osm(path, origin_lla=origin)
    fps = sorted(city.footprints, key=lambda f: f["height_m"])
    assert [f["height_m"] for f in fps] == pytest.approx([12.0, 30.0])  # 4 levels x 3 m; "30 meters"
    court, way = fps
    # OSM stores 1e-7 deg (~1 cm): areas to 0.5 %.
    assert Polygon(way["outer"]).area == pytest.approx(200.0, rel=5e-3)
    assert len(court["holes"]) == 1
    assert Polygon(court["outer"], court["holes"]).area == pytest.approx(1600.0 - 400.0, rel=5e-3)
    assert not city.contains([60.0, 20.0, 5.0])
    assert city.contains([45.0, 20.0, 5.0])
    occ = uf.OccupancyMap(city, resolution_m=1.0, inflation_m=3.0)
    assert not occ.occupied([60.0, 20.0, 5.0])
    assert occ.occupied([48.5, 20.0, 14.0])


def test_random_legs_in_the_osm_extract_blocked_refused_accepted_clear():
    """Seeded random legs from rest over the real extract (polygon footprints): a leg whose
    chord the 1 cm samples find blocked is refused, every accepted trajectory is clear at
    1 cm of path."""

    s = mission.default_scenario()
    city = io.city_from_osm(OSM)
    o = s.occupancy
    occ = uf.OccupancyMap(
        city,
        resolution_m=o.resolution_m,
        inflation_m=o.inflation_m,
        ground_clearance_m=o.ground_clearance_m,
        ceiling_m=o.ceiling_m,
        map_margin_m=o.map_margin_m,
    )
    limits = mission.planner_limits(s, uf.vehicles.s1000())
    rng = np.random.default_rng(12)

    def free_point(near=None):
        while True:
            if near is None:
                p = np.array([*rng.uniform(-300.0, 300.0, 2), rng.uniform(4.0, 12.0)])  # among the roofs
            else:
                p = near + np.array([*rng.uniform(-60.0, 60.0, 2), rng.uniform(-2.0, 2.0)])
                p[2] = np.clip(p[2], 4.0, 12.0)
            if not occ.occupied(p):
                return p

    accepted = refused = 0
    for _ in range(40):
        a = free_point()
        b = free_point(a)
        n = int(np.ceil(np.linalg.norm(b - a) / 0.01)) + 1
        blocked = bool(np.any(occ.occupied(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))))
        try:
            traj = uf.plan([a, b], limits=limits, obstacles=occ)
        except uf.InfeasibleError as exc:
            refused += 1
            assert "clearance" in str(exc) or not blocked, str(exc)  # noqa: PT017 - either outcome is checked
            continue
        accepted += 1
        assert not blocked, (a, b)
        v = np.linalg.norm(traj.sample(np.linspace(0.0, traj.duration, 500)).velocity, axis=1).max()
        t = np.arange(0.0, traj.duration, 0.01 / max(1.1 * v, 0.05))
        assert not np.any(occ.occupied(traj.sample(t).position)), (a, b)
    assert accepted >= 5, (accepted, refused)
    assert refused >= 5, (accepted, refused)

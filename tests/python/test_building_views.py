"""Buildings drawn as their footprints (docs/mission.md, "Buildings in the views"): a
non-rectangular polygon with a hole (an L-shaped block round a courtyard) and a hexagon in
Fig. 4 (3-D and top view), in flight.html's mesh and in flight.mcap's scene, each drawn with
its own vertices, not its bounding box. Oracles: shapely's area, the divergence theorem (the
extruded solid's volume from its surface triangles), matplotlib's own 3-D projection."""

from __future__ import annotations

import dataclasses
import io

import matplotlib.pyplot as plt
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mission_fixtures import short_scenario
from mpl_toolkits.mplot3d import proj3d
from shapely.geometry import Point, Polygon

from urbanflight import mission
from urbanflight.mission import building_mesh as bm
from urbanflight.mission import figures
from urbanflight.mission.flight_view import flight_figure
from urbanflight.mission.mcap_log import write_mcap
from urbanflight.wind import City

# An L-shaped block with a square courtyard, a hexagon, and a box, near the test route.
L_OUTER = np.array(
    [[-175.0, -115.0], [-145.0, -115.0], [-145.0, -105.0], [-165.0, -105.0], [-165.0, -85.0], [-175.0, -85.0]]
)
L_HOLE = np.array([[-172.0, -112.0], [-172.0, -108.0], [-168.0, -108.0], [-168.0, -112.0]])
HEX = np.array([[-100.0 + 8.0 * np.cos(a), -100.0 + 8.0 * np.sin(a)] for a in np.arange(6) * np.pi / 3])


def poly_city():
    return City(
        buildings=np.array([[-150.0, -140.0, 5.0, 4.0, 15.0]]),
        polygons=[
            {"outer": L_OUTER, "holes": [L_HOLE], "height_m": 22.0},
            {"outer": HEX, "holes": [], "height_m": 30.0, "min_height_m": 6.0},
        ],
    )


@pytest.fixture(scope="module")
def run():
    # The flight over the default city, drawn over the polygon city (what is drawn is tested,
    # not what was flown).
    return dataclasses.replace(mission.run_mission(short_scenario()), city=poly_city())


def _ell(city):
    return next(f for f in city.footprints if f["holes"])


def _hex(city):
    return next(f for f in city.footprints if f["min_height_m"] > 0)


def _near(points, targets, tol=1e-6):
    """For each target, whether some point is within tol."""
    points, targets = np.asarray(points, dtype=float), np.asarray(targets, dtype=float)
    d = np.linalg.norm(targets[:, None, :] - points[None, :, :], axis=2)
    return d.min(axis=1) <= tol


# ---------------------------------------------------------------- the mesh itself


def test_roof_triangles_cover_the_footprint_and_leave_the_hole_open():

    fp = _ell(poly_city())
    tris = bm.roof_triangles(fp)
    poly = Polygon(L_OUTER, [L_HOLE])
    assert sum(abs(bm.signed_area(t)) for t in tris) == pytest.approx(poly.area, rel=1e-12)
    assert all(bm.signed_area(t) > 0 for t in tris)  # counter-clockwise: roofs face up
    # Every triangle vertex is a footprint vertex, every footprint vertex is used.
    corners = np.vstack([L_OUTER, L_HOLE])
    assert _near(corners, tris.reshape(-1, 2)).all()
    assert _near(tris.reshape(-1, 2), corners).all()
    # Inside the polygon: every centroid; the courtyard's centre in no triangle.
    for t in tris:
        assert poly.contains(Point(t.mean(axis=0)))
    c = L_HOLE.mean(axis=0)
    for t in tris:
        assert not Polygon(t).contains(Point(c))


def test_extruded_solid_has_the_volume_of_its_footprint_times_its_height():
    """A bridge (min_height_m > 0) is a closed surface: by the divergence theorem its volume
    is sum over triangles of p0 . (p1 x p2) / 6, which holds only if every face is there and
    faces outwards."""

    for outer, holes, h, h0 in ((HEX, [], 30.0, 6.0), (L_OUTER, [L_HOLE], 22.0, 4.0)):
        fp = {"outer": outer, "holes": holes, "height_m": h, "min_height_m": h0}
        tris = bm.extruded_triangles([fp])
        vol = np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6.0
        assert vol == pytest.approx(Polygon(outer, holes).area * (h - h0), rel=1e-9)
        # Walls: 2 triangles per ring edge, roof and floor the footprint's triangles.
        n_edges = len(outer) + sum(len(x) for x in holes)
        assert len(tris) == 2 * n_edges + 2 * len(bm.roof_triangles(fp))


# ---------------------------------------------------------------- Fig. 4


def test_fig4_3d_draws_the_polygons_with_their_vertices(run):

    fig = figures.trajectory_3d(run)
    ax = fig.axes[0]
    fig.canvas.draw()
    coll = next(c for c in ax.collections if c.get_label() == "buildings")
    drawn = np.vstack([p.vertices for p in coll.get_paths()])
    for fp in (_hex(run.city), _ell(run.city)):
        for ring in (fp["outer"], *fp["holes"]):
            for z in (fp["min_height_m"], fp["height_m"]):
                x, y, _zz = proj3d.proj_transform(
                    ring[:, 0], ring[:, 1], np.full(len(ring), z), ax.get_proj()
                )
                assert _near(drawn, np.column_stack([x, y]), 1e-9).all()
    # ... and not the L's bounding box: its corner (-145, -85) at roof height is not drawn.
    x, y, _ = proj3d.proj_transform(np.array([-145.0]), np.array([-85.0]), np.array([22.0]), ax.get_proj())
    assert not _near(drawn, np.column_stack([x, y]), 1e-9).any()

    plt.close(fig)


def test_fig4_top_view_draws_each_footprint_with_its_hole(run):
    fig = figures.trajectory_top(run)
    ax = fig.axes[0]
    coll = next(c for c in ax.collections if c.get_label() == "buildings")
    paths = coll.get_paths()
    assert len(paths) == len(bm.near_footprints(run.city, *figures._window(run)[:2])) == 3
    lp = next(p for p in paths if _near(p.vertices, L_OUTER).all())
    assert _near(lp.vertices, L_HOLE).all()  # the courtyard is a ring of the same path
    hp = next(p for p in paths if _near(p.vertices, HEX).all())
    assert len(hp.vertices) == len(HEX) + 1
    # As rendered (Agg's fill): grey inside the footprints, the axes' white in the courtyard
    # and in the L's bounding box outside the L, and beside the hexagon's slanted sides.
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    h_px = rgba.shape[0]

    def shade(x, y):
        px, py = ax.transData.transform((x, y))
        r, c = int(round(h_px - py)), int(round(px))
        return rgba[r - 2 : r + 3, c - 2 : c + 3, :3].mean() / 255.0

    assert shade(-170.0, -95.0) < 0.92  # the L's vertical bar
    assert shade(*L_HOLE.mean(axis=0)) > 0.97  # the courtyard: open
    assert shade(-152.0, -92.0) > 0.97  # in the L's box, outside the L
    assert shade(-100.0, -100.0) < 0.92  # the hexagon's middle
    assert shade(-100.0 + 7.0, -100.0 + 6.5) > 0.97  # in its box, outside its sides
    assert "fig04_top_view" in figures.FIGURES
    for kind in ("flown", "reference (replanned)"):
        assert kind in [ln.get_label() for ln in ax.get_lines()]

    plt.close(fig)


# ---------------------------------------------------------------- flight.html and flight.mcap


def test_flight_html_mesh_is_the_extruded_footprints(run):

    fig = flight_figure(run)
    mesh = next(tr for tr in fig.data if tr.name == "buildings")
    v = np.column_stack([mesh.x, mesh.y, mesh.z])
    tri = v[np.column_stack([mesh.i, mesh.j, mesh.k])]
    expected = bm.extruded_triangles(bm.near_footprints(run.city))
    assert len(tri) == len(expected)
    # The same triangles (as sets of vertex triples, any order).
    key = lambda t: tuple(np.round(np.sort(t.reshape(-1)), 6))
    assert sorted(map(key, tri)) == sorted(map(key, expected))
    l_fp = _ell(run.city)
    for ring in (l_fp["outer"], *l_fp["holes"]):
        assert _near(v, np.column_stack([ring, np.full(len(ring), 22.0)])).all()
    assert not _near(v, [[-145.0, -85.0, 22.0]]).any()  # the L's bounding-box corner


def test_flight_mcap_scene_holds_the_polygons(run):

    buf = io.BytesIO()
    write_mcap(run, buf)
    buf.seek(0)
    reader = make_reader(buf, decoder_factories=[DecoderFactory()])
    scene = next(d for _, _, _, d in reader.iter_decoded_messages(topics=["/scene"]))
    b = next(e for e in scene.entities if e.id == "buildings")
    assert len(b.cubes) == 1
    assert len(b.triangles) == 2
    cube = b.cubes[0]
    assert (cube.size.x, cube.size.y, cube.size.z) == pytest.approx((10.0, 8.0, 15.0))
    for tl, fp in zip(b.triangles, [f for f in run.city.footprints if f["is_polygon"]]):
        pts = np.array([[p.x, p.y, p.z] for p in tl.points])
        assert len(pts) % 3 == 0
        np.testing.assert_allclose(pts.reshape(-1, 3, 3), bm.extruded_triangles([fp]))

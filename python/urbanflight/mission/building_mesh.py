"""Buildings as drawn in the figures, flight.html and flight.mcap: their real footprints
(a box's 4 corners, a polygon's outer ring and holes from GeoJSON / OpenStreetMap), not the
axis-aligned bounding boxes of ``City.buildings`` (docs/mission.md, "Buildings in the views").

    near_footprints(city, lo, hi)  the footprints whose bounding box meets the x/y window [lo, hi]
    roof_triangles(fp)             the footprint triangulated, holes left open (shapely's
                                   constrained Delaunay triangulation: every triangle inside the
                                   polygon, the vertices the polygon's own)
    extruded_triangles(fps)        (T, 3, 3) triangles of the solids: roof at height_m, walls of
                                   every ring from min_height_m to height_m, a floor where
                                   min_height_m > 0 (a bridge or an overhang seen from below)
    oriented_rings(fp)             outer ring counter-clockwise, holes clockwise (for a 2-D patch)

Pure functions (safe from any thread).
"""

from __future__ import annotations

import numpy as np

__all__ = ["extruded_triangles", "near_footprints", "oriented_rings", "roof_triangles", "signed_area"]


def _ring(a) -> np.ndarray:
    r = np.asarray(a, dtype=float).reshape(-1, 2)
    if len(r) > 1 and np.allclose(r[0], r[-1]):
        r = r[:-1]  # the closing vertex is optional in a City
    return r


def signed_area(ring) -> float:
    """Shoelace area of a ring, > 0 counter-clockwise."""
    r = _ring(ring)
    x, y = r[:, 0], r[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def oriented_rings(fp) -> tuple:
    """(outer counter-clockwise, [holes clockwise]) of a footprint dict."""
    outer = _ring(fp["outer"])
    if signed_area(outer) < 0:
        outer = outer[::-1]
    holes = []
    for ring in fp.get("holes") or []:
        h = _ring(ring)
        holes.append(h[::-1] if signed_area(h) > 0 else h)
    return outer, holes


def near_footprints(city, lo=None, hi=None) -> list:
    """``city.footprints`` (every building: outer, holes, height_m, min_height_m, is_polygon)
    whose footprint's bounding box meets [lo, hi] in x/y (all of them without a window)."""
    if city is None:
        return []
    out = []
    for fp in city.footprints:
        o = _ring(fp["outer"])
        if (
            lo is not None
            and hi is not None
            and (
                o[:, 0].max() < lo[0]
                or o[:, 0].min() > hi[0]
                or o[:, 1].max() < lo[1]
                or o[:, 1].min() > hi[1]
            )
        ):
            continue
        out.append(fp)
    return out


def roof_triangles(fp) -> np.ndarray:
    """(T, 3, 2) triangles covering the footprint (holes excluded)."""
    import shapely
    from shapely.geometry import Polygon

    outer, holes = oriented_rings(fp)
    poly = Polygon(outer, holes)
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
    tris = shapely.constrained_delaunay_triangles(poly)
    out = []
    for g in shapely.get_parts(tris):
        c = np.asarray(g.exterior.coords, dtype=float)[:3]
        if abs(signed_area(c)) > 0.0:
            out.append(c if signed_area(c) > 0 else c[::-1])
    return np.array(out, dtype=float).reshape(-1, 3, 2)


def extruded_triangles(fps) -> np.ndarray:
    """(T, 3, 3) triangles of the extruded footprints (roof, walls, floor above ground)."""
    out = []
    for fp in fps:
        top, bottom = float(fp["height_m"]), float(fp.get("min_height_m", 0.0))
        roof = roof_triangles(fp)
        for tri in roof:
            out.append(np.column_stack([tri, np.full(3, top)]))
            if bottom > 0.0:
                out.append(np.column_stack([tri[::-1], np.full(3, bottom)]))
        outer, holes = oriented_rings(fp)
        for ring in (outer, *holes):
            nxt = np.roll(ring, -1, axis=0)
            for a, b in zip(ring, nxt):
                a0, b0, a1, b1 = (*a, bottom), (*b, bottom), (*a, top), (*b, top)
                out.append(np.array([a0, b0, b1]))
                out.append(np.array([a0, b1, a1]))
    return np.array(out, dtype=float).reshape(-1, 3, 3)

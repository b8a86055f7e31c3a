#!/usr/bin/env python3
"""Fuzz harness: GeoJSON building footprints through urbanflight.io.city_from_geojson
(as JSON text and as an already-parsed dict, with fuzzed heights and origins).

Every input must either raise urbanflight.InvalidInputError or return a City
with at least one finite box (positive half sizes and height) and a finite origin
with latitude in [-90, 90] and longitude in [-180, 180]. Any other exception is a bug.

    python tests/fuzz/python/fuzz_geojson.py [libFuzzer flags] CORPUS_DIR...   (needs atheris)
"""

from __future__ import annotations

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _fuzzgen as fg
from _fuzzgen import check

SEED = {
    "type": "FeatureCollection",
    "features": [
        {
            "type": "Feature",
            "properties": {"building": "yes", "height": "24"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[8.5400, 47.3700], [8.5404, 47.3700], [8.5404, 47.3702], [8.5400, 47.3700]]],
            },
        },
        {
            "type": "Feature",
            "properties": {"building:levels": 5, "min_height": 3},
            "geometry": {
                "type": "MultiPolygon",
                "coordinates": [
                    [[[8.5410, 47.3705], [8.5412, 47.3705], [8.5412, 47.3708], [8.5410, 47.3705]]]
                ],
            },
        },
        {
            "type": "Feature",
            "properties": {"height": "30 ft"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[8.5395, 47.3710], [8.5397, 47.3710], [8.5397, 47.3711]]],
            },
        },
        {
            "type": "Feature",
            "properties": {"amenity": "bench"},
            "geometry": {"type": "Point", "coordinates": [8.5401, 47.3701]},
        },
    ],
}
KEYS = [
    "type",
    "features",
    "geometry",
    "properties",
    "coordinates",
    "height",
    "building:levels",
    "min_height",
]

urbanflight = None


def load():
    global urbanflight
    import urbanflight as uf
    import urbanflight.io

    urbanflight = uf


def one_input(data: bytes) -> bool:
    """False: a clean InvalidInputError; True: a result that passed the checks."""
    if urbanflight is None:
        load()
    r = fg.Reader(data)
    mode = r.byte()
    kwargs = {}
    if mode & 4:
        kwargs["origin_lla"] = (
            r.choice(fg.EDGE_NUMBERS),
            r.choice(fg.EDGE_NUMBERS),
            r.choice(fg.EDGE_NUMBERS),
        )
    if mode & 8:
        kwargs["level_height_m"] = r.choice(fg.EDGE_NUMBERS)
    if mode & 16:
        kwargs["default_height_m"] = r.choice(fg.EDGE_NUMBERS)
    if mode & 3 == 0:
        source = r.rest().decode("utf-8", "replace")
    else:
        source = fg.mutate(SEED, r, KEYS)
        if mode & 3 == 1:
            try:
                source = json.dumps(source)
            except (ValueError, RecursionError):  # the harness's own serialisation
                source = "{}"
    try:
        city = urbanflight.io.city_from_geojson(source, **kwargs)
        origin = city.origin_lla
    except urbanflight.InvalidInputError:
        return False
    b = city.buildings
    check(fg.finite_array(b, (5,)) and b.shape[0] >= 1, lambda: f"bad buildings {b!r}")
    check((b[:, 2] > 0).all() and (b[:, 3] > 0).all() and (b[:, 4] > 0).all(), lambda: f"bad boxes {b!r}")
    check(len(origin) == 3 and fg.finite_array([float(x) for x in origin]), lambda: f"bad origin {origin!r}")
    check(abs(origin[0]) <= 90 and abs(origin[1]) <= 180, lambda: f"origin out of range {origin!r}")
    if "origin_lla" in kwargs:
        check(
            all(float(a) == float(b) for a, b in zip(origin, kwargs["origin_lla"])),
            lambda: f"origin {origin!r} is not the one given, {kwargs['origin_lla']!r}",
        )
    else:
        _default_origin_oracle(source, origin)
    return True


def _lonlat_points(doc):
    """Every [lon, lat] pair of the Polygon/MultiPolygon outer rings, read from the document
    itself (independently of the reader)."""
    out = []
    for f in doc.get("features", []) if isinstance(doc, dict) else []:
        g = f.get("geometry") if isinstance(f, dict) else None
        if not isinstance(g, dict):
            continue
        rings = []
        if g.get("type") == "Polygon" and isinstance(g.get("coordinates"), list) and g["coordinates"]:
            rings = [g["coordinates"][0]]
        elif g.get("type") == "MultiPolygon" and isinstance(g.get("coordinates"), list):
            rings = [p[0] for p in g["coordinates"] if isinstance(p, list) and p]
        for ring in rings:
            for pt in ring if isinstance(ring, list) else []:
                if isinstance(pt, list) and len(pt) >= 2 and all(isinstance(x, (int, float)) for x in pt[:2]):
                    out.append((float(pt[0]), float(pt[1])))
    return out


def _default_origin_oracle(source, origin) -> None:
    """Frames: the default origin is the centre of the footprints' bounding box, altitude 0:
    it lies inside the box of the document's own vertices."""
    doc = source
    if isinstance(source, str):
        try:
            doc = json.loads(source)
        except (ValueError, RecursionError):
            return
    pts = _lonlat_points(doc)
    if not pts:
        return
    lons, lats = [p[0] for p in pts], [p[1] for p in pts]
    tol = 1e-9
    check(
        min(lats) - tol <= origin[0] <= max(lats) + tol and min(lons) - tol <= origin[1] <= max(lons) + tol,
        lambda: (
            f"default origin {origin!r} outside the footprints' box lat [{min(lats)}, {max(lats)}], "
            f"lon [{min(lons)}, {max(lons)}]"
        ),
    )
    check(float(origin[2]) == 0.0, lambda: f"default origin altitude {origin[2]!r}, expected 0")


def main():
    import atheris

    with atheris.instrument_imports(include=["urbanflight", "json", "_fuzzgen"]):
        load()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()

"""OpenStreetMap extracts (.osm XML, .osm.pbf) as a City, read with pyosmium (docs/formats.md).

Closed ways and multipolygon relations tagged ``building`` or
``building:part`` (io.footprints) are assembled into areas by pyosmium (outer
rings with their holes; one building per outer ring), projected to ENU around
one geodetic origin (io.geodetic) and made valid with shapely. Heights follow
the OSM tags (``height`` with units, ``building:levels``, ``min_height``,
``building:min_level``). Nothing else of the extract is used.
"""

from __future__ import annotations

import os

import numpy as np

from .._core import InvalidInputError
from .._limits import MAX_INPUT_BYTES, _regular
from ..environment import City
from . import footprints as fp
from .geodetic import MAX_RANGE_M, check_origin_lla, finite_number, lla_to_enu


def _read_areas(path: str, level_height_m: float, default_height_m: float) -> list:
    import osmium  # pyosmium: imported here so the rest of urbanflight.io works without it

    parts = []  # (name, [outer (lat, lon), hole, ...], min_height, height)
    try:
        proc = osmium.FileProcessor(path).with_areas().with_filter(osmium.filter.KeyFilter(*fp.BUILDING_KEYS))
        for obj in proc:
            if not obj.is_area():
                continue
            tags = {t.k: t.v for t in obj.tags}
            if not fp.is_building(tags):
                continue
            name = f"{'way' if obj.from_way() else 'relation'} {obj.orig_id()}"
            low, height = fp.building_heights(tags, f"{name}.tags", level_height_m, default_height_m)
            for outer in obj.outer_rings():
                rings = [np.array([(n.lat, n.lon) for n in outer], dtype=float)]
                rings += [
                    np.array([(n.lat, n.lon) for n in inner], dtype=float) for inner in obj.inner_rings(outer)
                ]
                parts.append((name, rings, low, height))
    except InvalidInputError:
        raise
    except (RuntimeError, ValueError, OSError) as exc:  # osmium: unreadable or corrupt file
        msg = f"osm {path!r}: not a readable OpenStreetMap file ({exc})"
        raise InvalidInputError(msg) from None
    return parts


def city_from_osm(
    path, origin_lla=None, level_height_m: float = fp.LEVEL_HEIGHT_M, default_height_m: float = 10.0
) -> City:
    """Build a City from an OpenStreetMap extract (.osm or .osm.pbf).

    origin_lla: (lat_deg, lon_deg, alt_m) of the ENU origin; default: the centre
    of the buildings' bounding box at altitude 0. The origin used is
    ``city.origin_lla``. Buildings farther than io.geodetic.MAX_RANGE_M from the
    origin are refused (crop the extract, e.g. ``osmium extract -b``).
    """
    src = os.fspath(path)
    if not os.path.exists(src):
        msg = f"osm {src!r}: file not found"
        raise InvalidInputError(msg)
    _regular(src, "osm", MAX_INPUT_BYTES["osm"])  # a regular file within its size cap
    for name, v, hi in (
        ("level_height_m", level_height_m, 100.0),
        ("default_height_m", default_height_m, 10000.0),
    ):
        x = finite_number(v, name)
        if not (0.0 < x <= hi):
            msg = f"{name} = {v!r:.80}: must be finite, > 0 and <= {hi:g}"
            raise InvalidInputError(msg)
    if origin_lla is not None:
        origin_lla = check_origin_lla(origin_lla)
    parts = _read_areas(src, float(level_height_m), float(default_height_m))
    if not parts:
        raise InvalidInputError(
            f"osm {src!r}: no buildings (areas tagged " + " or ".join(fp.BUILDING_KEYS) + ")"
        )
    if origin_lla is None:
        pts = np.concatenate([r for p in parts for r in p[1]])
        origin_lla = (
            0.5 * (pts[:, 0].min() + pts[:, 0].max()),
            0.5 * (pts[:, 1].min() + pts[:, 1].max()),
            0.0,
        )
    origin_lla = check_origin_lla(origin_lla)
    out = []
    for name, rings, low, height in parts:
        en = [
            lla_to_enu(r[:, 0], r[:, 1], origin_lla[2], origin_lla, name, MAX_RANGE_M)[:, :2] for r in rings
        ]
        for outer, holes in fp.enu_polygons(en[0], en[1:], name):
            out.append((outer, holes, low, height))
    return fp.make_city(out, origin_lla)

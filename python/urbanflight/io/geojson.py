"""Real building footprints from GeoJSON (OpenStreetMap style) as a City (docs/formats.md).

Features tagged ``building`` or ``building:part`` (io.footprints) with a Polygon
or MultiPolygon geometry become extruded polygons (outer ring, holes, one
building per MultiPolygon part) in local ENU around one geodetic origin
(io.geodetic; pymap3d), made valid with shapely. Heights follow OSM tagging
(``height`` with units, ``building:levels``, ``min_height``). Other features
(points, lines, untagged polygons) are skipped.
"""

from __future__ import annotations

import json
import os

import numpy as np

from .._core import InvalidInputError
from .._limits import read_input
from ..environment import City
from . import footprints as fp
from .geodetic import MAX_RANGE_M, check_origin_lla, finite_number, lla_to_enu


def _polygons(geometry: dict, index: int) -> list:
    """[[outer ring, hole, ...], ...] of a Polygon / MultiPolygon (lon, lat arrays)."""
    kind = geometry.get("type")
    coords = geometry.get("coordinates")
    where = f"features[{index}].geometry.coordinates"
    if kind == "Polygon":
        if not isinstance(coords, list) or not coords:
            msg = f"{where}: a Polygon needs a list of rings"
            raise InvalidInputError(msg)
        polys = [coords]
    else:
        if not isinstance(coords, list) or not coords or not all(isinstance(p, list) and p for p in coords):
            msg = f"{where}: a MultiPolygon needs a list of polygons, each a list of rings"
            raise InvalidInputError(msg)
        polys = coords
    out = []
    for poly in polys:
        rings = []
        for r, ring in enumerate(poly):
            try:
                arr = np.asarray(ring, dtype=float)
            except (TypeError, ValueError, OverflowError):
                arr = np.zeros((0,))
            if arr.ndim != 2 or arr.shape[0] < 3 or arr.shape[1] < 2 or not np.all(np.isfinite(arr[:, :2])):
                msg = f"{where}: need rings of >= 3 [lon, lat] pairs (ring {r})"
                raise InvalidInputError(msg)
            if np.any(np.abs(arr[:, 1]) > 90) or np.any(np.abs(arr[:, 0]) > 180):
                msg = f"{where}: lon/lat out of range"
                raise InvalidInputError(msg)
            rings.append(arr[:, :2])
        out.append(rings)
    return out


def _positive(value, name: str, hi: float) -> float:
    x = finite_number(value, name)
    if not (0.0 < x <= hi):
        msg = f"{name} = {value!r:.80}: must be finite, > 0 and <= {hi:g}"
        raise InvalidInputError(msg)
    return x


def _load(source):
    if isinstance(source, (dict, list)):  # already parsed
        return source
    text = source
    if isinstance(source, (str, os.PathLike)) and os.path.isfile(source):
        text = read_input(source, "geojson", "geojson")  # within its size cap
    try:
        return json.loads(text)
    except (TypeError, ValueError) as exc:  # JSONDecodeError, or bytes that are not UTF-8
        msg = f"geojson: not valid JSON ({exc})"
        raise InvalidInputError(msg) from None
    except RecursionError:
        msg = "geojson: not valid JSON (nested too deeply)"
        raise InvalidInputError(msg) from None


def city_from_geojson(
    source,
    origin_lla=None,
    level_height_m: float = fp.LEVEL_HEIGHT_M,
    default_height_m: float = 10.0,
    all_polygons: bool = False,
) -> City:
    """Build a City from a GeoJSON FeatureCollection (path, JSON string or dict).

    origin_lla: (lat_deg, lon_deg, alt_m) of the ENU origin (the ground is its
    altitude); default: the centre of the buildings' bounding box at altitude 0.
    The origin used is ``city.origin_lla``. all_polygons: count every Polygon as
    a building (for footprint files without OSM tags). Footprints farther than
    io.geodetic.MAX_RANGE_M from the origin are refused.
    """
    level_height_m = _positive(level_height_m, "level_height_m", 100.0)
    default_height_m = _positive(default_height_m, "default_height_m", 10000.0)
    if origin_lla is not None:
        origin_lla = check_origin_lla(origin_lla)
    data = _load(source)
    if (
        not isinstance(data, dict)
        or data.get("type") != "FeatureCollection"
        or not isinstance(data.get("features"), list)
    ):
        msg = "geojson.type: must be a FeatureCollection with a features list"
        raise InvalidInputError(msg)
    parts = []  # (feature index, rings (lon, lat), min_height, height)
    for i, feat in enumerate(data["features"]):
        if not isinstance(feat, dict):
            msg = f"features[{i}] = {feat!r:.80}: must be a Feature object"
            raise InvalidInputError(msg)
        geom = feat.get("geometry") or {}
        props = feat.get("properties") or {}
        if not isinstance(geom, dict):
            msg = f"features[{i}].geometry = {geom!r:.80}: must be an object or null"
            raise InvalidInputError(msg)
        if not isinstance(props, dict):
            msg = f"features[{i}].properties = {props!r:.80}: must be an object or null"
            raise InvalidInputError(msg)
        if geom.get("type") not in ("Polygon", "MultiPolygon"):
            continue  # points, lines: not buildings
        if not all_polygons and not fp.is_building(props):
            continue  # parks, parking lots, land use: not buildings
        low, height = fp.building_heights(
            props, f"features[{i}].properties", level_height_m, default_height_m
        )
        for rings in _polygons(geom, i):
            parts.append((i, rings, low, height))
    if not parts:
        raise InvalidInputError(
            "geojson.features: no buildings (Polygon or MultiPolygon features tagged "
            + " or ".join(fp.BUILDING_KEYS)
            + "; all_polygons=True counts every polygon)"
        )
    if origin_lla is None:
        allpts = np.concatenate([r for p in parts for r in p[1]])
        origin_lla = (
            0.5 * (allpts[:, 1].min() + allpts[:, 1].max()),
            0.5 * (allpts[:, 0].min() + allpts[:, 0].max()),
            0.0,
        )
    origin_lla = check_origin_lla(origin_lla)
    out = []
    for i, rings, low, height in parts:
        en = [
            lla_to_enu(
                r[:, 1],
                r[:, 0],
                origin_lla[2],
                origin_lla,
                f"features[{i}].geometry.coordinates",
                MAX_RANGE_M,
            )[:, :2]
            for r in rings
        ]
        for outer, holes in fp.enu_polygons(en[0], en[1:], f"features[{i}].geometry"):
            out.append((outer, holes, low, height))
    if not out:
        msg = "geojson.features: every building footprint encloses no area"
        raise InvalidInputError(msg)
    return fp.make_city(out, origin_lla)

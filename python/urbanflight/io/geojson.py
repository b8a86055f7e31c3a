"""Real building footprints from GeoJSON (OpenStreetMap style) as a City.

Each Polygon/MultiPolygon feature becomes one box building: its footprint is
projected to local ENU around a geodetic origin with pymap3d and replaced by
its axis-aligned bounding box (conservative: the box contains the footprint).
Heights follow OSM tagging: ``height`` (metres, "12", "12 m" or "40 ft"),
else ``building:levels`` x ``level_height_m``, else ``default_height_m``.
``min_height`` (a part that starts above ground, e.g. a bridge) is recorded
but the box still stands on the ground, which is conservative for clearance.
"""
from __future__ import annotations

import json
import math
import os
import re

import numpy as np
import pymap3d

from .._core import InvalidInputError
from .._limits import read_input
from ..wind import City
from .waypoints import check_origin_lla, finite_number

_NUMBER = re.compile(r"^\s*([-+]?\d+(?:\.\d+)?)\s*(m|ft|')?\s*$")


def _parse_height(value, field: str, index: int) -> float | None:
    if value is None:
        return None
    where = f"features[{index}].properties.{field}"
    if isinstance(value, bool) or isinstance(value, (list, dict)):
        raise InvalidInputError(f"{where} = {value!r:.80}: not a height")
    if isinstance(value, (int, float)):
        try:
            h = float(value)
        except OverflowError:
            h = math.inf
    else:
        m = _NUMBER.match(str(value))
        if not m:
            raise InvalidInputError(f"{where} = {value!r:.80}: not a height")
        h = float(m.group(1)) * (0.3048 if m.group(2) in ("ft", "'") else 1.0)
    if not np.isfinite(h) or h < 0 or h > 10000.0:
        raise InvalidInputError(f"{where} = {value!r:.80}: must be finite and in [0, 10000] m")
    return h


def _rings(geometry: dict, index: int):
    kind = geometry.get("type")
    coords = geometry.get("coordinates")
    where = f"features[{index}].geometry.coordinates"
    if kind == "Polygon":
        if not isinstance(coords, list) or not coords:
            raise InvalidInputError(f"{where}: a Polygon needs a list of rings")
        return [coords[0]]
    if kind == "MultiPolygon":
        if not isinstance(coords, list) or not coords or not all(isinstance(p, list) and p for p in coords):
            raise InvalidInputError(f"{where}: a MultiPolygon needs a list of polygons, each a list of rings")
        return [poly[0] for poly in coords]
    raise InvalidInputError(f"features[{index}].geometry.type = {kind!r:.80}: only Polygon and MultiPolygon are buildings")


def _positive(value, name: str, hi: float) -> float:
    x = finite_number(value, name)
    if not (0.0 < x <= hi):
        raise InvalidInputError(f"{name} = {value!r:.80}: must be finite, > 0 and <= {hi:g}")
    return x


def city_from_geojson(source, origin_lla=None, level_height_m: float = 3.0,
                      default_height_m: float = 10.0) -> tuple[City, tuple[float, float, float]]:
    """Build a City from a GeoJSON FeatureCollection (path, JSON string or dict).

    origin_lla: (lat_deg, lon_deg, alt_m) of the ENU origin; defaults to the
    centre of the footprints' bounding box at altitude 0. Returns the City and
    the origin used.
    """
    level_height_m = _positive(level_height_m, "level_height_m", 100.0)
    default_height_m = _positive(default_height_m, "default_height_m", 10000.0)
    if origin_lla is not None:
        origin_lla = check_origin_lla(origin_lla)
    if isinstance(source, (dict, list)):  # already parsed
        data = source
    else:
        text = source
        if isinstance(source, (str, os.PathLike)) and os.path.isfile(source):
            text = read_input(source, "geojson", "geojson")  # within its size cap
        try:
            data = json.loads(text)
        except (TypeError, ValueError) as exc:  # JSONDecodeError, or bytes that are not UTF-8
            raise InvalidInputError(f"geojson: not valid JSON ({exc})") from None
        except RecursionError:
            raise InvalidInputError("geojson: not valid JSON (nested too deeply)") from None
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection" or not isinstance(data.get("features"), list):
        raise InvalidInputError("geojson.type: must be a FeatureCollection with a features list")
    parts = []
    for i, feat in enumerate(data["features"]):
        if not isinstance(feat, dict):
            raise InvalidInputError(f"features[{i}] = {feat!r:.80}: must be a Feature object")
        geom = feat.get("geometry") or {}
        props = feat.get("properties") or {}
        if not isinstance(geom, dict):
            raise InvalidInputError(f"features[{i}].geometry = {geom!r:.80}: must be an object or null")
        if not isinstance(props, dict):
            raise InvalidInputError(f"features[{i}].properties = {props!r:.80}: must be an object or null")
        if geom.get("type") not in ("Polygon", "MultiPolygon"):
            continue  # points, lines: not buildings
        height = _parse_height(props.get("height"), "height", i)
        if height is None:
            levels = _parse_height(props.get("building:levels"), "building:levels", i)
            height = levels * level_height_m if levels is not None else default_height_m
        _parse_height(props.get("min_height"), "min_height", i)
        for ring in _rings(geom, i):
            try:
                arr = np.asarray(ring, dtype=float)
            except (TypeError, ValueError, OverflowError):
                arr = np.zeros((0,))
            if arr.ndim != 2 or arr.shape[0] < 3 or arr.shape[1] < 2 or not np.all(np.isfinite(arr[:, :2])):
                raise InvalidInputError(f"features[{i}].geometry.coordinates: need a ring of >= 3 [lon, lat] pairs")
            if np.any(np.abs(arr[:, 1]) > 90) or np.any(np.abs(arr[:, 0]) > 180):
                raise InvalidInputError(f"features[{i}].geometry.coordinates: lon/lat out of range")
            parts.append((arr[:, 1], arr[:, 0], height))
    if not parts:
        raise InvalidInputError("geojson.features: no Polygon or MultiPolygon buildings")
    if origin_lla is None:
        lat = np.concatenate([p[0] for p in parts])
        lon = np.concatenate([p[1] for p in parts])
        origin_lla = (0.5 * (lat.min() + lat.max()), 0.5 * (lon.min() + lon.max()), 0.0)
    lat0, lon0, alt0 = check_origin_lla(origin_lla)
    rows = []
    for lat, lon, height in parts:
        e, n, _ = pymap3d.geodetic2enu(lat, lon, np.full_like(lat, alt0), lat0, lon0, alt0)
        e, n = np.asarray(e), np.asarray(n)
        cx, cy = 0.5 * (e.min() + e.max()), 0.5 * (n.min() + n.max())
        hx, hy = max(0.5 * (e.max() - e.min()), 0.25), max(0.5 * (n.max() - n.min()), 0.25)
        if not all(math.isfinite(x) for x in (cx, cy, hx, hy)):
            raise InvalidInputError(f"geojson: a footprint does not map to finite ENU around origin "
                                    f"({lat0}, {lon0}, {alt0}) (too far from it?)")
        rows.append([cx, cy, hx, hy, max(height, 0.5)])
    return City(np.asarray(rows)), (lat0, lon0, alt0)

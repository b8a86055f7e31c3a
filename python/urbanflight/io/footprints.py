"""Building footprints shared by the GeoJSON and OpenStreetMap readers (docs/formats.md).

A footprint is an extruded polygon (outer ring, holes) from ``min_height`` to
``height``. Which features are buildings, and their heights, follow OSM tagging:

- a feature is a building if it has a ``building`` or ``building:part`` tag whose
  value is not ``"no"`` (BUILDING_KEYS); everything else (parks, roads, points)
  is skipped;
- ``height`` is the roof height in metres: a number, or a string with a unit
  ("12", "12 m", "12.5 metres", "30 meters", "40 ft", "40 feet", "12'6\\"");
  else ``building:levels`` x ``level_height_m`` (default LEVEL_HEIGHT_M = 3 m per
  level); else ``default_height_m``;
- ``min_height`` (same units) is the bottom of the solid; else
  ``building:min_level`` x ``level_height_m``; else 0.

Geometry is made valid with shapely (``make_valid``; self-intersections split,
slivers of no area dropped) and oriented (outer ring counter-clockwise) in the
local ENU frame; each polygon of a MultiPolygon is its own building.
"""

from __future__ import annotations

import math
import re

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from .._core import InvalidInputError
from ..environment import City

__all__ = [
    "BUILDING_KEYS",
    "LEVEL_HEIGHT_M",
    "building_heights",
    "enu_polygons",
    "is_building",
    "make_city",
    "parse_length_m",
]

BUILDING_KEYS = ("building", "building:part")
LEVEL_HEIGHT_M = 3.0
MAX_HEIGHT_M = 10000.0

_FEET = 0.3048
_LENGTH = re.compile(
    r"^\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+))\s*(m|meters?|metres?|ft|feet|foot|')?\s*$", re.IGNORECASE
)
_FEET_INCHES = re.compile(
    r"""^\s*(\d+(?:\.\d+)?)\s*(?:'|ft)\s*(\d+(?:\.\d+)?)\s*(?:"|in)\s*$""", re.IGNORECASE
)


def is_building(tags) -> bool:
    """A building or a building part (any value but "no")."""
    for k in BUILDING_KEYS:
        v = tags.get(k)
        if v is not None and str(v).strip().lower() != "no":
            return True
    return False


def parse_length_m(value, where: str, unitless: bool = False) -> float | None:
    """A height tag in metres (None if absent). unitless: a plain count (levels)."""
    if value is None:
        return None
    if isinstance(value, (bool, list, dict, tuple)):
        msg = f"{where} = {value!r:.80}: not a height"
        raise InvalidInputError(msg)
    if isinstance(value, (int, float)):
        try:
            h = float(value)
        except OverflowError:
            h = math.inf
    else:
        text = str(value)
        m = _LENGTH.match(text)
        fi = None if (m or unitless) else _FEET_INCHES.match(text)
        if m and not (unitless and m.group(2)):
            unit = (m.group(2) or "m").lower()
            h = float(m.group(1)) * (_FEET if unit in ("ft", "feet", "foot", "'") else 1.0)
        elif fi:
            h = float(fi.group(1)) * _FEET + float(fi.group(2)) * 0.0254
        else:
            kind = "a number of levels" if unitless else 'a height (e.g. 12, "12 m", "30 meters", "40 ft")'
            msg = f"{where} = {value!r:.80}: not {kind}"
            raise InvalidInputError(msg)
    if not np.isfinite(h) or h < 0 or h > MAX_HEIGHT_M:
        msg = f"{where} = {value!r:.80}: must be finite and in [0, {MAX_HEIGHT_M:g}] m"
        raise InvalidInputError(msg)
    return h


def building_heights(tags, where: str, level_height_m: float, default_height_m: float) -> tuple[float, float]:
    """(min_height_m, height_m) from OSM tags; `where` names the feature in errors."""
    height = parse_length_m(tags.get("height"), f"{where}.height")
    if height is None:
        levels = parse_length_m(tags.get("building:levels"), f"{where}.building:levels", unitless=True)
        height = levels * level_height_m if levels is not None else default_height_m
    low = parse_length_m(tags.get("min_height"), f"{where}.min_height")
    if low is None:
        min_level = parse_length_m(
            tags.get("building:min_level"), f"{where}.building:min_level", unitless=True
        )
        low = min_level * level_height_m if min_level is not None else 0.0
    height = max(height, 0.5)  # a footprint tagged 0 m still stands (and is an obstacle)
    if low >= height:
        msg = f"{where}.min_height = {low:g} m: must be below the height ({height:g} m)"
        raise InvalidInputError(msg)
    return low, height


def enu_polygons(outer_en, holes_en, where: str) -> list:
    """Valid, oriented polygons (ENU m) of one footprint: a list of (outer (K, 2), [holes])."""
    try:
        poly = Polygon(outer_en, [h for h in holes_en if len(h) >= 3])
    except (ValueError, TypeError) as exc:
        msg = f"{where}: not a polygon ({exc})"
        raise InvalidInputError(msg) from None
    geom = poly if poly.is_valid else shapely.make_valid(poly)
    parts = []
    stack = [geom]
    while stack:
        g = stack.pop()
        if isinstance(g, Polygon):
            if g.area > 1e-6:
                parts.append(g)
        elif hasattr(g, "geoms"):
            stack.extend(g.geoms)
    out = []
    for part in sorted(parts, key=lambda q: -q.area):
        p = orient(part, sign=1.0)
        outer = np.asarray(p.exterior.coords)[:-1, :2]
        holes = [np.asarray(r.coords)[:-1, :2] for r in p.interiors]
        out.append((outer, holes))
    return out


def make_city(footprints, origin_lla) -> City:
    """City of footprints [(outer, holes, min_height_m, height_m), ...]; city.origin_lla is set."""
    polys = [
        {
            "outer": np.ascontiguousarray(o, dtype=float),
            "holes": [np.ascontiguousarray(h, dtype=float) for h in hs],
            "height_m": float(top),
            "min_height_m": float(low),
        }
        for o, hs, low, top in footprints
    ]
    city = City(polygons=polys)
    city.origin_lla = tuple(float(x) for x in origin_lla)
    return city

"""One geodetic origin for everything a command loads (docs/formats.md).

Waypoints, city footprints and wind grids are placed in one local ENU frame
(east, north, up; metres) around one geodetic origin (lat_deg, lon_deg, alt_m
on WGS-84) with pymap3d's full 3-D conversion (no component dropped).

The city stands on the flat plane z = 0 of that frame. The real ground (the
ellipsoid) falls below the tangent plane by d^2 / (2 R) at horizontal distance d
(R = 6 371 km), so the farther a point from the origin, the larger the error of
treating the ground as flat. MAX_RANGE_M bounds that error by
MAX_FLAT_GROUND_ERROR_M = 1 m: d_max = sqrt(2 R x 1 m) = 3 570 m, rounded down to
3 500 m (0.96 m). Points farther than MAX_RANGE_M from the origin are refused.
"""

from __future__ import annotations

import math

import numpy as np
import pymap3d

from .._core import InvalidInputError

__all__ = [
    "EARTH_RADIUS_M",
    "MAX_FLAT_GROUND_ERROR_M",
    "MAX_RANGE_M",
    "check_origin_lla",
    "enu_to_lla",
    "finite_number",
    "flat_ground_error_m",
    "lla_to_enu",
]

EARTH_RADIUS_M = 6_371_000.0
MAX_FLAT_GROUND_ERROR_M = 1.0
MAX_RANGE_M = 3500.0


def flat_ground_error_m(distance_m):
    """Drop of the ellipsoid below the tangent plane at a horizontal distance (spherical, d^2 / 2R)."""
    d = np.asarray(distance_m, dtype=float)
    return d * d / (2.0 * EARTH_RADIUS_M)


def finite_number(value, name: str) -> float:
    """A JSON number as a finite float (bools, strings, containers and overflow are errors)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        msg = f"{name} = {value!r:.80}: must be a number"
        raise InvalidInputError(msg)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        msg = f"{name} = {value!r:.80}: must be finite"
        raise InvalidInputError(msg)
    return x


def check_origin_lla(origin, name: str = "origin_lla") -> tuple[float, float, float]:
    """(lat_deg, lon_deg, alt_m) as finite floats with |lat| <= 90, |lon| <= 180, |alt| <= 1e6 m."""
    if isinstance(origin, (str, bytes, dict)) or not hasattr(origin, "__len__") or len(origin) != 3:
        msg = f"{name} = {origin!r:.80}: must be [lat_deg, lon_deg, alt_m]"
        raise InvalidInputError(msg)
    vals = []
    for i, v in enumerate(origin):
        x = v.item() if isinstance(v, np.generic) else v  # numpy scalars are numbers too
        vals.append(finite_number(x, f"{name}[{i}]"))
    lat, lon, alt = vals
    if abs(lat) > 90.0:
        msg = f"{name}[0] = {lat!r}: latitude must be in [-90, 90] deg"
        raise InvalidInputError(msg)
    if abs(lon) > 180.0:
        msg = f"{name}[1] = {lon!r}: longitude must be in [-180, 180] deg"
        raise InvalidInputError(msg)
    if abs(alt) > 1e6:
        msg = f"{name}[2] = {alt!r}: altitude must be in [-1e6, 1e6] m"
        raise InvalidInputError(msg)
    return lat, lon, alt


def lla_to_enu(lat_deg, lon_deg, alt_m, origin_lla, what: str = "point", max_range_m: float = MAX_RANGE_M):
    """(N, 3) ENU of geodetic points (full 3-D conversion); refuses any farther than max_range_m.

    The range is the horizontal distance from the origin in the ENU frame; the
    message names the first offending point (`what`[index]).
    """
    lat0, lon0, alt0 = check_origin_lla(origin_lla)
    lat = np.atleast_1d(np.asarray(lat_deg, dtype=float))
    lon = np.atleast_1d(np.asarray(lon_deg, dtype=float))
    alt = np.broadcast_to(np.asarray(alt_m, dtype=float), lat.shape)
    e, n, u = pymap3d.geodetic2enu(lat, lon, alt, lat0, lon0, alt0)
    enu = np.column_stack([np.atleast_1d(e), np.atleast_1d(n), np.atleast_1d(u)])
    # Beyond a hemisphere the tangent plane folds back (the antipode maps near
    # the origin horizontally): the great-circle distance decides, not e, n.
    rng = np.hypot(enu[:, 0], enu[:, 1])
    arc = _great_circle_m(lat, lon, lat0, lon0)
    far = np.flatnonzero(~(np.maximum(rng, arc) <= max_range_m))
    if far.size:
        k = int(far[0])
        msg = (
            f"{what}[{k}] = ({lat[k]:.7f}, {lon[k]:.7f}): {max(rng[k], arc[k]):.0f} m from the origin "
            f"({lat0:.7f}, {lon0:.7f}, {alt0:g}); at most {max_range_m:g} m (ENU tangent-plane error; "
            "docs/formats.md), give an origin near the mission"
        )
        raise InvalidInputError(msg)
    return enu


def _great_circle_m(lat, lon, lat0, lon0):
    p1, p0 = np.radians(lat), math.radians(lat0)
    dl = np.radians(lon - lon0)
    a = np.sin(0.5 * (p1 - p0)) ** 2 + math.cos(p0) * np.cos(p1) * np.sin(0.5 * dl) ** 2
    return 2.0 * EARTH_RADIUS_M * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def enu_to_lla(enu_m, origin_lla):
    """(N, 3) geodetic (lat_deg, lon_deg, alt_m) of ENU points (full 3-D conversion)."""
    lat0, lon0, alt0 = check_origin_lla(origin_lla)
    p = np.atleast_2d(np.asarray(enu_m, dtype=float))
    lat, lon, alt = pymap3d.enu2geodetic(p[:, 0], p[:, 1], p[:, 2], lat0, lon0, alt0)
    return np.column_stack([np.atleast_1d(lat), np.atleast_1d(lon), np.atleast_1d(alt)])

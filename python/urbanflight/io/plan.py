"""QGroundControl .plan missions with MAVLink semantics (docs/formats.md).

Commands and frames are pymavlink's enums (pymavlink.dialects.v20.common), not
hand-kept numbers.

Position items (flown; ``command`` may be a JSON integer or an integral float):

- MAV_CMD_NAV_TAKEOFF: climb to params[6] at params[4:6]; latitude and longitude
  0 (ArduPilot) or null mean "at home";
- MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_LOITER_UNLIM / _TURNS / _TIME / _TO_ALT: fly
  to the point (the loiter itself is recorded in ``holds``, not flown as a
  circle); LOITER_UNLIM never ends, so the items after it are not flown;
  latitude/longitude 0 mean "the current position";
- MAV_CMD_NAV_LAND: to above the landing point at the current altitude, then
  down to params[6] (0: the ground) there; 0/0: land where the vehicle is;
- MAV_CMD_NAV_RETURN_TO_LAUNCH: to above home at the current altitude, then down
  to home's ground. Items after LAND or RTL are not flown (warned).

Altitude frames: MAV_FRAME_GLOBAL (0, AMSL: the altitude is converted relative
to home's altitude), MAV_FRAME_GLOBAL_RELATIVE_ALT (3, above home), and
MAV_FRAME_GLOBAL_TERRAIN_ALT (10, above the terrain): refused unless a terrain
model ``terrain_amsl_m(lat_deg, lon_deg) -> m`` is given; the _INT variants
(5, 6, 11) alike. ``DO_CHANGE_SPEED`` sets the cruise speed of the legs after
it. Every other item is listed by name in one warning and kept (write_plan
writes it back unchanged). ComplexItems (surveys) are refused.

Geofence inclusion/exclusion polygons and circles and rally points are read;
a route that leaves the union of the inclusion zones or enters an exclusion
zone is refused (its legs and the corner triangles the turns stay in).
"""

from __future__ import annotations

import copy
import json
import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np
from pymavlink.dialects.v20 import common as mav
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

from .._core import InvalidInputError
from .._limits import read_input
from .geodetic import MAX_RANGE_M, check_origin_lla, enu_to_lla, finite_number, lla_to_enu

__all__ = ["VEHICLE_TYPE_FOR_ROTORS", "Geofence", "PlanMission", "check_geofence", "read_plan", "write_plan"]

_TAKEOFF = mav.MAV_CMD_NAV_TAKEOFF
_WAYPOINT = mav.MAV_CMD_NAV_WAYPOINT
_LOITERS = (
    mav.MAV_CMD_NAV_LOITER_UNLIM,
    mav.MAV_CMD_NAV_LOITER_TURNS,
    mav.MAV_CMD_NAV_LOITER_TIME,
    mav.MAV_CMD_NAV_LOITER_TO_ALT,
)
_LAND = mav.MAV_CMD_NAV_LAND
_RTL = mav.MAV_CMD_NAV_RETURN_TO_LAUNCH
_CHANGE_SPEED = mav.MAV_CMD_DO_CHANGE_SPEED
_AMSL_FRAMES = (mav.MAV_FRAME_GLOBAL, mav.MAV_FRAME_GLOBAL_INT)
_RELATIVE_FRAMES = (mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
_TERRAIN_FRAMES = (mav.MAV_FRAME_GLOBAL_TERRAIN_ALT, mav.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT)

VEHICLE_TYPE_FOR_ROTORS = {4: mav.MAV_TYPE_QUADROTOR, 6: mav.MAV_TYPE_HEXAROTOR, 8: mav.MAV_TYPE_OCTOROTOR}


def _name(enum: str, value: int) -> str:
    e = mav.enums.get(enum, {}).get(value)
    return e.name if e is not None else f"{enum} {value}"


@dataclass
class Geofence:
    """Fence zones in ENU m: polygons as (K, 2) arrays, circles as (centre (2,), radius_m)."""

    inclusion_polygons: list = field(default_factory=list)
    exclusion_polygons: list = field(default_factory=list)
    inclusion_circles: list = field(default_factory=list)
    exclusion_circles: list = field(default_factory=list)

    def empty(self) -> bool:
        return not (
            self.inclusion_polygons
            or self.exclusion_polygons
            or self.inclusion_circles
            or self.exclusion_circles
        )


@dataclass
class PlanMission:
    """What read_plan found. Unpacks as ``waypoints, origin = read_plan(...)``."""

    waypoints_m: np.ndarray  # (N, 3) ENU of the flown positions
    origin_lla: tuple  # ENU origin (home by default)
    home_lla: tuple  # plannedHomePosition (lat, lon, alt AMSL)
    cruise_speed_mps: float | None  # speed of the first leg (mission.cruiseSpeed / DO_CHANGE_SPEED)
    leg_speeds_mps: list  # speed in effect on the leg to waypoint k (k >= 1; None: not set)
    waypoint_items: list  # mission item index that produced waypoint k
    holds: list  # (waypoint index, item name, params) of the loiter items
    lands: bool  # the route ends with LAND or RTL on the ground
    geofence: Geofence
    rally_points_m: np.ndarray  # (R, 3) ENU
    warnings: list  # the items not flown, by name
    document: dict  # the JSON as read (write_plan(source=...) writes it back)

    def __iter__(self):
        yield self.waypoints_m
        yield self.origin_lla


def _command(item, i: int) -> int:
    c = item.get("command")
    if isinstance(c, bool) or not isinstance(c, (int, float)):
        msg = f"mission.items[{i}].command = {c!r:.80}: must be a MAVLink command number"
        raise InvalidInputError(msg)
    if isinstance(c, float) and not (math.isfinite(c) and c.is_integer()):
        msg = f"mission.items[{i}].command = {c!r:.80}: must be an integer"
        raise InvalidInputError(msg)
    return int(c)


def _frame(item, i: int) -> int:
    f = item.get("frame", mav.MAV_FRAME_GLOBAL_RELATIVE_ALT)  # absent: QGroundControl's default
    if isinstance(f, bool) or not isinstance(f, (int, float)) or not float(f).is_integer():
        msg = f"mission.items[{i}].frame = {f!r:.80}: must be a MAV_FRAME number"
        raise InvalidInputError(msg)
    return int(f)


def _params(item, i: int) -> list:
    p = item.get("params")
    if not isinstance(p, list) or len(p) < 7:
        msg = f"mission.items[{i}].params: need 7 parameters"
        raise InvalidInputError(msg)
    return p


def _latlon(p, i: int):
    """(lat, lon), or None for 0/0 or null ("here")."""
    if p[4] is None or p[5] is None:
        return None
    lat, lon = (finite_number(p[k], f"mission.items[{i}].params[{k}]") for k in (4, 5))
    if lat == 0.0 and lon == 0.0:
        return None
    if abs(lat) > 90.0 or abs(lon) > 180.0:
        msg = f"mission.items[{i}].params: latitude {lat!r} / longitude {lon!r} out of range"
        raise InvalidInputError(msg)
    return lat, lon


def _amsl(frame: int, alt: float, lat: float, lon: float, home_alt: float, terrain, i: int) -> float:
    if frame in _RELATIVE_FRAMES:
        return home_alt + alt
    if frame in _AMSL_FRAMES:
        return alt
    if frame in _TERRAIN_FRAMES:
        if terrain is None:
            msg = (
                f"mission.items[{i}].frame = {frame} ({_name('MAV_FRAME', frame)}): altitude above terrain needs a "
                "terrain model (read_plan(..., terrain_amsl_m=f)); none was given"
            )
            raise InvalidInputError(msg)
        ground = finite_number(float(terrain(lat, lon)), f"terrain_amsl_m({lat}, {lon})")
        return ground + alt
    msg = (
        f"mission.items[{i}].frame = {frame} ({_name('MAV_FRAME', frame)}): not a global "
        "altitude frame (0 AMSL, 3 relative, 10 terrain and their _INT forms)"
    )
    raise InvalidInputError(msg)


def _load(path) -> dict:
    src = os.fspath(path)
    data = read_input(path, "waypoints", "waypoints", binary=True)  # a regular file within its size cap
    try:
        plan = json.loads(data.decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        msg = f"{src}: not valid JSON ({exc})"
        raise InvalidInputError(msg) from None
    except RecursionError:
        msg = f"{src}: not valid JSON (nested too deeply)"
        raise InvalidInputError(msg) from None
    if (
        not isinstance(plan, dict)
        or plan.get("fileType") != "Plan"
        or not isinstance(plan.get("mission"), dict)
    ):
        msg = f"{src}: fileType must be 'Plan' with a mission object"
        raise InvalidInputError(msg)
    return plan


def _read_fence(plan: dict, origin, home_alt: float) -> tuple[Geofence, np.ndarray]:
    fence = Geofence()
    gf = plan.get("geoFence") or {}
    if not isinstance(gf, dict):
        msg = f"geoFence = {gf!r:.80}: must be an object"
        raise InvalidInputError(msg)
    for k, poly in enumerate(gf.get("polygons") or []):
        where = f"geoFence.polygons[{k}]"
        pts = poly.get("polygon") if isinstance(poly, dict) else None
        try:
            arr = np.asarray(pts, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.ndim != 2 or arr.shape[0] < 3 or arr.shape[1] != 2 or not np.all(np.isfinite(arr)):
            msg = f"{where}.polygon: need >= 3 [lat, lon] pairs"
            raise InvalidInputError(msg)
        en = lla_to_enu(arr[:, 0], arr[:, 1], home_alt, origin, f"{where}.polygon")[:, :2]
        (fence.inclusion_polygons if poly.get("inclusion", True) else fence.exclusion_polygons).append(en)
    for k, circ in enumerate(gf.get("circles") or []):
        where = f"geoFence.circles[{k}]"
        c = circ.get("circle") if isinstance(circ, dict) else None
        if not isinstance(c, dict) or not isinstance(c.get("center"), list) or len(c["center"]) != 2:
            msg = f"{where}.circle: need center [lat, lon] and radius"
            raise InvalidInputError(msg)
        lat, lon = (finite_number(v, f"{where}.circle.center[{j}]") for j, v in enumerate(c["center"]))
        r = finite_number(c.get("radius"), f"{where}.circle.radius")
        if r <= 0:
            msg = f"{where}.circle.radius = {r!r}: must be > 0"
            raise InvalidInputError(msg)
        en = lla_to_enu(lat, lon, home_alt, origin, f"{where}.circle.center")[0, :2]
        (fence.inclusion_circles if circ.get("inclusion", True) else fence.exclusion_circles).append((en, r))
    rp = plan.get("rallyPoints") or {}
    pts = rp.get("points") if isinstance(rp, dict) else None
    rally = np.zeros((0, 3))
    if pts:
        try:
            arr = np.asarray(pts, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
            msg = "rallyPoints.points: need [lat, lon, alt] triples (alt relative to home)"
            raise InvalidInputError(msg)
        rally = lla_to_enu(arr[:, 0], arr[:, 1], home_alt + arr[:, 2], origin, "rallyPoints.points")
    return fence, rally


def check_geofence(waypoints_m, fence: Geofence, circle_segments: int = 64) -> None:
    """Refuse a route whose legs or corner triangles leave the inclusion zones or touch an exclusion zone.

    Horizontal check. Inclusion circles are taken as inscribed polygons
    (conservative); exclusion circles exactly.
    """
    w = np.asarray(waypoints_m, dtype=float)[:, :2]
    if fence.empty() or len(w) < 2:
        return
    shapes = [
        LineString(w[k : k + 2]) if np.any(w[k] != w[k + 1]) else Point(w[k]) for k in range(len(w) - 1)
    ]
    names = [f"leg {k} -> {k + 1}" for k in range(len(w) - 1)]
    for k in range(1, len(w) - 1):
        tri = Polygon(w[k - 1 : k + 2])
        if tri.area > 1e-9:
            shapes.append(tri)
            names.append(f"the turn at waypoint {k}")
    inc = [Polygon(p) for p in fence.inclusion_polygons]
    inc += [Point(c).buffer(r, quad_segs=circle_segments) for c, r in fence.inclusion_circles]
    if inc:
        zone = unary_union([p.buffer(0) for p in inc])
        for s, n in zip(shapes, names):
            if not zone.covers(s):
                msg = f"route: {n} leaves the geofence's inclusion zone"
                raise InvalidInputError(msg)
    for j, p in enumerate(fence.exclusion_polygons):
        ex = Polygon(p).buffer(0)
        for s, n in zip(shapes, names):
            if s.intersects(ex):
                msg = f"route: {n} enters geofence exclusion polygon {j}"
                raise InvalidInputError(msg)
    for j, (c, r) in enumerate(fence.exclusion_circles):
        for s, n in zip(shapes, names):
            if s.distance(Point(c)) <= r:
                msg = f"route: {n} enters geofence exclusion circle {j} (radius {r:g} m)"
                raise InvalidInputError(msg)


def read_plan(path, origin_lla=None, terrain_amsl_m=None) -> PlanMission:
    """A QGroundControl .plan as ENU waypoints around one origin (home by default), with its meaning.

    terrain_amsl_m: callable (lat_deg, lon_deg) -> ground altitude AMSL [m], for
    frame 10 (terrain) items. Returns a PlanMission (unpacks as waypoints, origin).
    """
    src = os.fspath(path)
    plan = _load(path)
    mission = plan["mission"]
    home = mission.get("plannedHomePosition")
    if not isinstance(home, list) or len(home) < 3:
        msg = f"mission.plannedHomePosition = {home!r:.80}: missing or not [lat, lon, alt] (needed for home and altitudes)"
        raise InvalidInputError(msg)
    home = check_origin_lla(home[:3], "mission.plannedHomePosition")
    origin = home if origin_lla is None else check_origin_lla(origin_lla)
    items = mission.get("items", [])
    if not isinstance(items, list):
        msg = f"mission.items = {items!r:.80}: must be a list"
        raise InvalidInputError(msg)
    speed = mission.get("hoverSpeed", mission.get("cruiseSpeed"))
    speed = None if speed is None else finite_number(speed, "mission.hoverSpeed")
    lla, from_item, leg_speed, holds, skipped = [], [], [], [], []
    lands, ended_by = False, None
    here = None  # current (lat, lon, amsl)

    def add(point, i):
        lla.append(point)
        from_item.append(i)
        leg_speed.append(speed)

    for i, item in enumerate(items):
        if not isinstance(item, dict):
            msg = f"mission.items[{i}] = {item!r:.80}: must be an object"
            raise InvalidInputError(msg)
        kind = item.get("type")
        if kind == "ComplexItem":
            msg = (
                f"mission.items[{i}]: complex item ({item.get('complexItemType', 'unknown')!r:.40}) is not "
                "supported; convert it to simple waypoints in QGroundControl"
            )
            raise InvalidInputError(msg)
        if kind != "SimpleItem":
            msg = f"mission.items[{i}].type = {kind!r:.80}: expected SimpleItem"
            raise InvalidInputError(msg)
        cmd = _command(item, i)
        name = _name("MAV_CMD", cmd)
        if ended_by is not None:
            skipped.append(f"items[{i}] {name} (after {ended_by}: not reached)")
            continue
        if cmd == _CHANGE_SPEED:
            p = _params(item, i)
            v = finite_number(p[1], f"mission.items[{i}].params[1]")
            if v > 0:  # -1 / 0: no change
                speed = v
            continue
        if cmd not in (_TAKEOFF, _WAYPOINT, _LAND, _RTL, *_LOITERS):
            skipped.append(f"items[{i}] {name}")
            continue
        p = _params(item, i)
        if cmd == _RTL:
            if here is None:
                msg = f"mission.items[{i}]: {name} before any position item"
                raise InvalidInputError(msg)
            add((home[0], home[1], here[2]), i)
            add((home[0], home[1], home[2]), i)
            lands, ended_by = True, name
            continue
        frame = _frame(item, i)
        ll = _latlon(p, i)
        if ll is None:
            ll = (home[0], home[1]) if cmd == _TAKEOFF or here is None else (here[0], here[1])
        if p[6] is None:
            msg = f"mission.items[{i}].params[6]: altitude missing"
            raise InvalidInputError(msg)
        alt = finite_number(p[6], f"mission.items[{i}].params[6]")
        if abs(alt) > 1e6:
            msg = f"mission.items[{i}].params[6] = {alt!r}: altitude must be in [-1e6, 1e6] m"
            raise InvalidInputError(msg)
        amsl = _amsl(frame, alt, ll[0], ll[1], home[2], terrain_amsl_m, i)
        if cmd == _LAND:
            if here is not None and (ll[0], ll[1]) != (here[0], here[1]):
                add((ll[0], ll[1], here[2]), i)
            add((ll[0], ll[1], amsl), i)
            lands, ended_by = True, name
        else:
            add((ll[0], ll[1], amsl), i)
            if cmd in _LOITERS:
                holds.append((len(lla) - 1, name, [p[k] for k in range(4)]))
                if cmd == mav.MAV_CMD_NAV_LOITER_UNLIM:
                    ended_by = name
        here = lla[-1]
    if skipped:
        warnings.warn(f"{src}: not flown, kept for export: " + "; ".join(skipped), stacklevel=2)
    if len(lla) < 2:
        msg = f"mission.items: {len(lla)} waypoint(s), need at least 2"
        raise InvalidInputError(msg)
    arr = np.asarray(lla, dtype=float)
    w = lla_to_enu(arr[:, 0], arr[:, 1], arr[:, 2], origin, "mission waypoint", MAX_RANGE_M)
    bad = np.argwhere(~np.isfinite(w))
    if bad.size:
        msg = f"{src}: waypoint {bad[0][0]} has a non-finite coordinate"
        raise InvalidInputError(msg)
    fence, rally = _read_fence(plan, origin, home[2])
    check_geofence(w, fence)
    return PlanMission(
        waypoints_m=w,
        origin_lla=tuple(origin),
        home_lla=tuple(home),
        cruise_speed_mps=leg_speed[1] if len(leg_speed) > 1 else speed,
        leg_speeds_mps=leg_speed,
        waypoint_items=from_item,
        holds=holds,
        lands=lands,
        geofence=fence,
        rally_points_m=rally,
        warnings=skipped,
        document=plan,
    )


def _waypoint_item(lat, lon, rel_alt, jump_id):
    return {
        "type": "SimpleItem",
        "autoContinue": True,
        "command": _WAYPOINT,
        "doJumpId": jump_id,
        "frame": mav.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        "params": [0, 0, 0, None, lat, lon, rel_alt],
        "AMSLAltAboveTerrain": None,
        "Altitude": rel_alt,
        "AltitudeMode": 1,
    }


def write_plan(
    path,
    waypoints,
    origin_lla,
    cruise_speed_mps: float = 10.0,
    rotor_count: int = 4,
    source: PlanMission | None = None,
    source_rows=None,
) -> None:
    """A QGroundControl .plan of ENU waypoints around origin_lla.

    Without source: one NAV_WAYPOINT per waypoint (altitude relative to home =
    the origin). With source (a PlanMission from read_plan): every item of the
    source is written back unchanged, in order (also those not flown), and the
    waypoints whose source_rows entry is -1 (new points, e.g. the planner's turn
    points) are inserted as NAV_WAYPOINTs after the item of the waypoint before
    them; source_rows[k] = j says that waypoint k is source waypoint j (default:
    all of them, in order). vehicleType follows the rotor count (4, 6, 8).
    """
    origin = check_origin_lla(origin_lla)
    if isinstance(rotor_count, bool) or rotor_count not in VEHICLE_TYPE_FOR_ROTORS:
        msg = f"rotor_count = {rotor_count!r}: must be 4, 6 or 8"
        raise InvalidInputError(msg)
    cruise = finite_number(cruise_speed_mps, "cruise_speed_mps")
    if cruise <= 0:
        msg = f"cruise_speed_mps = {cruise!r}: must be > 0"
        raise InvalidInputError(msg)
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or len(w) < 1 or not np.all(np.isfinite(w)):
        msg = f"waypoints: need finite (N, 3) ENU points (got shape {w.shape})"
        raise InvalidInputError(msg)
    if source is None:
        lla = enu_to_lla(w, origin)
        items = [
            _waypoint_item(float(a), float(b), float(c - origin[2]), k + 1) for k, (a, b, c) in enumerate(lla)
        ]
        plan = {
            "fileType": "Plan",
            "groundStation": "urbanflight",
            "version": 1,
            "geoFence": {"circles": [], "polygons": [], "version": 2},
            "rallyPoints": {"points": [], "version": 2},
            "mission": {
                "cruiseSpeed": cruise,
                "hoverSpeed": cruise,
                "globalPlanAltitudeMode": 1,
                "version": 2,
                "plannedHomePosition": list(origin),
                "items": items,
            },
        }
    else:
        plan = copy.deepcopy(source.document)
        home = source.home_lla
        rows = list(range(len(w))) if source_rows is None else [int(r) for r in source_rows]
        if len(rows) != len(w):
            msg = f"source_rows: {len(rows)} entries for {len(w)} waypoints"
            raise InvalidInputError(msg)
        src_items = plan["mission"]["items"]
        inserts: dict = {}  # source item index -> new items after it
        last_item = -1
        jump = max(
            [it.get("doJumpId", 0) for it in src_items if isinstance(it.get("doJumpId", 0), int)] + [0]
        )
        lla = enu_to_lla(w, source.origin_lla)
        for k, r in enumerate(rows):
            if r >= 0:
                last_item = source.waypoint_items[r]
                continue
            jump += 1
            inserts.setdefault(last_item, []).append(
                _waypoint_item(float(lla[k, 0]), float(lla[k, 1]), float(lla[k, 2] - home[2]), jump)
            )
        items = list(inserts.get(-1, []))
        for i, it in enumerate(src_items):
            items.append(it)
            items.extend(inserts.get(i, []))
        plan["mission"]["items"] = items
    plan["mission"]["vehicleType"] = VEHICLE_TYPE_FOR_ROTORS[rotor_count]
    plan["mission"].setdefault("firmwareType", mav.MAV_AUTOPILOT_PX4)
    text = json.dumps(plan, indent=2, allow_nan=False)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)

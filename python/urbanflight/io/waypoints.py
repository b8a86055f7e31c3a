"""Waypoint files: CSV (ENU metres) and QGroundControl .plan missions.

A .plan is JSON; its ``mission.items`` of type ``SimpleItem`` with MAVLink
command 16 (NAV_WAYPOINT) or 22 (NAV_TAKEOFF) carry latitude, longitude and
altitude in params[4:7]. ``ComplexItem`` entries (surveys, corridor scans,
structure scans) are rejected with a message naming the item. Altitudes are
taken relative to the home position (frames 3 and 0 are both read as
relative to home, as QGroundControl writes them for simple missions).
ENU conversions use pymap3d around the home position (or a given origin).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os

import numpy as np
import pymap3d

from .._core import InvalidInputError
from .._limits import read_input

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
_POSITION_COMMANDS = {MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_TAKEOFF}


def finite_number(value, name: str) -> float:
    """A JSON number as a finite float (bools, strings, containers and overflow are errors)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidInputError(f"{name} = {value!r:.80}: must be a number")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise InvalidInputError(f"{name} = {value!r:.80}: must be finite")
    return x


def check_origin_lla(origin, name: str = "origin_lla") -> tuple[float, float, float]:
    """(lat_deg, lon_deg, alt_m) as finite floats with |lat| <= 90, |lon| <= 180, |alt| <= 1e6 m."""
    if isinstance(origin, (str, bytes, dict)) or not hasattr(origin, "__len__") or len(origin) != 3:
        raise InvalidInputError(f"{name} = {origin!r:.80}: must be [lat_deg, lon_deg, alt_m]")
    lat, lon, alt = (finite_number(x, f"{name}[{i}]") for i, x in enumerate(origin))
    if abs(lat) > 90.0:
        raise InvalidInputError(f"{name}[0] = {lat!r}: latitude must be in [-90, 90] deg")
    if abs(lon) > 180.0:
        raise InvalidInputError(f"{name}[1] = {lon!r}: longitude must be in [-180, 180] deg")
    if abs(alt) > 1e6:
        raise InvalidInputError(f"{name}[2] = {alt!r}: altitude must be in [-1e6, 1e6] m")
    return lat, lon, alt


def _check_waypoints(w: np.ndarray, source: str) -> np.ndarray:
    if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 2:
        raise InvalidInputError(f"{source}: need at least 2 waypoints with x, y, z (got shape {w.shape})")
    bad = np.argwhere(~np.isfinite(w))
    if bad.size:
        raise InvalidInputError(f"{source}: waypoint {bad[0][0]} has a non-finite coordinate")
    return w


def read_csv_waypoints(path) -> np.ndarray:
    """(N, 3) ENU waypoints from a CSV with columns x, y, z (a header row is optional)."""
    text = read_input(path, "waypoints", "waypoints")  # a regular file within its size cap
    try:
        rows = _read_csv_rows(path, io.StringIO(text, newline=""))
    except csv.Error as exc:
        raise InvalidInputError(f"{os.fspath(path)}: not CSV ({exc})") from None
    return _check_waypoints(np.asarray(rows, dtype=float).reshape(-1, 3), os.fspath(path))


def _read_csv_rows(path, fh) -> list:
    rows = []
    for lineno, row in enumerate(csv.reader(fh), start=1):
        if not row or row[0].lstrip().startswith("#"):
            continue
        try:
            vals = [float(v) for v in row[:3]]
        except ValueError:
            if not rows and lineno == 1:
                continue  # header
            raise InvalidInputError(f"{os.fspath(path)}:{lineno}: not three numbers: {row}") from None
        if len(vals) != 3:
            raise InvalidInputError(f"{os.fspath(path)}:{lineno}: need x, y, z")
        rows.append(vals)
    return rows


def write_csv_waypoints(path, waypoints) -> None:
    w = _check_waypoints(np.asarray(waypoints, dtype=float), "waypoints")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(["x_m", "y_m", "z_m"])
        out.writerows(w.tolist())


def read_plan(path, origin_lla=None) -> tuple[np.ndarray, tuple[float, float, float]]:
    """ENU waypoints (N, 3) from a QGroundControl .plan, and the origin used (home by default)."""
    src = os.fspath(path)
    data = read_input(path, "waypoints", "waypoints", binary=True)  # a regular file within its size cap
    try:
        plan = json.loads(data.decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"{src}: not valid JSON ({exc})") from None
    except RecursionError:
        raise InvalidInputError(f"{src}: not valid JSON (nested too deeply)") from None
    if not isinstance(plan, dict) or plan.get("fileType") != "Plan" or not isinstance(plan.get("mission"), dict):
        raise InvalidInputError(f"{src}: fileType must be 'Plan' with a mission object")
    mission = plan["mission"]
    if origin_lla is None:
        home = mission.get("plannedHomePosition")
        if not isinstance(home, list) or len(home) < 3:
            raise InvalidInputError(
                f"mission.plannedHomePosition = {home!r:.80}: missing or not [lat, lon, alt] (needed as the ENU origin)")
        origin_lla = check_origin_lla(home[:3], "mission.plannedHomePosition")
    else:
        origin_lla = check_origin_lla(origin_lla)
    lat0, lon0, alt0 = origin_lla
    items = mission.get("items", [])
    if not isinstance(items, list):
        raise InvalidInputError(f"mission.items = {items!r:.80}: must be a list")
    lla = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise InvalidInputError(f"mission.items[{i}] = {item!r:.80}: must be an object")
        kind = item.get("type")
        if kind == "ComplexItem":
            raise InvalidInputError(
                f"mission.items[{i}]: complex item ({item.get('complexItemType', 'unknown')!r:.40}) is not "
                "supported; convert it to simple waypoints in QGroundControl")
        if kind != "SimpleItem":
            raise InvalidInputError(f"mission.items[{i}].type = {kind!r:.80}: expected SimpleItem")
        command = item.get("command")
        if isinstance(command, bool) or not isinstance(command, int) or command not in _POSITION_COMMANDS:
            continue  # speed changes, camera triggers, ...: no position
        params = item.get("params", [])
        if not isinstance(params, list) or len(params) < 7 or any(p is None for p in params[4:7]):
            raise InvalidInputError(f"mission.items[{i}].params: need latitude, longitude, altitude")
        lat, lon, alt = (finite_number(params[k], f"mission.items[{i}].params[{k}]") for k in (4, 5, 6))
        if abs(lat) > 90.0 or abs(lon) > 180.0:
            raise InvalidInputError(f"mission.items[{i}].params: latitude {lat!r} / longitude {lon!r} out of range")
        if abs(alt) > 1e6:
            raise InvalidInputError(f"mission.items[{i}].params[6] = {alt!r}: altitude must be in [-1e6, 1e6] m")
        lla.append([lat, lon, alt])
    if len(lla) < 2:
        raise InvalidInputError(f"mission.items: {len(lla)} waypoint(s), need at least 2")
    lla = np.asarray(lla)
    e, n, _ = pymap3d.geodetic2enu(lla[:, 0], lla[:, 1], np.full(len(lla), alt0), lat0, lon0, alt0)
    w = np.column_stack([e, n, lla[:, 2]])
    return _check_waypoints(w, src), (lat0, lon0, alt0)


def write_plan(path, waypoints, origin_lla, cruise_speed_mps: float = 10.0) -> None:
    """A QGroundControl .plan with one NAV_WAYPOINT per ENU waypoint (altitude relative to home)."""
    w = _check_waypoints(np.asarray(waypoints, dtype=float), "waypoints")
    lat0, lon0, alt0 = (float(x) for x in origin_lla)
    lat, lon, _ = pymap3d.enu2geodetic(w[:, 0], w[:, 1], np.zeros(len(w)), lat0, lon0, alt0)
    items = []
    for k in range(len(w)):
        items.append({
            "type": "SimpleItem", "autoContinue": True, "command": MAV_CMD_NAV_WAYPOINT, "doJumpId": k + 1,
            "frame": 3, "params": [0, 0, 0, None, float(lat[k]), float(lon[k]), float(w[k, 2])],
            "AMSLAltAboveTerrain": None, "Altitude": float(w[k, 2]), "AltitudeMode": 1,
        })
    plan = {
        "fileType": "Plan", "groundStation": "urbanflight", "version": 1,
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "cruiseSpeed": cruise_speed_mps, "hoverSpeed": 5, "firmwareType": 12, "vehicleType": 2,
            "globalPlanAltitudeMode": 1, "version": 2,
            "plannedHomePosition": [lat0, lon0, alt0], "items": items,
        },
    }
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(plan, fh, indent=2)


def read_waypoints(path, origin_lla=None):
    """CSV or .plan by extension; returns (waypoints, origin_lla or None)."""
    if os.fspath(path).lower().endswith(".plan"):
        return read_plan(path, origin_lla)
    return read_csv_waypoints(path), None

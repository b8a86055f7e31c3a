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
import json
import os

import numpy as np
import pymap3d

from .._core import InvalidInputError

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
_POSITION_COMMANDS = {MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_TAKEOFF}


def _check_waypoints(w: np.ndarray, source: str) -> np.ndarray:
    if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 2:
        raise InvalidInputError(f"{source}: need at least 2 waypoints with x, y, z (got shape {w.shape})")
    bad = np.argwhere(~np.isfinite(w))
    if bad.size:
        raise InvalidInputError(f"{source}: waypoint {bad[0][0]} has a non-finite coordinate")
    return w


def read_csv_waypoints(path) -> np.ndarray:
    """(N, 3) ENU waypoints from a CSV with columns x, y, z (a header row is optional)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as fh:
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
    return _check_waypoints(np.asarray(rows, dtype=float).reshape(-1, 3), os.fspath(path))


def write_csv_waypoints(path, waypoints) -> None:
    w = _check_waypoints(np.asarray(waypoints, dtype=float), "waypoints")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(["x_m", "y_m", "z_m"])
        out.writerows(w.tolist())


def read_plan(path, origin_lla=None) -> tuple[np.ndarray, tuple[float, float, float]]:
    """ENU waypoints (N, 3) from a QGroundControl .plan, and the origin used (home by default)."""
    try:
        with open(path, encoding="utf-8") as fh:
            plan = json.load(fh)
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{os.fspath(path)}: not valid JSON ({exc})") from None
    if plan.get("fileType") != "Plan" or "mission" not in plan:
        raise InvalidInputError(f"{os.fspath(path)}: fileType must be 'Plan' with a mission")
    mission = plan["mission"]
    home = mission.get("plannedHomePosition")
    if origin_lla is None:
        if not home or len(home) < 3:
            raise InvalidInputError("mission.plannedHomePosition: missing (needed as the ENU origin)")
        origin_lla = tuple(float(x) for x in home[:3])
    lat0, lon0, alt0 = origin_lla
    lla = []
    for i, item in enumerate(mission.get("items", [])):
        kind = item.get("type")
        if kind == "ComplexItem":
            raise InvalidInputError(
                f"mission.items[{i}]: complex item ({item.get('complexItemType', 'unknown')}) is not "
                "supported; convert it to simple waypoints in QGroundControl")
        if kind != "SimpleItem":
            raise InvalidInputError(f"mission.items[{i}].type = {kind!r}: expected SimpleItem")
        if item.get("command") not in _POSITION_COMMANDS:
            continue  # speed changes, camera triggers, ...: no position
        params = item.get("params", [])
        if len(params) < 7 or any(p is None for p in params[4:7]):
            raise InvalidInputError(f"mission.items[{i}].params: need latitude, longitude, altitude")
        lla.append([float(params[4]), float(params[5]), float(params[6])])
    if len(lla) < 2:
        raise InvalidInputError(f"mission.items: {len(lla)} waypoint(s), need at least 2")
    lla = np.asarray(lla)
    e, n, _ = pymap3d.geodetic2enu(lla[:, 0], lla[:, 1], np.full(len(lla), alt0), lat0, lon0, alt0)
    w = np.column_stack([e, n, lla[:, 2]])
    return _check_waypoints(w, os.fspath(path)), (lat0, lon0, alt0)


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

#!/usr/bin/env python3
"""Fuzz harness: waypoint files (QGroundControl .plan and CSV) through
urbanflight.io.read_waypoints (read_plan / read_csv_waypoints).

Every input must either raise urbanflight.InvalidInputError or return an (N, 3)
float array of finite ENU waypoints with N >= 2 (and, for a .plan, a finite
origin with latitude in [-90, 90] and longitude in [-180, 180]). Any other
exception (KeyError, TypeError, AttributeError, ...) is a bug, and so is a
result the semantic oracles reject:
- round trip: what was read, written back (write_csv_waypoints / write_plan with
  the origin used) and read again, is the same waypoints (CSV: exactly; .plan,
  within 100 km of the origin: to 1 mm + d^3 / R^2, the tangent-plane error);
- frames (.plan read from a JSON document): the position items of the document
  (NAV_WAYPOINT / NAV_TAKEOFF, in order) are the waypoints; each one's horizontal
  distance and bearing from the origin agree with the great circle (haversine, a
  sphere: within 1 % + 1 m and 1 deg) up to 1000 km, and a frame-3 item
  (MAV_FRAME_GLOBAL_RELATIVE_ALT) keeps its altitude as z.
The oracles raise _fuzzgen.OracleError (no `assert`: `python -O` keeps them).

    python tests/fuzz/python/fuzz_waypoints.py [libFuzzer flags] CORPUS_DIR...   (needs atheris)
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _fuzzgen as fg
from _fuzzgen import check

SEED_PLAN = {
    "fileType": "Plan",
    "groundStation": "QGroundControl",
    "version": 1,
    "geoFence": {"circles": [], "polygons": [], "version": 2},
    "rallyPoints": {"points": [], "version": 2},
    "mission": {
        "cruiseSpeed": 10,
        "hoverSpeed": 5,
        "firmwareType": 12,
        "vehicleType": 2,
        "version": 2,
        "plannedHomePosition": [47.3769, 8.5417, 408.0],
        "items": [
            {
                "type": "SimpleItem",
                "command": 22,
                "frame": 3,
                "doJumpId": 1,
                "autoContinue": True,
                "params": [0, 0, 0, None, 47.3769, 8.5417, 20.0],
            },
            {
                "type": "SimpleItem",
                "command": 178,
                "frame": 2,
                "doJumpId": 2,
                "params": [1, 8, -1, 0, 0, 0, 0],
            },
            {
                "type": "SimpleItem",
                "command": 16,
                "frame": 3,
                "doJumpId": 3,
                "params": [0, 0, 0, None, 47.3775, 8.5420, 25.0],
            },
            {
                "type": "SimpleItem",
                "command": 16,
                "frame": 0,
                "doJumpId": 4,
                "params": [0, 0, 0, None, 47.3780, 8.5430, 30.0],
            },
        ],
    },
}
PLAN_KEYS = [
    "fileType",
    "mission",
    "items",
    "plannedHomePosition",
    "type",
    "command",
    "params",
    "complexItemType",
    "frame",
]

_tmp = tempfile.mkdtemp(prefix="uf_fuzz_waypoints_")
urbanflight = None


def load():
    global urbanflight
    import urbanflight as uf
    import urbanflight.io

    urbanflight = uf


def _document(r: fg.Reader) -> tuple[bytes, str]:
    mode = r.byte() % 3
    if mode == 0:
        return r.rest(), ".plan"
    if mode == 1:
        return r.rest(), ".csv"
    doc = fg.mutate(SEED_PLAN, r, PLAN_KEYS)
    try:
        text = json.dumps(doc)
    except (ValueError, RecursionError):  # the harness's own serialisation, not the parser
        text = "[]"
    return text.encode(), ".plan"


def one_input(data: bytes) -> bool:
    """False: a clean InvalidInputError; True: a result that passed the checks."""
    if urbanflight is None:
        load()
    r = fg.Reader(data)
    origin = None
    if r.byte() % 4 == 0:
        origin = (r.choice(fg.EDGE_NUMBERS), r.choice(fg.EDGE_NUMBERS), r.choice(fg.EDGE_NUMBERS))
    body, ext = _document(r)
    path = os.path.join(_tmp, "route" + ext)
    with open(path, "wb") as fh:
        fh.write(body)
    try:
        w, used = urbanflight.io.read_waypoints(path, origin)
    except urbanflight.InvalidInputError:
        return False
    check(fg.finite_array(w, (3,)) and w.ndim == 2 and w.shape[0] >= 2, lambda: f"bad waypoints {w!r}")
    if ext == ".plan":
        check(
            len(used) == 3 and all(isinstance(x, float) and math.isfinite(x) for x in used),
            lambda: f"bad origin {used!r}",
        )
        check(abs(used[0]) <= 90 and abs(used[1]) <= 180, lambda: f"origin out of range {used!r}")
        _plan_oracles(body, w, used)
    else:
        _csv_round_trip(w)
    return True


def _csv_round_trip(w) -> None:
    p = os.path.join(_tmp, "back.csv")
    urbanflight.io.write_csv_waypoints(p, w)
    back = urbanflight.io.read_csv_waypoints(p)
    check(back.shape == w.shape and (back == w).all(), lambda: f"CSV round trip changed {w!r} into {back!r}")


def _position_items(doc):
    """The position items of a simple mission (NAV_WAYPOINT / NAV_TAKEOFF at given coordinates,
    frames 0 or 3), or None when the mission has items whose positions follow other rules
    (0/0 = home or here, LAND / RTL / LOITER; docs/formats.md): no per-item oracle then."""
    out = []
    for it in doc["mission"].get("items", []):
        c = it.get("command")
        if c in (17, 18, 19, 20, 21, 31):
            return None
        if c not in (16, 22):
            continue
        p = it["params"]
        if p[4] is None or p[5] is None or (float(p[4]) == 0.0 and float(p[5]) == 0.0):
            return None
        out.append(it)
    return out


def _plan_oracles(body: bytes, w, used) -> None:
    import numpy as np

    # Round trip through write_plan with the origin the reader used (both convert in full
    # 3-D; the tolerance of the tangent-plane era, 1 mm + d^3 / R^2, is kept as a bound).
    d = float(np.max(np.hypot(w[:, 0], w[:, 1])))
    if d <= 1.0e5:
        p = os.path.join(_tmp, "back.plan")
        urbanflight.io.write_plan(p, w, used)
        back, origin2 = urbanflight.io.read_plan(p)
        tol = 1e-3 + d**3 / fg.EARTH_RADIUS_M**2
        check(
            np.allclose(back, w, rtol=0.0, atol=tol),
            lambda: (
                f".plan round trip moved waypoints by {np.max(np.abs(back - w)):.3g} m (> {tol:.3g} m): "
                f"{w!r} -> {back!r}"
            ),
        )
        check(
            np.allclose(origin2, used, rtol=0.0, atol=1e-9),
            lambda: f".plan round trip moved the origin {used!r}",
        )
    # Frames: the document's own position items against the waypoints.
    try:
        doc = json.loads(body)
    except (ValueError, RecursionError):
        return  # parsed by the reader but not by json (impossible today): nothing to compare
    items = _position_items(doc)
    if items is None:
        return
    check(
        len(items) == len(w), lambda: f"{len(items)} position items in the document, {len(w)} waypoints read"
    )
    lat0, lon0, alt0 = used
    home_alt = float(doc["mission"]["plannedHomePosition"][2])
    for k, (it, wk) in enumerate(zip(items, w)):
        lat, lon, alt = (float(it["params"][j]) for j in (4, 5, 6))
        dist, bearing = fg.great_circle(lat0, lon0, lat, lon)
        if dist > 1.0e6:
            continue  # beyond the tangent-plane range of the oracle
        horiz = math.hypot(wk[0], wk[1])
        # On a sphere the tangent-plane distance of an arc d is R sin(d / R).
        expect = fg.EARTH_RADIUS_M * math.sin(dist / fg.EARTH_RADIUS_M)
        check(
            abs(horiz - expect) <= 0.01 * expect + 1.0,
            lambda: f"waypoint {k}: {horiz:.3f} m from the origin in ENU, {expect:.3f} m on the great circle",
        )
        if dist > 10.0 and abs(lat0) < 89.0:
            got = math.atan2(wk[0], wk[1])  # east over north: bearing from north
            diff = abs((got - bearing + math.pi) % (2 * math.pi) - math.pi)
            check(
                diff <= math.radians(1.0),
                lambda: (
                    f"waypoint {k}: bearing {math.degrees(got):.3f} deg in ENU, "
                    f"{math.degrees(bearing):.3f} deg on the great circle"
                ),
            )
        # Altitude: frame 3 above home, frame 0 AMSL; ENU up is the height above the origin
        # minus the drop of the tangent plane's distance below the sphere, d^2 / 2R (the
        # full 3-D conversion keeps it; the ellipsoid's radii are within 1 % of R).
        frame = it.get("frame", 3)
        amsl = home_alt + alt if frame == 3 else alt
        drop = horiz * horiz / (2.0 * fg.EARTH_RADIUS_M)
        want = amsl - alt0 - drop
        check(
            abs(wk[2] - want) <= 0.02 * drop + 1e-6 * max(1.0, abs(amsl - alt0)) + 1e-6,
            lambda: (
                f"waypoint {k}: frame {frame} altitude {alt} (home {home_alt}) read as z = {wk[2]}, "
                f"expected {want}"
            ),
        )


def main():
    import atheris

    with atheris.instrument_imports(include=["urbanflight", "json", "csv", "_fuzzgen"]):
        load()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()

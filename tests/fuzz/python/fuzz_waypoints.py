#!/usr/bin/env python3
"""Fuzz harness: waypoint files (QGroundControl .plan and CSV) through
urbanflight.io.read_waypoints (read_plan / read_csv_waypoints).

Every input must either raise urbanflight.InvalidInputError or return an (N, 3)
float array of finite ENU waypoints with N >= 2 (and, for a .plan, a finite
origin with latitude in [-90, 90] and longitude in [-180, 180]). Any other
exception (KeyError, TypeError, AttributeError, ...) is a bug.

    python tests/fuzz/python/fuzz_waypoints.py [libFuzzer flags] CORPUS_DIR...   (needs atheris)
"""
from __future__ import annotations

import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _fuzzgen as fg  # noqa: E402

SEED_PLAN = {
    "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
    "geoFence": {"circles": [], "polygons": [], "version": 2},
    "rallyPoints": {"points": [], "version": 2},
    "mission": {
        "cruiseSpeed": 10, "hoverSpeed": 5, "firmwareType": 12, "vehicleType": 2, "version": 2,
        "plannedHomePosition": [47.3769, 8.5417, 408.0],
        "items": [
            {"type": "SimpleItem", "command": 22, "frame": 3, "doJumpId": 1, "autoContinue": True,
             "params": [0, 0, 0, None, 47.3769, 8.5417, 20.0]},
            {"type": "SimpleItem", "command": 178, "frame": 2, "doJumpId": 2,
             "params": [1, 8, -1, 0, 0, 0, 0]},
            {"type": "SimpleItem", "command": 16, "frame": 3, "doJumpId": 3,
             "params": [0, 0, 0, None, 47.3775, 8.5420, 25.0]},
            {"type": "SimpleItem", "command": 16, "frame": 0, "doJumpId": 4,
             "params": [0, 0, 0, None, 47.3780, 8.5430, 30.0]},
        ],
    },
}
PLAN_KEYS = ["fileType", "mission", "items", "plannedHomePosition", "type", "command", "params",
             "complexItemType", "frame"]

_tmp = tempfile.mkdtemp(prefix="uf_fuzz_waypoints_")
urbanflight = None


def load():
    global urbanflight
    import urbanflight as uf
    import urbanflight.io  # noqa: F401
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
    assert fg.finite_array(w, (3,)) and w.ndim == 2 and w.shape[0] >= 2, f"bad waypoints {w!r}"
    if ext == ".plan":
        assert len(used) == 3 and all(isinstance(x, float) and x == x and abs(x) != float("inf")
                                      for x in used), f"bad origin {used!r}"
        assert abs(used[0]) <= 90 and abs(used[1]) <= 180, f"origin out of range {used!r}"

    return True

def main():
    import atheris
    with atheris.instrument_imports(include=["urbanflight", "json", "csv", "_fuzzgen"]):
        load()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()

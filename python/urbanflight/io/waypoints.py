"""Waypoint files: CSV (ENU metres) and QGroundControl .plan missions (io.plan).

CSV: columns x, y, z in ENU metres; lines starting with # are comments. The
first row is a header only if none of its first three fields is a number; any
other field that is not a number is an error naming its row and column.
"""

from __future__ import annotations

import csv
import io
import os

import numpy as np

from .._core import InvalidInputError
from .._limits import read_input
from .geodetic import check_origin_lla, finite_number  # noqa: F401  (re-exported)
from .plan import read_plan, write_plan  # noqa: F401  (re-exported)


def _check_waypoints(w: np.ndarray, source: str) -> np.ndarray:
    if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 2:
        msg = f"{source}: need at least 2 waypoints with x, y, z (got shape {w.shape})"
        raise InvalidInputError(msg)
    bad = np.argwhere(~np.isfinite(w))
    if bad.size:
        msg = f"{source}: waypoint {bad[0][0]} has a non-finite coordinate"
        raise InvalidInputError(msg)
    return w


def read_csv_waypoints(path) -> np.ndarray:
    """(N, 3) ENU waypoints from a CSV with columns x, y, z (a header row is optional)."""
    text = read_input(path, "waypoints", "waypoints")  # a regular file within its size cap
    try:
        rows = _read_csv_rows(path, io.StringIO(text, newline=""))
    except csv.Error as exc:
        msg = f"{os.fspath(path)}: not CSV ({exc})"
        raise InvalidInputError(msg) from None
    return _check_waypoints(np.asarray(rows, dtype=float).reshape(-1, 3), os.fspath(path))


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _read_csv_rows(path, fh) -> list:
    rows = []
    first = True
    for lineno, row in enumerate(csv.reader(fh), start=1):
        if not row or row[0].lstrip().startswith("#"):
            continue
        if first:
            first = False
            if not any(_is_number(v) for v in row[:3]):
                continue  # a header: no numeric field
        if len(row) < 3:
            msg = f"{os.fspath(path)}: row {lineno}: need x, y, z (got {len(row)} column(s))"
            raise InvalidInputError(msg)
        vals = []
        for col, v in enumerate(row[:3], start=1):
            try:
                vals.append(float(v))
            except ValueError:
                msg = f"{os.fspath(path)}: row {lineno}, column {col}: {v!r:.40} is not a number"
                raise InvalidInputError(msg) from None
        rows.append(vals)
    return rows


def write_csv_waypoints(path, waypoints) -> None:
    w = _check_waypoints(np.asarray(waypoints, dtype=float), "waypoints")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(["x_m", "y_m", "z_m"])
        out.writerows(w.tolist())


def read_waypoints(path, origin_lla=None):
    """CSV or .plan by extension; returns (waypoints, origin_lla or None).

    A .plan is placed around origin_lla (default: its home) and its geofence
    checked (io.plan.read_plan); CSV waypoints are ENU already.
    """
    if os.fspath(path).lower().endswith(".plan"):
        m = read_plan(path, origin_lla)
        return m.waypoints_m, m.origin_lla
    return read_csv_waypoints(path), None

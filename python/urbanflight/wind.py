"""Wind fields (derivations: docs/wind.md). Each has ``velocity(t, position)``,
``velocity_rate(t, position)`` and ``angular_velocity(t, position)`` (half the
curl), for a point (3,) or many (N, 3); t a float or (N,).

- ``Constant(velocity, angular_velocity)``: uniform and steady.
- ``Dryden(...)``: MIL-F-8785C gusts (gust only; add the mean with ``Sum``).
- ``Urban(city=None, **params)``: analytic urban wind over an
  ``urbanflight.environment.City``; no arguments gives the calibrated default city field (about 6 m/s and 1.7 rad/s along a route).
- ``Grid(x, y, z, u, v, w)`` / ``Grid.from_npz(path)``: tabulated steady wind.
- ``Sum(*fields)``: superposition.
"""

from __future__ import annotations

import os

import numpy as np

from ._core import InvalidInputError
from ._core.wind import Constant, Dryden, Grid, Sum, Urban, WindField
from ._limits import check_npz

# The city belongs to urbanflight.environment; these aliases keep code written before the
# move working (Urban takes a City).
from .environment import City, default_city  # noqa: F401 (the aliases above)

__all__ = ["SUM_MAX_DEPTH", "SUM_MAX_LEAVES", "Constant", "Dryden", "Grid", "Sum", "Urban", "WindField"]

_GRID_KEYS = ("x", "y", "z", "u", "v", "w")
# Bounds of a tree of Sum fields (C++ SumWind::kMaxDepth / kMaxLeaves; docs/limits.md).
SUM_MAX_DEPTH = 8
SUM_MAX_LEAVES = 64


def _grid_from_npz(path):
    """Grid from an .npz holding arrays x, y, z (1-D) and u, v, w shaped (nx, ny, nz)."""
    try:
        path = os.fspath(path)
    except TypeError:
        msg = f"path: must be a str or os.PathLike, got {path!r:.60}"
        raise InvalidInputError(msg) from None
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    check_npz(path, "Grid.from_npz", _GRID_KEYS)  # headers: numeric dtypes, bounded sizes
    try:
        data = np.load(path, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001 - not an npz at all
        msg = f"{path}: not a readable .npz file ({exc})"
        raise InvalidInputError(msg) from None
    with data:
        missing = [k for k in _GRID_KEYS if k not in data.files]
        if missing:
            msg = f"{missing[0]}: missing from {path} (has {sorted(data.files)})"
            raise InvalidInputError(msg)
        arrays = {k: np.asarray(data[k], dtype=float) for k in _GRID_KEYS}
    return Grid(**arrays)


Grid.from_npz = staticmethod(_grid_from_npz)

"""Wind fields (derivations: docs/wind.md). Each has ``velocity(t, position)``,
``velocity_rate(t, position)`` and ``angular_velocity(t, position)`` (half the
curl), for a point (3,) or many (N, 3); t a float or (N,).

- ``Constant(velocity, angular_velocity)``: uniform and steady.
- ``Dryden(...)``: MIL-F-8785C gusts (gust only; add the mean with ``Sum``).
- ``Urban(city=None, **params)``: analytic urban wind; no arguments gives the
  calibrated default city field (about 6 m/s and 1.7 rad/s along a route).
- ``Grid(x, y, z, u, v, w)`` / ``Grid.from_npz(path)``: tabulated steady wind.
- ``Sum(*fields)``: superposition.
"""
import os

import numpy as np

from ._core import InvalidInputError
from ._core.wind import City, Constant, Dryden, Grid, Sum, Urban, WindField, default_city

__all__ = ["WindField", "Constant", "Dryden", "Urban", "Grid", "Sum", "City", "default_city",
           "SUM_MAX_DEPTH", "SUM_MAX_LEAVES"]

_GRID_KEYS = ("x", "y", "z", "u", "v", "w")
# Bounds of a tree of Sum fields (C++ SumWind::kMaxDepth / kMaxLeaves; docs/limits.md).
SUM_MAX_DEPTH = 8
SUM_MAX_LEAVES = 64


# Bounds of Grid.from_npz (docs/limits.md): each axis and the whole grid, checked from the
# .npz members' headers before any array is decompressed.
MAX_GRID_AXIS = 4096
MAX_GRID_POINTS = 16_000_000


def _npz_headers(path):
    """{name: (shape, dtype)} of the arrays in an .npz, read from the .npy headers only."""
    import zipfile

    from numpy.lib import format as npy_format

    out = {}
    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            if not info.filename.endswith(".npy"):
                continue
            with zf.open(info) as f:
                version = npy_format.read_magic(f)
                if version == (1, 0):
                    shape, _, dtype = npy_format.read_array_header_1_0(f)
                elif version == (2, 0):
                    shape, _, dtype = npy_format.read_array_header_2_0(f)
                else:
                    raise ValueError(f"unsupported .npy version {version}")
            out[info.filename[:-4]] = (shape, dtype)
    return out


def _grid_from_npz(path):
    """Grid from an .npz holding arrays x, y, z (1-D) and u, v, w shaped (nx, ny, nz).

    The shapes and dtypes are checked from the array headers before anything is loaded:
    real (integer or float) arrays only, at most MAX_GRID_AXIS points per axis and
    MAX_GRID_POINTS in the grid."""
    try:
        path = os.fspath(path)
    except TypeError:
        raise InvalidInputError(f"path: must be a str or os.PathLike, got {path!r:.60}") from None
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    if os.path.isdir(path):
        raise InvalidInputError(f"path = {path!r}: is a directory, not an .npz file")
    try:
        headers = _npz_headers(path)
    except Exception as exc:  # not a zip, or a member with a bad header
        raise InvalidInputError(f"path = {path!r}: not a readable .npz file ({exc})") from None
    missing = [k for k in _GRID_KEYS if k not in headers]
    if missing:
        raise InvalidInputError(f"{missing[0]}: missing from {path} (has {sorted(headers)})")
    for k in _GRID_KEYS:
        shape, dtype = headers[k]
        if dtype.kind not in "iuf":
            raise InvalidInputError(f"{k}: dtype {dtype} in {path}: must be a real number array")
        want = 1 if k in "xyz" else 3
        if len(shape) != want:
            raise InvalidInputError(f"{k}: shape {shape} in {path}: must have {want} dimension(s)")
        if any(n > MAX_GRID_AXIS for n in shape):
            raise InvalidInputError(f"{k}: shape {shape} in {path}: at most {MAX_GRID_AXIS} points per axis")
    n_points = headers["x"][0][0] * headers["y"][0][0] * headers["z"][0][0]
    if n_points > MAX_GRID_POINTS:
        raise InvalidInputError(f"x, y, z: {n_points} grid points in {path}: at most {MAX_GRID_POINTS}")
    for k in "uvw":
        if headers[k][0] != (headers["x"][0][0], headers["y"][0][0], headers["z"][0][0]):
            raise InvalidInputError(
                f"{k}: shape {headers[k][0]} in {path}: must be (len(x), len(y), len(z))")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k], dtype=float) for k in _GRID_KEYS}
    except Exception as exc:
        raise InvalidInputError(f"path = {path!r}: not a readable .npz file ({exc})") from None
    return Grid(**arrays)


Grid.from_npz = staticmethod(_grid_from_npz)

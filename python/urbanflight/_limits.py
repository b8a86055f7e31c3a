"""Resource bounds on the files and command-line values urbanflight reads
(docs/limits.md, "Files and CLI"): an input is a regular file no larger than its
documented cap (a symlink to /dev/zero, a FIFO or a directory is refused before
anything is read, and no more than the cap is ever read), an .npz is checked
member by member from its headers (dtype, shape, size) before any array is
decompressed. Every refusal is an InvalidInputError naming the field and value.
Stateless functions: safe to call from any thread.
"""

from __future__ import annotations

import os
import stat
import zipfile

import numpy as np

from ._core import InvalidInputError

__all__ = ["MAX_INPUT_BYTES", "MAX_NPZ_ELEMENTS", "check_npz", "read_input"]

# The largest input file of each kind (bytes).
MAX_INPUT_BYTES = {
    "waypoints": 16 * 1024 * 1024,  # CSV or QGroundControl .plan
    "scenario": 1024 * 1024,  # mission TOML
    "geojson": 256 * 1024 * 1024,  # building footprints
    "osm": 256 * 1024 * 1024,  # OpenStreetMap extract (.osm, .osm.pbf), read by pyosmium
    "npz": 1024 * 1024 * 1024,  # wind grid .npz, on disk
}
# The most elements one array of an .npz input may hold once loaded (8 bytes each: 512 MiB).
MAX_NPZ_ELEMENTS = 64 * 1024 * 1024


def _regular(path, what: str, max_bytes: int) -> str:
    p = os.fspath(path)
    try:
        st = os.stat(p)  # follows symlinks: what would be read
    except FileNotFoundError:
        raise
    except OSError as exc:
        msg = f"{what} = {p!r}: cannot be read ({exc.strerror})"
        raise InvalidInputError(msg) from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file (device, pipe or socket)"
        msg = f"{what} = {p!r}: is {kind}"
        raise InvalidInputError(msg)
    if st.st_size > max_bytes:
        msg = f"{what} = {p!r}: {st.st_size} bytes, more than the limit of {max_bytes} bytes"
        raise InvalidInputError(msg)
    return p


def read_input(path, what: str, kind: str, binary: bool = False):
    """The content of an input file of ``kind`` (a key of MAX_INPUT_BYTES) as text (UTF-8)
    or bytes; ``what`` names it in errors. FileNotFoundError for a missing file,
    InvalidInputError for a non-regular file, one over the cap or text that is not UTF-8."""
    cap = MAX_INPUT_BYTES[kind]
    p = _regular(path, what, cap)
    try:
        with open(p, "rb") as fh:
            data = fh.read(cap + 1)
    except IsADirectoryError:
        msg = f"{what} = {p!r}: is a directory"
        raise InvalidInputError(msg) from None
    except OSError as exc:
        msg = f"{what} = {p!r}: cannot be read ({exc.strerror})"
        raise InvalidInputError(msg) from None
    if len(data) > cap:  # grew while being read
        msg = f"{what} = {p!r}: more than the limit of {cap} bytes"
        raise InvalidInputError(msg)
    if binary:
        return data
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        msg = f"{what} = {p!r}: not UTF-8 text ({exc})"
        raise InvalidInputError(msg) from None


def check_npz(path, what: str = "npz", keys=None, max_elements: int = MAX_NPZ_ELEMENTS) -> dict:
    """Check an .npz from its headers only: a regular file within MAX_INPUT_BYTES['npz'],
    a zip of .npy members, each with a numeric (bool, int or float) dtype and at most
    max_elements elements, and (if given) holding every name of ``keys``. Returns
    {name: (shape, dtype)}. Nothing is decompressed beyond the array headers."""
    p = _regular(path, what, MAX_INPUT_BYTES["npz"])
    try:
        zf = zipfile.ZipFile(p)
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        msg = f"{what} = {p!r}: not an .npz archive ({exc})"
        raise InvalidInputError(msg) from None
    out = {}
    with zf:
        for info in zf.infolist():
            name = info.filename.removesuffix(".npy")
            try:
                with zf.open(info) as fh:
                    version = np.lib.format.read_magic(fh)
                    if version == (1, 0):
                        shape, _fortran, dtype = np.lib.format.read_array_header_1_0(fh)
                    else:
                        shape, _fortran, dtype = np.lib.format.read_array_header_2_0(fh)
            except Exception as exc:  # noqa: BLE001 - any malformed member is bad input
                msg = f"{what} = {p!r}: member {name!r} is not a .npy array ({exc})"
                raise InvalidInputError(msg) from None
            if dtype.kind not in "biuf" or dtype.hasobject:
                msg = f"{what}[{name!r}]: dtype {dtype} is not numeric"
                raise InvalidInputError(msg)
            n = 1
            for d in shape:
                n *= int(d)
            if n > max_elements:
                msg = (
                    f"{what}[{name!r}]: shape {shape} has {n} elements, more than the limit of {max_elements}"
                )
                raise InvalidInputError(msg)
            out[name] = (tuple(shape), dtype)
    for k in keys or ():
        if k not in out:
            msg = f"{k}: missing from {p} (has {sorted(out)})"
            raise InvalidInputError(msg)
    return out

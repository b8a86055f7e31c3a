"""Shared pieces of the Python fuzz harnesses (atheris at fuzz time, plain replay
in pytest): a byte reader that never runs out, and a structural mutator that
turns fuzz bytes into a mutated copy of a valid document (values replaced by
wrong types, edge numbers, deep nesting; keys deleted or added), so the
harnesses reach the parsers' field handling and not only the JSON/TOML syntax.

No atheris import here: the corpus replay (tests/python/test_fuzz_corpus.py)
must run without it.
"""

from __future__ import annotations

import copy
import math
import struct


class Reader:
    def __init__(self, data: bytes):
        self.data = data
        self.pos = 0

    def byte(self) -> int:
        if self.pos >= len(self.data):
            return 0
        b = self.data[self.pos]
        self.pos += 1
        return b

    def take(self, n: int) -> bytes:
        out = self.data[self.pos : self.pos + n]
        self.pos += len(out)
        return out

    def rest(self) -> bytes:
        out = self.data[self.pos :]
        self.pos = len(self.data)
        return out

    def choice(self, seq):
        return seq[self.byte() % len(seq)]

    def double(self) -> float:
        raw = self.take(8).ljust(8, b"\0")
        return struct.unpack("<d", raw)[0]

    def text(self, max_len: int = 24) -> str:
        n = self.byte() % (max_len + 1)
        return self.take(n).decode("utf-8", "replace")


EDGE_NUMBERS = [
    0,
    -0.0,
    1,
    -1,
    0.5,
    2,
    3,
    7,
    16,
    22,
    90.0,
    180.0,
    -90.0,
    91.0,
    181.0,
    1e308,
    -1e308,
    1e-320,
    math.nan,
    math.inf,
    -math.inf,
    2**63,
    2**64 + 1,
    10**400,
    -(2**63),
    12.5,
]
EDGE_STRINGS = [
    "",
    "abc",
    "12",
    "12 m",
    "40 ft",
    "3'",
    "nan",
    "inf",
    "-5",
    "1e999",
    " 7 m ",
    "\0",
    "Polygon",
    "MultiPolygon",
    "FeatureCollection",
    "Feature",
    "SimpleItem",
    "ComplexItem",
    "Plan",
    "default",
    ".",
    "/",
    "s1000",
    "adaptive",
    "\u00e9\U0001f600",
    "a\nb",
]


def random_value(r: Reader, donor, depth: int = 0):
    """A replacement value: edge numbers and strings, containers, a random float, a
    subtree of the donor document, or deep nesting."""
    k = r.byte() % 14
    if k == 0:
        return None
    if k == 1:
        return bool(r.byte() & 1)
    if k in (2, 3):
        return r.choice(EDGE_NUMBERS)
    if k == 4:
        return r.double()
    if k == 5:
        return int.from_bytes(r.take(2), "little", signed=True)
    if k == 6:
        return r.choice(EDGE_STRINGS)
    if k == 7:
        return r.text()
    if k == 8:
        return [] if r.byte() & 1 else {}
    if k == 9 and depth < 3:
        return [random_value(r, donor, depth + 1) for _ in range(r.byte() % 4)]
    if k == 10 and depth < 3:
        return {
            r.choice([*EDGE_STRINGS, "type", "coordinates", "params", "height"]): random_value(
                r, donor, depth + 1
            )
            for _ in range(r.byte() % 3)
        }
    if k == 11:
        return copy.deepcopy(r.choice(_subtrees(donor)))
    if k == 12:
        v = 0.0
        for _ in range(r.byte() % 200 + 1):
            v = [v]
        return v
    return [r.double(), r.double()] if r.byte() & 1 else [r.double(), r.double(), r.double()]


def _subtrees(doc):
    out = [doc]
    if isinstance(doc, dict):
        for v in doc.values():
            out.extend(_subtrees(v))
    elif isinstance(doc, list):
        for v in doc:
            out.extend(_subtrees(v))
    return out


def mutate(doc, r: Reader, keys=()):
    """A mutated deep copy of doc: 1-8 edits, each at a path walked with the bytes."""
    doc = copy.deepcopy(doc)
    donor = copy.deepcopy(doc)
    for _ in range(r.byte() % 8 + 1):
        parent, key = None, None
        node = doc
        # Walk down a random path.
        for _ in range(r.byte() % 6):
            if isinstance(node, dict) and node:
                parent, key = node, r.choice(list(node))
            elif isinstance(node, list) and node:
                parent, key = node, r.byte() % len(node)
            else:
                break
            node = parent[key]
        op = r.byte() % 5
        if parent is None:
            if op == 0:
                return random_value(r, donor)  # the whole document replaced
            continue
        if op == 0 and isinstance(parent, dict):
            del parent[key]
        elif op == 0 and isinstance(parent, list):
            parent.pop(key)
        elif op == 1 and isinstance(parent, dict):
            parent[r.choice(list(keys) or ["x"])] = random_value(r, donor)
        elif op == 2 and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[key]) if parent else random_value(r, donor))
        else:
            parent[key] = random_value(r, donor)
    return doc


def finite_array(a, shape_tail=None) -> bool:
    import numpy as np

    a = np.asarray(a)
    if a.dtype.kind != "f" or not np.all(np.isfinite(a)):
        return False
    return shape_tail is None or a.shape[1:] == shape_tail


class OracleError(Exception):
    """A harness oracle failed: the parser returned a wrong result without an error."""


def check(condition, message) -> None:
    """The harnesses' assertion: an explicit raise, so `python -O` (which strips `assert`)
    keeps every oracle. `message` may be a callable, evaluated only on failure."""
    if not condition:
        raise OracleError(message() if callable(message) else message)


EARTH_RADIUS_M = 6371008.8  # mean radius (IUGG), for the spherical oracles


def great_circle(lat0_deg, lon0_deg, lat_deg, lon_deg):
    """(distance_m, initial bearing_rad from north, clockwise) on the sphere (haversine):
    an oracle independent of pymap3d's ellipsoid/ECEF chain."""
    import math

    p0, p1 = math.radians(lat0_deg), math.radians(lat_deg)
    dl = math.radians(lon_deg - lon0_deg)
    a = math.sin((p1 - p0) / 2) ** 2 + math.cos(p0) * math.cos(p1) * math.sin(dl / 2) ** 2
    d = 2 * EARTH_RADIUS_M * math.asin(min(1.0, math.sqrt(a)))
    b = math.atan2(
        math.sin(dl) * math.cos(p1), math.cos(p0) * math.sin(p1) - math.sin(p0) * math.cos(p1) * math.cos(dl)
    )
    return d, b

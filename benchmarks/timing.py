"""Shared timing helper of the Python benchmarks (run as scripts from benchmarks/)."""

from __future__ import annotations

import json
import statistics
import sys
import time

import numpy as np


def median_time(fn, repeats=7, inner=1):
    """Median wall time [s] of one call of fn over `repeats` samples of `inner` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times)


def wall_times(fn, repeats):
    """Wall time [s] of each of `repeats` calls (after one warm-up call), as an array."""
    fn()
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return np.array(out)


def log(*args):
    """A readable line on stderr (stdout carries the JSON rows)."""
    print(*args, file=sys.stderr)


def row(name, median_ns, note="", **extra):
    """One JSON result row on stdout for benchmarks/run.py."""
    r = {"name": name, "median_ns": median_ns, "note": note}
    r.update(extra)
    print(json.dumps(r))

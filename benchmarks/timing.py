"""Shared timing helper of the Python benchmarks (run as scripts from benchmarks/)."""
import statistics
import time


def median_time(fn, repeats=7, inner=1):
    """Median wall time [s] of one call of fn over `repeats` samples of `inner` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times)

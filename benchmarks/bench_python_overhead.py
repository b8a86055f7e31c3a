"""Python overhead of urbanflight.plan(), measured in one process against the C++ call.

    .venv/bin/python benchmarks/bench_python_overhead.py [build/bench/benchmarks]

Method: the benchmark-only module _bench_inprocess (benchmarks/inprocess_module.cpp, built
with the C++ benchmarks) times with std::chrono, inside this process, the C++ work that
urbanflight.plan(route) does (configure the planner, Planner::plan); this script times
urbanflight.plan(route) with time.perf_counter_ns on the same route, one call of each
alternately (same caches, same load), 21 pairs per route, over 100 seeded 10-waypoint
routes (half street grids, half random turns), S1000 limits. Overhead of one call = its
Python time - timer cost (an empty perf_counter_ns pair) - the C++ Planner::plan time of that
same call (PlannerDiagnostics.compute_time_s, steady clock inside the call): paired per call,
so the plan's own spread (hundreds of us on a loaded machine) does not enter the difference.
Per route the median over its 21 calls. Rows: median and p99 of the overhead over the routes;
the Python call's own median and p99 against the interleaved _bench_inprocess C++ call.
Also the cost of sampling 10 000 points from Python (a reference row).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from routes import random_turns, street_grid
from timing import log, median_time, row

import urbanflight as uf


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else str(Path("build") / "bench" / "benchmarks")
    sys.path.insert(0, build)
    try:
        import _bench_inprocess
    except ImportError as exc:
        row("planner.python_overhead_route10", None, skipped=f"_bench_inprocess not built in {build}: {exc}")
        return
    rng = np.random.default_rng(11)
    pc = time.perf_counter_ns
    timer = np.median([-(pc() - pc()) for _ in range(10001)])
    from urbanflight import _core
    from urbanflight.planning import _DEFAULT_OPTIONS, _start_state

    _NO_DISTURBANCE = uf.DisturbanceEstimate()

    limits = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000())
    overhead, py_all, cpp_all, core_all, skipped = [], [], [], [], 0
    for i in range(100):
        route = street_grid(rng) if i % 2 == 0 else random_turns(rng)
        try:
            uf.plan(route)
        except uf.InfeasibleError:
            skipped += 1
            continue
        py, cpp, over, core = [], [], [], []
        for _ in range(21):
            cpp.append(_bench_inprocess.plan_ns(route, 1)[0])
            t0 = pc()
            tr = uf.plan(route)
            py.append(pc() - t0 - timer)
            over.append(py[-1] - tr.diagnostics["compute_time_s"] * 1e9)
            t0 = pc()
            c = _core.planning.plan(
                route, limits, _DEFAULT_OPTIONS, _start_state(None), _NO_DISTURBANCE, None, None
            )
            core.append(pc() - t0 - timer - c.diagnostics["compute_time_s"] * 1e9)
        overhead.append(np.median(over))
        core_all.append(np.median(core))
        py_all.append(np.median(py))
        cpp_all.append(np.median(cpp))
    p = lambda v, q: float(np.percentile(v, q))
    log(
        f"plan(): Python median {p(py_all, 50) / 1e3:.2f} us, C++ same process {p(cpp_all, 50) / 1e3:.2f} us, "
        f"overhead median {p(overhead, 50) / 1e3:.2f} us p99 {p(overhead, 99) / 1e3:.2f} us (timer {timer:.0f} ns)"
    )
    row(
        "planner.python_overhead_route10",
        p(overhead, 50),
        p99_ns=p(overhead, 99),
        goal_ns=5000.0,
        note=f"urbanflight.plan(route) minus the same call's Planner::plan time (its compute_time_s, steady "
        f"clock inside the call), {len(overhead)} seeded 10-waypoint routes ({skipped} infeasible skipped); "
        f"per route median of 21 calls; timer cost {timer:.0f} ns subtracted; "
        f"of it the binding alone (_core.planning.plan called directly, same limits): median "
        f"{p(core_all, 50) / 1e3:.2f} us, p99 {p(core_all, 99) / 1e3:.2f} us",
    )
    row(
        "planner.route10_python_call",
        p(py_all, 50),
        p99_ns=p(py_all, 99),
        peer="same call's C++ work, same process",
        peer_ns=p(cpp_all, 50),
        peer_p99_ns=p(cpp_all, 99),
        ratio=p(cpp_all, 50) / p(py_all, 50),
        note="urbanflight.plan(route) from Python, same routes; peer = the C++ part of it; ratio = C++ / Python",
    )

    traj = uf.plan(street_grid(np.random.default_rng(3)))
    t = np.linspace(0, traj.duration, 10000)
    times = [median_time(lambda: traj.sample(t), repeats=1) for _ in range(51)]
    row(
        "planner.sample_10k_python",
        p(times, 50) * 1e9,
        p99_ns=p(times, 99) * 1e9,
        note="traj.sample(t) from Python, 10 000 times (51 calls)",
    )


if __name__ == "__main__":
    main()

"""Power profile of 10 000 samples along the rest-to-rest fixture (issue 4: the Python
call with numpy output at most 20 % slower than C++). Prints medians.

    .venv/bin/python benchmarks/bench_power.py [path/to/bench_power]

With the C++ benchmark binary (build with -DURBANFLIGHT_BUILD_BENCHMARKS=ON) it is run
too and the ratio printed.
"""
import os
import re
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
import urbanflight as uf  # noqa: E402
from urbanflight import _core  # noqa: E402
from power_fixtures import RestToRest  # noqa: E402


def median_ms(fn, reps):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times))


def main():
    n, reps = 10000, 300
    traj = RestToRest(length_m=80.0, duration=16.0)
    t = np.linspace(0.0, 16.0, n)
    s = traj.sample(t)
    vel, acc = np.ascontiguousarray(s.velocity), np.ascontiguousarray(s.acceleration)
    vehicle = uf.vehicles.s1000(9.5)
    model = uf.power.PowerModel.s1000()
    dist = uf.power.as_disturbance({"wind_mps": [-2.0, 1.0, 0.0],
                                    "drag_accel_mps2": [0.3, -0.1, 0.0]})
    core = median_ms(lambda: _core.power._power_profile(vehicle, model, dist, t, vel, acc), reps)
    full = median_ms(lambda: uf.required_power(traj, vehicle, dist, t, model=model), reps)
    print(f"python: _core.power._power_profile n={n}  median {core:.4f} ms (numpy output)")
    print(f"python: required_power(trajectory) n={n}  median {full:.4f} ms "
          "(includes the fixture's numpy sample(t))")
    exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(__file__), "..", "build", "bench", "benchmarks", "bench_power")
    if os.path.exists(exe):
        out = subprocess.run([exe, str(reps)], capture_output=True, text=True).stdout.strip()
        print(out)
        m = re.search(r"median ([0-9.]+) ms", out)
        if m:
            cpp = float(m.group(1))
            print(f"ratio python/C++: binding {core / cpp:.3f}, required_power {full / cpp:.3f}")


if __name__ == "__main__":
    main()

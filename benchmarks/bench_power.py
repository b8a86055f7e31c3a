"""Power profile of 10 000 samples along the rest-to-rest fixture (issue 4: the Python
call with numpy output at most 20 % slower than C++). Prints medians.

    .venv/bin/python benchmarks/bench_power.py [path/to/bench_power]

With the C++ benchmark binary (build with -DURBANFLIGHT_BUILD_BENCHMARKS=ON) it is run
too and the ratio printed.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "python"))
from power_fixtures import RestToRest

import urbanflight as uf
from urbanflight import _core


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
    dist = uf.power.as_disturbance({"wind_mps": [-2.0, 1.0, 0.0], "drag_accel_mps2": [0.3, -0.1, 0.0]})
    core = median_ms(lambda: _core.power._power_profile(vehicle, model, dist, t, vel, acc), reps)
    full = median_ms(lambda: uf.required_power(traj, vehicle, dist, t, model=model), reps)
    print(f"python: _core.power._power_profile n={n}  median {core:.4f} ms (numpy output)", file=sys.stderr)
    print(
        f"python: required_power(trajectory) n={n}  median {full:.4f} ms "
        "(includes the fixture's numpy sample(t))",
        file=sys.stderr,
    )
    exe = (
        sys.argv[1]
        if len(sys.argv) > 1
        else str(HERE.parent / "build" / "bench" / "benchmarks" / "bench_power")
    )
    if not Path(exe).exists():
        print(json.dumps({"name": "power.python_profile_vs_cpp", "skipped": "bench_power not built"}))
        return
    out = subprocess.run([exe, str(reps)], check=False, capture_output=True, text=True).stdout
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    cpp_ns = rows[0]["median_ns"]
    # Goal: the Python call with numpy output at most 20 % slower than C++ (ratio C++/Python >= 1/1.2).
    print(
        json.dumps(
            {
                "name": "power.python_profile_10k_numpy",
                "median_ns": core * 1e6,
                "goal_ns": None,
                "peer": "our C++ power_profile (same run)",
                "peer_ns": cpp_ns,
                "ratio": cpp_ns / (core * 1e6),
                "goal_ratio": 1 / 1.2,
                "note": "ratio = C++ / Python; the goal is Python at most 20 % slower",
            }
        )
    )
    print(
        json.dumps(
            {
                "name": "power.required_power_10k_python",
                "median_ns": full * 1e6,
                "goal_ns": None,
                "note": "urbanflight.required_power(trajectory), including the fixture's numpy sample(t)",
            }
        )
    )


if __name__ == "__main__":
    main()

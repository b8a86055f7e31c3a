"""Side-by-side planner benchmark against ruckig (time-optimal, jerk-limited), same run.

    .venv/bin/pip install ruckig
    .venv/bin/python benchmarks/bench_planner_ruckig.py [path/to/bench_planner]

Prints JSON lines on stdout (name, median_ns, goal_ns or goal_ratio, peer, peer_ns, ratio)
for benchmarks/run.py, and a readable summary on stderr: ruckig's solve time (1-DoF and 3-DoF, from Python), the 50 m rest-to-rest
durations (ruckig vs ours vs the paper's single quintic) and their ratio, the
Python overhead of urbanflight.plan() against the C++ median (when the C++
benchmark binary is given or found in build/bench), and sampling cost.
"""
import json
import os
import subprocess
import sys

import numpy as np

import urbanflight as uf
from timing import log, median_time, row


def ruckig_case(dofs, target):
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    otg = Ruckig(dofs)
    inp = InputParameter(dofs)
    inp.current_position = [0.0] * dofs
    inp.current_velocity = [0.0] * dofs
    inp.current_acceleration = [0.0] * dofs
    inp.target_position = target
    inp.target_velocity = [0.0] * dofs
    inp.target_acceleration = [0.0] * dofs
    inp.max_velocity = [10.0] * dofs
    inp.max_acceleration = [5.0] * dofs
    inp.max_jerk = [20.0] * dofs
    traj = Trajectory(dofs)
    res = otg.calculate(inp, traj)
    assert res in (Result.Working, Result.Finished), res
    solve_s = median_time(lambda: otg.calculate(inp, traj), repeats=2001, inner=5)
    return traj.duration, solve_s


def main():
    out = {}
    try:
        import ruckig  # noqa: F401

        have_ruckig = True
    except ImportError:
        have_ruckig = False
        log("ruckig not installed (.venv/bin/pip install ruckig): ruckig columns skipped")

    # Our planner on the 50 m move with equivalent limits (generous vehicle, kinematic caps).
    limits = {"max_thrust_mps2": 40.0, "max_tilt_rad": np.radians(80.0), "max_body_rate_radps": 20.0,
              "max_speed_mps": 10.0, "max_accel_mps2": 5.0, "max_jerk_mps3": 20.0}
    ours = uf.plan([[0, 0, 10], [50, 0, 10]], limits=limits).duration
    quintic = uf.plan([[0, 0, 10], [50, 0, 10]], limits=limits, options={"use_scurve": False}).duration
    out["move50_ours_s"] = ours
    out["move50_quintic_s"] = quintic
    if have_ruckig:
        dur1, solve1 = ruckig_case(1, [50.0])
        dur3, solve3 = ruckig_case(3, [30.0, -20.0, 5.0])
        out.update(move50_ruckig_s=dur1, ruckig_1dof_us=solve1 * 1e6, ruckig_3dof_us=solve3 * 1e6)
        log(f"ruckig 1-DoF solve (Python): {solve1 * 1e6:.2f} us, 3-DoF: {solve3 * 1e6:.2f} us")
        log(f"50 m rest-to-rest v10 a5 j20: ruckig {dur1:.4f} s, ours {ours:.4f} s "
              f"(ratio {ours / dur1:.4f}), single quintic {quintic:.4f} s (ratio {quintic / dur1:.4f})")
    else:
        log(f"50 m rest-to-rest v10 a5 j20: ours {ours:.4f} s, single quintic {quintic:.4f} s")

    # Python overhead of plan() on the 10-waypoint route of the C++ benchmark.
    route = np.array([[0, 0, 20], [60, 0, 20], [60, 45, 20], [120, 45, 25], [120, 110, 25],
                      [70, 140, 25], [20, 140, 30], [20, 90, 30], [-30, 90, 30], [-30, 20, 20]], float)
    d = uf.DisturbanceEstimate()
    d.drag_accel_mps2 = [0.4, -0.2, 0.0]
    d.air_angular_velocity_radps = [0.1, 0.0, 0.3]
    lim = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000(9.5))
    start = uf.StartState()
    start.position_m = route[0]
    start.yaw_rad = 0.0
    py_route = median_time(lambda: uf.plan(route, limits=lim, start=start, disturbance=d), repeats=301)
    out["route10_python_us"] = py_route * 1e6
    traj = uf.plan(route, limits=lim, start=start, disturbance=d)
    t = np.linspace(0, traj.duration, 10000)
    out["sample10k_python_us"] = median_time(lambda: traj.sample(t), repeats=51) * 1e6
    log(f"10-waypoint route from Python: median {py_route * 1e6:.1f} us; "
          f"sampling 10 000 points from Python: {out['sample10k_python_us']:.0f} us")

    exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join("build", "bench", "benchmarks", "bench_planner")
    if os.path.exists(exe):
        lines = subprocess.run([exe], check=True, capture_output=True, text=True).stdout.splitlines()
        rows = {r["name"]: r for r in (json.loads(x) for x in lines if x.startswith("{"))}
        cpp = {"straight_us": rows["planner.straight_segment_20m"]["median_ns"] / 1e3,
               "route10_us": rows["planner.route10_from_scratch"]["median_ns"] / 1e3,
               "sample10k_us": rows["planner.sample_10k_points"]["median_ns"] / 1e3}
        out["cpp"] = cpp
        log(f"C++ (same run): straight segment {cpp['straight_us']:.2f} us, route {cpp['route10_us']:.1f} us, "
            f"sampling 10k {cpp['sample10k_us']:.0f} us")
        log(f"Python overhead of plan() on the route: {py_route * 1e6 - cpp['route10_us']:.1f} us")
        row("planner.python_overhead_route10", (py_route * 1e6 - cpp["route10_us"]) * 1e3,
            "urbanflight.plan() from Python minus the C++ median, same run", goal_ns=5000.0)
        if have_ruckig:
            log(f"straight segment vs ruckig 1-DoF: {cpp['straight_us'] / out['ruckig_1dof_us']:.1f}x")
            for dofs in (1, 3):
                peer_us = out[f"ruckig_{dofs}dof_us"]
                row(f"planner.straight_segment_vs_ruckig_{dofs}dof", cpp["straight_us"] * 1e3,
                    "ours: C++ straight segment with checks; ruckig: calculate() from Python",
                    goal_ns=1000.0, peer=f"ruckig {dofs}-DoF (Python)", peer_ns=peer_us * 1e3,
                    ratio=peer_us / cpp["straight_us"])
    else:
        log(f"(C++ benchmark binary not found at {exe}; build with -DURBANFLIGHT_BUILD_BENCHMARKS=ON)")
    if have_ruckig:
        row("planner.move50_duration_vs_ruckig", ours * 1e9,
            f"50 m rest to rest v10 a5 j20; value is our duration, ratio = ruckig / ours "
            f"(single quintic {quintic:.4f} s)",
            peer="ruckig (time-optimal)", peer_ns=out["move50_ruckig_s"] * 1e9,
            ratio=out["move50_ruckig_s"] / ours, goal_ratio=1.0 / 1.15)
    row("planner.sample_10k_python", out["sample10k_python_us"] * 1e3, "traj.sample(t) from Python, 10 000 times")
    log(json.dumps(out))


if __name__ == "__main__":
    main()

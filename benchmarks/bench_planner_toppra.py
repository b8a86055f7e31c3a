"""Side-by-side route benchmark against TOPP-RA (time-optimal path parameterisation), same run.

    .venv/bin/pip install toppra
    .venv/bin/python benchmarks/bench_planner_toppra.py

TOPP-RA solves a different problem from ours: it times a *given* geometric path
under per-axis velocity and acceleration bounds (no jerk, no thrust cone, no
attitude), while urbanflight.plan() builds the path (straight legs and coordinated
turns) and its timing together. Two comparisons on the 10-waypoint route of the
C++ route benchmark, both called from Python:

1. Planning cost: TOPP-RA on its usual input (a cubic spline through the same
   waypoints, velocity |v_i| <= 10 m/s, acceleration |a_i| <= 5 m/s^2 per axis,
   201 grid points) against urbanflight.plan() with speed cap 10 m/s, acceleration
   and turn acceleration 5 m/s^2 (tilt atan(5/g)) and jerk 20 m/s^3.
2. Optimality of our timing: TOPP-RA re-times *our* path (our positions as a
   spline in our own time) under the same per-axis bounds. Our trajectory is
   feasible for those bounds (speed norm <= 10, acceleration norm <= 5), so the
   TOPP-RA duration is a lower bound on ours without the jerk limit; the ratio says
   how much time the jerk limit and the coordinated-turn shape cost.

Prints JSON lines (name, median_ns, peer, peer_ns, ratio, note) for benchmarks/run.py
and a readable summary on stderr. No goal is set by the issues for these rows.
"""

from __future__ import annotations

import math
from importlib.metadata import version

import numpy as np
from timing import log, median_time, row

import urbanflight as uf

ROUTE = np.array(
    [
        [0, 0, 20],
        [60, 0, 20],
        [60, 45, 20],
        [120, 45, 25],
        [120, 110, 25],
        [70, 140, 25],
        [20, 140, 30],
        [20, 90, 30],
        [-30, 90, 30],
        [-30, 20, 20],
    ],
    float,
)
V_MAX = 10.0
A_MAX = 5.0
J_MAX = 20.0


def toppra_time(path, gridpoints=None):
    import toppra as ta
    import toppra.algorithm as algo
    from toppra import constraint

    vel = constraint.JointVelocityConstraint(np.array([[-V_MAX, V_MAX]] * 3))
    acc = constraint.JointAccelerationConstraint(np.array([[-A_MAX, A_MAX]] * 3))
    ta.setup_logging("WARNING")

    def solve():
        inst = algo.TOPPRA([vel, acc], path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
        return inst.compute_trajectory()

    return solve


def main():
    try:
        import toppra as ta
    except ImportError:
        log("toppra not installed (.venv/bin/pip install toppra): TOPP-RA rows skipped")
        return

    limits = {
        "max_thrust_mps2": 40.0,
        "max_tilt_rad": math.atan(A_MAX / 9.80665),
        "max_body_rate_radps": 20.0,
        "max_roll_accel_radps2": 60.0,
        "max_speed_mps": V_MAX,
        "max_accel_mps2": A_MAX,
        "max_jerk_mps3": J_MAX,
    }
    start = uf.StartState()
    start.position_m = ROUTE[0]
    ours = uf.plan(ROUTE, limits=limits, start=start)
    ours_s = median_time(lambda: uf.plan(ROUTE, limits=limits, start=start), repeats=301)

    # 1. TOPP-RA on a cubic spline through the waypoints (its usual input).
    spline = ta.SplineInterpolator(np.linspace(0.0, 1.0, len(ROUTE)), ROUTE)
    # A 201-point grid: its duration is within 0.3 % of TOPP-RA's default proposed
    # grid (about 8000 points here, 25x slower), the fair setting for a speed race.
    solve = toppra_time(spline, gridpoints=np.linspace(0.0, 1.0, 201))
    traj_spline = solve()
    peer_s = median_time(solve, repeats=21)
    log(
        f"toppra {version('toppra')}: spline through the 10 waypoints, duration {traj_spline.duration:.2f} s, "
        f"solve {peer_s * 1e3:.1f} ms; urbanflight.plan() duration {ours.duration:.2f} s, "
        f"{ours_s * 1e6:.1f} us: {peer_s / ours_s:.0f}x less time"
    )
    row(
        "planner.route10_vs_toppra",
        ours_s * 1e9,
        f"urbanflight.plan() from Python vs TOPP-RA on a spline through the same waypoints "
        f"(v {V_MAX:g}, a {A_MAX:g} per axis, 201 grid points); durations: ours {ours.duration:.2f} s, "
        f"TOPP-RA {traj_spline.duration:.2f} s (no jerk limit)",
        peer=f"TOPP-RA {version('toppra')} (Python)",
        peer_ns=peer_s * 1e9,
        ratio=peer_s / ours_s,
    )

    # 2. TOPP-RA re-times our own path: how far our timing is from time-optimal on it.
    # The path is parameterised by arc length (our trajectory starts and ends at rest,
    # where a time parameter has zero path speed and TOPP-RA cannot start).
    t = np.linspace(0.0, ours.duration, 4001)
    s = ours.sample(t)
    assert np.max(np.linalg.norm(s["velocity"], axis=1)) <= V_MAX * (1 + 1e-6)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(s["position"], axis=0), axis=1))])
    keep = np.concatenate([[True], np.diff(arc) > 1e-9])
    ours_path = ta.SplineInterpolator(arc[keep], s["position"][keep])
    traj_ours_path = toppra_time(ours_path, gridpoints=np.linspace(0.0, arc[-1], 1001))()
    log(
        f"TOPP-RA re-timing our path (no jerk limit, per-axis bounds): {traj_ours_path.duration:.2f} s "
        f"vs ours {ours.duration:.2f} s (ratio {ours.duration / traj_ours_path.duration:.3f})"
    )
    row(
        "planner.route10_duration_vs_toppra_retime",
        ours.duration * 1e9,
        "value is our duration; peer: TOPP-RA time-optimal re-timing of our own path without jerk limit "
        "(a lower bound); ratio = TOPP-RA / ours",
        peer="TOPP-RA re-timing",
        peer_ns=traj_ours_path.duration * 1e9,
        ratio=traj_ours_path.duration / ours.duration,
    )


if __name__ == "__main__":
    main()

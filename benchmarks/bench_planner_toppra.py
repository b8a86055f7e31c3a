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
2. Optimality of our timing, over a seeded distribution (20 routes of benchmarks/routes.py,
   half street grids, half random turns, seed 5): TOPP-RA re-times *our* path (our positions
   as a spline in arc length) under the same *norm* limits, |v| <= 10 m/s exactly (the path
   speed, |p'(s)| = 1) and |a| <= 5 m/s^2 as a circumscribed polytope of 64 directions (a
   relaxation of the ball: n . a <= 5 for each unit n). Our trajectory meets both norms, so
   the TOPP-RA duration is a lower bound on ours without the jerk limit; the ratio (ours /
   TOPP-RA, median and p99 over the routes) says how much time the jerk (and snap) limit and
   the coordinated-turn shape cost.

Prints JSON lines (name, median_ns, peer, peer_ns, ratio, note) for benchmarks/run.py
and a readable summary on stderr. No goal is set by the issues for these rows.
"""

from __future__ import annotations

import json
import math
from importlib.metadata import version

import numpy as np
from routes import route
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


def fibonacci_directions(k):
    """k unit vectors spread evenly over the sphere (Fibonacci lattice)."""
    i = np.arange(k) + 0.5
    polar, azimuth = np.arccos(1.0 - 2.0 * i / k), np.pi * (1.0 + 5.0**0.5) * i
    return np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)], axis=1)


def norm_constraint(directions=64):
    """TOPP-RA constraint for |qd| <= V_MAX (qd . qd, exact) and |qdd| <= A_MAX (n . qdd <= A_MAX
    over `directions` unit vectors n: a circumscribed polytope, so a relaxation of the ball)."""
    from toppra import constraint

    n = fibonacci_directions(directions)
    f = np.eye(directions + 1)
    g = np.concatenate([np.full(directions, A_MAX), [V_MAX * V_MAX]])
    return constraint.SecondOrderConstraint(
        lambda _q, qd, qdd: np.concatenate([n @ qdd, [qd @ qd]]), lambda _q: f, lambda _q: g, dof=3
    )


def retime_ratio(traj, cnst):
    """(ours, TOPP-RA) durations: TOPP-RA re-timing our own path under cnst. The path is
    parameterised by arc length (our trajectory starts and ends at rest, where a time
    parameter has zero path speed and TOPP-RA cannot start)."""
    import toppra as ta
    import toppra.algorithm as algo

    t = np.linspace(0.0, traj.duration, 4001)
    s = traj.sample(t)
    assert np.max(np.linalg.norm(s["velocity"], axis=1)) <= V_MAX * (1 + 1e-6)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(s["position"], axis=0), axis=1))])
    keep = np.concatenate([[True], np.diff(arc) > 1e-9])
    path = ta.SplineInterpolator(arc[keep], s["position"][keep])
    inst = algo.TOPPRA(
        [cnst], path, gridpoints=np.linspace(0.0, arc[-1], 1001), parametrizer="ParametrizeConstAccel"
    )
    out = inst.compute_trajectory()
    return traj.duration, (out.duration if out is not None else float("nan"))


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

    # 2. TOPP-RA re-times our own paths under the same norm limits: how far our timing is
    # from time-optimal on them, over a seeded distribution of routes.
    cnst = norm_constraint()
    rng = np.random.default_rng(5)
    ratios, moving, durations, failed = [], [], [], 0
    for i in range(20):
        try:
            traj = uf.plan(route(rng, i), limits=limits)
        except uf.InfeasibleError:
            failed += 1
            continue
        d_ours, d_toppra = retime_ratio(traj, cnst)
        if not np.isfinite(d_toppra):
            failed += 1
            continue
        ratios.append(d_ours / d_toppra)
        # The yaw in place at stops takes time on a path of zero length (TOPP-RA has none).
        hover = sum(g["t1"] - g["t0"] for g in traj.segments if g["kind"] == "hover_yaw")
        moving.append((d_ours - hover) / d_toppra)
        durations.append(d_ours)
    med, p99 = float(np.percentile(ratios, 50)), float(np.percentile(ratios, 99))
    log(
        f"TOPP-RA re-timing our paths (norm limits, no jerk limit), {len(ratios)} routes: ours / TOPP-RA "
        f"median {med:.3f}, p99 {p99:.3f}, min {min(ratios):.3f}"
    )
    print(
        json.dumps(
            {
                "name": "planner.route10_duration_vs_toppra_retime",
                "median": med,
                "p99": p99,
                "unit": "x",
                "note": f"flight time ours / TOPP-RA's time-optimal re-timing of our own path under the same norm limits "
                f"(|v| <= {V_MAX:g}, |a| <= {A_MAX:g} as a 64-direction circumscribed polytope; no jerk limit: a "
                f"lower bound, so >= 1), {len(ratios)} seeded 10-waypoint routes (half street grids, half random "
                f"turns, benchmarks/routes.py seed 5; {failed} skipped); min {min(ratios):.3f}; mean flight "
                f"{np.mean(durations):.1f} s; ours includes the yaw in place at stops (a path of zero length); "
                f"without it: median {np.percentile(moving, 50):.3f}, p99 {np.percentile(moving, 99):.3f}",
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()

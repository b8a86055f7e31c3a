"""The urban mission end to end, and closed-loop tracking side by side with RotorPy.

1. mission.default_wall: the default mission (A*, planning, 1 kHz closed loop with
   replanning every 5 s, power, summary; no plotting, no file output). Goal: median
   wall time at most 1/100 of its simulated duration.
2. mission.quadrotor_tracking_vs_rotorpy: the same planned trajectory (our planner,
   Crazyflie limits) and the same constant wind flown in closed loop by ours
   (urbanflight.vehicles.quadrotor() = RotorPy's Crazyflie, 1 kHz, adaptive controller
   + estimator) and by RotorPy 3.0's Environment with its SE3 controller. Three rows:
   each tool at its own default rate (ours 1 kHz, RotorPy 100 Hz; goal ratio >= 100),
   and both at the same rate, 100 Hz and 1 kHz (RotorPy's Environment takes any
   sim_rate; its controller runs every step). Wall time per simulated second (median
   and max over the runs) with the RMS tracking error of each run beside it.
3. mission.quadrotor_tracking_rms_*: the RMS position error of the same runs as a row of its
   own (metres; the runs are deterministic), ratio = RotorPy's / ours, goal ratio >= 1.25
   (ours at most 0.8x RotorPy's SE3, issue 15), at the same rate (100 Hz, 1 kHz) and at each
   tool's default rate (ours 1 kHz, RotorPy 100 Hz).
Prints JSON lines for benchmarks/run.py.
"""

from __future__ import annotations

import json

import numpy as np
from timing import wall_times

import urbanflight as uf
from urbanflight import _core, mission

WIND = np.array([2.0, 1.0, 0.0])
# Tracking goal against RotorPy's SE3 controller (issue 15): our RMS error at most 0.8x its.
TRACKING_GOAL_RATIO = 1.0 / 0.8


def bench_default_mission():
    holder = {}

    def run():
        holder["r"] = mission.run_mission()

    walls = wall_times(run, 5)
    sim_s = holder["r"].summary["mission_time_s"]
    print(
        json.dumps(
            {
                "name": "mission.default_wall",
                "median_ns": float(np.median(walls)) * 1e9,
                "p99_ns": float(np.max(walls)) * 1e9,
                "goal_ns": sim_s * 1e9 / 100.0,
                "note": f"default mission end to end without plotting: {sim_s:.1f} s simulated at 1 kHz, "
                f"{holder['r'].summary['replans']} replans; goal = simulated duration / 100; p99 = max of 5 runs",
            }
        )
    )


def quadrotor_trajectory():
    vehicle = uf.vehicles.quadrotor()
    limits = uf.PlannerLimits.from_vehicle(vehicle)
    limits.max_speed_mps = 2.0
    limits.max_tilt_rad = np.radians(25.0)
    limits.max_thrust_mps2 *= 0.8
    w = [[0.0, 0.0, 1.0], [3.0, 0.0, 1.0], [3.0, 3.0, 1.5], [0.0, 3.0, 1.0], [0.0, 0.5, 1.0]]
    return vehicle, uf.plan(w, limits=limits)


def ours_per_simulated_second(vehicle, traj, rate=1000.0, repeats=7):
    log_every = max(1, int(round(rate / 100.0)))
    loop = _core.mission.ClosedLoop(
        vehicle, uf.wind.Constant(WIND), "adaptive", 1.0, 0, 1.0 / rate, log_every, traj.duration + 2.0
    )

    def run():
        loop.reset(traj.sample(0.0).position[0], np.zeros(3), 0.0)
        loop.set_reference(traj._core, 0.0)
        loop.run_until(traj.duration)

    walls = wall_times(run, repeats)
    run()
    err = np.linalg.norm(loop.log()["position"] - loop.log()["reference_position"], axis=1)
    return walls / traj.duration, rms(err)


def rms(err):
    """RMS of a tracking-error series; a diverged run (NaN) reports inf, never NaN."""
    v = float(np.sqrt(np.mean(np.asarray(err) ** 2)))
    return v if np.isfinite(v) else float("inf")


def rotorpy_per_simulated_second(traj, rate=100.0, repeats=3):
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import ConstantWind

    t_grid = np.arange(0.0, traj.duration + 1.0 / rate, 1.0 / rate)
    s = traj.sample(t_grid)
    snap = np.gradient(s.jerk, t_grid, axis=0)
    yaw = np.unwrap(s.euler[:, 2])
    yaw_dot = np.gradient(yaw, t_grid)

    class Tabulated:
        """Our planned trajectory, pre-sampled at the sim rate (no Python planning per step)."""

        def update(self, t):
            k = min(int(round(t * rate)), len(t_grid) - 1)
            return {
                "x": s.position[k],
                "x_dot": s.velocity[k],
                "x_ddot": s.acceleration[k],
                "x_dddot": s.jerk[k],
                "x_ddddot": snap[k],
                "yaw": yaw[k],
                "yaw_dot": yaw_dot[k],
                "yaw_ddot": 0.0,
            }

    x0 = {
        "x": s.position[0].copy(),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": WIND.copy(),
        "rotor_speeds": np.full(4, 1788.53),
    }
    out = {}

    def run():
        env = Environment(
            vehicle=Multirotor(quad_params, initial_state={k: v.copy() for k, v in x0.items()}),
            controller=SE3Control(quad_params),
            trajectory=Tabulated(),
            wind_profile=ConstantWind(*WIND),
            sim_rate=rate,
        )
        out["r"] = env.run(
            t_final=traj.duration,
            use_mocap=False,
            terminate=False,
            plot=False,
            animate_bool=False,
            verbose=False,
        )

    walls = wall_times(run, repeats)
    r = out["r"]
    err = np.linalg.norm(r["state"]["x"] - r["flat"]["x"], axis=1)
    return walls / traj.duration, rms(err)


def main():
    bench_default_mission()
    vehicle, traj = quadrotor_trajectory()
    ours = {rate: ours_per_simulated_second(vehicle, traj, rate) for rate in (1000.0, 100.0)}
    try:
        peer = {
            rate: rotorpy_per_simulated_second(traj, rate, repeats=3 if rate == 100.0 else 2)
            for rate in (100.0, 1000.0)
        }
    except ImportError as exc:  # optional benchmark dependency
        print(
            json.dumps(
                {"name": "mission.quadrotor_tracking_vs_rotorpy", "skipped": f"peer not available: {exc}"}
            )
        )
        return
    cases = [
        ("default_rates", 1000.0, 100.0, 100.0),
        ("same_rate_100hz", 100.0, 100.0, None),
        ("same_rate_1khz", 1000.0, 1000.0, None),
    ]
    for tag, ours_rate, peer_rate, goal_ratio in cases:
        (w, e), (pw, pe) = ours[ours_rate], peer[peer_rate]
        print(
            json.dumps(
                {
                    "name": f"mission.quadrotor_tracking_{tag}_wall_per_simulated_second",
                    "median_ns": float(np.median(w)) * 1e9,
                    "p99_ns": float(np.max(w)) * 1e9,
                    "goal_ns": None,
                    "peer": f"RotorPy 3.0 Environment.run, SE3Control, {peer_rate:.0f} Hz (RMS {pe:.3f} m)",
                    "peer_ns": float(np.median(pw)) * 1e9,
                    "peer_p99_ns": float(np.max(pw)) * 1e9,
                    "ratio": float(np.median(pw) / np.median(w)),
                    "goal_ratio": goal_ratio,
                    "note": f"same planned Crazyflie trajectory ({traj.duration:.1f} s) and constant wind {WIND.tolist()} m/s; "
                    f"ours {ours_rate:.0f} Hz adaptive + estimator, RMS tracking error {e:.3f} m; RotorPy "
                    f"{peer_rate:.0f} Hz SE3, RMS {pe:.3f} m; p99 column = max of the {len(w)} / {len(pw)} runs; "
                    "ratio = RotorPy / ours",
                }
            )
        )
    for tag, ours_rate, peer_rate, _ in cases:
        e, pe = ours[ours_rate][1], peer[peer_rate][1]
        print(
            json.dumps(
                {
                    "name": f"mission.quadrotor_tracking_rms_{tag}",
                    "median": e,
                    "p99": None,
                    "unit": "m",
                    "peer": f"RotorPy 3.0 SE3Control, {peer_rate:.0f} Hz, RMS",
                    "peer_median": pe,
                    "ratio": pe / e if e > 0.0 else 0.0,
                    "goal_ratio": TRACKING_GOAL_RATIO,
                    "note": f"RMS position error on the planned Crazyflie trajectory ({traj.duration:.1f} s) in "
                    f"constant wind {WIND.tolist()} m/s: ours {ours_rate:.0f} Hz adaptive + estimator {e:.3f} m, "
                    f"RotorPy {peer_rate:.0f} Hz SE3 {pe:.3f} m; goal: ours <= 0.8 x RotorPy's (ratio >= 1.25)",
                }
            )
        )


if __name__ == "__main__":
    main()

"""The urban mission end to end, and closed-loop tracking side by side with RotorPy.

1. mission.default_wall: the default mission (A*, planning, 1 kHz closed loop with
   replanning every 5 s, power, summary; no plotting, no file output). Goal: median
   wall time at most 1/100 of its simulated duration.
2. mission.quadrotor_tracking_vs_rotorpy: the same planned trajectory (our planner,
   Crazyflie limits) and the same constant wind flown in closed loop by ours
   (urbanflight.vehicles.quadrotor() = RotorPy's Crazyflie, 1 kHz, adaptive controller
   + estimator) and by RotorPy 3.0's Environment with its SE3 controller at its
   default 100 Hz. Wall time per simulated second; goal ratio >= 100.
Prints JSON lines for benchmarks/run.py.
"""
import json

import numpy as np

import urbanflight as uf
from urbanflight import _core, mission
from timing import median_time

WIND = np.array([2.0, 1.0, 0.0])


def bench_default_mission():
    holder = {}

    def run():
        holder["r"] = mission.run_mission()

    wall = median_time(run, repeats=5)
    sim_s = holder["r"].summary["mission_time_s"]
    print(json.dumps({
        "name": "mission.default_wall", "median_ns": wall * 1e9, "goal_ns": sim_s * 1e9 / 100.0,
        "note": f"default mission end to end without plotting: {sim_s:.1f} s simulated at 1 kHz, "
                f"{holder['r'].summary['replans']} replans; goal = simulated duration / 100",
    }))


def quadrotor_trajectory():
    vehicle = uf.vehicles.quadrotor()
    limits = uf.PlannerLimits.from_vehicle(vehicle)
    limits.max_speed_mps = 2.0
    limits.max_tilt_rad = np.radians(25.0)
    limits.max_thrust_mps2 *= 0.8
    w = [[0.0, 0.0, 1.0], [3.0, 0.0, 1.0], [3.0, 3.0, 1.5], [0.0, 3.0, 1.0], [0.0, 0.5, 1.0]]
    return vehicle, uf.plan(w, limits=limits)


def ours_per_simulated_second(vehicle, traj):
    loop = _core.mission.ClosedLoop(vehicle, uf.wind.Constant(WIND), "adaptive", 1.0, 0, 0.001, 10,
                                    traj.duration + 2.0)

    def run():
        loop.reset(traj.sample(0.0).position[0], np.zeros(3), 0.0)
        loop.set_reference(traj._core, 0.0)
        loop.run_until(traj.duration)

    wall = median_time(run, repeats=7)
    run()
    err = np.linalg.norm(loop.log()["position"] - loop.log()["reference_position"], axis=1)
    return wall / traj.duration, float(np.sqrt(np.mean(err ** 2)))


def rotorpy_per_simulated_second(traj):
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import ConstantWind

    rate = 100.0
    t_grid = np.arange(0.0, traj.duration + 1.0 / rate, 1.0 / rate)
    s = traj.sample(t_grid)
    snap = np.gradient(s.jerk, t_grid, axis=0)
    yaw = np.unwrap(s.euler[:, 2])
    yaw_dot = np.gradient(yaw, t_grid)

    class Tabulated:
        """Our planned trajectory, pre-sampled at the sim rate (no Python planning per step)."""

        def update(self, t):
            k = min(int(round(t * rate)), len(t_grid) - 1)
            return {"x": s.position[k], "x_dot": s.velocity[k], "x_ddot": s.acceleration[k],
                    "x_dddot": s.jerk[k], "x_ddddot": snap[k], "yaw": yaw[k], "yaw_dot": yaw_dot[k],
                    "yaw_ddot": 0.0}

    x0 = {"x": s.position[0].copy(), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3),
          "wind": WIND.copy(), "rotor_speeds": np.full(4, 1788.53)}
    out = {}

    def run():
        env = Environment(vehicle=Multirotor(quad_params, initial_state={k: v.copy() for k, v in x0.items()}),
                          controller=SE3Control(quad_params), trajectory=Tabulated(),
                          wind_profile=ConstantWind(*WIND), sim_rate=rate)
        out["r"] = env.run(t_final=traj.duration, use_mocap=False, terminate=False, plot=False, animate_bool=False,
                           verbose=False)

    wall = median_time(run, repeats=3)
    r = out["r"]
    err = np.linalg.norm(r["state"]["x"] - r["flat"]["x"], axis=1)
    return wall / traj.duration, float(np.sqrt(np.mean(err ** 2)))


def main():
    bench_default_mission()
    vehicle, traj = quadrotor_trajectory()
    ours, ours_rms = ours_per_simulated_second(vehicle, traj)
    try:
        peer, peer_rms = rotorpy_per_simulated_second(traj)
    except ImportError as exc:  # optional benchmark dependency
        print(json.dumps({"name": "mission.quadrotor_tracking_vs_rotorpy", "skipped": str(exc)}))
        return
    print(json.dumps({
        "name": "mission.quadrotor_tracking_wall_per_simulated_second",
        "median_ns": ours * 1e9, "goal_ns": None,
        "peer": "RotorPy 3.0 Environment.run, SE3Control, 100 Hz", "peer_ns": peer * 1e9,
        "ratio": peer / ours, "goal_ratio": 100.0,
        "note": f"same planned Crazyflie trajectory ({traj.duration:.1f} s) and constant wind {WIND.tolist()} m/s; "
                f"ours 1 kHz adaptive + estimator (RMS {ours_rms:.3f} m), RotorPy 100 Hz SE3 (RMS {peer_rms:.3f} m); "
                "ratio = RotorPy / ours",
    }))


if __name__ == "__main__":
    main()

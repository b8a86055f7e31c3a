"""Simulation speed side by side with RotorPy (installed from PyPI), in one run.

Both simulate one second of hover-thrust flight of their quadrotor: RotorPy's
Multirotor.step at its usual 100 Hz, ours at 1 kHz (ten times more steps).
Prints JSON lines for benchmarks/run.py.
"""
import json

import numpy as np

import urbanflight as uf
from timing import median_time


def ours_per_simulated_second():
    sim = uf.Multirotor(uf.vehicles.quadrotor(), wind=uf.wind.Constant([1.0, 0.0, 0.0]), dt_s=0.001)
    hover = np.array(sim.hover_thrust_n)

    def run():
        sim.reset([0.0, 0.0, 1.0])
        sim.step(hover, steps=1000)

    return median_time(run)


def rotorpy_per_simulated_second():
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    vehicle = Multirotor(quad_params)
    hover_speed = np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    control = {"cmd_motor_speeds": np.full(4, hover_speed)}

    def initial():
        return {
            "x": np.array([0.0, 0.0, 1.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
            "w": np.zeros(3), "wind": np.array([1.0, 0.0, 0.0]), "rotor_speeds": np.full(4, hover_speed),
        }

    def run():
        state = initial()
        for _ in range(100):
            state = vehicle.step(state, control, 0.01)

    return median_time(run)


def main():
    ours = ours_per_simulated_second()
    try:
        peer = rotorpy_per_simulated_second()
    except ImportError as exc:  # optional benchmark dependency
        print(json.dumps({"name": "dynamics.python_sim_second_vs_rotorpy", "skipped": str(exc)}))
        return
    print(json.dumps({
        "name": "dynamics.python_wall_per_simulated_second_quadrotor",
        "median_ns": ours * 1e9, "goal_ns": None,
        "peer": "RotorPy 3.0 Multirotor.step at 100 Hz", "peer_ns": peer * 1e9,
        "ratio": peer / ours,
        "note": "ours at 1 kHz (1000 steps), RotorPy at 100 Hz (100 steps); ratio = RotorPy / ours",
    }))
    print(json.dumps({
        "name": "dynamics.rotorpy_step_100hz", "median_ns": peer * 1e9 / 100, "goal_ns": None,
        "note": "RotorPy wall time per 100 Hz step (REFERENCE_DATA quotes ~1.6 ms)",
    }))


if __name__ == "__main__":
    main()

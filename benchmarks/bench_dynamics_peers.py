"""Simulation speed side by side with RotorPy (installed from PyPI), in one run.

Both simulate one second of open-loop hover-thrust flight of their quadrotor (the same
Crazyflie parameters) in a 1 m/s constant wind: ours with Multirotor.step(steps=n), RotorPy
with Multirotor.step in a Python loop. Rows: each tool at its usual rate (ours 1 kHz,
RotorPy 100 Hz) and both at the same rate (100 Hz and 1 kHz; RotorPy's step takes any dt).
Open loop there is no tracking error; beside each speed figure the row gives the drift
from the start point after the simulated second (both should agree at the same rate).
Median and p99 over 21 runs (7 for RotorPy at 1 kHz). Prints JSON lines for benchmarks/run.py.
"""

from __future__ import annotations

import json

import numpy as np
from timing import wall_times

import urbanflight as uf


def ours(rate):
    n = int(round(rate))
    sim = uf.Multirotor(uf.vehicles.quadrotor(), wind=uf.wind.Constant([1.0, 0.0, 0.0]), dt_s=1.0 / rate)
    hover = np.array(sim.hover_thrust_n)

    def run():
        sim.reset([0.0, 0.0, 1.0])
        sim.step(hover, steps=n)

    walls = wall_times(run, 21)
    run()
    drift = float(np.linalg.norm(np.asarray(sim.state.position) - [0.0, 0.0, 1.0]))
    return walls, drift


def rotorpy(rate):
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    n = int(round(rate))
    vehicle = Multirotor(quad_params)
    hover_speed = np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    control = {"cmd_motor_speeds": np.full(4, hover_speed)}
    out = {}

    def run():
        state = {
            "x": np.array([0.0, 0.0, 1.0]),
            "v": np.zeros(3),
            "q": np.array([0.0, 0.0, 0.0, 1.0]),
            "w": np.zeros(3),
            "wind": np.array([1.0, 0.0, 0.0]),
            "rotor_speeds": np.full(4, hover_speed),
        }
        for _ in range(n):
            state = vehicle.step(state, control, 1.0 / rate)
        out["x"] = state["x"]

    walls = wall_times(run, 21 if rate <= 100 else 7)
    return walls, float(np.linalg.norm(out["x"] - [0.0, 0.0, 1.0]))


def main():
    mine = {rate: ours(rate) for rate in (1000.0, 100.0)}
    try:
        peer = {rate: rotorpy(rate) for rate in (100.0, 1000.0)}
    except ImportError as exc:  # optional benchmark dependency
        print(
            json.dumps(
                {"name": "dynamics.python_sim_second_vs_rotorpy", "skipped": f"peer not available: {exc}"}
            )
        )
        return
    p99 = lambda v: float(np.percentile(v, 99))
    for tag, r_ours, r_peer in (
        ("default_rates", 1000.0, 100.0),
        ("same_rate_100hz", 100.0, 100.0),
        ("same_rate_1khz", 1000.0, 1000.0),
    ):
        (w, d), (pw, pd) = mine[r_ours], peer[r_peer]
        print(
            json.dumps(
                {
                    "name": f"dynamics.python_wall_per_simulated_second_quadrotor_{tag}",
                    "median_ns": float(np.median(w)) * 1e9,
                    "p99_ns": p99(w) * 1e9,
                    "goal_ns": None,
                    "peer": f"RotorPy 3.0 Multirotor.step at {r_peer:.0f} Hz (drift {pd:.3f} m)",
                    "peer_ns": float(np.median(pw)) * 1e9,
                    "peer_p99_ns": p99(pw) * 1e9,
                    "ratio": float(np.median(pw) / np.median(w)),
                    "note": f"ours at {r_ours:.0f} Hz ({int(r_ours)} steps), RotorPy at {r_peer:.0f} Hz ({int(r_peer)} steps); "
                    f"open loop at hover thrust, drift after 1 s: ours {d:.3f} m, RotorPy {pd:.3f} m; "
                    "ratio = RotorPy / ours",
                }
            )
        )
    pw = peer[100.0][0]
    print(
        json.dumps(
            {
                "name": "dynamics.rotorpy_step_100hz",
                "median_ns": float(np.median(pw)) * 1e9 / 100,
                "p99_ns": p99(pw) * 1e9 / 100,
                "goal_ns": None,
                "note": "RotorPy wall time per 100 Hz step (REFERENCE_DATA quotes ~1.6 ms)",
            }
        )
    )


if __name__ == "__main__":
    main()

"""The foundation demo: the S1000 released at hover thrust into the default
city's urban wind with Dryden gusts, open loop (no controller yet), so the
drift shows what the wind alone does to the vehicle."""

from __future__ import annotations

import json

import numpy as np

from . import vehicles, wind
from ._atomic import OutputDir, check_out_dir
from ._core import InvalidInputError, Multirotor

START_ENU_M = (-150.0, -120.0, 25.0)  # above a street of the default city


def simulate(duration_s: float = 10.0, seed: int = 0, dt_s: float = 0.001, log_hz: float = 50.0) -> dict:
    """Fly the demo and return its time series as numpy arrays."""
    vehicle = vehicles.s1000()
    urban = wind.Urban()
    mean = urban.velocity(0.0, START_ENU_M)
    gusts = wind.Dryden(altitude_m=START_ENU_M[2], mean_wind_mps=mean, seed=seed, dt_s=dt_s)
    field = wind.Sum(urban, gusts)
    sim = Multirotor(vehicle, wind=field, dt_s=dt_s)
    sim.reset(START_ENU_M)
    hover = np.array(sim.hover_thrust_n)
    every = max(1, int(round(1.0 / (log_hz * dt_s))))
    n = int(round(duration_s / (every * dt_s)))
    log = {k: np.zeros((n + 1, 3)) for k in ("position", "velocity", "euler", "wind", "air_angular_velocity")}
    log["time"] = np.zeros(n + 1)

    def record(i: int) -> None:
        s = sim.state
        log["time"][i] = s.time
        log["position"][i] = s.position
        log["velocity"][i] = s.velocity
        log["euler"][i] = s.euler
        log["wind"][i] = sim.outputs.wind_velocity
        log["air_angular_velocity"][i] = sim.outputs.wind_angular_velocity

    sim.step(hover, steps=1)
    record(0)
    for i in range(1, n + 1):
        sim.step(hover, steps=every)
        record(i)
    return log


def plot(log: dict):
    """Figure of the drift, attitude and wind at the vehicle; returns the Figure."""
    import matplotlib as mpl

    mpl.use("Agg", force=False)
    import matplotlib.pyplot as plt

    t = log["time"]
    drift = log["position"] - log["position"][0]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for k, name in enumerate(("east", "north", "up")):
        axes[0].plot(t, drift[:, k], label=name)
    axes[0].set_ylabel("drift [m]")
    axes[0].legend()
    for k, name in enumerate(("roll", "pitch", "yaw")):
        axes[1].plot(t, np.degrees(log["euler"][:, k]), label=name)
    axes[1].set_ylabel("attitude [deg]")
    axes[1].legend()
    axes[2].plot(t, np.linalg.norm(log["wind"], axis=1), label="|wind| [m/s]")
    axes[2].plot(
        t, np.linalg.norm(log["air_angular_velocity"], axis=1), label="|air angular velocity| [rad/s]"
    )
    axes[2].set_xlabel("time [s]")
    axes[2].legend()
    fig.suptitle("S1000 released at hover thrust in urban wind + Dryden gusts (open loop)")
    fig.tight_layout()
    return fig


# The longest demo flight (simulated seconds; docs/limits.md).
MAX_DEMO_DURATION_S = 3600.0


def run_demo(
    out_dir: str = "out/demo", duration_s: float = 10.0, seed: int = 0, overwrite: bool = False
) -> dict:
    """Fly the demo and write summary.json (last), drift.png and log.npz atomically into
    out_dir (urbanflight._atomic.OutputDir); returns the summary."""

    if (
        isinstance(duration_s, bool)
        or not isinstance(duration_s, (int, float))
        or not (0.0 < float(duration_s) <= MAX_DEMO_DURATION_S)
    ):
        msg = f"duration_s = {duration_s!r}: must be a number in (0, {MAX_DEMO_DURATION_S:g}] s"
        raise InvalidInputError(msg)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        msg = f"seed = {seed!r}: must be an integer in [0, 2**63)"
        raise InvalidInputError(msg)
    check_out_dir(out_dir, "demo", overwrite)
    log = simulate(duration_s=float(duration_s), seed=seed)
    drift = log["position"][-1] - log["position"][0]
    summary = {
        "duration_s": float(log["time"][-1]),
        "drift_m": float(np.linalg.norm(drift)),
        "drift_enu_m": [float(x) for x in drift],
        "max_tilt_deg": float(
            np.degrees(
                np.max(np.arccos(np.clip(np.cos(log["euler"][:, 0]) * np.cos(log["euler"][:, 1]), -1, 1)))
            )
        ),
        "max_wind_mps": float(np.max(np.linalg.norm(log["wind"], axis=1))),
        "max_air_angular_velocity_radps": float(np.max(np.linalg.norm(log["air_angular_velocity"], axis=1))),
        "seed": seed,
    }
    fig = plot(log)
    # The file's keys carry their units (as the mission's log.npz, docs/mission.md "Log columns").
    units = {
        "time": "t_s",
        "position": "position_m",
        "velocity": "velocity_mps",
        "euler": "euler_rad",
        "wind": "wind_mps",
        "air_angular_velocity": "air_angular_velocity_radps",
    }
    with OutputDir(out_dir, "demo", overwrite) as d:
        with d.writing("drift.png") as p:
            fig.savefig(p, dpi=110)
        with d.writing("log.npz") as p:
            np.savez(p, **{units.get(k, k): v for k, v in log.items()})
        with d.open("summary.json") as fh:
            json.dump(summary, fh, indent=2)
        d.commit()
    import matplotlib.pyplot as plt

    plt.close(fig)
    return summary

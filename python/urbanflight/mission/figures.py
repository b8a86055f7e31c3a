"""The paper's figures from a mission run (matplotlib, headless-safe). Each function
takes a MissionResult and returns its Figure (use it in a notebook or save it);
``all_figures`` returns them all by file stem, ``save_figures`` writes PNGs.

    trajectory_3d     Fig. 4   flown path over the city; original, inserted (P-, P+) and
                               left-out (cut corner) waypoints
    drag_force        Fig. 5   drag force estimate vs truth
    drag_torque       Fig. 6   drag torque estimate vs truth
    wind_velocity     Fig. 7   wind velocity estimate vs truth
    air_angular_velocity Fig. 8 air angular velocity estimate vs truth
    position_tracking Fig. 9   position vs reference, and the error norm
    euler_tracking    Fig. 10  roll, pitch, yaw vs command with the 45 deg limit
    total_thrust      Fig. 11  total thrust (and per rotor)
    power_energy      Fig. 12  required power of the flown reference and energy used
"""
from __future__ import annotations

import math
import os

import numpy as np

__all__ = [
    "trajectory_3d", "drag_force", "drag_torque", "wind_velocity", "air_angular_velocity",
    "position_tracking", "euler_tracking", "total_thrust", "power_energy", "all_figures",
    "save_figures", "planned_trajectory", "FIGURES",
]

_AXES = ("x (east)", "y (north)", "z (up)")
_BODY = ("x (forward)", "y (left)", "z (up)")


def _plt():
    import matplotlib

    if not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _estimate_vs_truth(result, true_key, hat_key, labels, unit, title):
    plt = _plt()
    log = result.log
    t = log["time"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, log[true_key][:, k], color="k", lw=1.0, label="truth")
        ax.plot(t, log[hat_key][:, k], color="tab:red", lw=0.9, ls="--", label="estimate")
        ax.set_ylabel(f"{labels[k]} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _flown_points(result, kinds):
    """Passed points of the given kinds, of each plan only within the time it was flown."""
    out = []
    for rec in result.plans:
        for w in rec.trajectory.waypoints:
            if w["kind"] in kinds and rec.t0_s + w["time"] <= rec.t_end_flown_s + 1e-9:
                out.append(np.asarray(w["position"], dtype=float))
    return np.array(out).reshape(-1, 3)


def _skipped_points(result):
    out = []
    for rec in result.plans:
        for w in rec.trajectory.skipped:
            # source_index 0 is the start of the line a replan joins (the vehicle was not on it),
            # not a corner a turn cut.
            if w["source_index"] > 0 and rec.t0_s + w["time"] <= rec.t_end_flown_s + 1e-9:
                out.append(np.asarray(w["position"], dtype=float))
    if not out:
        return np.zeros((0, 3))
    pts = np.unique(np.round(np.array(out), 6), axis=0)
    return pts


def trajectory_3d(result, show_buildings: bool = True):
    """Fig. 4: the 3-D trajectory over the city with original, inserted and left-out waypoints."""
    plt = _plt()
    fig = plt.figure(figsize=(9, 7.5))
    ax = fig.add_subplot(111, projection="3d")
    pos = result.log["position"]
    ref = result.log["reference_position"]
    lo = np.minimum(pos.min(axis=0), result.waypoints.min(axis=0)) - 30.0
    hi = np.maximum(pos.max(axis=0), result.waypoints.max(axis=0)) + 30.0
    if show_buildings:
        b = np.asarray(result.city.buildings).reshape(-1, 5)
        keep = ((b[:, 0] + b[:, 2] > lo[0]) & (b[:, 0] - b[:, 2] < hi[0]) &
                (b[:, 1] + b[:, 3] > lo[1]) & (b[:, 1] - b[:, 3] < hi[1]))
        b = b[keep]
        if len(b):
            ax.bar3d(b[:, 0] - b[:, 2], b[:, 1] - b[:, 3], np.zeros(len(b)), 2 * b[:, 2], 2 * b[:, 3], b[:, 4],
                     color="0.75", alpha=0.35, shade=True, edgecolor="0.55", linewidth=0.2)
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], color="tab:blue", lw=1.0, ls="--", label="reference (replanned)")
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color="k", lw=1.4, label="flown")
    w = result.waypoints
    ax.scatter(w[:, 0], w[:, 1], w[:, 2], color="tab:green", s=36, marker="o", depthshade=False,
               label="original waypoints (A*)")
    ins = _flown_points(result, ("turn_entry", "turn_exit"))
    if len(ins):
        ax.scatter(ins[:, 0], ins[:, 1], ins[:, 2], color="tab:orange", s=14, marker="^", depthshade=False,
                   label="inserted P-/P+")
    sk = _skipped_points(result)
    if len(sk):
        ax.scatter(sk[:, 0], sk[:, 1], sk[:, 2], color="tab:red", s=40, marker="x", depthshade=False,
                   label="left out (cut corners)")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(0.0, max(hi[2], 40.0))
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("up [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"Mission over the city ({result.summary['controller']}, {result.summary['replans']} replans)")
    fig.tight_layout()
    return fig


def drag_force(result):
    """Fig. 5: drag force estimate vs truth (ENU)."""
    return _estimate_vs_truth(result, "drag_force_true_n", "drag_force_hat_n", _AXES, "N",
                              "Drag force: estimate vs truth")


def drag_torque(result):
    """Fig. 6: drag torque estimate vs truth (body FLU)."""
    return _estimate_vs_truth(result, "drag_torque_true_nm", "drag_torque_hat_nm", _BODY, "N m",
                              "Drag torque: estimate vs truth")


def wind_velocity(result):
    """Fig. 7: wind velocity estimate vs truth (ENU). The estimate is weakly observable at
    low relative airspeed (ERRATA 18)."""
    return _estimate_vs_truth(result, "wind_true", "wind_hat", _AXES, "m/s",
                              "Wind velocity: estimate vs truth")


def air_angular_velocity(result):
    """Fig. 8: air angular velocity (half the curl) estimate vs truth (ENU)."""
    return _estimate_vs_truth(result, "air_angular_velocity_true", "air_angular_velocity_hat", _AXES, "rad/s",
                              "Air angular velocity: estimate vs truth")


def position_tracking(result):
    """Fig. 9: position vs the (replanned) reference, and the error norm."""
    plt = _plt()
    log = result.log
    t = log["time"]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for k in range(3):
        axes[k].plot(t, log["reference_position"][:, k], color="tab:blue", ls="--", lw=1.0, label="reference")
        axes[k].plot(t, log["position"][:, k], color="k", lw=1.0, label="flown")
        axes[k].set_ylabel(f"{_AXES[k]} [m]")
        axes[k].grid(alpha=0.3)
    err = np.linalg.norm(log["position"] - log["reference_position"], axis=1)
    axes[3].plot(t, err, color="tab:red", lw=1.0, label="|error|")
    for rec in result.plans[1:]:
        axes[3].axvline(rec.t0_s, color="0.6", lw=0.6, ls=":")
    axes[3].set_ylabel("|error| [m]")
    axes[3].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[3].set_xlabel("time [s] (dotted: replans)")
    fig.suptitle(f"Position tracking: RMS {result.summary['rms_position_error_m']:.2f} m")
    fig.tight_layout()
    return fig


def euler_tracking(result, limit_deg: float = 45.0):
    """Fig. 10: roll, pitch, yaw vs the filtered command, with the tilt limit."""
    plt = _plt()
    log = result.log
    t = log["time"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    names = ("roll", "pitch", "yaw")
    for k in range(3):
        cmd = np.degrees(log["euler_command"][:, k])
        act = np.degrees(log["euler"][:, k])
        if k == 2:
            cmd, act = np.degrees(np.unwrap(log["euler_command"][:, 2])), np.degrees(np.unwrap(log["euler"][:, 2]))
        axes[k].plot(t, cmd, color="tab:blue", ls="--", lw=1.0, label="command")
        axes[k].plot(t, act, color="k", lw=0.9, label="actual")
        if k < 2:
            for sgn in (1, -1):
                axes[k].axhline(sgn * limit_deg, color="tab:red", lw=0.8, ls=":",
                                label=f"{limit_deg:g} deg limit" if sgn > 0 else None)
        axes[k].set_ylabel(f"{names[k]} [deg]")
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Euler angle tracking")
    fig.tight_layout()
    return fig


def total_thrust(result):
    """Fig. 11: total thrust command and the rotors' thrusts."""
    plt = _plt()
    log = result.log
    t = log["time"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, log["thrust_n"], color="k", lw=1.0, label="total thrust")
    axes[0].set_ylabel("thrust [N]")
    axes[0].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    rt = log["rotor_thrust_n"]
    for i in range(rt.shape[1]):
        axes[1].plot(t, rt[:, i], lw=0.7, label=f"rotor {i + 1}")
    axes[1].set_ylabel("rotor thrust [N]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    axes[1].legend(loc="upper right", fontsize=7, ncol=4)
    fig.suptitle("Total thrust")
    fig.tight_layout()
    return fig


def power_energy(result):
    """Fig. 12: required (battery) power of the flown reference and the energy used."""
    plt = _plt()
    p = result.power
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(p["time"], p["power_w"], color="tab:purple", lw=1.0, label="required power")
    axes[0].set_ylabel("power [W]")
    axes[0].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[1].plot(p["time"], p["energy_wh"], color="k", lw=1.2, label="energy used")
    for rec in result.plans:
        e0 = float(np.interp(rec.t0_s, p["time"], p["energy_wh"]))
        axes[1].plot([rec.t0_s], [e0 + rec.energy_to_go_wh], marker=".", color="tab:orange", ls="none")
    axes[1].plot([], [], marker=".", color="tab:orange", ls="none", label="used + plan's energy to go")
    axes[1].set_ylabel("energy [Wh]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    axes[1].legend(loc="upper left")
    s = result.summary
    fig.suptitle(f"Required power and energy: {s['energy_wh']:.1f} Wh used, margin {s['battery_margin_wh']:.0f} Wh")
    fig.tight_layout()
    return fig


FIGURES = {
    "fig04_trajectory_3d": trajectory_3d,
    "fig05_drag_force": drag_force,
    "fig06_drag_torque": drag_torque,
    "fig07_wind_velocity": wind_velocity,
    "fig08_air_angular_velocity": air_angular_velocity,
    "fig09_position": position_tracking,
    "fig10_euler": euler_tracking,
    "fig11_thrust": total_thrust,
    "fig12_power_energy": power_energy,
}


def all_figures(result) -> dict:
    """Every figure, by file stem."""
    return {name: f(result) for name, f in FIGURES.items()}


def save_figures(result, out_dir, dpi: int = 110) -> list:
    """Write every figure as PNG into out_dir; returns the paths. Closes the figures."""
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, f in FIGURES.items():
        fig = f(result)
        path = os.path.join(out_dir, name + ".png")
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths


def planned_trajectory(trajectory, waypoints, city=None):
    """A planned trajectory alone (``urbanflight plan``): 3-D path with original, inserted and
    left-out waypoints, and the speed profile."""
    plt = _plt()
    t = np.linspace(0.0, trajectory.duration, 1000)
    s = trajectory.sample(t)
    fig = plt.figure(figsize=(10, 5))
    ax = fig.add_subplot(121, projection="3d")
    if city is not None and len(city):
        b = np.asarray(city.buildings).reshape(-1, 5)
        ax.bar3d(b[:, 0] - b[:, 2], b[:, 1] - b[:, 3], np.zeros(len(b)), 2 * b[:, 2], 2 * b[:, 3], b[:, 4],
                 color="0.75", alpha=0.3, edgecolor="0.55", linewidth=0.2)
    p = s.position
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="k", lw=1.2, label="planned")
    w = np.asarray(waypoints, dtype=float)
    ax.scatter(w[:, 0], w[:, 1], w[:, 2], color="tab:green", s=30, depthshade=False, label="original")
    ins = np.array([x["position"] for x in trajectory.waypoints if x["kind"] in ("turn_entry", "turn_exit")])
    if len(ins):
        ax.scatter(ins[:, 0], ins[:, 1], ins[:, 2], color="tab:orange", s=14, marker="^", depthshade=False,
                   label="inserted P-/P+")
    sk = np.array([x["position"] for x in trajectory.skipped]).reshape(-1, 3)
    if len(sk):
        ax.scatter(sk[:, 0], sk[:, 1], sk[:, 2], color="tab:red", marker="x", s=36, depthshade=False,
                   label="left out")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("up [m]")
    ax.legend(fontsize=8)
    ax2 = fig.add_subplot(122)
    ax2.plot(t, np.linalg.norm(s.velocity, axis=1), color="k", label="speed [m/s]")
    ax2.plot(t, np.degrees(np.arccos(np.clip(np.cos(s.euler[:, 0]) * np.cos(s.euler[:, 1]), -1, 1))),
             color="tab:blue", label="tilt [deg]")
    ax2.set_xlabel("time [s]")
    ax2.grid(alpha=0.3)
    ax2.legend()
    fig.suptitle(f"Planned trajectory: {trajectory.duration:.1f} s")
    fig.tight_layout()
    return fig

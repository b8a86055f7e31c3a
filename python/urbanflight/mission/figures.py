"""The paper's figures from a mission run (matplotlib, headless-safe). Each function
takes a MissionResult and returns its Figure (use it in a notebook or save it);
``all_figures`` returns them all by file stem, ``save_figures`` writes PNG, SVG or PDF.

    trajectory_3d     Fig. 4   flown path over the city; original, inserted (P-, P+) and
                               left-out (cut corner) waypoints
    trajectory_top    Fig. 4   the same from above (top view), the footprints with their holes
    drag_force        Fig. 5   drag force estimate vs truth
    drag_torque       Fig. 6   drag torque estimate vs truth
    wind_velocity     Fig. 7   wind velocity estimate vs truth
    air_angular_velocity Fig. 8 air angular velocity estimate vs truth
    position_tracking Fig. 9   position vs reference, and the error norm
    euler_tracking    Fig. 10  roll, pitch, yaw vs command with the 45 deg limit
    total_thrust      Fig. 11  total thrust, rotor thrust spread (min-max band)
    power_energy      Fig. 12  power flown (simulated thrust, airspeed) beside each plan's
                               predicted power; energy used
"""

from __future__ import annotations

import math
import os

import numpy as np

from .._core import InvalidInputError
from .flown import flown_power

__all__ = [
    "FIGURES",
    "FIGURE_FORMATS",
    "air_angular_velocity",
    "all_figures",
    "drag_force",
    "drag_torque",
    "euler_tracking",
    "planned_trajectory",
    "position_tracking",
    "power_energy",
    "save_figure",
    "save_figures",
    "total_thrust",
    "trajectory_3d",
    "trajectory_top",
    "wind_velocity",
]

_AXES = ("x (east)", "y (north)", "z (up)")
_BODY = ("x (forward)", "y (left)", "z (up)")


def _plt():
    import matplotlib as mpl

    if not os.environ.get("MPLBACKEND"):
        mpl.use("Agg", force=False)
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
    return np.unique(np.round(np.array(out), 6), axis=0)


_LIGHT = np.array([-0.4, -0.6, 0.7]) / np.linalg.norm([-0.4, -0.6, 0.7])


def _draw_buildings_3d(ax, fps, zorder=1):
    """The buildings' real footprints extruded (building_mesh), one Poly3DCollection labelled
    "buildings", shaded by each face's normal; None when there is none."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .building_mesh import extruded_triangles

    tris = extruded_triangles(fps)
    if not len(tris):
        return None
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    shade = 0.5 + 0.35 * np.abs(n @ _LIGHT)
    face = np.column_stack([shade, shade, shade + 0.03, np.full(len(tris), 0.3)]).clip(0.0, 1.0)
    coll = Poly3DCollection(tris, facecolors=face, edgecolors="none", zorder=zorder)
    coll.set_label("buildings")
    ax.add_collection3d(coll)
    return coll


def _draw_buildings_top(ax, fps, zorder=1):
    """The footprints from above: one filled path per building, holes open (courtyards), grey
    by roof height; a PatchCollection labelled "buildings", or None."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    from .building_mesh import oriented_rings

    patches, heights = [], []
    for fp in fps:
        outer, holes = oriented_rings(fp)
        verts, codes = [], []
        for ring in (outer, *holes):
            verts += [*ring, ring[0]]
            codes += [Path.MOVETO] + [Path.LINETO] * (len(ring) - 1) + [Path.CLOSEPOLY]
        patches.append(PathPatch(Path(np.array(verts), codes)))
        heights.append(float(fp["height_m"]))
    if not patches:
        return None
    h = np.array(heights)
    g = 0.85 - 0.35 * (h - h.min()) / max(float(np.ptp(h)), 1e-9)
    coll = PatchCollection(
        patches,
        facecolors=np.column_stack([g, g, g + 0.03]).clip(0, 1),
        edgecolors="0.45",
        linewidths=0.4,
        zorder=zorder,
    )
    coll.set_label("buildings")
    ax.add_collection(coll)
    return coll


def _window(result):
    pos = result.log["position"]
    lo = np.minimum(pos.min(axis=0), result.waypoints.min(axis=0)) - 30.0
    hi = np.maximum(pos.max(axis=0), result.waypoints.max(axis=0)) + 30.0
    return lo, hi


def trajectory_3d(result, show_buildings: bool = True):
    """Fig. 4: the 3-D trajectory over the city with original, inserted and left-out waypoints.
    Drawn in a fixed order (mplot3d's depth sort off): buildings, flown path, the reference
    dashed on top of it, then the markers, so no box hides the path or a marker."""
    plt = _plt()
    fig = plt.figure(figsize=(9, 7.5))
    ax = fig.add_subplot(111, projection="3d", computed_zorder=False)
    from .building_mesh import near_footprints

    pos = result.log["position"]
    ref = result.log["reference_position"]
    lo, hi = _window(result)
    if show_buildings:
        _draw_buildings_3d(ax, near_footprints(result.city, lo, hi), zorder=1)
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color="k", lw=1.3, label="flown", zorder=3)
    ax.plot(
        ref[:, 0],
        ref[:, 1],
        ref[:, 2],
        color="tab:cyan",
        lw=1.6,
        ls=(0, (4, 3)),
        label="reference (replanned)",
        zorder=4,
    )
    w = result.waypoints
    ax.scatter(
        w[:, 0],
        w[:, 1],
        w[:, 2],
        color="tab:green",
        edgecolors="k",
        linewidths=0.6,
        s=110,
        marker="o",
        depthshade=False,
        label="original waypoints (A*)",
        zorder=5,
    )
    ins = _flown_points(result, ("turn_entry", "turn_exit"))
    if len(ins):
        ax.scatter(
            ins[:, 0],
            ins[:, 1],
            ins[:, 2],
            color="tab:orange",
            edgecolors="k",
            linewidths=0.4,
            s=28,
            marker="^",
            depthshade=False,
            label="inserted P-/P+",
            zorder=6,
        )
    sk = _skipped_points(result)
    if len(sk):
        ax.scatter(
            sk[:, 0],
            sk[:, 1],
            sk[:, 2],
            color="tab:red",
            s=55,
            marker="X",
            edgecolors="k",
            linewidths=0.6,
            depthshade=False,
            label="left out (cut corners)",
            zorder=7,
        )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(0.0, max(hi[2], 40.0))
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("up [m]")
    ax.legend(loc="upper left", fontsize=9, framealpha=0.9)
    ax.set_title(
        f"Mission over the city ({result.summary['controller']}, {result.summary['replans']} replans)"
    )
    fig.tight_layout()
    return fig


def trajectory_top(result, show_buildings: bool = True):
    """Fig. 4 from above: the footprints (polygons with their holes, grey by height), the
    flown path, the reference dashed on top of it and the three kinds of waypoint."""
    from .building_mesh import near_footprints

    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 7.5))
    pos = result.log["position"]
    ref = result.log["reference_position"]
    lo, hi = _window(result)
    if show_buildings:
        _draw_buildings_top(ax, near_footprints(result.city, lo, hi), zorder=1)
    ax.plot(pos[:, 0], pos[:, 1], color="k", lw=1.3, label="flown", zorder=3)
    ax.plot(
        ref[:, 0],
        ref[:, 1],
        color="tab:cyan",
        lw=1.6,
        ls=(0, (4, 3)),
        label="reference (replanned)",
        zorder=4,
    )
    w = result.waypoints
    ax.scatter(
        w[:, 0],
        w[:, 1],
        color="tab:green",
        edgecolors="k",
        linewidths=0.6,
        s=90,
        marker="o",
        label="original waypoints (A*)",
        zorder=5,
    )
    ins = _flown_points(result, ("turn_entry", "turn_exit"))
    if len(ins):
        ax.scatter(
            ins[:, 0],
            ins[:, 1],
            color="tab:orange",
            edgecolors="k",
            linewidths=0.4,
            s=28,
            marker="^",
            label="inserted P-/P+",
            zorder=6,
        )
    sk = _skipped_points(result)
    if len(sk):
        ax.scatter(
            sk[:, 0],
            sk[:, 1],
            color="tab:red",
            s=55,
            marker="X",
            edgecolors="k",
            linewidths=0.6,
            label="left out (cut corners)",
            zorder=7,
        )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(alpha=0.25)
    ax.legend(loc="upper left", fontsize=9, framealpha=0.9)
    ax.set_title(f"Mission over the city, top view ({result.summary['controller']})")
    fig.tight_layout()
    return fig


def drag_force(result):
    """Fig. 5: drag force estimate vs truth (ENU)."""
    return _estimate_vs_truth(
        result, "drag_force_true_n", "drag_force_hat_n", _AXES, "N", "Drag force: estimate vs truth"
    )


def drag_torque(result):
    """Fig. 6: drag torque estimate vs truth (body FLU)."""
    return _estimate_vs_truth(
        result, "drag_torque_true_nm", "drag_torque_hat_nm", _BODY, "N m", "Drag torque: estimate vs truth"
    )


def wind_velocity(result):
    """Fig. 7: wind velocity estimate vs truth (ENU). The estimate is weakly observable at
    low relative airspeed (ERRATA 18)."""
    return _estimate_vs_truth(
        result, "wind_true", "wind_hat", _AXES, "m/s", "Wind velocity: estimate vs truth"
    )


def air_angular_velocity(result):
    """Fig. 8: air angular velocity (half the curl) estimate vs truth (ENU)."""
    return _estimate_vs_truth(
        result,
        "air_angular_velocity_true",
        "air_angular_velocity_hat",
        _AXES,
        "rad/s",
        "Air angular velocity: estimate vs truth",
    )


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
            cmd, act = (
                np.degrees(np.unwrap(log["euler_command"][:, 2])),
                np.degrees(np.unwrap(log["euler"][:, 2])),
            )
        axes[k].plot(t, cmd, color="tab:blue", ls="--", lw=1.0, label="command")
        axes[k].plot(t, act, color="k", lw=0.9, label="actual")
        if k < 2:
            for sgn in (1, -1):
                axes[k].axhline(
                    sgn * limit_deg,
                    color="tab:red",
                    lw=0.8,
                    ls=":",
                    label=f"{limit_deg:g} deg limit" if sgn > 0 else None,
                )
        axes[k].set_ylabel(f"{names[k]} [deg]")
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Euler angle tracking")
    fig.tight_layout()
    return fig


def total_thrust(result):
    """Fig. 11: total thrust, and the spread of the rotors' thrusts (min to max over the rotors
    as a band, the mean, the rotor limit)."""
    plt = _plt()
    log = result.log
    t = log["time"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, log["thrust_n"], color="k", lw=1.0, label="total thrust")
    axes[0].set_ylabel("total thrust [N]")
    axes[0].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    rt = np.asarray(log["rotor_thrust_n"], dtype=float)
    axes[1].fill_between(
        t,
        rt.min(axis=1),
        rt.max(axis=1),
        color="tab:blue",
        alpha=0.35,
        lw=0,
        label=f"min to max over the {rt.shape[1]} rotors",
    )
    axes[1].plot(t, rt.mean(axis=1), color="tab:blue", lw=1.0, label="mean rotor thrust")
    try:
        from .run import build_vehicle

        t_max = float(build_vehicle(result.scenario).rotor_thrust_max_n)
        axes[1].axhline(t_max, color="tab:red", lw=0.9, ls=":", label=f"rotor limit {t_max:.0f} N")
        axes[1].set_ylim(0.0, 1.1 * max(t_max, float(rt.max())))
    except Exception:  # noqa: BLE001, S110 - the limit line is optional decoration
        pass
    axes[1].set_ylabel("rotor thrust [N]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    axes[1].legend(loc="upper right", fontsize=9)
    fig.suptitle("Total thrust and rotor thrusts")
    fig.tight_layout()
    return fig


def power_energy(result):
    """Fig. 12: the battery power flown (the power model evaluated on the simulated thrust
    and airspeed, mission/flown.py) with each plan's predicted power over the interval it was
    flown beside it, and the energy used (flown, and predicted for the flown references)."""

    plt = _plt()
    p = result.power
    fl = flown_power(result)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(fl["time"], fl["power_w"], color="k", lw=1.0, label="flown (simulated thrust, airspeed)")
    t = np.asarray(p["time"])
    for k, rec in enumerate(result.plans):
        lo = rec.t0_s if k > 0 else -math.inf
        hi = result.plans[k + 1].t0_s if k + 1 < len(result.plans) else math.inf
        m = (t >= lo - 1e-9) & (t < hi - 1e-9)
        if np.any(m):
            axes[0].plot(
                t[m],
                np.asarray(p["power_w"])[m],
                color="tab:orange" if k % 2 == 0 else "tab:purple",
                lw=1.2,
                ls="--",
                label="predicted by each plan (alternating colours)" if k == 0 else None,
            )
    axes[0].set_ylabel("battery power [W]")
    axes[0].grid(alpha=0.3)
    lo_w, hi_w = axes[0].get_ylim()
    axes[0].set_ylim(lo_w, hi_w + 0.3 * (hi_w - lo_w))  # room for the legend above the curves
    axes[0].legend(loc="upper center", fontsize=9, ncol=2)
    axes[1].plot(fl["time"], fl["energy_wh"], color="k", lw=1.2, label="energy used (flown)")
    axes[1].plot(
        t, p["energy_wh"], color="tab:orange", lw=1.0, ls="--", label="predicted for the flown references"
    )
    for rec in result.plans:
        e0 = float(np.interp(rec.t0_s, fl["time"], fl["energy_wh"]))
        axes[1].plot([rec.t0_s], [e0 + rec.energy_to_go_wh], marker=".", color="tab:red", ls="none")
    axes[1].plot([], [], marker=".", color="tab:red", ls="none", label="used + plan's energy to go")
    axes[1].set_ylabel("energy [Wh]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    axes[1].legend(loc="upper left", fontsize=9)
    s = result.summary
    fig.suptitle(
        f"Power and energy: {fl['energy_wh'][-1]:.1f} Wh flown, {s['energy_wh']:.1f} Wh predicted, "
        f"margin {s['battery_margin_wh']:.0f} Wh"
    )
    fig.tight_layout()
    return fig


FIGURES = {
    "fig04_trajectory_3d": trajectory_3d,
    "fig04_top_view": trajectory_top,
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


FIGURE_FORMATS = ("png", "svg", "pdf")


def check_dpi(dpi) -> None:
    """InvalidInputError unless dpi is a number in [10, 1200]."""
    if isinstance(dpi, bool) or not (isinstance(dpi, (int, float)) and 10 <= dpi <= 1200):
        msg = f"dpi = {dpi!r}: must be a number in [10, 1200]"
        raise InvalidInputError(msg)


def save_figure(fig, path, dpi: int = 150):
    """Write one figure (format from the path's suffix: .png, .svg or .pdf) to a temporary
    name beside it, then move it into place (a reader never sees half a file)."""
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower()
    if fmt not in FIGURE_FORMATS:
        msg = f"figure format = {fmt!r}: must be one of {', '.join(FIGURE_FORMATS)}"
        raise InvalidInputError(msg)
    check_dpi(dpi)
    tmp = f"{os.fspath(path)}.tmp-{os.getpid()}"
    try:
        fig.savefig(tmp, dpi=dpi, format=fmt, metadata={"Date": None} if fmt == "pdf" else None)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def save_figures(result, out_dir, dpi: int = 150, fmt: str = "png") -> list:
    """Write every figure as ``fmt`` (png, svg or pdf; dpi for PNG and the raster parts)
    into out_dir; returns the paths. Closes the figures."""
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, f in FIGURES.items():
        fig = f(result)
        try:
            paths.append(save_figure(fig, os.path.join(out_dir, f"{name}.{fmt}"), dpi=dpi))
        finally:
            plt.close(fig)
    return paths


def planned_trajectory(trajectory, waypoints, city=None):
    """A planned trajectory alone (``urbanflight plan``): 3-D path with original, inserted and
    left-out waypoints, and the speed profile."""
    plt = _plt()
    t = np.linspace(0.0, trajectory.duration, 1000)
    s = trajectory.sample(t)
    fig = plt.figure(figsize=(10, 5))
    ax = fig.add_subplot(121, projection="3d", computed_zorder=False)  # drawn in call order, as Fig. 4
    p = s.position
    if city is not None and len(city):
        from .building_mesh import near_footprints

        w = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        lo = np.minimum(p.min(axis=0), w.min(axis=0)) - 30.0
        hi = np.maximum(p.max(axis=0), w.max(axis=0)) + 30.0
        _draw_buildings_3d(ax, near_footprints(city, lo, hi), zorder=1)
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="k", lw=1.2, label="planned", zorder=3)
    w = np.asarray(waypoints, dtype=float)
    ax.scatter(
        w[:, 0], w[:, 1], w[:, 2], color="tab:green", s=30, depthshade=False, label="original", zorder=5
    )
    ins = np.array([x["position"] for x in trajectory.waypoints if x["kind"] in ("turn_entry", "turn_exit")])
    if len(ins):
        ax.scatter(
            ins[:, 0],
            ins[:, 1],
            ins[:, 2],
            color="tab:orange",
            s=14,
            marker="^",
            depthshade=False,
            label="inserted P-/P+",
            zorder=6,
        )
    sk = np.array([x["position"] for x in trajectory.skipped]).reshape(-1, 3)
    if len(sk):
        ax.scatter(
            sk[:, 0],
            sk[:, 1],
            sk[:, 2],
            color="tab:red",
            marker="x",
            s=36,
            depthshade=False,
            label="left out",
            zorder=7,
        )
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("up [m]")
    ax.legend(fontsize=8)
    ax2 = fig.add_subplot(122)
    ax2.plot(t, np.linalg.norm(s.velocity, axis=1), color="k", label="speed [m/s]")
    ax2.plot(
        t,
        np.degrees(np.arccos(np.clip(np.cos(s.euler[:, 0]) * np.cos(s.euler[:, 1]), -1, 1))),
        color="tab:blue",
        label="tilt [deg]",
    )
    ax2.set_xlabel("time [s]")
    ax2.grid(alpha=0.3)
    ax2.legend()
    fig.suptitle(f"Planned trajectory: {trajectory.duration:.1f} s")
    fig.tight_layout()
    return fig

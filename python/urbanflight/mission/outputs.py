"""Writing a mission's results: summary.json, log.npz, log.csv, power.csv,
route.csv, plans.json, the resolved scenario.toml, flight.mcap (Foxglove, PlotJuggler),
flight.html (3-D view), setpoints_ned.csv (PX4 offboard), and the figures
(docs/mission.md, "Outputs"). Every file is written to a temporary name and moved into
place, so a reader never sees half a file."""

from __future__ import annotations

import csv
import json
import os

import numpy as np

from .. import frames
from .._atomic import OutputDir, atomic_write
from .columns import file_key, log_columns
from .flown import flown_power, reference_samples
from .scenario import scenario_to_toml

__all__ = ["log_columns", "write_outputs", "write_power_csv", "write_setpoints_ned"]


def _replace(path, write, mode="w"):
    """write(fh) into path's temporary sibling, then rename it into place (urbanflight._atomic)."""

    with atomic_write(path, mode, newline="") as fh:
        write(fh)
    return path


def _write_table(path, names, table):
    def write(fh):
        w = csv.writer(fh)
        w.writerow(names)
        for row in table:
            w.writerow([f"{x:.9g}" for x in row])

    return _replace(path, write)


def write_power_csv(result, path):
    """power.csv: t_s, the power and energy the plans predicted for the flown references
    (power_w, energy_wh, as summary.json's energy_wh) and those of the simulated flight
    (flown_power_w, flown_energy_wh, mission/flown.py)."""

    fl = flown_power(result)
    p = result.power
    table = np.column_stack([p["time"], p["power_w"], p["energy_wh"], fl["power_w"], fl["energy_wh"]])
    return _write_table(path, ["t_s", "power_w", "energy_wh", "flown_power_w", "flown_energy_wh"], table)


def write_setpoints_ned(result, path):
    """setpoints_ned.csv: the flown reference as PX4 offboard TrajectorySetpoint fields in
    NED (position, velocity, acceleration [m, m/s, m/s^2], yaw from north clockwise and its
    rate [rad, rad/s]) at the log times (docs/frames.md, "PX4 conventions")."""

    r = reference_samples(result)
    yaw_ned = frames.euler_enu_flu_to_ned_frd(
        np.column_stack([np.zeros((len(r["yaw_rad"]), 2)), r["yaw_rad"]])
    )[:, 2]
    table = (
        np.column_stack(
            [
                result.log["time"],
                frames.enu_to_ned(r["position_m"]),
                frames.enu_to_ned(r["velocity_mps"]),
                frames.enu_to_ned(r["acceleration_mps2"]),
                yaw_ned,
                -r["yaw_rate_radps"],
            ]
        )
        + 0.0
    )  # + 0.0: no "-0" in the file
    names = [
        "t_s",
        "x_north_m",
        "y_east_m",
        "z_down_m",
        "vx_north_mps",
        "vy_east_mps",
        "vz_down_mps",
        "ax_north_mps2",
        "ay_east_mps2",
        "az_down_mps2",
        "yaw_ned_rad",
        "yawspeed_ned_radps",
    ]
    return _write_table(path, names, table)


def write_outputs(
    result,
    out_dir,
    figures: bool = True,
    *,
    figure_format: str = "png",
    dpi: int = 150,
    mcap: bool = True,
    html: bool = True,
    overwrite: bool = False,
) -> dict:
    """Write everything into out_dir atomically (urbanflight._atomic.OutputDir): each file
    into a staging folder inside out_dir, renamed into place with summary.json last, stale
    files of a previous run of ours removed; returns {what: path}. figure_format: png, svg
    or pdf; mcap / html: write flight.mcap / flight.html. An existing non-empty out_dir
    that is not ours is refused (InvalidInputError) unless overwrite; a failed write raises
    OutputError naming the file and leaves no summary.json (docs/limits.md)."""

    names = {
        "summary": "summary.json",
        "scenario": "scenario.toml",
        "npz": "log.npz",
        "csv": "log.csv",
        "route": "route.csv",
        "plans": "plans.json",
        "power": "power.csv",
        "setpoints_ned": "setpoints_ned.csv",
    }
    if mcap:
        names["mcap"] = "flight.mcap"
    if html:
        names["html"] = "flight.html"
    with OutputDir(out_dir, "fly", overwrite=overwrite) as d:
        with d.writing(names["summary"]) as p:
            _replace(p, lambda fh: fh.write(json.dumps(result.summary, indent=2) + "\n"))
        with d.writing(names["scenario"]) as p:
            _replace(
                p,
                lambda fh: fh.write(
                    "# The resolved scenario of this run (every field, defaults filled in).\n"
                    + scenario_to_toml(result.scenario)
                ),
            )
        log = dict(result.log)
        log.update({"power_w": result.power["power_w"], "energy_wh": result.power["energy_wh"]})
        with d.writing(names["npz"]) as p:
            _replace(
                p,
                lambda fh: np.savez_compressed(
                    fh, **{file_key(k): v for k, v in log.items()}, waypoints_m=result.waypoints
                ),
                mode="wb",
            )
        cols, table = log_columns(log)
        with d.writing(names["csv"]) as p:
            _write_table(p, cols, table)
        with d.writing(names["route"]) as p:
            _write_table(p, ["x_m", "y_m", "z_m"], result.waypoints)
        plans = []
        for rec in result.plans:
            plans.append(
                {
                    "t0_s": rec.t0_s,
                    "kind": rec.kind,
                    "fallback": rec.fallback,
                    "duration_s": rec.trajectory.duration,
                    "flown_until_s": rec.t_end_flown_s,
                    "waypoint_indices": [int(i) for i in rec.waypoint_indices],
                    "plan_time_us": rec.replan_time_us,
                    "energy_to_go_wh": rec.energy_to_go_wh,
                    "drag_scale": float(getattr(rec, "drag_scale", 1.0)),
                    "disturbance": {
                        "drag_accel_mps2": list(map(float, rec.disturbance.drag_accel_mps2)),
                        "wind_mps": list(map(float, rec.disturbance.wind_mps)),
                    },
                    "passed": [
                        {
                            "kind": w["kind"],
                            "time_s": w["time"],
                            "source_index": w["source_index"],
                            "position_m": list(map(float, w["position"])),
                        }
                        for w in rec.trajectory.waypoints
                    ],
                    "skipped": [
                        {"time_s": w["time"], "position_m": list(map(float, w["position"]))}
                        for w in rec.trajectory.skipped
                    ],
                }
            )
        doc = {"plans": plans, "failed_replans": [{"t_s": t, "error": e} for t, e in result.failed_replans]}
        with d.writing(names["plans"]) as p:
            _replace(p, lambda fh: json.dump(doc, fh, indent=1))
        with d.writing(names["power"]) as p:
            write_power_csv(result, p)
        with d.writing(names["setpoints_ned"]) as p:
            write_setpoints_ned(result, p)
        if mcap:
            from .mcap_log import write_mcap

            with d.writing(names["mcap"]) as p:
                _replace(p, lambda fh: write_mcap(result, fh), mode="wb")
        if html:
            from .flight_view import flight_html

            page = flight_html(result)
            with d.writing(names["html"]) as p:
                _replace(p, lambda fh: fh.write(page))
        fig_names = []
        if figures:
            from .figures import save_figures

            with d.guard("figures"):
                written = save_figures(result, d.stage, dpi=dpi, fmt=figure_format)
            d.adopt(written)
            fig_names = [os.path.relpath(os.fspath(p), d.stage) for p in written]
        final = d.commit()
    paths = {k: final[v] for k, v in names.items()}
    if figures:
        paths["figures"] = [final[n] for n in fig_names]
    return paths

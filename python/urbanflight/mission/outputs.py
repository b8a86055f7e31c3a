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

from .columns import file_key, log_columns
from .scenario import scenario_to_toml

__all__ = ["write_outputs", "log_columns", "write_power_csv", "write_setpoints_ned"]


def _replace(path, write, mode="w"):
    """write(fh) into path's temporary sibling, then os.replace it into place."""
    tmp = f"{os.fspath(path)}.tmp-{os.getpid()}"
    try:
        kw = {"newline": "", "encoding": "utf-8"} if mode == "w" else {}
        with open(tmp, mode, **kw) as fh:
            write(fh)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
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
    from .flown import flown_power

    fl = flown_power(result)
    p = result.power
    table = np.column_stack([p["time"], p["power_w"], p["energy_wh"], fl["power_w"], fl["energy_wh"]])
    return _write_table(path, ["t_s", "power_w", "energy_wh", "flown_power_w", "flown_energy_wh"], table)


def write_setpoints_ned(result, path):
    """setpoints_ned.csv: the flown reference as PX4 offboard TrajectorySetpoint fields in
    NED (position, velocity, acceleration [m, m/s, m/s^2], yaw from north clockwise and its
    rate [rad, rad/s]) at the log times (docs/frames.md, "PX4 conventions")."""
    from .. import frames
    from .flown import reference_samples

    r = reference_samples(result)
    yaw_ned = frames.euler_enu_flu_to_ned_frd(np.column_stack([np.zeros((len(r["yaw_rad"]), 2)), r["yaw_rad"]]))[:, 2]
    table = np.column_stack([result.log["time"], frames.enu_to_ned(r["position_m"]),
                             frames.enu_to_ned(r["velocity_mps"]), frames.enu_to_ned(r["acceleration_mps2"]),
                             yaw_ned, -r["yaw_rate_radps"]]) + 0.0  # + 0.0: no "-0" in the file
    names = ["t_s", "x_north_m", "y_east_m", "z_down_m", "vx_north_mps", "vy_east_mps", "vz_down_mps",
             "ax_north_mps2", "ay_east_mps2", "az_down_mps2", "yaw_ned_rad", "yawspeed_ned_radps"]
    return _write_table(path, names, table)


def write_outputs(result, out_dir, figures: bool = True, *, figure_format: str = "png", dpi: int = 150,
                  mcap: bool = True, html: bool = True) -> dict:
    """Write everything into out_dir; returns {what: path}. figure_format: png, svg or pdf;
    mcap / html: write flight.mcap / flight.html."""
    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    p = os.path.join(out_dir, "summary.json")
    _replace(p, lambda fh: fh.write(json.dumps(result.summary, indent=2) + "\n"))
    paths["summary"] = p
    p = os.path.join(out_dir, "scenario.toml")
    _replace(p, lambda fh: fh.write("# The resolved scenario of this run (every field, defaults filled in).\n"
                                    + scenario_to_toml(result.scenario)))
    paths["scenario"] = p
    log = dict(result.log)
    log.update({"power_w": result.power["power_w"], "energy_wh": result.power["energy_wh"]})
    p = os.path.join(out_dir, "log.npz")
    _replace(p, lambda fh: np.savez_compressed(fh, **{file_key(k): v for k, v in log.items()},
                                               waypoints_m=result.waypoints), mode="wb")
    paths["npz"] = p
    names, table = log_columns(log)
    p = os.path.join(out_dir, "log.csv")
    _write_table(p, names, table)
    paths["csv"] = p
    p = os.path.join(out_dir, "route.csv")
    _write_table(p, ["x_m", "y_m", "z_m"], result.waypoints)
    paths["route"] = p
    plans = []
    for rec in result.plans:
        plans.append({
            "t0_s": rec.t0_s, "duration_s": rec.trajectory.duration, "flown_until_s": rec.t_end_flown_s,
            "waypoint_indices": [int(i) for i in rec.waypoint_indices], "plan_time_us": rec.replan_time_us,
            "energy_to_go_wh": rec.energy_to_go_wh,
            "disturbance": {"drag_accel_mps2": list(map(float, rec.disturbance.drag_accel_mps2)),
                            "wind_mps": list(map(float, rec.disturbance.wind_mps))},
            "passed": [{"kind": w["kind"], "time_s": w["time"], "source_index": w["source_index"],
                        "position_m": list(map(float, w["position"]))} for w in rec.trajectory.waypoints],
            "skipped": [{"time_s": w["time"], "position_m": list(map(float, w["position"]))}
                        for w in rec.trajectory.skipped],
        })
    p = os.path.join(out_dir, "plans.json")
    doc = {"plans": plans, "failed_replans": [{"t_s": t, "error": e} for t, e in result.failed_replans]}
    _replace(p, lambda fh: json.dump(doc, fh, indent=1))
    paths["plans"] = p
    paths["power"] = write_power_csv(result, os.path.join(out_dir, "power.csv"))
    paths["setpoints_ned"] = write_setpoints_ned(result, os.path.join(out_dir, "setpoints_ned.csv"))
    if mcap:
        from .mcap_log import write_mcap

        p = os.path.join(out_dir, "flight.mcap")
        _replace(p, lambda fh: write_mcap(result, fh), mode="wb")
        paths["mcap"] = p
    if html:
        from .flight_view import flight_html

        p = os.path.join(out_dir, "flight.html")
        page = flight_html(result)
        _replace(p, lambda fh: fh.write(page))
        paths["html"] = p
    if figures:
        from .figures import save_figures

        paths["figures"] = save_figures(result, out_dir, dpi=dpi, fmt=figure_format)
    return paths

"""Writing a mission's results: summary.json, log.npz, log.csv, power.csv,
route.csv, plans.json, the resolved scenario.toml, and the figures."""
from __future__ import annotations

import csv
import json
import os

import numpy as np

from .scenario import scenario_to_toml

__all__ = ["write_outputs", "log_columns"]


def log_columns(log: dict) -> tuple[list, np.ndarray]:
    """Flat CSV columns (name_x, name_y, ... or name_0..) and the (N, C) table of a log."""
    names, cols = [], []
    for key in sorted(log, key=lambda k: (k != "time", k)):
        a = np.asarray(log[key])
        if a.ndim == 1:
            names.append(key)
            cols.append(a.astype(float))
        else:
            suffix = ("x", "y", "z") if a.shape[1] == 3 else tuple(str(i) for i in range(a.shape[1]))
            for i in range(a.shape[1]):
                names.append(f"{key}_{suffix[i]}")
                cols.append(a[:, i].astype(float))
    return names, np.column_stack(cols) if cols else np.zeros((0, 0))


def _write_table(path, names, table):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in table:
            w.writerow([f"{x:.9g}" for x in row])


def write_outputs(result, out_dir, figures: bool = True, overwrite: bool = False) -> dict:
    """Write everything into out_dir atomically (urbanflight._atomic.OutputDir): each file
    under a temporary name, renamed into place with summary.json last, stale files of a
    previous run of ours removed; returns {what: path}. An existing non-empty out_dir
    that is not ours is refused (InvalidInputError) unless overwrite; a failed write
    raises OutputError naming the file and leaves no summary.json."""
    from .._atomic import OutputDir

    names = {"summary": "summary.json", "scenario": "scenario.toml", "npz": "log.npz", "csv": "log.csv",
             "route": "route.csv", "plans": "plans.json"}
    with OutputDir(out_dir, "fly", overwrite=overwrite) as d:
        with d.open(names["summary"]) as fh:
            json.dump(result.summary, fh, indent=2)
            fh.write("\n")
        with d.open(names["scenario"]) as fh:
            fh.write("# The resolved scenario of this run (every field, defaults filled in).\n")
            fh.write(scenario_to_toml(result.scenario))
        log = dict(result.log)
        log.update({"power_w": result.power["power_w"], "energy_wh": result.power["energy_wh"]})
        with d.writing(names["npz"]) as p:
            np.savez_compressed(p, **log, waypoints=result.waypoints)
        cols, table = log_columns(log)
        with d.writing(names["csv"]) as p:
            _write_table(p, cols, table)
        with d.writing(names["route"]) as p:
            _write_table(p, ["x_m", "y_m", "z_m"], result.waypoints)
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
        with d.open(names["plans"]) as fh:
            json.dump({"plans": plans,
                       "failed_replans": [{"t_s": t, "error": e} for t, e in result.failed_replans]}, fh, indent=1)
        fig_names = []
        if figures:
            from .figures import save_figures

            with d.guard("figures"):
                written = save_figures(result, d.stage)
            d.adopt(written)
            fig_names = [os.path.relpath(os.fspath(p), d.stage) for p in written]
        final = d.commit()
    paths = {k: final[v] for k, v in names.items()}
    if figures:
        paths["figures"] = [final[n] for n in fig_names]
    return paths

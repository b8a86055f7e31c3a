"""The ``urbanflight`` command line.

Commands:
    urbanflight fly [SCENARIO.toml] --out DIR [--seed N] [--controller adaptive|baseline]
                    [--figure-format png|svg|pdf] [--dpi N] [--no-mcap] [--no-html]
    urbanflight plan WAYPOINTS(.csv|.plan) --out DIR [--origin LAT,LON,ALT] [--city default|GEOJSON]
    urbanflight demo --out DIR
    urbanflight montecarlo [SCENARIO.toml] --runs N --workers K --out DIR [--seed S] [--scheduler ADDR]
                           [--record]
    urbanflight rotor-failures [SCENARIO.toml] --out DIR [--leg M] [--workers K]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

from . import _atomic, io, vehicles
from ._atomic import OutputDir, OutputError, check_out_dir
from ._core import Error, InvalidInputError, OccupancyMap
from .io import check_origin_lla

# Printed after a fly run, in this order.
_FLY_KEYS = (
    "reached_goal",
    "mission_time_s",
    "rms_position_error_m",
    "max_position_error_m",
    "max_tilt_deg",
    "min_clearance_m",
    "energy_wh",
    "battery_margin_wh",
    "replans",
    "failed_replans",
    "max_replan_time_us",
    "max_wind_mps",
    "max_vorticity_radps",
)

# Printed digits after the point, by the unit suffix of a summary key (the JSON keeps every digit).
_SUMMARY_DECIMALS = (("_us", 0), ("_deg", 1), ("_wh", 2), ("_s", 2), ("_m", 3), ("_mps", 2), ("_radps", 2))


def format_summary_value(key: str, value) -> str:
    """A summary value as printed: floats rounded by their unit (``mission_time_s`` 59.22,
    ``rms_position_error_m`` 0.101, ``max_replan_time_us`` 1234), anything else as is."""
    if isinstance(value, float) and not isinstance(value, bool):
        if not math.isfinite(value):
            return str(value)
        for suffix, decimals in _SUMMARY_DECIMALS:
            if key.endswith(suffix):
                return f"{value:.{decimals}f}"
        return f"{value:.4g}"
    return str(value)


# The default origin for ENU <-> geodetic when neither the file nor --origin gives one.
DEFAULT_ORIGIN_LLA = (47.3769, 8.5417, 408.0)

# plan's trajectory.csv: one row per PLAN_CSV_DT_S, at most PLAN_CSV_ROW_BYTES per row (14 columns
# of "%.6f" up to 1e6 m); a plan whose CSV would exceed _atomic.MAX_OUTPUT_BYTES is refused.
PLAN_CSV_DT_S = 0.05
PLAN_CSV_ROW_BYTES = 14 * 16

# Exit codes (docs/limits.md): 0 done, 1 runtime failure (infeasible, a failed write, an
# unreachable scheduler), 2 bad input (InvalidInputError, a missing or wrong file, bad
# arguments), 3 fly: the goal was not reached, 130 interrupted (Ctrl-C).
EXIT_RUNTIME, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 1, 2, 130


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    summary = run_demo(out_dir=args.out, duration_s=args.duration, seed=args.seed, overwrite=args.overwrite)
    for key, value in summary.items():
        print(f"{key:28s} {value}")
    return 0


def _cmd_fly(args: argparse.Namespace) -> int:
    from .mission import default_scenario, figures, load_scenario, run_mission, write_outputs

    figures.check_dpi(args.dpi)
    check_out_dir(args.out, "fly", args.overwrite, "--out")  # refused before flying, not after
    scenario = load_scenario(args.scenario) if args.scenario else default_scenario()
    result = run_mission(scenario, seed=args.seed, controller=args.controller, progress=not args.quiet)
    paths = write_outputs(
        result,
        args.out,
        figures=not args.no_figures,
        figure_format=args.figure_format,
        dpi=args.dpi,
        mcap=not args.no_mcap,
        html=not args.no_html,
        overwrite=args.overwrite,
    )
    if not args.quiet:
        print(f"{scenario.name} -> {args.out}")
        for key in _FLY_KEYS:
            print(f"  {key:24s} {format_summary_value(key, result.summary[key])}")
        written = [os.path.basename(p) for k, p in paths.items() if k != "figures"]
        print(
            f"  wrote {', '.join(written)}"
            + (
                f" and {len(paths.get('figures', []))} {args.figure_format.upper()} figures"
                if "figures" in paths
                else ""
            )
        )
    return 0 if result.summary["reached_goal"] else 3


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from .montecarlo import run_campaign

    summary = run_campaign(
        args.scenario,
        runs=args.runs,
        workers=args.workers,
        out_dir=args.out,
        seed=args.seed,
        scheduler=args.scheduler,
        progress=not args.quiet,
        figure=not args.no_figures,
        overwrite=args.overwrite,
        record=args.record,
    )
    bad = summary.get("reflown_invalid") or []
    if bad:  # said even with --quiet: records were found wrong
        print(
            f"urbanflight montecarlo: {len(bad)} record(s) failed verification and were flown again: "
            + "; ".join(f"run {b['index']} ({b['reason']}; kept as runs/{b['moved_to']})" for b in bad[:20])
            + (" ..." if len(bad) > 20 else ""),
            file=sys.stderr,
        )
    if not args.quiet:
        print(
            f"{summary['runs']} runs ({summary['skipped_finished']} already done): {summary['passed']} passed, "
            f"{summary['failed']} failed, {summary['crashed']} crashed -> {args.out}/montecarlo.json"
        )
        fails = ", ".join(f"{k} {v}" for k, v in summary["criterion_failures"].items() if v)
        if fails:
            print(f"  criterion failures: {fails}")
        for m in ("rms_position_error_m", "max_tilt_deg", "min_clearance_m", "mission_time_s"):
            p = summary["metrics"][m]
            if p.get("n"):
                print(
                    f"  {m:24s} p5 {p['p5']:.3f}  p50 {p['p50']:.3f}  p95 {p['p95']:.3f}  max {p['max']:.3f}"
                )
        if summary.get("failing_seeds"):
            print(
                f"  failing runs (replay: montecarlo.replay({summary['campaign_seed']}, i)): "
                f"{summary['failing_seeds']}"
            )
    return 0


def _cmd_rotor_failures(args: argparse.Namespace) -> int:
    from .montecarlo import rotor_failure_matrix, rotor_failure_table

    check_out_dir(args.out, "rotor-failures", args.overwrite, "--out")
    result = rotor_failure_matrix(args.scenario, leg_m=args.leg, workers=args.workers)
    table = rotor_failure_table(result)
    with OutputDir(
        args.out, "rotor-failures", args.overwrite, summary="rotor_failures.json", field="--out"
    ) as d:
        with d.open("rotor_failures.md") as fh:
            fh.write(table + "\n")
        with d.open("rotor_failures.json") as fh:
            json.dump(result, fh, indent=1)
        d.commit()
    s = result["summary"]
    print(table)
    print(
        f"{s['cases']} cases: {s['ok']} ok ({s['goal']} reached the goal, {s['hold']} safe hold, "
        f"{s['neither']} neither, {s['crashed']} crashed); worst altitude loss {s['worst_altitude_loss_m']:.2f} m, "
        f"max tilt {s['max_tilt_deg']:.1f} deg, min clearance {s['min_clearance_m']:.1f} m -> {args.out}"
    )
    return 0 if s["ok"] == s["cases"] else 1


def _parse_origin(text):

    try:
        lat, lon, alt = (float(x) for x in text.split(","))
    except ValueError:
        msg = f"--origin {text!r}: must be LAT,LON,ALT (degrees, degrees, metres)"
        raise InvalidInputError(msg) from None

    return check_origin_lla((lat, lon, alt), "--origin")  # finite and in range, before any output


def _cmd_plan(args: argparse.Namespace) -> int:

    from .mission import default_scenario, figures, planner_limits
    from .planning import plan

    figures.check_dpi(args.dpi)
    check_out_dir(args.out, "plan", args.overwrite, "--out")
    origin = _parse_origin(args.origin) if args.origin else None
    # One origin for everything loaded (docs/formats.md): --origin, else the .plan's home.
    source_plan = None
    if os.fspath(args.waypoints).lower().endswith(".plan"):
        source_plan = io.read_plan(args.waypoints, origin)
        waypoints, file_origin = source_plan.waypoints_m, source_plan.origin_lla
    else:
        waypoints, file_origin = io.read_waypoints(args.waypoints, origin)
    origin = origin or file_origin or DEFAULT_ORIGIN_LLA
    scenario = default_scenario()
    if source_plan is not None and source_plan.leg_speeds_mps and any(source_plan.leg_speeds_mps[1:]):
        # DO_CHANGE_SPEED / the plan's speed: no leg faster than commanded.
        scenario.planner.max_speed_mps = min(v for v in source_plan.leg_speeds_mps[1:] if v)
    vehicle = vehicles.s1000()
    limits = planner_limits(scenario, vehicle)
    obstacles = None
    city = None
    if args.city:
        from .mission.run import build_city

        scenario.city.source = args.city
        if args.city != "default":
            scenario.city.origin_lla = list(origin)  # the city in the waypoints' frame
        scenario.validate()
        city, _ = build_city(scenario)
        o = scenario.occupancy
        obstacles = OccupancyMap(
            city,
            resolution_m=o.resolution_m,
            inflation_m=o.inflation_m,
            ground_clearance_m=o.ground_clearance_m,
            ceiling_m=o.ceiling_m,
            map_margin_m=o.map_margin_m,
        )
    traj = plan(waypoints, vehicle=vehicle, limits=limits, obstacles=obstacles)
    csv_bytes = traj.duration / PLAN_CSV_DT_S * PLAN_CSV_ROW_BYTES
    if not csv_bytes <= _atomic.MAX_OUTPUT_BYTES:  # NaN too
        # Refused before sampling or writing anything (an antipode waypoint plans for days).
        msg = (
            f"waypoints = {args.waypoints!r}: the plan lasts {traj.duration:.0f} s, its trajectory.csv would take "
            f"about {csv_bytes / 2**20:.0f} MiB (> the {_atomic.MAX_OUTPUT_BYTES // 2**20} MiB output limit; "
            f"at most {_atomic.MAX_OUTPUT_BYTES // PLAN_CSV_ROW_BYTES * PLAN_CSV_DT_S:.0f} s of plan)"
        )
        raise InvalidInputError(msg)
    t = np.arange(0.0, traj.duration, PLAN_CSV_DT_S)
    t = np.append(t, traj.duration)
    s = traj.sample(t)
    cols = [t[:, None], s.position, s.velocity, s.acceleration, np.degrees(s.euler), s.thrust[:, None]]
    header = (
        "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,ax_mps2,ay_mps2,az_mps2,roll_deg,pitch_deg,yaw_deg,thrust_mps2"
    )
    d = OutputDir(args.out, "plan", args.overwrite, summary="trajectory.json", field="--out")
    with d:
        _plan_outputs(
            d,
            traj,
            waypoints,
            origin,
            limits,
            city,
            np.hstack(cols),
            header,
            args.figure_format,
            args.dpi,
            int(vehicle.rotor_count),
            source_plan,
        )
        d.commit()
    print(
        f"planned {len(waypoints)} waypoints: {traj.duration:.2f} s, {len(traj.segments)} segments -> {args.out} "
        f"(trajectory.csv, trajectory.json, planned.plan, trajectory.{args.figure_format})"
    )
    return 0


def _plan_outputs(
    d, traj, waypoints, origin, limits, city, table, header, fmt, dpi, rotor_count=4, source_plan=None
) -> None:

    from .mission import figures

    with d.writing("trajectory.csv") as p:
        np.savetxt(p, table, delimiter=",", header=header, comments="", fmt="%.6f")
    passed = list(traj.waypoints)
    with d.open("trajectory.json") as fh:
        json.dump(
            {
                "duration_s": traj.duration,
                "origin_lla": list(origin),
                "passed": [
                    {"kind": w["kind"], "time_s": w["time"], "position_m": list(map(float, w["position"]))}
                    for w in passed
                ],
                "skipped": [{"position_m": list(map(float, w["position"]))} for w in traj.skipped],
                "segments": [{"kind": g["kind"], "t0_s": g["t0"], "t1_s": g["t1"]} for g in traj.segments],
            },
            fh,
            indent=1,
        )
    # The planned route back to QGroundControl: original waypoints with the inserted turn points.
    route = np.array([w["position"] for w in passed])
    keep = np.concatenate([[True], np.linalg.norm(np.diff(route, axis=0), axis=1) > 1e-3])
    rows = []  # the original waypoints map to the imported items, the turn points are new (-1)
    for w in passed:
        dist = np.linalg.norm(np.asarray(waypoints) - np.asarray(w["position"]), axis=1)
        rows.append(int(np.argmin(dist)) if w["kind"] == "original" and dist.min() < 1e-6 else -1)
    rows = [r for r, kp in zip(rows, keep) if kp]
    with d.writing("planned.plan") as p:
        io.write_plan(
            p,
            route[keep],
            origin,
            cruise_speed_mps=float(limits.max_speed_mps),
            rotor_count=rotor_count,
            source=source_plan,
            source_rows=rows if source_plan is not None else None,
        )
    fig = figures.planned_trajectory(traj, waypoints, city=city)
    with d.writing(f"trajectory.{fmt}") as p:
        figures.save_figure(fig, p, dpi=dpi)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="urbanflight", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    fly = sub.add_parser(
        "fly", help="fly a mission scenario (no argument: the embedded default city crossing)"
    )
    fly.add_argument("scenario", nargs="?", help="scenario TOML (see examples/mission.toml)")
    fly.add_argument("--out", default="out/mission", help="output folder")
    fly.add_argument("--seed", type=int, default=None, help="overrides the scenario's seed")
    fly.add_argument(
        "--controller",
        choices=("adaptive", "baseline"),
        default=None,
        help="overrides the scenario's controller",
    )
    fly.add_argument("--no-figures", action="store_true", help="skip the figures")
    fly.add_argument(
        "--figure-format", choices=("png", "svg", "pdf"), default="png", help="figure file format"
    )
    fly.add_argument(
        "--dpi", type=int, default=150, help="figure resolution (PNG, and raster parts of SVG/PDF)"
    )
    fly.add_argument("--no-mcap", action="store_true", help="skip flight.mcap (Foxglove, PlotJuggler)")
    fly.add_argument("--no-html", action="store_true", help="skip flight.html (3-D view in the browser)")
    fly.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")
    fly.set_defaults(func=_cmd_fly)
    pl = sub.add_parser("plan", help="plan a trajectory through waypoints (CSV x,y,z in ENU m, or a .plan)")
    pl.add_argument("waypoints", help="waypoints file: .csv or QGroundControl .plan")
    pl.add_argument("--out", default="out/plan", help="output folder")
    pl.add_argument(
        "--origin", default=None, help="LAT,LON,ALT of the ENU origin (default: the .plan's home)"
    )
    pl.add_argument(
        "--city",
        default=None,
        help="'default', a GeoJSON or an OpenStreetMap (.osm, .osm.pbf) path, placed around the same origin "
        "as the waypoints: keep the trajectory clear of its buildings",
    )
    pl.add_argument(
        "--figure-format", choices=("png", "svg", "pdf"), default="png", help="trajectory plot format"
    )
    pl.add_argument("--dpi", type=int, default=150, help="plot resolution")
    pl.set_defaults(func=_cmd_plan)
    demo = sub.add_parser("demo", help="S1000 released at hover thrust into the urban wind with Dryden gusts")
    demo.add_argument("--out", default="out/demo", help="output folder (summary.json, drift.png)")
    demo.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    demo.add_argument("--seed", type=int, default=0)
    demo.set_defaults(func=_cmd_demo)
    mc = sub.add_parser(
        "montecarlo", help="Monte Carlo campaign: dispersed runs of a scenario (docs/montecarlo.md)"
    )
    mc.add_argument("scenario", nargs="?", help="scenario TOML (default: the embedded default mission)")
    mc.add_argument("--runs", type=int, default=100, help="number of runs")
    mc.add_argument(
        "--workers", type=int, default=None, help="local processes (default: all cores; 1: in-process)"
    )
    mc.add_argument(
        "--out", default="out/montecarlo", help="output folder (runs/, montecarlo.json, montecarlo.png)"
    )
    mc.add_argument(
        "--seed", type=int, default=0, help="campaign seed (run i: child i of SeedSequence(seed))"
    )
    mc.add_argument(
        "--scheduler",
        default=None,
        help="Dask scheduler address (e.g. tcp://host:8786) instead of "
        "the local pool (needs the 'montecarlo' extra: dask[distributed])",
    )
    mc.add_argument("--no-figures", action="store_true", help="skip montecarlo.png")
    mc.add_argument(
        "--record",
        action="store_true",
        help="also write each run's flight log as runs/run_NNNNN.mcap (Foxglove, PlotJuggler)",
    )
    mc.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")
    mc.set_defaults(func=_cmd_montecarlo)

    rf = sub.add_parser(
        "rotor-failures", help="every rotor failed mid-flight x 4 headings (docs/montecarlo.md)"
    )
    rf.add_argument(
        "scenario", nargs="?", help="scenario TOML for the vehicle and wind (default: the default mission)"
    )
    rf.add_argument("--out", default="out/rotor_failures", help="output folder (rotor_failures.json, .md)")
    rf.add_argument("--leg", type=float, default=60.0, help="length of the straight leg per heading [m]")
    rf.add_argument("--workers", type=int, default=1, help="local processes")
    rf.set_defaults(func=_cmd_rotor_failures)
    for p in (fly, pl, demo, mc, rf):
        p.add_argument(
            "--overwrite",
            action="store_true",
            help="write into a non-empty folder that is not the output of this command (docs/limits.md)",
        )
    args = parser.parse_args(argv)
    return _run(args)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 600 else text[:597] + "..."


def _run(args: argparse.Namespace) -> int:
    """One subcommand under one error policy: a one-line message on stderr, no traceback
    (URBANFLIGHT_DEBUG=1 shows it), and the exit codes above."""

    code = None
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"urbanflight {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except InvalidInputError as exc:
        msg, code = _one_line(exc), EXIT_BAD_INPUT
    except OutputError as exc:  # before OSError: a failed write is a runtime failure
        msg, code = _one_line(exc), EXIT_RUNTIME
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        msg, code = _one_line(exc), EXIT_BAD_INPUT  # an input path that cannot be read
    except Error as exc:  # InfeasibleError, NotConvergedError, NumericalError
        msg, code = f"{type(exc).__name__}: {_one_line(exc)}", EXIT_RUNTIME
    except (OSError, MemoryError) as exc:  # a connection, the disk, the machine
        msg, code = f"{type(exc).__name__}: {_one_line(exc)}", EXIT_RUNTIME
    except Exception as exc:
        msg, code = f"internal error, {type(exc).__name__}: {_one_line(exc)}", EXIT_RUNTIME
        if os.environ.get("URBANFLIGHT_DEBUG"):
            raise
    print(f"urbanflight {args.command}: error: {msg}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())

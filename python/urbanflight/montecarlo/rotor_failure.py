"""The rotor-failure matrix (docs/montecarlo.md): every rotor failed at a fixed time on a
straight leg in each of four headings through a crossroads of the default city, one
mission per case (``rotor_failure_case``, ``rotor_failure_matrix``,
``rotor_failure_table``).
"""

from __future__ import annotations

import copy
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .._core import InvalidInputError
from .campaign import _worker_init
from .dispersion import OUTCOMES, SAFE_OUTCOMES, _scenario, run_outcome

__all__ = ["HEADINGS", "MATRIX_CENTER_M", "rotor_failure_case", "rotor_failure_matrix", "rotor_failure_table"]

HEADINGS = {"N": (0.0, 1.0), "E": (1.0, 0.0), "S": (0.0, -1.0), "W": (-1.0, 0.0)}
# A crossroads of the default city with >= 18 m clearance 60 m out in all four directions.
MATRIX_CENTER_M = (30.0, 30.0, 30.0)


def _heading_scenario(scenario, heading: str, center_m, leg_m: float, duration_limit_s: float):

    if heading not in HEADINGS:
        msg = f"heading = {heading!r}: must be one of {', '.join(HEADINGS)}"
        raise InvalidInputError(msg)
    if not (math.isfinite(leg_m) and leg_m > 0.0):
        msg = f"leg_m = {leg_m!r}: must be finite and > 0"
        raise InvalidInputError(msg)
    s = copy.deepcopy(_scenario(scenario))
    c = np.asarray(center_m, dtype=float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        msg = f"center_m = {center_m!r}: must be 3 finite numbers (ENU, m)"
        raise InvalidInputError(msg)
    hx, hy = HEADINGS[heading]
    s.route.waypoints_m = [c.tolist(), (c + leg_m * np.array([hx, hy, 0.0])).tolist()]
    s.mission.duration_limit_s = float(duration_limit_s)
    return s.validate()


def rotor_failure_case(
    scenario,
    heading: str,
    rotor: int,
    failure_time_s: float,
    *,
    center_m=MATRIX_CENTER_M,
    leg_m: float = 60.0,
    duration_limit_s: float = 40.0,
    max_altitude_loss_m: float = 5.0,
) -> dict:
    """Fly a straight leg of leg_m from center_m towards `heading` (N/E/S/W) and fail
    `rotor` at loop time failure_time_s (permanent). The record: outcome (run_outcome: "goal" |
    "hold" | "landed" | "landed_after_downwind" | "downwind" | "landing" | "impact" | "neither"),
    failure_response and end_reason of the mission, altitude loss after the failure (reference
    z - z), max tilt, min clearance, and ok = no crash (clearance >= inflation, finite), altitude
    loss < max_altitude_loss_m and a safe outcome (SAFE_OUTCOMES: the goal, a safe hold, a landing
    here or after a flight downwind). A bad heading, leg or
    scenario raises InvalidInputError; a run that raises is recorded as "crashed"."""
    from ..mission import Fault, run_mission

    t0 = time.perf_counter()
    rec = {"heading": heading, "rotor": int(rotor), "failure_time_s": float(failure_time_s)}
    s = _heading_scenario(scenario, heading, center_m, leg_m, duration_limit_s)  # bad input raises
    try:
        res = run_mission(s, faults=[Fault(time_s=failure_time_s, kind="rotor_failure", rotor=int(rotor))])
        sm = res.summary
        outcome = run_outcome(sm)
        finite = all(
            math.isfinite(v) for v in sm.values() if isinstance(v, (int, float)) and not isinstance(v, bool)
        )
        rec.update(
            outcome=outcome,
            reached_goal=bool(sm["reached_goal"]),
            safe_hold=bool(sm["safe_hold"]),
            hold_reason=sm["hold_reason"],
            failure_response=sm["failure_response"],
            end_reason=sm["end_reason"],
            landed=bool(sm["landed"]),
            detected_s=sm["rotor_failure_time_s"],
            altitude_loss_m=float(sm["altitude_loss_after_failure_m"]),
            max_tilt_deg=float(sm["max_tilt_deg"]),
            min_clearance_m=float(sm["min_clearance_m"]),
            inflation_m=float(sm["inflation_m"]),
            rms_position_error_m=float(sm["rms_position_error_m"]),
            mission_time_s=float(sm["mission_time_s"]),
            ground_impact=bool(sm["ground_impact"]),
            impact_speed_mps=float(sm["impact_speed_mps"]),
            error=None,
        )
        rec["ok"] = bool(
            finite
            and outcome in SAFE_OUTCOMES
            and rec["altitude_loss_m"] < max_altitude_loss_m
            and rec["min_clearance_m"] >= rec["inflation_m"]
        )
    except Exception as exc:  # noqa: BLE001 - a crashed case is a result
        rec.update(outcome="crashed", ok=False, error=f"{type(exc).__name__}: {exc}")
    rec["wall_s"] = time.perf_counter() - t0
    return rec


def _case(args):
    return rotor_failure_case(*args[0], **args[1])


def rotor_failure_matrix(
    scenario=None,
    *,
    rotors=None,
    headings=("N", "E", "S", "W"),
    center_m=MATRIX_CENTER_M,
    leg_m: float = 60.0,
    failure_fraction: float = 0.5,
    duration_limit_s: float = 40.0,
    max_altitude_loss_m: float = 5.0,
    workers: int = 1,
) -> dict:
    """Every rotor x every heading: a straight leg of leg_m from center_m (a crossroads of
    the default city) towards N, E, S, W, with the rotor failing mid-flight, at
    failure_fraction of the leg's nominal flight time (after the initial hover; the
    vehicle is at cruise speed). The scenario's wind (default: urban + Dryden gusts)
    and seed are kept. Returns {"cases": [...], "summary": {...}}; docs/montecarlo.md."""
    from ..mission import run_mission
    from ..mission.run import build_vehicle

    s = _scenario(scenario)
    if not 0.0 < failure_fraction < 1.0:
        msg = f"failure_fraction = {failure_fraction!r}: must be in (0, 1)"
        raise InvalidInputError(msg)
    n_rotors = build_vehicle(s).rotor_count
    rotors = list(range(n_rotors)) if rotors is None else [int(r) for r in rotors]
    for r in rotors:
        if not 0 <= r < n_rotors:
            msg = f"rotor = {r}: must be in [0, {n_rotors})"
            raise InvalidInputError(msg)
    jobs = []
    nominal = {}
    for h in headings:
        nom = run_mission(_heading_scenario(s, h, center_m, leg_m, duration_limit_s)).summary
        t_h = s.mission.initial_hover_s
        nominal[h] = {"mission_time_s": nom["mission_time_s"], "reached_goal": nom["reached_goal"]}
        t_fail = t_h + failure_fraction * max(nom["mission_time_s"] - t_h, 0.0)
        for r in rotors:
            jobs.append(
                (
                    (s, h, r, t_fail),
                    {
                        "center_m": center_m,
                        "leg_m": leg_m,
                        "duration_limit_s": duration_limit_s,
                        "max_altitude_loss_m": max_altitude_loss_m,
                    },
                )
            )
    if workers <= 1:
        cases = [_case(j) for j in jobs]
    else:
        with ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_worker_init,
            initargs=(os.getpid(),),
        ) as ex:
            cases = list(ex.map(_case, jobs))
    flown = [c for c in cases if c["outcome"] != "crashed"]
    summary = {
        "cases": len(cases),
        "ok": sum(c["ok"] for c in cases),
        # One count per outcome (run_outcome, and "crashed"), 0 when none.
        **{k: sum(c["outcome"] == k for c in cases) for k in OUTCOMES},
        "worst_altitude_loss_m": max((c["altitude_loss_m"] for c in flown), default=math.nan),
        "max_tilt_deg": max((c["max_tilt_deg"] for c in flown), default=math.nan),
        "min_clearance_m": min((c["min_clearance_m"] for c in flown), default=math.nan),
        "nominal": nominal,
        "leg_m": leg_m,
        "center_m": list(center_m),
        "failure_fraction": failure_fraction,
        "max_altitude_loss_m": max_altitude_loss_m,
    }
    return {"cases": cases, "summary": summary}


def rotor_failure_table(result: dict) -> str:
    """The matrix as a Markdown table (one row per case)."""
    rows = [
        "| rotor | heading | fails at [s] | outcome | altitude loss [m] | max tilt [deg] | min clearance [m] | ok |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in sorted(result["cases"], key=lambda c: (c["rotor"], "NESW".find(c["heading"]))):
        if c["outcome"] == "crashed":
            rows.append(
                f"| {c['rotor']} | {c['heading']} | {c['failure_time_s']:.1f} | crashed: {c['error']} | | | | no |"
            )
            continue
        rows.append(
            f"| {c['rotor']} | {c['heading']} | {c['failure_time_s']:.1f} | {c['outcome']} | "
            f"{c['altitude_loss_m']:.2f} | {c['max_tilt_deg']:.1f} | {c['min_clearance_m']:.1f} | "
            f"{'yes' if c['ok'] else 'no'} |"
        )
    return "\n".join(rows)

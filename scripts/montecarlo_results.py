"""Writes docs/montecarlo_results.md from a real Monte Carlo campaign and the rotor-failure matrix.

Every campaign number docs/montecarlo.md refers to comes from here (nothing is typed by hand):
the campaign's pass counts, per-criterion failures, faults flown, metric percentiles and every
failing run (its dispersion, faults, failed criteria and metrics), and the rotor-failure
matrix. tests/python/test_montecarlo_results.py replays the listed failing runs (and the first
passed ones) alone and flies the matrix afresh, and fails when the file no longer matches what
the code produces.

    .venv/bin/python scripts/montecarlo_results.py [--runs 1000] [--seed 1] [--workers 2]

A machine-readable copy of what the tests check sits in the file's last HTML comment.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from urbanflight import montecarlo as mc

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "montecarlo_results.md"
DATA_BEGIN = "<!-- data: "
DATA_END = " -->"
# Passed runs the test replays beside every failing one.
CHECKED_PASSED = 5
METRICS = (
    "mission_time_s",
    "rms_position_error_m",
    "max_position_error_m",
    "max_tilt_deg",
    "min_clearance_m",
    "energy_wh",
    "max_wind_mps",
)


def _fmt(v, digits=2):
    return "-" if v is None else f"{v:.{digits}f}"


def _faults(spec: dict) -> str:
    out = []
    for f in spec.get("faults", []):
        what = f["kind"].replace("_", " ")
        if f["kind"] == "rotor_failure":
            what += f" (rotor {f.get('rotor')})"
        out.append(f"{what} at {f['time_s']:.1f} s")
    return ", ".join(out) or "none"


def render(summary: dict, records: dict, matrix: dict, command: str, wall_s: float) -> str:
    runs = summary["runs"]
    lines = [
        "# Monte Carlo results (generated)",
        "",
        "Written by `scripts/montecarlo_results.py` from the runs below; do not edit by hand.",
        "`tests/python/test_montecarlo_results.py` replays every failing run and the first passed",
        "ones alone and flies the rotor-failure matrix again, and fails when this file is stale.",
        "",
        (
            f"- when: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC; machine: "
            f"{platform.machine()}, {os.cpu_count()} cores; campaign wall time {wall_s:.0f} s (shared machine)"
        ),
        f"- command: `{command}`",
        "",
        "## Campaign",
        "",
        f"**{summary['passed']} passed, {summary['failed']} failed, {summary['crashed']} crashed of {runs} "
        f"({100.0 * summary['passed'] / runs:.1f} %).** Faults flown (runs with at least one): "
        + ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in summary["with_faults"].items())
        + ".",
        "",
        "Failures per criterion (a run can fail several): "
        + ", ".join(f"{k} {v}" for k, v in summary["criterion_failures"].items())
        + ".",
        "",
        "| metric | min | p5 | p50 | p95 | max |",
        "|---|---|---|---|---|---|",
    ]
    for m in METRICS:
        p = summary["metrics"].get(m, {})
        if p.get("n"):
            lines.append(
                f"| {m} | " + " | ".join(_fmt(p[k]) for k in ("min", "p5", "p50", "p95", "max")) + " |"
            )
    lines += [
        "",
        (
            "Every run that did not pass (replay one alone with `montecarlo.run_one(montecarlo.replay("
            f"{summary.get('campaign_seed')}, i))`; m mass, cd drag, g baseline gains as scale factors, "
            "w the added wind's speed):"
        ),
        "",
        "| run | m | cd | g | w [m/s] | faults | failed | RMS [m] | max tilt [deg] | min clearance [m] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    failing = []
    for f in summary["failing_runs"]:
        rec = records[f["index"]]
        sp, sm = rec["spec"], rec.get("summary") or {}
        w = sum(x * x for x in sp["wind_mps"]) ** 0.5
        lines.append(
            f"| {f['index']} | {sp['mass_scale']:.2f} | {sp['drag_scale']:.2f} | "
            f"{sp['baseline_gain_scale']:.2f} | {w:.1f} | {_faults(sp)} | "
            f"{', '.join(f['failed_criteria']) or f['status']} | {_fmt(sm.get('rms_position_error_m'), 3)} | "
            f"{_fmt(sm.get('max_tilt_deg'), 1)} | {_fmt(sm.get('min_clearance_m'))} |"
        )
        failing.append({"index": f["index"], "status": f["status"], "failed": f["failed_criteria"]})
    if not failing:
        lines.append("| (none: every run passed) | | | | | | | | | |")
    passed = sorted(i for i, r in records.items() if r["status"] == "passed")[:CHECKED_PASSED]
    s = matrix["summary"]
    lines += [
        "",
        "## Rotor-failure matrix",
        "",
        (
            "`urbanflight rotor-failures` (default scenario): "
            f"{s['ok']} / {s['cases']} ok, {s['goal']} reached the goal, {s['hold']} safe holds, "
            f"{s['neither']} neither, {s['crashed']} crashed; worst altitude loss "
            f"{s['worst_altitude_loss_m']:.2f} m, max tilt {s['max_tilt_deg']:.1f} deg, min clearance "
            f"{s['min_clearance_m']:.1f} m."
        ),
        "",
        mc.rotor_failure_table(matrix),
        "",
    ]
    data = {
        "seed": summary.get("campaign_seed"),
        "runs": runs,
        "passed": summary["passed"],
        "failed": summary["failed"],
        "crashed": summary["crashed"],
        "failing": failing,
        "checked_passed": passed,
    }
    lines.append(DATA_BEGIN + json.dumps(data, sort_keys=True) + DATA_END)
    return "\n".join(lines) + "\n"


def read_data(text: str) -> dict:
    i = text.rindex(DATA_BEGIN) + len(DATA_BEGIN)
    return json.loads(text[i : text.index(DATA_END, i)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "mc"
        t0 = time.perf_counter()
        summary = mc.run_campaign(
            runs=args.runs, workers=args.workers, out_dir=str(out), seed=args.seed, figure=False
        )
        wall = time.perf_counter() - t0
        records = {}
        for f in (out / "runs").glob("*.json"):
            rec = json.loads(f.read_text(encoding="utf-8"))
            records[rec["index"]] = rec
    matrix = mc.rotor_failure_matrix(workers=1)
    command = f"scripts/montecarlo_results.py --runs {args.runs} --seed {args.seed} --workers {args.workers}"
    OUT.write_text(render(summary, records, matrix, command, wall), encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: {summary['passed']} / {summary['runs']} passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

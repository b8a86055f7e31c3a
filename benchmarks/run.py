"""Run every benchmark and write BENCHMARKS.md.

    scripts/bench.sh            (builds the C++ benchmarks, runs them and the Python ones)

Each C++ benchmark binary (build/bench/benchmarks/bench_*) and each
benchmarks/bench_*.py prints JSON lines: name, median_ns, p99_ns, goal_ns and, for
side-by-side comparisons measured in the same run, peer, peer_ns, peer_p99_ns and
ratio. Rows that are not times carry median, p99 and unit instead. Goals that are
missed are reported as missed; a peer that is not available is a "skipped" row.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import os
import platform
import subprocess
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def machine() -> list[str]:
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = []
    for pkg in ("numpy", "ruckig", "rotorpy", "toppra", "pybind11"):
        with contextlib.suppress(PackageNotFoundError):
            versions.append(f"{pkg} {version(pkg)}")
    for src in sorted((ROOT / "build" / "bench-peers").glob("ruckig-*/CMakeLists.txt")):
        versions.append(f"ruckig C++ {src.parent.name.split('-', 1)[1]} (PyPI sdist)")
    gcc = subprocess.run(
        ["g++", "--version"], check=False, capture_output=True, text=True
    ).stdout.splitlines()
    return [
        f"- date: {dt.datetime.now(dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
        f"- machine: {model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}",
        f"- compiler: {gcc[0] if gcc else 'unknown'}; Python {platform.python_version()}",
        f"- packages: {', '.join(versions)}",
    ]


def _short(arg: str) -> str:
    p = Path(arg)
    if p.is_absolute() and ROOT in p.parents:
        return str(p.relative_to(ROOT))
    return "python" if arg == sys.executable else arg


def collect(cmd: list[str]) -> list[dict]:
    out = subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=ROOT, timeout=1800)
    rows = []
    for raw in out.stdout.splitlines():
        line = raw.strip()
        if line.startswith("{"):
            row = json.loads(line)
            row["command"] = " ".join(_short(c) for c in cmd)
            rows.append(row)
    if out.returncode != 0:
        rows.append({"name": " ".join(cmd), "error": out.stderr[-500:]})
    return rows


def fmt_ns(ns) -> str:
    if ns is None:
        return "-"
    ns = float(ns)
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def callgrind_ir(cmd: list[str], function: str) -> float | None:
    """Instructions executed inside `function` (callgrind --toggle-collect), or None."""
    out_file = ROOT / "build" / "bench" / "callgrind.out"
    try:
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                f"--callgrind-out-file={out_file}",
                f"--toggle-collect={function}",
                *cmd,
            ],
            capture_output=True,
            cwd=ROOT,
            timeout=900,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    for line in out_file.read_text().splitlines():
        if line.startswith(("totals:", "summary:")):
            return float(line.split()[1])
    return None


def instruction_counts(bench_dir: Path) -> list[dict]:
    """Instruction counts (repeatable under load) of the planner route and straight leg."""
    rows = []
    routes = bench_dir / "bench_planner_routes"
    peers = bench_dir / "bench_planner_peers"
    if routes.exists():
        # --once: 20 seeded 10-waypoint routes (the distribution's first 20), one plan() each.
        ir = callgrind_ir([str(routes), "--once"], "*urbanflight::*Planner::plan(*")
        if ir is not None:
            rows.append(
                {
                    "name": "callgrind.route10_plan_instructions",
                    "median": ir / 20,
                    "p99": None,
                    "unit": "instr",
                    "command": f"valgrind --tool=callgrind {_short(str(routes))} --once",
                    "note": "mean instructions per Planner::plan over 20 seeded 10-waypoint routes",
                }
            )
    if peers.exists():
        # 20 moves x 2 limit sets, 6 calls of each per move (warm-up + 5).
        for tag, fn in (
            ("ours_plan_straight", "*urbanflight::*Planner::plan_straight(*"),
            ("ruckig3_calculate", "*TargetCalculator<3ul*calculate<*"),
        ):
            ir = callgrind_ir([str(peers), "20"], fn)
            if ir is not None:
                rows.append(
                    {
                        "name": f"callgrind.straight_leg_{tag}_instructions",
                        "median": ir / 240,
                        "p99": None,
                        "unit": "instr",
                        "command": f"valgrind --tool=callgrind {_short(str(peers))} 20",
                        "note": "mean instructions per call over the first 20 seeded moves of both limit "
                        "sets (240 calls)",
                    }
                )
    return rows


def fmt_value(r: dict, key: str) -> str:
    """A row's median or p99: a time (key_ns) or a plain value with its unit."""
    if r.get("unit"):
        v = r.get(key)
        return "-" if v is None else f"{v:.4g} {r['unit']}"
    return fmt_ns(r.get(f"{key}_ns"))


def load_average() -> str:
    try:
        return " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def main() -> int:
    bench_dir = ROOT / "build" / "bench" / "benchmarks"
    load_before = load_average()
    rows: list[dict] = []
    for exe in sorted(bench_dir.glob("bench_*")):
        if os.access(exe, os.X_OK) and exe.is_file():
            rows += collect([str(exe)])
    for exe, name in (
        ("bench_planner_peers", "planner.straight_leg_vs_ruckig"),
        ("bench_planner_stopgo", "planner.route10_duration_vs_ruckig_stop_and_go"),
    ):
        if not (bench_dir / exe).exists():
            rows.append(
                {
                    "name": name,
                    "command": "scripts/bench.sh",
                    "skipped": "peer not available: ruckig's C++ sources not found (set RUCKIG_SRC, or let "
                    "scripts/bench.sh fetch PyPI's ruckig sdist)",
                }
            )
    for script in sorted((ROOT / "benchmarks").glob("bench_*.py")):
        rows += collect([sys.executable, str(script)])
    if os.environ.get("URBANFLIGHT_BENCH_CALLGRIND", "1") != "0":
        rows += instruction_counts(bench_dir)

    lines = ["# Benchmarks", "", "Produced by `scripts/bench.sh` (which runs `benchmarks/run.py`).", ""]
    lines += machine()
    lines += [
        (
            f"- load average (1/5/15 min) before: {load_before}, after: {load_average()} "
            "(a shared machine: medians are robust to it, p99 less so)"
        ),
        "- median and p99 are over the samples or the seeded distribution each note names",
        "",
        "| benchmark | median | p99 | goal | verdict | peer (same run): median / p99 | ratio | command |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "error" in r or "skipped" in r:
            lines.append(
                f"| {r['name']} | - | - | - | {'error' if 'error' in r else 'skipped'}: "
                f"{(r.get('error') or r.get('skipped'))[:160]!s} | | | `{r.get('command', '')}` |"
            )
            continue
        goal = r.get("goal_ns")
        if r.get("goal_ratio") is None and (r.get("unit") or goal is None):
            verdict = "reference"
        elif goal is not None:
            verdict = "meets goal" if r["median_ns"] <= goal else "**misses goal**"
        else:
            verdict = "meets goal" if r.get("ratio", 0) >= r["goal_ratio"] else "**misses goal**"
        if r.get("goal_ratio") is not None:
            goal_txt = f"ratio >= {r['goal_ratio']:g}"
        else:
            goal_txt = fmt_ns(goal) if goal is not None else "-"
        peer = ""
        if r.get("peer"):
            peer_value = (
                fmt_value({**r, "median": r.get("peer_median")}, "median")
                if r.get("unit")
                else fmt_ns(r.get("peer_ns"))
            )
            peer = f"{r['peer']}: {peer_value}"
            if r.get("peer_p99_ns") is not None:
                peer += f" / {fmt_ns(r['peer_p99_ns'])}"
        ratio = f"{r['ratio']:.2f}" if r.get("ratio") is not None else ""
        lines.append(
            f"| {r['name']} | {fmt_value(r, 'median')} | {fmt_value(r, 'p99')} | {goal_txt} | {verdict} | "
            f"{peer} | "
            f"{ratio} | `{r['command']}` |"
        )
    notes = [r for r in rows if r.get("note")]
    if notes:
        lines += ["", "Notes:", ""]
        lines += [f"- {r['name']}: {r['note']}" for r in notes]
    (ROOT / "BENCHMARKS.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

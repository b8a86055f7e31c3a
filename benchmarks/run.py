"""Run every benchmark and write BENCHMARKS.md.

    scripts/bench.sh            (builds the C++ benchmarks, runs them and the Python ones)

Each C++ benchmark binary (build/bench/benchmarks/bench_*) and each
benchmarks/bench_*.py prints JSON lines: name, median_ns, goal_ns and, for
side-by-side comparisons, peer, peer_ns and ratio. Goals that are missed are
reported as missed.
"""
from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
import sys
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
        try:
            from importlib.metadata import version

            versions.append(f"{pkg} {version(pkg)}")
        except Exception:
            pass
    gcc = subprocess.run(["g++", "--version"], capture_output=True, text=True).stdout.splitlines()
    return [
        f"- date: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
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
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=1800)
    rows = []
    for line in out.stdout.splitlines():
        line = line.strip()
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


def main() -> int:
    bench_dir = ROOT / "build" / "bench" / "benchmarks"
    rows: list[dict] = []
    for exe in sorted(bench_dir.glob("bench_*")):
        if os.access(exe, os.X_OK) and exe.is_file():
            rows += collect([str(exe)])
    for script in sorted((ROOT / "benchmarks").glob("bench_*.py")):
        rows += collect([sys.executable, str(script)])

    lines = ["# Benchmarks", "", "Produced by `scripts/bench.sh` (which runs `benchmarks/run.py`).", ""]
    lines += machine()
    lines += ["", "| benchmark | median | goal | verdict | peer (same run) | ratio | command |",
              "|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r or "skipped" in r:
            lines.append(f"| {r['name']} | - | - | {'error' if 'error' in r else 'skipped'}: "
                         f"{(r.get('error') or r.get('skipped'))[:120]!s} | | | |")
            continue
        goal = r.get("goal_ns")
        if goal is None and r.get("goal_ratio") is None:
            verdict = "reference"
        elif goal is not None:
            verdict = "meets goal" if r["median_ns"] <= goal else "**misses goal**"
        else:
            verdict = "meets goal" if r.get("ratio", 0) >= r["goal_ratio"] else "**misses goal**"
        if r.get("goal_ratio") is not None:
            goal_txt = f"ratio >= {r['goal_ratio']:g}"
        else:
            goal_txt = fmt_ns(goal) if goal is not None else "-"
        peer = f"{r['peer']}: {fmt_ns(r['peer_ns'])}" if r.get("peer") else ""
        ratio = f"{r['ratio']:.2f}" if r.get("ratio") is not None else ""
        lines.append(f"| {r['name']} | {fmt_ns(r.get('median_ns'))} | {goal_txt} | {verdict} | {peer} | "
                     f"{ratio} | `{r['command']}` |")
    notes = [r for r in rows if r.get("note")]
    if notes:
        lines += ["", "Notes:", ""]
        lines += [f"- {r['name']}: {r['note']}" for r in notes]
    (ROOT / "BENCHMARKS.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

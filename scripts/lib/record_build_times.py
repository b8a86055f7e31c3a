"""Writes one section of docs/build_times.md from a timings file that a build script wrote.

    python3 scripts/lib/record_build_times.py SECTION TIMINGS TITLE [NOTE]

TIMINGS: lines "step-name  <seconds> s" (scripts/cross.sh, scripts/install_check.sh), optionally
followed by "cpu <seconds> s" (the user+sys CPU time of the step, scripts/cold_build_times.sh),
and lines "result <what>: <text>" (e.g. a ctest step's pass/skip/fail counts), listed as they are. The
section (between <!-- SECTION:begin --> and <!-- SECTION:end -->) is replaced, the others kept,
so each script records its own measurement; the machine and its load at the time are stated
beside the numbers, which on a shared machine vary by a factor of several.
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "build_times.md"
HEAD = """# Build times (generated)

Written by the build scripts themselves (`scripts/cross.sh`, `scripts/install_check.sh`,
`scripts/cold_build_times.sh`, `scripts/tu_times.sh`, each with `--record`) from their own
timings; do not edit by hand. Wall times are on the machine named in each section, under the load stated there: on a
shared machine they vary several-fold, so compare steps within one section rather than across
sections. Where a section also gives CPU time (user+sys of the step's processes), that one moves
much less with the load than the wall time (though shared caches and cores still move it some),
and is the figure to compare.
"""


def _cpu() -> str:
    try:
        with Path("/proc/cpuinfo").open() as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cxx() -> str:
    try:
        return subprocess.run(
            ["c++", "--version"], check=False, capture_output=True, text=True
        ).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "?"


def main(argv) -> int:
    if len(argv) < 4:
        print(__doc__)
        return 2
    section, timings, title = argv[1], argv[2], argv[3]
    note = argv[4] if len(argv) > 4 else ""
    rows = []
    results = []
    total = 0
    cpu_total = 0
    with Path(timings).open() as fh:
        for line in fh:
            r = re.match(r"\s*result\s+(\S+?):\s*(.+?)\s*$", line)
            if r:
                results.append(f"- result of {r.group(1)}: {r.group(2)}")
                continue
            m = re.match(r"\s*(\S+)\s+(\d+)\s*s(?:\s+cpu\s+(\d+)\s*s)?\s*$", line)
            if m:
                cpu = int(m.group(3)) if m.group(3) is not None else None
                rows.append((m.group(1), int(m.group(2)), cpu))
                total += int(m.group(2))
                cpu_total += cpu or 0
    with_cpu = any(cpu is not None for _, _, cpu in rows)
    body = [f"<!-- {section}:begin -->", *header_lines(title)]
    if note:
        body.append(f"- {note}")
    body += results
    if with_cpu:
        body += ["", "| step | wall [s] | cpu, user+sys [s] |", "|---|---|---|"]
        body += [f"| {name} | {sec} | {'' if cpu is None else cpu} |" for name, sec, cpu in rows]
        body += [f"| total | {total} | {cpu_total} |", f"<!-- {section}:end -->"]
    else:
        body += ["", "| step | wall [s] |", "|---|---|"]
        body += [f"| {name} | {sec} |" for name, sec, _ in rows]
        body += [f"| total | {total} |", f"<!-- {section}:end -->"]
    write_section(section, body)
    return 0


def header_lines(title: str) -> list[str]:
    """The section's heading, the time, the machine with its load and the compiler."""
    load = " / ".join(f"{x:.1f}" for x in os.getloadavg())
    return [
        f"## {title}",
        "",
        f"- when: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC",
        f"- machine: {_cpu()}, {os.cpu_count()} cores, load average (1/5/15 min) at the end {load}",
        f"- host compiler: {_cxx()}",
    ]


def write_section(section: str, body: list[str]) -> None:
    """Replaces (or appends) the section between its begin and end markers in docs/build_times.md."""
    if body[0] != f"<!-- {section}:begin -->":
        body = [f"<!-- {section}:begin -->", *body, f"<!-- {section}:end -->"]
    block = "\n".join(body)
    text = OUT.read_text() if OUT.exists() else HEAD
    if "<!--" in text:  # the heading is the script's: keep it in step with HEAD
        text = HEAD + "\n" + text[text.index("<!--") :]
    b, e = f"<!-- {section}:begin -->", f"<!-- {section}:end -->"
    if b in text and e in text:
        text = text[: text.index(b)] + block + text[text.index(e) + len(e) :]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    OUT.write_text(text)
    print(f"recorded {section} in {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    sys.exit(main(sys.argv))

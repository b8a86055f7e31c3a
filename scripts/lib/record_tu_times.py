"""Writes the per-unit compile times of scripts/tu_times.sh into docs/build_times.md.

    python3 scripts/lib/record_tu_times.py WHAT BEFORE_TABLE AFTER_TABLE [TOP]

The tables are scripts/tu_times.sh's build/tu_times/<what>-<commit>.txt: a first line
"# <n> units, compiler cpu user+sys <s> s, wall <s> s (commit <c>)", then "<cpu seconds>  <unit>"
lines. The section (tu-<what>) lists the totals of both builds and the TOP (default 15) units
that were heaviest before, with their CPU time after (units the later commit no longer has are
blank; its new units, such as the precompiled headers, follow).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from record_build_times import header_lines, write_section

TITLES = {
    "python": "the library and the Python extension (what `pip install .` and scripts/run.sh build)",
    "tests": "the library and the GoogleTest suite (what scripts/test.sh builds in build/cpp)",
}


def _read(path: str) -> tuple[str, dict[str, float]]:
    lines = Path(path).read_text().splitlines()
    head = lines[0].lstrip("# ").strip()
    units = {}
    for line in lines[1:]:
        m = re.match(r"\s*([0-9.]+)\s+(\S+)\s*$", line)
        if m:
            units[m.group(2)] = float(m.group(1))
    return head, units


def main(argv) -> int:
    if len(argv) < 4:
        print(__doc__)
        return 2
    what, before_path, after_path = argv[1], argv[2], argv[3]
    top = int(argv[4]) if len(argv) > 4 else 15
    head_b, before = _read(before_path)
    head_a, after = _read(after_path)
    body = header_lines(f"scripts/tu_times.sh {what}: compiler CPU time per unit, {TITLES.get(what, what)}")
    body += [
        (
            "- cold Release build without ccache under nice -n 10; cpu is user+sys of each compiler "
            "run (scripts/lib/tu_cpu_launcher.sh), which moves much less with the load than wall time"
        ),
        f"- before: {head_b}",
        f"- after: {head_a}",
        "",
        "| unit | before, cpu [s] | after, cpu [s] |",
        "|---|---|---|",
    ]
    for unit in sorted(before, key=before.get, reverse=True)[:top]:
        a = after.get(unit)
        body.append(f"| {unit} | {before[unit]:.1f} | {'' if a is None else f'{a:.1f}'} |")
    for unit in sorted(set(after) - set(before), key=after.get, reverse=True):
        body.append(f"| {unit} (new) | | {after[unit]:.1f} |")
    body.append(
        f"| all {len(before)} / {len(after)} units | {sum(before.values()):.0f} | {sum(after.values()):.0f} |"
    )
    write_section(f"tu-{what}", body)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

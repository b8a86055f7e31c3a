"""Numbers that docs/*.md quote in prose, against a fresh computation.

Measured numbers in the docs are either included from a generated file (docs/results.md,
docs/montecarlo_results.md, docs/build_times.md, BENCHMARKS.md, the README's generated block)
or recomputed here: a change that moves one fails this test until the prose is updated.
Constants and parameters (the paper's, REFERENCE_DATA's, the code's defaults) are not
measurements and are not listed.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

import urbanflight as uf

ROOT = Path(__file__).resolve().parents[2]


def _doc(name: str) -> str:
    return " ".join((ROOT / "docs" / name).read_text(encoding="utf-8").split())  # prose wraps anywhere


# docs/wind.md, "Calibration of the defaults": street centre lines across the default city,
# flown at 10 m/s (t = arc length / 10), sampled every 0.25 m as tests/cpp/test_wind_urban.cpp does.
_ROUTE_M = np.array(
    [[-200, -120, 20], [120, -120, 20], [120, -40, 25], [-200, -40, 25], [-200, 120, 35], [200, 120, 40]],
    dtype=float,
)


def _reference_route():
    points, times, s_m = [], [], 0.0
    for a, b in zip(_ROUTE_M[:-1], _ROUTE_M[1:]):
        length = float(np.linalg.norm(b - a))
        along = np.arange(0.0, length, 0.25)
        points.append(a + np.outer(along / length, b - a))
        times.append((s_m + along) / 10.0)
        s_m += length
    return np.concatenate(times), np.concatenate(points)


def test_wind_md_reference_route_maxima_match_the_field():
    t, p = _reference_route()
    field = uf.wind.Urban()
    assert not np.any(uf.environment.default_city().contains(p))  # the route keeps to the streets
    vmax = float(np.max(np.linalg.norm(field.velocity(t, p), axis=1)))
    omax = float(np.max(np.linalg.norm(field.angular_velocity(t, p), axis=1)))
    text = _doc("wind.md")
    quoted_v = re.search(r"max \|w\| = ([0-9.]+) m/s", text)
    quoted_o = re.search(r"max \|omega_c\| = ([0-9.]+) rad/s", text)
    assert quoted_v, "docs/wind.md no longer quotes the reference route's max |w|"
    assert quoted_o, "docs/wind.md no longer quotes the reference route's max |omega_c|"
    assert quoted_v.group(1) == f"{vmax:.2f}", (
        f"docs/wind.md: max |w| = {quoted_v.group(1)}, the field gives {vmax:.4f}"
    )
    assert quoted_o.group(1) == f"{omax:.2f}", (
        f"docs/wind.md: max |omega_c| = {quoted_o.group(1)}, the field gives {omax:.4f}"
    )

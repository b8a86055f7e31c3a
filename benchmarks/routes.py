"""Seeded route generators of the Python benchmarks: the distributions of the C++ route
benchmark (benchmarks/bench_planner_routes.cpp), half street grids and half random turns."""

from __future__ import annotations

import numpy as np


def street_grid(rng, n=10):
    """Legs of 40-120 m along x or y, turning +-90 deg or going straight, 15-40 m altitude."""
    p = np.array([0.0, 0.0, rng.uniform(15, 40)])
    heading, w = 0, [p.copy()]
    dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    for _ in range(n - 1):
        heading = (heading + int(rng.integers(-1, 2))) % 4
        p = p + rng.uniform(40, 120) * np.array([*dirs[heading], 0.0])
        if rng.integers(0, 4) == 0:
            p[2] = np.clip(p[2] + 5.0 * int(rng.integers(-1, 2)), 15, 40)
        w.append(p.copy())
    return np.array(w)


def random_turns(rng, n=10):
    """Headings changing by up to +-150 deg, legs log-uniform over 5-200 m, climbs of +-5 m."""
    p, psi, w = np.array([0.0, 0.0, 30.0]), 0.0, []
    w.append(p.copy())
    for _ in range(n - 1):
        psi += rng.uniform(-np.radians(150), np.radians(150))
        length = 5.0 * 40.0 ** rng.uniform()
        p = p + np.array([length * np.cos(psi), length * np.sin(psi), 0.0])
        p[2] = np.clip(p[2] + rng.uniform(-5, 5), 10, 60)
        w.append(p.copy())
    return np.array(w)


def route(rng, i, n=10):
    """Route i of the distribution: even i a street grid, odd i random turns."""
    return street_grid(rng, n) if i % 2 == 0 else random_turns(rng, n)

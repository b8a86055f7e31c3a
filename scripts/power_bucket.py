#!/usr/bin/env python3
"""The S1000's electrical power against speed in level flight, still air (docs/power.md):
writes docs/power_bucket.csv (the numbers) and docs/power_bucket.png (the figure), with
the power split into induced, parasite and profile parts.

    .venv/bin/python scripts/power_bucket.py [--out docs]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from types import SimpleNamespace

import numpy as np

import urbanflight as uf
from urbanflight import power


class Level:
    duration = 0.0

    def __init__(self, speed):
        self.v = np.array([speed, 0.0, 0.0])

    def sample(self, t):
        n = np.size(t)
        return SimpleNamespace(velocity=np.tile(self.v, (n, 1)), acceleration=np.zeros((n, 3)))


def bucket(speeds, vehicle=None, model=None):
    """Rows (speed, electrical, induced + climb shaft, parasite shaft, profile shaft) [W]."""
    vehicle = vehicle or uf.vehicles.s1000()
    model = model or power.PowerModel.s1000()
    kappa = min(model.induced_power_factor, 1.0 / model.figure_of_merit)
    rows = []
    for s in speeds:
        p = uf.required_power(Level(s), vehicle, t=[0.0], model=model)
        parasite = p.thrust_n[0] * p.sin_alpha[0] * p.airspeed_mps[0]  # T . v_a = -D . v_a
        induced = kappa * p.thrust_n[0] * p.induced_velocity_mps[0]
        rows.append(
            (float(s), float(p.power_w[0]), float(induced), float(parasite), float(p.profile_power_w[0]))
        )
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs")
    args = ap.parse_args()
    rows = bucket(np.arange(0.0, 16.01, 0.5))
    csv_path = args.out / "power_bucket.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "speed_mps",
                "electrical_power_w",
                "induced_shaft_power_w",
                "parasite_shaft_power_w",
                "profile_shaft_power_w",
            ]
        )
        for r in rows:
            w.writerow([f"{r[0]:.1f}"] + [f"{x:.1f}" for x in r[1:]])
    import matplotlib as mpl

    mpl.use("Agg")
    from matplotlib.figure import Figure

    a = np.array(rows)
    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.plot(a[:, 0], a[:, 1], "k-", lw=2, label="electrical (battery)")
    ax.plot(a[:, 0], a[:, 2], "--", label="induced (shaft)")
    ax.plot(a[:, 0], a[:, 3], "--", label="parasite (shaft)")
    ax.plot(a[:, 0], a[:, 4], "--", label="profile (shaft)")
    k = int(np.argmin(a[:, 1]))
    ax.plot(a[k, 0], a[k, 1], "ko")
    ax.set_xlabel("level-flight airspeed [m/s]")
    ax.set_ylabel("power [W]")
    ax.set_title("DJI S1000, 9.5 kg, still air: the power bucket")
    ax.grid(alpha=0.3)
    ax.legend()
    png = args.out / "power_bucket.png"
    fig.savefig(png, dpi=100)
    print(
        f"minimum {a[k, 1]:.0f} W at {a[k, 0]:.1f} m/s; hover {a[0, 1]:.0f} W; "
        f"10 m/s {a[20, 1]:.0f} W; 15 m/s {a[30, 1]:.0f} W -> {csv_path}, {png}"
    )


if __name__ == "__main__":
    main()

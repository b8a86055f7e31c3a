"""The main job's demo runs headless, writes its outputs and drifts downwind."""

from __future__ import annotations

import json

import numpy as np

from urbanflight import cli, demo, wind


def test_demo_drifts_downwind_and_writes_outputs(tmp_path):
    assert cli.main(["demo", "--out", str(tmp_path), "--duration", "4"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert (tmp_path / "drift.png").stat().st_size > 10_000
    log = np.load(tmp_path / "log.npz")
    assert np.all(np.isfinite(log["position_m"]))
    assert set(log.files) == {
        "t_s",
        "position_m",
        "velocity_mps",
        "euler_rad",
        "wind_mps",
        "air_angular_velocity_radps",
    }
    # Released at hover thrust, the vehicle is carried by the wind: the drift
    # points along the mean wind at the start and grows with time.
    mean = wind.Urban().velocity(0.0, demo.START_ENU_M)
    drift = np.array(summary["drift_enu_m"])
    assert summary["drift_m"] > 1.0
    assert np.dot(drift[:2], mean[:2]) / (np.linalg.norm(drift[:2]) * np.linalg.norm(mean[:2])) > 0.8
    assert 0 < summary["max_wind_mps"] < 10


def test_demo_is_deterministic_for_a_seed():
    a = demo.simulate(duration_s=1.0, seed=3)
    b = demo.simulate(duration_s=1.0, seed=3)
    c = demo.simulate(duration_s=1.0, seed=4)
    assert np.array_equal(a["position"], b["position"])
    assert not np.array_equal(a["wind"], c["wind"])

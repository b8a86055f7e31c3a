"""Gain identification on the urban route (issue 15): the default mission flown with the
autopilot's true gains at 0.4x and 2.5x nominal; every altitude and attitude gain estimate in
the mission summary ends within 10 % of the truth (the configured scale x nominal, which the
augmentation does not know), with a confidence that covers it."""

from __future__ import annotations

import numpy as np
import pytest

import urbanflight as uf
from urbanflight import mission

_KEYS = ("altitude_gains", "attitude_kp", "attitude_ki", "attitude_kd")


def _true_gains(vehicle, scale):
    """The autopilot's gains from the documented nominal rule (docs/control.md, section 2),
    computed here from the vehicle's inertia, not read from the controller."""
    j = np.diag(np.asarray(vehicle.inertia_kgm2, dtype=float))
    wn, zeta = np.array([5.0, 5.0, 3.0]), 0.8
    kp = j * wn**2
    return {
        "altitude_gains": scale * np.array([4.0, 1.0, 3.0]),
        "attitude_kp": scale * kp,
        "attitude_ki": scale * 0.4 * kp,
        "attitude_kd": scale * 2.0 * zeta * j * wn,
    }


@pytest.mark.parametrize("scale", [0.4, 2.5])
def test_urban_route_identifies_the_autopilot_gains_within_10_percent(scale):
    s = mission.default_scenario()
    s.controller.baseline_gain_scale = scale
    r = mission.run_mission(s)
    truth = _true_gains(uf.vehicles.s1000(), scale)
    sm = r.summary
    for key in _KEYS:
        est, std = np.asarray(sm[key]), np.asarray(sm[key + "_std"])
        np.testing.assert_allclose(est, truth[key], rtol=0.10, err_msg=key)
        assert np.all(std >= 0.0), key
        # The confidence covers the truth: within 3 standard deviations (+ 1 %).
        assert np.all(np.abs(est - truth[key]) <= 3.0 * std + 0.01 * truth[key]), (key, est, std)
    assert sm["gains_identified"] == [True, True, True, True]
    # Without the identification the estimates stayed at nominal (issue 15: ratio of the
    # final estimates between true scales 0.4 and 1.0 was 0.99); now they follow the truth.
    assert sm["altitude_gains"][0] == pytest.approx(4.0 * scale, rel=0.10)


def test_tracking_result_carries_the_confidence():
    traj = uf.plan([[0, 0, 10], [20, 0, 10], [20, 15, 12]])
    r = uf.track(traj, baseline_gain_scale=2.5)
    n = len(r.time)
    for key in _KEYS:
        assert getattr(r, key + "_std").shape == (n, 3)
        assert np.all(np.isfinite(getattr(r, key + "_std")))
    assert r.gains_identified.shape == (n, 4)
    assert r.gains_identified.dtype == bool
    # Not identified before any data: the prior's width (projection [0.1, 5] x nominal).
    np.testing.assert_allclose(r.altitude_gains_std[0], 4.9 * np.array([4.0, 1.0, 3.0]))
    assert not r.gains_identified[0].any()

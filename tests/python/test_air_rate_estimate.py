"""Drag torque and air angular velocity estimates on the urban route (issue 15): the drag
torque error RMS at most 30 % of the true torque's RMS, the air angular velocity error RMS at
most 0.2 rad/s, and no inversion spikes (the error never exceeds the largest true air rate);
axes reported unobservable are those whose true air-relative rate is small."""

from __future__ import annotations

import numpy as np
import pytest

from urbanflight import mission


@pytest.fixture(scope="module")
def run():
    return mission.run_mission()


def _rms(x):
    return float(np.sqrt(np.mean(np.sum(np.asarray(x) ** 2, axis=1))))


def test_drag_torque_error_is_at_most_30_percent_of_the_signal(run):
    true, hat = run.log["drag_torque_true_nm"], run.log["drag_torque_hat_nm"]
    assert _rms(true) > 0.0
    assert _rms(hat - true) <= 0.30 * _rms(true)


def test_air_angular_velocity_error_rms_and_no_spikes(run):
    true, hat = run.log["air_angular_velocity_true"], run.log["air_angular_velocity_hat"]
    err = np.linalg.norm(hat - true, axis=1)
    assert _rms(hat - true) <= 0.2
    # The regularised inversion on main spiked to ~3x the largest true rate; the observer's
    # error stays below the largest true air angular velocity itself.
    assert np.max(err) < np.max(np.linalg.norm(true, axis=1))
    assert np.all(np.isfinite(hat))


def test_unobservable_axes_are_those_with_a_small_true_air_relative_rate(run):
    # The truth's air-relative rate from the true torque -c_tau omega_a |omega_a| (the S1000
    # preset's c_tau), independent of the estimator: where it is well above the threshold
    # (0.2 rad/s) the estimator must call the axis observable on nearly every sample.
    c_tau = np.array([0.03, 0.03, 0.05])
    omega_a = np.sqrt(np.abs(run.log["drag_torque_true_nm"]) / c_tau)
    flag = run.log["air_rate_observable"]
    assert flag.shape == omega_a.shape
    assert flag.dtype == bool
    strong = omega_a > 0.4
    assert strong.sum() > 0
    assert flag[strong].mean() > 0.9

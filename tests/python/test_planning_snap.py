"""Snap-limited straight legs against ruckig (issue 11, continuous body rates).

ruckig (PyPI) is the oracle for the time-optimal jerk-limited move under the same speed,
acceleration and jerk limits; it has no snap limit, so the planner's duration may only be
longer, and the difference is what the snap limit (derived from the vehicle's roll/pitch
angular-acceleration limit, docs/planner.md "Snap-limited straight legs") costs.
"""

from __future__ import annotations

import numpy as np
import pytest

import urbanflight as uf

ruckig = pytest.importorskip("ruckig")


def _ruckig_duration(d, v, a, j):
    inp = ruckig.InputParameter(1)
    inp.current_position = [0.0]
    inp.target_position = [d]
    inp.max_velocity = [v]
    inp.max_acceleration = [a]
    inp.max_jerk = [j]
    traj = ruckig.Trajectory(1)
    assert ruckig.Ruckig(1).calculate(inp, traj) == ruckig.Result.Working
    return traj.duration


def _limits():
    lim = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000())
    lim.max_speed_mps = 10.0
    lim.max_accel_mps2 = 5.0
    lim.max_jerk_mps3 = 20.0
    return lim


def _leg(d, lim):
    return uf.plan([[0.0, 0.0, 20.0], [d, 0.0, 20.0]], limits=lim)


def test_50m_rest_to_rest_within_15_percent_of_ruckig():
    t_ruckig = _ruckig_duration(50.0, 10.0, 5.0, 20.0)
    t_ours = _leg(50.0, _limits()).duration
    print(
        f"[snap cost] 50 m v10 a5 j20: ours {t_ours:.4f} s, ruckig {t_ruckig:.4f} s, "
        f"ratio {t_ours / t_ruckig:.4f}"
    )
    assert t_ours >= t_ruckig * (1.0 - 1e-9)
    assert t_ours <= 1.15 * t_ruckig


@pytest.mark.parametrize("d", [0.5, 2.0, 5.0, 10.0, 20.0, 100.0, 500.0])
def test_never_faster_than_the_jerk_limited_optimum(d):
    # ruckig's duration is the minimum under v/a/j: a shorter plan would break a limit.
    t_ruckig = _ruckig_duration(d, 10.0, 5.0, 20.0)
    t_ours = _leg(d, _limits()).duration
    print(f"[snap cost] {d:g} m: ours {t_ours:.4f} s, ruckig {t_ruckig:.4f} s, ratio {t_ours / t_ruckig:.4f}")
    assert t_ours >= t_ruckig * (1.0 - 1e-9)


def test_jerk_and_body_rate_continuous_along_the_leg():
    lim = _limits()
    traj = _leg(50.0, lim)
    dt = 1e-4
    t = np.arange(0.0, traj.duration, dt)
    s = traj.sample(t)
    # Finite snap and angular acceleration everywhere (no jump of jerk or body rate): the
    # differences over one step stay within the limits the planner derives them from.
    snap = np.linalg.norm(np.diff(s.jerk, axis=0), axis=1) / dt
    alpha = np.diff(s.body_rate, axis=0) / dt
    roll_pitch = np.linalg.norm(alpha[:, :2], axis=1)
    assert roll_pitch.max() <= lim.max_roll_accel_radps2 * (1.0 + 1e-6)
    # The snap of a level leg is at most the roll-acceleration share times the thrust
    # (|alpha| >= |snap| / |f| cos^2(tilt) at the piece ends where the jerk is 0).
    f_max = np.max(s.thrust)
    assert snap.max() <= lim.max_roll_accel_radps2 * f_max * (1.0 + 1e-6)
    # Zero acceleration and jerk at both ends (C3 junctions with whatever comes next).
    end = traj.sample(np.array([0.0, traj.duration]))
    assert np.abs(end.acceleration).max() < 1e-9
    assert np.abs(end.jerk).max() < 1e-9
